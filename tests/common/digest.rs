//! The numbers of a report folder's tables in fixed formatting, for snapshots.

use std::fmt::Write;
use std::path::Path;

use serde_json::Value;

fn read(dir: &Path, name: &str) -> Option<Value> {
    let text = std::fs::read_to_string(dir.join(name)).ok()?;
    serde_json::from_str(&text).ok()
}

fn num(v: &Value, decimals: usize) -> String {
    match v.as_f64() {
        Some(x) => format!("{x:.decimals$}"),
        None => "null".into(),
    }
}

fn p(v: &Value) -> String {
    match v.as_f64() {
        Some(x) => format!("{x:.6e}"),
        None => "null".into(),
    }
}

fn flag(v: &Value) -> &'static str {
    match v.as_bool() {
        Some(true) => "*",
        Some(false) => "-",
        None => "null",
    }
}

/// Tables I-III and Section V, and each variant's mean/max error from errors.csv.
pub fn tables_digest(dir: &Path) -> String {
    let mut out = String::new();
    if let Some(t) = read(dir, "tables/table1.json") {
        out.push_str("Table I: variant n r p star\n");
        for r in t["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(out, "  {} {} {} {} {}", r["variant"].as_str().unwrap_or(""), r["n"], num(&r["r"], 6), p(&r["p"]), flag(&r["significant"]));
        }
    }
    if let Some(t) = read(dir, "tables/table2.json") {
        out.push_str("Table II: variant mean var | ks D p star | levene W p star | t-test t p star\n");
        for r in t["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} {} {} | {} {} {} | {} {} {} | {} {} {} {}",
                r["variant"].as_str().unwrap_or(""),
                num(&r["mean_mm"], 6),
                num(&r["variance_mm2"], 6),
                num(&r["ks_statistic"], 6),
                p(&r["ks_p"]),
                flag(&r["ks_significant"]),
                num(&r["levene_statistic"], 6),
                p(&r["levene_p"]),
                flag(&r["variance_significant"]),
                r["t_test"].as_str().unwrap_or("null"),
                num(&r["t_statistic"], 6),
                p(&r["t_p"]),
                flag(&r["mean_significant"]),
            );
        }
    }
    if let Some(t) = read(dir, "tables/table3.json") {
        out.push_str("Table III: variant successes/trials mean max ps ps_display conover_p star\n");
        for r in t["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} {}/{} {} {} {} {} {} {}",
                r["variant"].as_str().unwrap_or(""),
                r["successes"],
                r["trials"],
                num(&r["mean_mm"], 6),
                num(&r["max_mm"], 6),
                num(&r["ps"], 6),
                r["ps_display"].as_str().unwrap_or(""),
                p(&r["conover_p"]),
                flag(&r["significant"]),
            );
        }
    }
    if let Some(s) = read(dir, "tables/section5.json") {
        let _ = writeln!(
            out,
            "Section V: r_max {} p_max {} r_mean {} p_mean {}",
            num(&s["r_max_error"], 6),
            p(&s["p_max_error"]),
            num(&s["r_mean_error"], 6),
            p(&s["p_mean_error"])
        );
    }
    if let Some(s) = read(dir, "tables/section5.json") {
        let _ = writeln!(out, "Section V power at the paper's r: {} (n {})", num(&s["power_at_paper_r"], 6), s["n"]);
    }
    if let Some(a) = read(dir, "tables/agreement.json") {
        out.push_str("Agreement with the paper: table stars values\n");
        for (name, t) in a["tables"].as_object().into_iter().flatten() {
            let count = |k: &str| t.get(format!("{k}_agree")).map(|v| format!("{v}/{}", t[format!("{k}_total")])).unwrap_or("-".into());
            let _ = writeln!(out, "  {name} {} {}", count("stars"), count("values"));
        }
        let _ = writeln!(out, "  inputs {}", a["inputs"]);
    }
    if let Some(u) = read(dir, "tables/uncertainty.json") {
        out.push_str("Uncertainty: variant n_sites mean [site ci] [iid ci] max r [fisher ci]\n");
        let pair = |v: &Value| format!("[{} {}]", num(&v[0], 6), num(&v[1], 6));
        for r in u["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} {} {} {} {} {} {} {}",
                r["variant"].as_str().unwrap_or(""),
                r["n_sites"],
                num(&r["mean_mm"], 6),
                pair(&r["mean_ci"]),
                pair(&r["iid_mean_ci"]),
                num(&r["max_mm"], 6),
                num(&r["r"], 6),
                pair(&r["r_ci"]),
            );
        }
    }
    if let Some(t) = read(dir, "tables/paired.json") {
        out.push_str("Paired: variant previous n_sites diff t_p wilcoxon_p holm_p star\n");
        for r in t["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} {} {} {} {} {} {} {}",
                r["variant"].as_str().unwrap_or(""),
                r["previous"].as_str().unwrap_or(""),
                r["n_sites"],
                num(&r["mean_diff_mm"], 6),
                p(&r["t_p"]),
                p(&r["wilcoxon_p"]),
                p(&r["holm_p"]),
                flag(&r["significant"]),
            );
        }
    }
    if let Some(t) = read(dir, "tables/heldout.json") {
        out.push_str("Held out: variant in-sample held-out-sites loso (n mean max)\n");
        let summary = |v: &Value| if v.is_null() { "-".to_string() } else { format!("{} {} {}", v["n"], num(&v["mean_mm"], 6), num(&v["max_mm"], 6)) };
        for r in t["rows"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} | {} | {} | {}",
                r["variant"].as_str().unwrap_or(""),
                summary(&r["in_sample"]),
                summary(&r["held_out_sites"]),
                summary(&r["loso"]),
            );
        }
    }
    if let Some(t) = read(dir, "tables/like_for_like.json") {
        out.push_str("Like for like: a b n_sites | mean a mean b diff [lo hi] | wilcoxon p | assessable\n");
        for r in t["pairs"].as_array().into_iter().flatten() {
            let ci = &r["diff_ci"];
            let _ = writeln!(
                out,
                "  {} {} {} | {} {} {} [{} {}] | {} | {}",
                r["a"].as_str().unwrap_or(""),
                r["b"].as_str().unwrap_or(""),
                r["n_sites"],
                num(&r["a_mean_mm"], 6),
                num(&r["b_mean_mm"], 6),
                num(&r["mean_diff_mm"], 6),
                num(&ci[0], 6),
                num(&ci[1], 6),
                p(&r["wilcoxon_p"]),
                flag(&r["assessable"]),
            );
        }
    }
    if let Some(t) = read(dir, "tables/tre.json") {
        let _ = writeln!(out, "TRE: fle {}; variant predicted observed ratio | rigid-check outliers", num(&t["fle"]["fle_rms_mm"], 6));
        for v in t["variants"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} {} {} {}",
                v["variant"].as_str().unwrap_or(""),
                num(&v["predicted_rms_mm"], 6),
                num(&v["observed_rms_mm"], 6),
                num(&v["ratio"], 6)
            );
        }
        for r in t["rigid_checks"].as_array().into_iter().flatten() {
            let outliers: Vec<&str> = r["check"]["outliers"].as_array().into_iter().flatten().filter_map(Value::as_str).collect();
            let _ = writeln!(out, "  rigid {} [{}]", r["variant"].as_str().unwrap_or(""), outliers.join(","));
        }
    }
    if let Some(t) = read(dir, "tables/eq8_readings.json") {
        out.push_str("Eq. (8) readings: number paper | per reading: at_least median typicality typical\n");
        let places = |under: &Value| -> String {
            under
                .as_array()
                .into_iter()
                .flatten()
                .map(|u| {
                    format!(
                        "{} {} {} {} {}",
                        u["cost_sites"].as_str().unwrap_or(""),
                        num(&u["fraction_at_least"], 3),
                        num(&u["median_mm"], 6),
                        num(&u["typicality"], 3),
                        flag(&u["typical"])
                    )
                })
                .collect::<Vec<_>>()
                .join(" | ")
        };
        for e in t["effects"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  {} over {} {} | {}",
                e["a"].as_str().unwrap_or(""),
                e["b"].as_str().unwrap_or(""),
                num(&e["paper_diff_mm"], 3),
                places(&e["under"])
            );
        }
        for m in t["means"].as_array().into_iter().flatten() {
            let _ = writeln!(out, "  mean {} {} | {}", m["variant"].as_str().unwrap_or(""), num(&m["paper_mm"], 3), places(&m["under"]));
        }
        let _ = writeln!(out, "  favoured {}", t["favoured"].as_str().unwrap_or("none"));
    }
    out.push_str("Errors: variant n mean max\n");
    let errors = std::fs::read_to_string(dir.join("errors.csv")).unwrap_or_default();
    let mut per_variant: Vec<(String, Vec<f64>)> = Vec::new();
    for line in errors.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let (Some(variant), Some(e)) = (cells.first(), cells.get(3).and_then(|c| c.parse::<f64>().ok())) else { continue };
        match per_variant.iter_mut().find(|(v, _)| v == variant) {
            Some((_, list)) => list.push(e),
            None => per_variant.push((variant.to_string(), vec![e])),
        }
    }
    for (variant, list) in per_variant {
        let mean = list.iter().sum::<f64>() / list.len() as f64;
        let max = list.iter().cloned().fold(f64::MIN, f64::max);
        let _ = writeln!(out, "  {variant} {} {mean:.6} {max:.6}", list.len());
    }
    out
}
