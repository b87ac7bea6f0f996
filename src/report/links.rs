//! "Robot to robot": `tables/links.json` as the page shows it — each link's transform and
//! its errors, the links compared on their common sites, and per robot pair the reading
//! of which link to use. Renders only; the readings are the `links` node's.

use serde::Serialize;

use super::cells::{Cell, Table, align_headers, header, header_titled, number_cell, text_cell};
use super::model::ReportModel;
use crate::format::{fixed, fixed_or_na, p_value, signed_difference};
use crate::tables::links::{Link, LinkTable};

#[derive(Debug, Serialize)]
pub struct LinksView {
    /// Per robot pair, the node's sentence.
    pub readings: Vec<String>,
    pub transforms: Table,
    pub errors: Table,
    pub comparisons: Option<Table>,
    /// One table per link with a sweep, file order: (caption, table).
    pub sweeps: Vec<(String, Table)>,
    /// The links whose two fits are both upside down, said once.
    pub flipped: Option<String>,
}

pub fn build(model: &ReportModel) -> Option<LinksView> {
    let t = model.links.as_ref()?;
    let flipped: Vec<&str> = t.links.iter().filter(|l| l.both_flipped).map(|l| l.id.as_str()).collect();
    Some(LinksView {
        readings: t.readings.iter().map(|r| r.text.clone()).collect(),
        transforms: transforms(t),
        errors: errors(t),
        comparisons: comparisons(t),
        sweeps: t.links.iter().filter_map(sweep).collect(),
        flipped: (!flipped.is_empty()).then(|| {
            format!(
                "Both registrations of {} {} are judged upside down by the same site file (see the warning above): each is mirrored, but the link composes two \
                 mirrors, so it is a proper rigid map between the two robots and exports as one.",
                if flipped.len() == 1 { "link" } else { "links" },
                flipped.join(", ")
            )
        }),
    })
}

fn ends(l: &Link) -> String {
    format!("{} ({}) → {} ({})", l.from.robot, l.from.label, l.to.robot, l.to.label)
}

fn transforms(t: &LinkTable) -> Table {
    let headers = vec![
        header("Link"),
        header("Method"),
        header("From → to"),
        header_titled("x, y, z (mm)", "Translation of the link: where the first robot's base origin lies in the second robot's base frame"),
        header_titled("Roll, pitch, yaw (rad)", "Euler ZYX of the rotation, as `regpipe export --link` prints it"),
        header_titled("Angle (rad)", "The angle of the link's rotation: how far the two base frames are turned apart"),
    ];
    let rows = t
        .links
        .iter()
        .map(|l| {
            vec![
                text_cell(l.id.clone()),
                text_cell(l.method.as_str()),
                text_cell(ends(l)),
                number_cell(l.xyz_mm.map(|v| fixed(v, 3)).join(", "), false),
                number_cell(l.rpy_rad.map(|v| fixed(v, 5)).join(", "), false),
                number_cell(fixed(l.angle_from_identity_rad, 5), false),
            ]
        })
        .collect();
    align_headers(Table { id: "link-transforms".into(), headers, rows, notes: Vec::new() })
}

fn errors(t: &LinkTable) -> Table {
    let headers = vec![
        header("Link"),
        header_titled("Common sites", "Sites both robots touched in the evaluation selection"),
        header_titled("In sample: mean, max (mm)", "|H p_a − p_b| between the two robots' per-site mean touches, with every fit as trained"),
        header_titled("Site left out: mean, max (mm)", "The same with the site left out of every fit that used it: the error to expect at a new place"),
        header_titled(
            "Predicted RMS (mm)",
            "sqrt(TRE_a² + TRE_b²) from each robot's FLE and training pattern (Fitzpatrick), plus the scatter of the touches compared",
        ),
        header_titled("FLE (mm)", "Each robot's localisation error, from repeated touches or, with one touch per site, from least-squares residuals"),
    ];
    let pair =
        |s: Option<crate::tables::links::ErrorSummary>| s.map_or_else(|| "n/a".to_string(), |s| format!("{}, {}", fixed(s.mean_mm, 3), fixed(s.max_mm, 3)));
    let rows = t
        .links
        .iter()
        .map(|l| {
            let loso = match (l.loso, l.in_sample) {
                (Some(o), Some(i)) if o.sites < i.sites => format!("{} ({} of {} sites)", pair(Some(o)), o.sites, i.sites),
                (o, _) => pair(o),
            };
            vec![
                text_cell(l.id.clone()),
                number_cell(l.common_sites.len().to_string(), false),
                number_cell(pair(l.in_sample), false),
                Cell { title: l.loso_note.clone(), ..number_cell(loso, false) },
                number_cell(fixed_or_na(l.predicted.map(|p| p.mean_mm), 3), false),
                number_cell(format!("{} / {}", fixed_or_na(l.from.fle_rms_mm, 3), fixed_or_na(l.to.fle_rms_mm, 3)), false),
            ]
        })
        .collect();
    let mut notes: Vec<String> = t.links.iter().filter_map(|l| l.loso_note.as_ref().map(|n| format!("{}: {n}.", l.id))).collect();
    let sources: Vec<String> =
        t.links.iter().flat_map(|l| [&l.from, &l.to]).map(|e| format!("{}: {}", e.robot, e.fle_source.describe())).fold(Vec::new(), |mut seen, s| {
            if !seen.contains(&s) {
                seen.push(s);
            }
            seen
        });
    notes.push(format!("FLE per robot (from / to): {}.", sources.join("; ")));
    align_headers(Table { id: "link-errors".into(), headers, rows, notes })
}

