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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::eq8_readings::{Eq8ReadingsInput, MemberMeans, ReadingMembers, SaContrast, SaMean, eq8_readings};

    fn readings() -> Eq8Readings {
        let reading = |cost_sites: &str, gain: f64| ReadingMembers {
            cost_sites: cost_sites.into(),
            folder: format!("reports/{cost_sites}"),
            variants: vec![
                MemberMeans { variant: "small-3pt".into(), mean_mm: vec![1.0; 4] },
                MemberMeans { variant: "sa-small-3pt".into(), mean_mm: (0..4).map(|i| 1.0 - gain * f64::from(i)).collect() },
            ],
        };
        eq8_readings(&Eq8ReadingsInput {
            readings: vec![reading("base", 0.01), reading("training", 0.2)],
            contrasts: vec![SaContrast {
                a: "sa-small-3pt".into(),
                a_label: "SA Small 3-point".into(),
                b: "small-3pt".into(),
                b_label: "Small 3-point".into(),
                paper_diff_mm: 0.412,
                source: "the annealing’s gain on its base".into(),
            }],
            means: vec![SaMean { variant: "sa-small-3pt".into(), label: "SA Small 3-point".into(), paper_mm: 0.594 }],
        })
    }

    #[test]
    fn the_table_shows_each_reading_as_the_node_placed_it() {
        let model = ReportModel { eq8_readings: Some(readings()), ..ReportModel::example() };
        let view = build(&model).unwrap();
        assert_eq!(view.reading, model.eq8_readings.as_ref().unwrap().reading);
        let headers: Vec<&str> = view.table.headers.iter().map(|h| h.text.as_str()).collect();
        assert_eq!(headers, ["Paper’s number", "Paper", "Cost over its base’s training sites", "Cost over every training site"]);
        let rows: Vec<Vec<&str>> = view.table.rows.iter().map(|r| r.iter().map(|c| c.text.as_str()).collect()).collect();
        // Gains 0, 0.01, 0.02, 0.03 (base) and 0, 0.2, 0.4, 0.6 (training) against 0.412.
        assert_eq!(rows[0], ["SA Small 3-point gains over Small 3-point", "0.412 mm", "0.0 % (median 0.015 mm) — outside", "25.0 % (median 0.300 mm)"]);
        assert_eq!(rows[1], ["SA Small 3-point mean", "0.594 mm", "100.0 % (median 0.985 mm) — outside", "75.0 % (median 0.700 mm)"]);
        let html = crate::report::render(&model).unwrap().index_html;
        assert!(
            html.contains("<h3 id=\"eq8-readings\">Which reading of eq. (8)?</h3>") && html.contains("the testbeds favour the cost over every training site")
        );
        assert!(!crate::report::render(&ReportModel::example()).unwrap().index_html.contains("eq8-readings"), "no section without the node's result");
    }
}
