//! Every fit of a sweep as `tables/sweep-<id>.csv`, written directly in the bytes polars
//! writes (its float form is `zmij`'s), and `.parquet`, through polars.

use std::fmt::Write;

use polars::prelude::*;

use super::SweepRows;
use crate::tables::csv::{header, text_cell};

const COLUMNS: [&str; 10] = ["size", "sites", "held_out_sites", "n", "mean_mm", "max_mm", "diagonal_mm", "hull_area_mm2", "tre_pred_rms_mm", "ill_conditioned"];

fn frame(rows: &SweepRows) -> PolarsResult<DataFrame> {
    let [size, sites, held_out_sites, n, mean_mm, max_mm, diagonal_mm, hull_area_mm2, tre_pred_rms_mm, ill_conditioned] = COLUMNS.map(PlSmallStr::from);
    DataFrame::new(
        rows.len(),
        vec![
            Column::new(size, &rows.size),
            Column::new(sites, &rows.sites),
            Column::new(held_out_sites, &rows.held_out_sites),
            Column::new(n, &rows.n),
            Column::new(mean_mm, &rows.mean_mm),
            Column::new(max_mm, &rows.max_mm),
            Column::new(diagonal_mm, &rows.diagonal_mm),
            Column::new(hull_area_mm2, &rows.hull_area_mm2),
            Column::new(tre_pred_rms_mm, &rows.tre_pred_rms_mm),
            Column::new(ill_conditioned, &rows.ill_conditioned),
        ],
    )
}

/// The rows as CSV, one line a fit, in the frame's columns.
fn csv(rows: &SweepRows) -> Vec<u8> {
    let mut out = header(&COLUMNS);
    out.reserve(rows.len() * 120);
    let mut float = zmij::Buffer::new();
    for i in 0..rows.len() {
        let _ = write!(out, "{},{},{},{},", rows.size[i], text_cell(&rows.sites[i]), rows.held_out_sites[i], rows.n[i]);
        for v in [rows.mean_mm[i], rows.max_mm[i], rows.diagonal_mm[i], rows.hull_area_mm2[i]] {
            out.push_str(float.format(v));
            out.push(',');
        }
        if let Some(v) = rows.tre_pred_rms_mm[i] {
            out.push_str(float.format(v));
        }
        let _ = writeln!(out, ",{}", rows.ill_conditioned[i]);
    }
    out.into_bytes()
}

/// (CSV, Parquet) bytes.
pub fn sweep_files(rows: &SweepRows) -> PolarsResult<(Vec<u8>, Vec<u8>)> {
    Ok((csv(rows), crate::tables::frame::parquet_bytes(&mut frame(rows)?)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct CSV is the one polars writes of the same frame, cell for cell.
    #[test]
    fn the_csv_is_polars_csv_of_the_frame() {
        let mut rows = SweepRows::default();
        let values = [0.30000000000000004, 2500.0, 2.5e-7, 1e16, 123456.789, 1.0 / 3.0, 0.0, 7e-5, -1.25e-6, 1e300];
        for (i, &v) in values.iter().enumerate() {
            rows.size.push(3 + i as u32);
            rows.sites.push(match i {
                1 => "=S1 S2".into(),
                2 => "S1,\"S2\"".into(),
                _ => format!("S0{i} S1{i} S2{i}"),
            });
            rows.held_out_sites.push(13 - i as u32);
            rows.n.push(52);
            rows.mean_mm.push(v);
            rows.max_mm.push(v * 3.0);
            rows.diagonal_mm.push(305.16389039334257 + v);
            rows.hull_area_mm2.push(v / 7.0);
            rows.tre_pred_rms_mm.push((i % 3 != 0).then_some(v + 0.5));
            rows.ill_conditioned.push(i % 2 == 0);
        }
        let polars = crate::tables::frame::csv_bytes(&frame(&rows).unwrap(), &["sites"]).unwrap();
        assert_eq!(String::from_utf8(csv(&rows)).unwrap(), String::from_utf8(polars).unwrap());
    }
}
