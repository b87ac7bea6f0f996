//! Checks a model before rendering: every number finite, every variant and site it
//! names defined. A NaN in a report would print as a number nobody can trust.

use std::collections::BTreeSet;

use super::error::ReportError;
use super::model::ReportModel;
use crate::tables::Published;

pub fn validate(model: &ReportModel) -> Result<(), ReportError> {
    let site_ids: BTreeSet<&str> = model.sites.iter().map(|s| s.id.as_str()).collect();
    let variant_ids: BTreeSet<&str> = model.variants.iter().map(|v| v.id.as_str()).collect();
    let site = |context: String, id: &str| known(&site_ids, "site", context, id);
    let variant = |context: String, id: &str| known(&variant_ids, "variant", context, id);

    finite("experiment.confidence", model.experiment.confidence)?;
    if !(model.experiment.confidence > 0.0 && model.experiment.confidence < 1.0) {
        return Err(ReportError::NonFinite { field: "experiment.confidence (expected between 0 and 1)".to_string(), value: model.experiment.confidence });
    }
    for s in &model.sites {
        all_finite(&format!("site `{}` position_n", s.id), &s.position_n)?;
    }
    for v in &model.variants {
        let at = |what: &str| format!("variant `{}` {what}", v.id);
        if let Some(base) = &v.base {
            variant(at("base"), base)?;
        }
        for s in &v.training_sites {
            site(at("training_sites"), s)?;
        }
        for (k, kernel) in v.clusters.iter().enumerate() {
            all_finite(&at(&format!("kernel {k} center_n")), &kernel.center_n)?;
            all_finite(&at(&format!("kernel {k} matrix")), kernel.matrix.as_flattened())?;
            for s in &kernel.members {
                site(at(&format!("kernel {k} members")), s)?;
            }
        }
        if let Some(m) = &v.matrix {
            all_finite(&at("matrix"), m.as_flattened())?;
        }
        if let Some(t) = &v.translation_mm {
            all_finite(&at("translation_mm"), t)?;
        }
        if let Some(r) = &v.rpy_rad {
            all_finite(&at("rpy_rad"), r)?;
        }
    }
    for row in &model.errors {
        variant("errors".to_string(), &row.variant)?;
        let at = format!("errors of `{}` at site `{}` rep {}", row.variant, row.site, row.rep);
        site(at.clone(), &row.site)?;
        finite(&format!("{at}: e_mm"), row.e_mm)?;
        finite(&format!("{at}: distance_mm"), row.distance_mm)?;
        all_finite(&format!("{at}: mapped_mm"), &row.mapped_mm)?;
        all_finite(&format!("{at}: truth_mm"), &row.truth_mm)?;
    }
    for row in &model.table1 {
        variant("table1".to_string(), &row.variant)?;
        optional_finite(&format!("table1 `{}` r", row.variant), row.r)?;
        optional_finite(&format!("table1 `{}` p", row.variant), row.p)?;
    }
    for row in &model.table2 {
        variant("table2".to_string(), &row.variant)?;
        let at = |what: &str| format!("table2 `{}` {what}", row.variant);
        finite(&at("mean_mm"), row.mean_mm)?;
        for (name, value) in [
            ("variance_mm2", row.variance_mm2),
            ("ks_statistic", row.ks_statistic),
            ("ks_p", row.ks_p),
            ("levene_statistic", row.levene_statistic),
            ("levene_p", row.levene_p),
            ("t_statistic", row.t_statistic),
            ("t_p", row.t_p),
        ] {
            optional_finite(&at(name), value)?;
        }
    }
    for row in model.table3.iter().flatten() {
        variant("table3".to_string(), &row.variant)?;
        let at = |what: &str| format!("table3 `{}` {what}", row.variant);
        finite(&at("mean_mm"), row.mean_mm)?;
        finite(&at("max_mm"), row.max_mm)?;
        finite(&at("ps"), row.ps)?;
        optional_finite(&at("conover_p"), row.conover_p)?;
    }
    if let Some(s5) = &model.section5 {
        optional_finite("section5 r_max_error", s5.r_max_error)?;
        optional_finite("section5 p_max_error", s5.p_max_error)?;
        optional_finite("section5 r_mean_error", s5.r_mean_error)?;
        optional_finite("section5 p_mean_error", s5.p_mean_error)?;
    }
    if let Some(published) = &model.published {
        validate_published(published)?;
    }
    if let Some(tre) = &model.tre {
        for row in &tre.rows {
            variant("tre".to_string(), &row.variant)?;
            let at = format!("tre `{}` at site `{}`", row.variant, row.site);
            site(at.clone(), &row.site)?;
            all_finite(&at, &[row.tre_mm, row.predicted_rms_mm, row.observed_rms_mm, row.ratio])?;
        }
        for v in &tre.variants {
            variant("tre".to_string(), &v.variant)?;
            for (name, value) in [("predicted_rms_mm", v.predicted_rms_mm), ("observed_rms_mm", v.observed_rms_mm), ("ratio", v.ratio)] {
                optional_finite(&format!("tre `{}` {name}", v.variant), value)?;
            }
        }
        for r in &tre.rigid_checks {
            variant("rigid check".to_string(), &r.variant)?;
            for s in r.check.iter().flat_map(|c| &c.sites) {
                site(format!("rigid check of `{}`", r.variant), &s.site)?;
                all_finite(&format!("rigid check of `{}` at `{}`", r.variant, s.site), &[s.residual_mm, s.robust_z])?;
            }
        }
    }
    if let Some(l) = &model.like_for_like {
        for v in &l.variants {
            variant("like_for_like".to_string(), &v.variant)?;
            for s in &v.sites {
                site(format!("like_for_like `{}`", v.variant), &s.site)?;
                finite(&format!("like_for_like `{}` at `{}` mean_mm", v.variant, s.site), s.mean_mm)?;
            }
        }
        for p in &l.pairs {
            let at = format!("like_for_like `{}` vs `{}`", p.a, p.b);
            variant(at.clone(), &p.a)?;
            variant(at.clone(), &p.b)?;
            for s in &p.sites {
                site(at.clone(), s)?;
            }
            for value in
                [p.a_mean_mm, p.b_mean_mm, p.mean_diff_mm, p.wilcoxon_statistic, p.wilcoxon_p].into_iter().chain(p.diff_ci.into_iter().flatten().map(Some))
            {
                optional_finite(&at, value)?;
            }
        }
    }
    for sweep in &model.sweeps {
        let s = &sweep.summary;
        let at = |what: &str| format!("sweep `{}` {what}", s.id);
        for id in &s.pool {
            site(at("pool"), id)?;
        }
        for p in &sweep.points {
            all_finite(&at(&format!("fit of {} sites", p.size)), &[p.diagonal_mm, p.mean_mm])?;
        }
        for z in &s.sizes {
            let at = |what: &str| at(&format!("size {} {what}", z.size));
            for (name, value) in [
                ("median_mm", z.median_mm),
                ("p05_mm", z.p05_mm),
                ("p95_mm", z.p95_mm),
                ("rho", z.spearman_diagonal.rho),
                ("p_bootstrap", z.spearman_diagonal.p_bootstrap),
                ("p_holm", z.spearman_diagonal.p_holm),
            ] {
                optional_finite(&at(name), value)?;
            }
            for (name, pattern) in [("best", &z.best), ("worst", &z.worst)] {
                let Some(pattern) = pattern else { continue };
                for id in &pattern.sites {
                    site(at(name), id)?;
                }
                finite(&at(&format!("{name} mean_mm")), pattern.mean_mm)?;
                optional_finite(&at(&format!("{name} honest_mean_mm")), pattern.honest_mean_mm)?;
            }
        }
        if let Some(e) = &s.order_effect {
            all_finite(&at("order effect"), &[e.median_ratio, e.max_ratio, e.largest.ratio, e.largest.best.mean_mm, e.largest.worst.mean_mm])?;
            for r in &e.rules {
                all_finite(&at(&format!("ordering rule `{}`", r.rule)), &[r.best_fraction, r.median_ratio_to_best])?;
            }
        }
    }
    for f in &model.residual_fields {
        variant("residual field".to_string(), &f.variant)?;
        variant(format!("residual field `{}` base", f.variant), &f.details.base)?;
    }
    Ok(())
}

