//! The first screen's "Which reading of eq. (8)?" table: `tables/eq8_readings.json` as
//! the page shows it. Renders only; the reading is the `eq8-readings` node's.

use serde::Serialize;

use super::cells::{Cell, Table, align_headers, header, header_titled, number_cell, text_cell};
use super::model::ReportModel;
use crate::format::fixed;
use crate::tables::eq8_readings::{Eq8Readings, Place, reading_words};

#[derive(Debug, Serialize)]
pub struct Eq8View {
    /// The node's sentence.
    pub reading: String,
    pub table: Table,
}

pub fn build(model: &ReportModel) -> Option<Eq8View> {
    let r = model.eq8_readings.as_ref()?;
    Some(Eq8View { reading: r.reading.clone(), table: table(r) })
}

/// "12.5 % (median 0.048 mm)", the typical ones marked.
fn place_cell(p: &Place) -> Cell {
    let text = format!("{} % (median {} mm){}", fixed(100.0 * p.fraction_at_least, 1), fixed(p.median_mm, 3), if p.typical { "" } else { " — outside" });
    Cell {
        title: Some(format!(
            "typicality {} (inside the central 95 % at 0.05 or more); at or below the paper’s: {} %",
            fixed(p.typicality, 3),
            fixed(100.0 * p.fraction_at_or_below, 1)
        )),
        class: Some(if p.typical { "typical" } else { "atypical" }),
        ..number_cell(text, false)
    }
}

fn table(r: &Eq8Readings) -> Table {
    let mut headers = vec![header("Paper’s number"), header("Paper")];
    for reading in &r.readings {
        headers.push(header_titled(
            &format!("Cost {}", reading_words(&reading.cost_sites)),
            &format!("{}: share of the {} testbeds at least the paper’s, and their median", reading.folder, reading.members),
        ));
    }
    let mut rows: Vec<Vec<Cell>> = Vec::new();
    for e in &r.effects {
        let mut row = vec![
            Cell { title: Some(e.source.clone()), ..text_cell(format!("{} gains over {}", e.a_label, e.b_label)) },
            number_cell(format!("{} mm", fixed(e.paper_diff_mm, 3)), false),
        ];
        row.extend(e.under.iter().map(place_cell));
        rows.push(row);
    }
    for m in &r.means {
        let mut row = vec![text_cell(format!("{} mean", m.label)), number_cell(format!("{} mm", fixed(m.paper_mm, 3)), false)];
        row.extend(m.under.iter().map(place_cell));
        rows.push(row);
    }
    let notes = vec![
        "Each cell: the share of testbeds whose difference (or mean) is at least the paper’s, and the testbeds’ median; “outside” marks a paper’s number outside the central 95 % of the testbeds.".to_string(),
    ];
    align_headers(Table { id: "eq8-readings".into(), headers, rows, notes })
}
