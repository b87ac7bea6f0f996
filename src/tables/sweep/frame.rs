//! Every fit of a sweep as `tables/sweep-<id>.csv` and `.parquet`, through polars.

use polars::prelude::*;

use super::SweepRows;

fn frame(rows: &SweepRows) -> PolarsResult<DataFrame> {
    DataFrame::new(
        rows.len(),
        vec![
            Column::new("size".into(), &rows.size),
            Column::new("sites".into(), &rows.sites),
            Column::new("held_out_sites".into(), &rows.held_out_sites),
            Column::new("n".into(), &rows.n),
            Column::new("mean_mm".into(), &rows.mean_mm),
            Column::new("max_mm".into(), &rows.max_mm),
            Column::new("diagonal_mm".into(), &rows.diagonal_mm),
            Column::new("hull_area_mm2".into(), &rows.hull_area_mm2),
            Column::new("tre_pred_rms_mm".into(), &rows.tre_pred_rms_mm),
            Column::new("ill_conditioned".into(), &rows.ill_conditioned),
        ],
    )
}

/// (CSV, Parquet) bytes.
pub fn sweep_files(rows: &SweepRows) -> PolarsResult<(Vec<u8>, Vec<u8>)> {
    let mut frame = frame(rows)?;
    Ok((crate::tables::frame::csv_bytes(&frame, &["sites"])?, crate::tables::frame::parquet_bytes(&mut frame)?))
}