fn sweep(l: &Link) -> Option<(String, Table)> {
    let s = l.sweep.as_ref()?;
    let headers = vec![
        header_titled("Sites", "How many sites both robots train on"),
        header_titled("Fits", "Subsets fitted (a seeded sample of at most max_subsets where there are more); degenerate ones, all on one line, left out"),
        header_titled("Held-out mean: 5 / 50 / 95 % (mm)", "Each fit's mean |H p_a − p_b| at the common sites outside its subset; the spread over the fits"),
        header_titled("Best subset", "The subset with the lowest held-out mean, and that mean: chosen after the fact, so optimistic"),
    ];
    let rows = s
        .sizes
        .iter()
        .map(|z| {
            let fits = if z.degenerate > 0 { format!("{} ({} degenerate)", z.fits, z.degenerate) } else { z.fits.to_string() };
            let fits = if z.sampled { format!("{fits}, sampled") } else { fits };
            vec![
                number_cell(z.size.to_string(), false),
                number_cell(fits, false),
                number_cell(format!("{} / {} / {}", fixed_or_na(z.q05_mm, 3), fixed_or_na(z.median_mm, 3), fixed_or_na(z.q95_mm, 3)), false),
                text_cell(format!("{} ({} mm)", z.best_sites.join(", "), fixed_or_na(z.best_mean_mm, 3))),
            ]
        })
        .collect();
    let notes = vec![format!(
        "Pool: {} (sites both robots train on). Each subset fits {}.",
        s.pool.join(", "),
        match l.method {
            crate::experiment::LinkMethod::ThroughBoard => "both robots' registrations by least squares, composed",
            crate::experiment::LinkMethod::Direct => "the robots' mean touches to each other by least squares",
        }
    )];
    let caption = format!("How many sites to link: link {} ({}), refitted on subsets of the common training sites", l.id, l.method.as_str());
    Some((caption, align_headers(Table { id: format!("link-sweep-{}", l.id).into(), headers, rows, notes })))
}

fn comparisons(t: &LinkTable) -> Option<Table> {
    if t.comparisons.is_empty() {
        return None;
    }
    let alpha = 1.0 - t.confidence;
    let headers = vec![
        header("Links"),
        header_titled("Sites", "Common sites where both links have a left-out error"),
        header_titled("Mean difference (mm)", "First link's left-out error minus the second's: negative when the first lands closer"),
        header("Closer at"),
        header_titled("Holm p", "Paired t-test on the per-site errors, the site the unit; Holm over the comparisons of the same two robots"),
    ];
    let rows = t
        .comparisons
        .iter()
        .map(|c| {
            vec![
                text_cell(format!("{} − {}", c.a, c.b)),
                number_cell(c.sites.len().to_string(), false),
                number_cell(signed_difference(c.mean_difference_mm), false),
                text_cell(format!("{}: {}, {}: {}", c.a, c.a_lower, c.b, c.b_lower)),
                number_cell(p_value(c.holm_p), c.holm_p.is_some_and(|p| p < alpha)),
            ]
        })
        .collect();
    Some(align_headers(Table { id: "link-comparisons".into(), headers, rows, notes: Vec::new() }))
}
