//! A `Draft` as the experiment file `regpipe init` writes: TOML written as text, so that
//! every section keeps the comment that explains it in the words of docs/formats.md.

use crate::toml_text::toml_string;
use std::fmt::Write;

use super::build::{Draft, RESIDUAL_FIELD_MIN_SITES, SPREAD_SITES, SWEEP_MAX_SIZE};
use crate::experiment::plan::{Reps, Selection};
use crate::registration::DEFAULT_MIN_ALTITUDE_MM;

/// An array of TOML values, on one line when it is short, else eight to a line.
fn array(items: &[String]) -> String {
    let one_line = format!("[{}]", items.join(", "));
    if one_line.len() <= 90 {
        return one_line;
    }
    let lines: Vec<String> = items.chunks(8).map(|chunk| format!("    {},", chunk.join(", "))).collect();
    format!("[\n{}\n]", lines.join("\n"))
}

fn strings(items: &[String]) -> String {
    array(&items.iter().map(|s| toml_string(s)).collect::<Vec<_>>())
}

fn reps(reps: &Reps) -> String {
    match reps {
        Reps::All => "\"all\"".into(),
        Reps::Only(list) => array(&list.iter().map(u32::to_string).collect::<Vec<_>>()),
    }
}

/// `text` as `# ` comment lines of at most about 90 characters.
fn comment(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 90 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

fn selection(out: &mut String, section: &str, s: &Selection) {
    let _ = writeln!(out, "[{section}]\nphase = {}\nreps = {}", toml_string(&s.phase), reps(&s.reps));
}

fn sites(list: &[String]) -> String {
    list.join(",")
}

/// The experiment file's text, naming the dataset folder as `dataset_ref` (relative to the
/// file's folder). The same draft gives the same bytes.
pub fn render(d: &Draft, dataset_ref: &str) -> String {
    let mut out = String::new();
    let source = d.source.map_or("no dataset.toml".to_string(), |s| format!("dataset.toml: {}", s.as_str()));
    comment(
        &mut out,
        &format!(
            "Experiment drafted by `regpipe init` from the dataset {} ({} sites, {} seatings; {source}). Each choice below comes from that data and \
             says why; edit any of it. Then `regpipe check` on this file says what is wrong or prints the plan, and `regpipe run` writes \
             reports/{}/. Paths are relative to this file; unknown keys are errors (docs/formats.md).",
            dataset_ref, d.site_count, d.seating_count, d.id
        ),
    );
    out.push('\n');

    out.push_str("[experiment]\n");
    out.push_str("# The output folder's name: reports/<id>/ (letters, digits, '-', '_', '.').\n");
    let _ = writeln!(out, "id = {}", toml_string(&d.id));
    let _ = writeln!(out, "title = {}", toml_string(&d.title));
    out.push_str("# The dataset folder (sites.csv, seatings.csv, optionally dataset.toml).\n");
    let _ = writeln!(out, "dataset = {}", toml_string(dataset_ref));
    out.push_str("# Every random stream (annealing, the site bootstrap, sampled sweeps) derives from it.\n");
    out.push_str("seed = 1\n");
    out.push_str("# confidence = 0.95       # of every interval and test (the default)\n");
    out.push_str("# description = \"...\"     # a paragraph for the report\n");
    comment(&mut out, "No `published`: it names a paper's printed numbers (paper/published.toml's format), which your own data does not have.");
    out.push('\n');

    let t = &d.phases.training;
    let e = &d.phases.evaluation;
    let why = if t.phase == e.phase {
        format!(
            "One phase, `{}`, trains and is scored (named with --train-phase / --eval-phase): its first rep, {}, trains and its other reps are scored.",
            t.phase,
            t.reps.describe()
        )
    } else if d.phases.from_names {
        format!("Chosen from the phase names: `{}` trains, `{}` is scored.", t.phase, e.phase)
    } else {
        format!("Named with --train-phase / --eval-phase: `{}` trains, `{}` is scored.", t.phase, e.phase)
    };
    comment(
        &mut out,
        &format!(
            "Which seatings train the variants: a phase of seatings.csv and its reps (\"all\", averaged per site where a method uses one point \
             per site, or a list such as [1, 2]). {why} Here {} seatings at {} sites train.",
            d.training_seatings,
            d.training_sites.len()
        ),
    );
    selection(&mut out, "registration", t);
    out.push('\n');
    comment(
        &mut out,
        &format!(
            "Which seatings are scored, each one: its error is the distance between where the registration maps the robot's reading and the \
             site's known position. Here {} seatings at {} sites.",
            d.scored_seatings, d.scored_sites
        ),
    );
    selection(&mut out, "evaluation", e);
    out.push('\n');

    comment(
        &mut out,
        "The robot cell. `board_up` is which way the breadboard's z axis (up out of the board, the cross product of sites.csv's x and y \
         axes) points in the robot base: \"+z\" (the default) for a robot standing on or beside the board, \"-z\" for one mounted upside down above it. A fit \
         whose board points the other way is warned about: most often two columns of sites.csv are swapped, or one is negated. `frames` \
         names the two frames `regpipe export` prints (defaults breadboard and base, one word each).",
    );
    out.push_str("[cell]\n# board_up = \"-z\"\n# frames = { breadboard = \"table\", robot_base = \"base_link\" }\n\n");
    out.push_str("# The report: index.html always; \"pdf\" also prints report.pdf with headless Chromium.\n");
    out.push_str("[report]\n# formats = [\"html\", \"pdf\"]\n\n");
    comment(
        &mut out,
        "Peg-in-hole trials in the dataset folder add Table III and Section V; the `variant` column of the file must name variants of this \
         experiment. The site bootstrap's resamples default to 2000.",
    );
    out.push_str("# [validation]\n# trials = \"peg_trials.csv\"\n# [uncertainty]\n# resamples = 2000\n\n");

    comment(
        &mut out,
        "Each [[variant]] is one registration strategy (`method`: three-point, combinatorial, annealing, clustering, least-squares or \
         residual-field) on its training sites, in order; docs/formats.md lists each method's options. Table II lists the variants in this \
         order and tests each against the one before it ([statistics] table2_order = [...] changes the order).",
    );
    out.push('\n');
    variants(&mut out, d);
    sweep(&mut out, d);
    out
}

fn variants(out: &mut String, d: &Draft) {
    let tri = &d.triangle;
    let [origin, x, third] = &tri.sites;
    comment(
        out,
        &format!(
            "Three-point (eqs. 1-5): the frame's origin is the first site, its x axis points toward the second, the third fixes the plane. Of \
             the {} triangles of training sites a three-point fit accepts (smallest altitude {DEFAULT_MIN_ALTITUDE_MM} mm or more), this one \
             spreads widest along its narrowest direction: the smaller singular value of its centred corners is {:.1} mm (the larger \
             {:.1} mm; docs/methods.md, \"Drafting an experiment\"). The origin {origin} is at its widest angle ({:.1}°), x points toward \
             the farther other corner {x} ({:.1} mm; {third} is {:.1} mm away).",
            tri.candidates, tri.narrow_mm, tri.wide_mm, tri.origin_angle_deg, tri.sides_mm[0], tri.sides_mm[1]
        ),
    );
    let _ = writeln!(out, "[[variant]]\nid = \"three-point\"\nlabel = {}", toml_string(&format!("3-point {}", sites(&tri.sites))));
    let _ = writeln!(out, "method = \"three-point\"\nsites = {}\n", strings(&tri.sites));

    match &d.spread {
        Some(spread) if !spread.usable => comment(
            out,
            &format!(
                "No combinatorial and annealing five-point variants: the five spread sites of the training sites (farthest-point \
                 sampling: {}) lie on a line, no triangle of them {DEFAULT_MIN_ALTITUDE_MM} mm wide.",
                spread.sites.iter().map(|(s, _)| s.as_str()).collect::<Vec<_>>().join(", ")
            ),
        ),
        Some(spread) => {
            let names: Vec<String> = spread.sites.iter().map(|(s, _)| s.clone()).collect();
            let steps: Vec<String> = spread.sites[2..].iter().map(|(s, gap)| format!("{s} ({gap:.1} mm)")).collect();
            comment(
                out,
                &format!(
                    "Combinatorial (eqs. 6-7): the mean of the three-point transforms of every triple of its sites that is not collinear \
                     (smallest altitude below `min_altitude_mm`, default 10). Five spread sites by farthest-point sampling: {} and {} are \
                     the training sites farthest apart ({:.1} mm), then each next site is the one farthest from its nearest chosen site: {}.",
                    names[0],
                    names[1],
                    spread.sites[0].1,
                    steps.join(", ")
                ),
            );
            let _ = writeln!(
                out,
                "[[variant]]\nid = \"combinatorial-5pt\"\nlabel = \"Combinatorial 5-point\"\nmethod = \"combinatorial\"\nsites = {}\n",
                strings(&names)
            );
            comment(
                out,
                "Simulated annealing (eqs. 8-15) refines its base's transform on the base's training seatings. `iterations` (default \
                 20000), `cooling_c` (2.0), `step_mm` (0.05) and `step_rad` (0.0002) tune it; a wide five-point base may need 200000 \
                 iterations to come near the least-squares optimum (docs/methods.md).",
            );
            out.push_str(
                "[[variant]]\nid = \"sa-combinatorial-5pt\"\nlabel = \"SA combinatorial 5-point\"\nmethod = \"annealing\"\nbase = \"combinatorial-5pt\"\n\n",
            );
        }
        None => comment(
            out,
            &format!("No combinatorial and annealing five-point variants: there are {} training sites, fewer than {SPREAD_SITES}.", d.training_sites.len()),
        ),
    }
    if !d.spread.as_ref().is_some_and(|s| s.usable) {
        out.push('\n');
    }

    let n = d.training_sites.len();
    comment(out, &format!("Least squares: the closed-form rigid fit over every training seating of all {n} training sites."));
    let _ = writeln!(out, "[[variant]]\nid = \"least-squares\"\nlabel = \"Least squares, all {n} sites\"\nmethod = \"least-squares\"");
    let _ = writeln!(out, "sites = {}\n", strings(&d.training_sites));

    if d.residual_field {
        comment(
            out,
            "A local correction: the least-squares fit plus a smooth field of its residuals at its training sites, the smoothing chosen by \
             leave-one-out on those sites alone. Scored at its own training sites it is in-sample; the report's leave-one-site-out \
             score is the one to expect elsewhere.",
        );
        out.push_str(
            "[[variant]]\nid = \"ls-residual-field\"\nlabel = \"Least squares + residual field\"\nmethod = \"residual-field\"\nbase = \"least-squares\"\n\n",
        );
    } else {
        comment(
            out,
            &format!(
                "No residual-field variant: there are {n} training sites, and its leave-one-out choice of smoothing needs \
                 {RESIDUAL_FIELD_MIN_SITES} or more."
            ),
        );
        out.push('\n');
    }
}

fn sweep(out: &mut String, d: &Draft) {
    let n = d.training_sites.len();
    let Some([lo, hi]) = d.sweep_sizes else {
        comment(out, &format!("No [[sweep]]: each of the {n} training sites is scored, so no subset of 3 or more training sites leaves a site to score."));
        return;
    };
    let why = if hi == SWEEP_MAX_SIZE && hi < n {
        format!("{SWEEP_MAX_SIZE}, a cap: beyond a dozen sites a least-squares fit changes little")
    } else if hi < n {
        format!("{hi}: every scored site is a training site, so each subset leaves one out to score")
    } else {
        format!("{hi}, all of them: scored sites that never train are left to score")
    };
    comment(
        out,
        &format!(
            "How many sites to touch, and which: least squares fitted on every subset of {lo} to {hi} of the {n} training sites (the pool: every \
             training site unless `pool = [...]`; the largest size is {why}). At most `max_subsets` fits per size (default 2000), beyond \
             it a seeded sample; each fit is scored only at the sites it did not train on. Writes tables/sweep-ls-size.json, .csv and \
             .parquet, and the report's sweep section."
        ),
    );
    let _ = writeln!(out, "[[sweep]]\nid = \"ls-size\"\nmethod = \"least-squares\"\nsizes = [{lo}, {hi}]");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::draft::build::{SpreadChoice, TriangleChoice};
    use crate::experiment::draft::phases::Phases;
    use crate::experiment::schema::ExperimentFile;

    fn draft(training: usize, scored_outside: bool) -> Draft {
        let training_sites: Vec<String> = (1..=training).map(|i| format!("P{i:02}")).collect();
        let hi = if scored_outside { training } else { training - 1 }.min(SWEEP_MAX_SIZE);
        Draft {
            id: "my-cell".into(),
            title: "my \"cell\": registration strategies".into(),
            site_count: training + 2,
            seating_count: 40,
            source: None,
            phases: Phases {
                training: Selection { phase: "verification".into(), reps: Reps::Only(vec![1]), robot: None },
                evaluation: Selection { phase: "verification".into(), reps: Reps::Only(vec![2, 3]), robot: None },
                from_names: false,
            },
            training_seatings: training,
            scored_seatings: 2 * training,
            scored_sites: training,
            triangle: TriangleChoice {
                sites: ["P03".into(), "P01".into(), "P02".into()],
                narrow_mm: 100.0,
                wide_mm: 150.0,
                sides_mm: [300.0, 200.0],
                origin_angle_deg: 90.0,
                candidates: 4,
            },
            spread: (training >= SPREAD_SITES)
                .then(|| SpreadChoice { sites: training_sites[..5].iter().enumerate().map(|(i, s)| (s.clone(), 100.0 - i as f64)).collect(), usable: true }),
            residual_field: training >= RESIDUAL_FIELD_MIN_SITES,
            sweep_sizes: (hi >= 3).then_some([3, hi]),
            training_sites,
        }
    }

    /// The comments' words as one paragraph, whatever their line breaks.
    fn prose(text: &str) -> String {
        text.lines().filter_map(|l| l.strip_prefix("# ")).collect::<Vec<_>>().join(" ")
    }

    fn parse(text: &str) -> ExperimentFile {
        toml::from_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    #[test]
    fn the_text_parses_as_an_experiment_file_with_every_drafted_section() {
        let text = render(&draft(10, false), "../raw-data/my cell");
        let file = parse(&text);
        assert_eq!(file.experiment.id.get_ref(), "my-cell");
        assert_eq!(file.experiment.title, "my \"cell\": registration strategies");
        assert_eq!(file.experiment.dataset.get_ref(), "../raw-data/my cell");
        let ids: Vec<&str> = file.variants.iter().map(|v| v.id.get_ref().as_str()).collect();
        assert_eq!(ids, ["three-point", "combinatorial-5pt", "sa-combinatorial-5pt", "least-squares", "ls-residual-field"]);
        assert_eq!(file.variants[0].sites.as_ref().unwrap().get_ref(), &["P03", "P01", "P02"]);
        assert_eq!(file.variants[3].sites.as_ref().unwrap().get_ref().len(), 10);
        assert_eq!(file.sweeps.len(), 1);
        assert_eq!(file.sweeps[0].sizes.as_ref().unwrap().get_ref(), &[3, 9]);
        assert!(file.cell.board_up.is_none() && file.report.formats.is_none() && file.experiment.published.is_none());
        for line in ["# board_up = \"-z\"", "[cell]", "[report]", "# formats = [\"html\", \"pdf\"]"] {
            assert!(text.lines().any(|l| l == line), "{line} missing:\n{text}");
        }
        assert!(prose(&text).contains("its first rep, 1, trains"), "{text}");
        assert!(text.lines().all(|l| l.chars().count() <= 100), "{text}");
    }

    #[test]
    fn fewer_sites_leave_out_variants_and_say_why() {
        let text = render(&draft(4, false), "../raw-data/my cell");
        let file = parse(&text);
        let ids: Vec<&str> = file.variants.iter().map(|v| v.id.get_ref().as_str()).collect();
        assert_eq!(ids, ["three-point", "least-squares"]);
        assert!(prose(&text).contains("there are 4 training sites, fewer than 5"), "{text}");
        assert!(prose(&text).contains("No residual-field variant: there are 4 training sites"), "{text}");
        let text = render(&draft(3, false), "../raw-data/my cell");
        assert!(parse(&text).sweeps.is_empty());
        assert!(prose(&text).contains("No [[sweep]]"), "{text}");
    }

    #[test]
    fn the_sweep_says_why_it_stops_where_it_does() {
        assert!(prose(&render(&draft(10, false), "../raw-data/my cell")).contains("is 9: every scored site is a training site"));
        assert!(prose(&render(&draft(7, true), "../raw-data/my cell")).contains("is 7, all of them"));
        let capped = render(&draft(20, true), "../raw-data/my cell");
        assert!(prose(&capped).contains("is 12, a cap"), "{capped}");
        assert_eq!(parse(&capped).sweeps[0].sizes.as_ref().unwrap().get_ref(), &[3, 12]);
        // 20 sites wrap onto several lines and still parse.
        assert_eq!(parse(&capped).variants[3].sites.as_ref().unwrap().get_ref().len(), 20);
    }

    #[test]
    fn strings_are_escaped() {
        assert_eq!(toml_string("a\"b\\c\nd\u{1}"), "\"a\\\"b\\\\c\\nd\\u0001\"");
        let parsed: toml::Table = toml::from_str(&format!("x = {}", toml_string("a\"b\\c\nd\u{1}é"))).unwrap();
        assert_eq!(parsed["x"].as_str(), Some("a\"b\\c\nd\u{1}é"));
    }
}