/// The paper's numbers: consistent (one value per row in every column), every number finite.
fn validate_published(published: &Published) -> Result<(), ReportError> {
    finite("published.confidence", published.confidence)?;
    published.check().map_err(ReportError::Published)?;
    let t1 = &published.table1;
    let t2 = &published.table2;
    let t3 = &published.table3;
    for (i, label) in t1.order.iter().enumerate() {
        all_finite(&format!("published table1 `{label}`"), &[t1.r[i], t1.p[i]])?;
    }
    for (i, label) in t2.order.iter().enumerate() {
        let at = format!("published table2 `{label}`");
        all_finite(&at, &[t2.mean_mm[i], t2.variance_mm2[i]])?;
        optional_finite(&format!("{at} ks_p"), t2.ks_p[i])?;
    }
    for (i, label) in t3.order.iter().enumerate() {
        all_finite(&format!("published table3 `{label}`"), &[t3.mean_mm[i], t3.max_mm[i], t3.ps[i]])?;
    }
    let s5 = &published.section5;
    all_finite("published section5", &[s5.r_max_error, s5.p_max_error, s5.r_mean_error, s5.p_mean_error])
}

fn known(ids: &BTreeSet<&str>, what: &'static str, context: String, id: &str) -> Result<(), ReportError> {
    if ids.contains(id) { Ok(()) } else { Err(ReportError::UnknownReference { context, what, id: id.to_string() }) }
}

fn finite(field: &str, value: f64) -> Result<(), ReportError> {
    if value.is_finite() { Ok(()) } else { Err(ReportError::NonFinite { field: field.to_string(), value }) }
}

fn optional_finite(field: &str, value: Option<f64>) -> Result<(), ReportError> {
    value.map_or(Ok(()), |v| finite(field, v))
}

fn all_finite(field: &str, values: &[f64]) -> Result<(), ReportError> {
    values.iter().try_for_each(|&v| finite(field, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_is_valid() {
        assert!(validate(&ReportModel::example()).is_ok());
    }

    #[test]
    fn a_nan_is_named() {
        type Spoil = fn(&mut ReportModel);
        let cases: [(Spoil, &str); 2] = [
            (|m| m.table2[3].mean_mm = f64::NAN, "table2 `sa-large-3pt` mean_mm is NaN"),
            (|m| m.errors[6].mapped_mm[1] = f64::NAN, "errors of `small-3pt` at site `S02` rep 2: mapped_mm is NaN"),
        ];
        for (spoil, expected) in cases {
            let mut model = ReportModel::example();
            spoil(&mut model);
            let message = validate(&model).unwrap_err().to_string();
            assert!(message.contains(expected), "{message}");
        }
    }

    #[test]
    fn an_unknown_site_is_named() {
        let mut model = ReportModel::example();
        model.variants[0].training_sites.push("S99".to_string());
        let message = validate(&model).unwrap_err().to_string();
        assert!(message.contains("unknown site `S99`"), "{message}");
    }
}
