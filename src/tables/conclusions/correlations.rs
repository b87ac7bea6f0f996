//! Conclusion 4: Section V's two correlations over the same variants, compared by Meng,
//! Rosenthal & Rubin's test of dependent correlations.

use super::{Analysis, Conclusion, ConclusionsInput, Correlations, Section5Source, Verdict, not_assessable};
use crate::format::{fixed, p_equals_at};
use crate::tables::Section5;
use crate::tables::section5::{DECISIVE_POWER, DEPENDENT_CORRELATIONS_TEST};

impl Section5Source {
    /// The table's name, as `cites` and `correlations.source` give it.
    fn as_str(self) -> &'static str {
        match self {
            Section5Source::Section5 => "section5",
            Section5Source::Section5Model => "section5_model",
        }
    }
}

pub(super) fn max_error_indicator(input: &ConclusionsInput, s5: Option<&Section5>) -> Conclusion {
    let alpha = 1.0 - input.confidence;
    let source = input.section5_source.as_str();
    let claim = "Maximum registration error is a better performance indicator than mean error.";
    let rule = "Section V: success correlates more strongly (|r|) with max error than with mean error, and Meng, Rosenthal & Rubin's \
                test of the two dependent correlations is significant in that direction";
    let cites =
        ["r_max_error", "r_mean_error", "dependent_correlations.r_max_mean", "dependent_correlations.z", "dependent_correlations.p", "power_at_paper_r"]
            .map(|f| format!("{source}.{f}"))
            .to_vec();
    let held_out = not_assessable("Section V correlates the variants' errors with their success: held-out scoring does not apply".into());
    let (verdict, primary) = match s5 {
        None => (Verdict::NotAssessable, not_assessable("no peg-in-hole trials (no Section V)".into())),
        Some(s5) => correlations_analysis(source, s5, alpha, input.section5_source == Section5Source::Section5Model),
    };
    Conclusion {
        number: 4,
        claim: claim.into(),
        rule: rule.into(),
        verdict,
        held_out_verdict: Verdict::NotAssessable,
        cites,
        common_sites: None,
        min_effect_mm: input.min_effect_mm,
        primary,
        held_out,
    }
}

fn correlations_analysis(source: &str, s5: &Section5, alpha: f64, model_outcomes: bool) -> (Verdict, Analysis) {
    let dependent = s5.dependent_correlations.as_ref();
    let correlations = Correlations {
        source: source.to_string(),
        n_variants: s5.n,
        r_max_error: s5.r_max_error,
        r_mean_error: s5.r_mean_error,
        r_max_mean: dependent.map(|d| d.r_max_mean),
        z: dependent.map(|d| d.z),
        p: dependent.map(|d| d.p),
        power_at_paper_r: s5.power_at_paper_r,
        decisive_power: DECISIVE_POWER,
    };
    let (Some(r_max), Some(r_mean)) = (s5.r_max_error, s5.r_mean_error) else {
        let reason = s5.reason.clone().unwrap_or_else(|| "a Section V correlation is missing".into());
        return (Verdict::NotAssessable, Analysis { correlations: Some(correlations), ..not_assessable(reason) });
    };
    let effect = r_max.abs() - r_mean.abs();
    let mut evidence = vec![format!(
        "success against max error: r = {}; against mean error: r = {}; over {} variants{}",
        fixed(r_max, 3),
        fixed(r_mean, 3),
        s5.n,
        dependent.map_or(String::new(), |d| format!(", whose max and mean errors correlate with r = {}", fixed(d.r_max_mean, 3)))
    )];
    if model_outcomes {
        evidence.push("on the capture model's own outcomes (the dataset's outcomes come from the paper's counts)".into());
    }
    let verdict = match dependent {
        None => {
            evidence.push(
                "the two correlations cannot be compared: fewer than four variants, a perfect correlation, or max and mean error that move as one".into(),
            );
            Verdict::NotAssessable
        }
        Some(d) => {
            evidence.push(format!(
                "|r| with max error minus |r| with mean error: {}; Meng, Rosenthal & Rubin z = {}, p {}",
                fixed(effect, 3),
                fixed(d.z, 3),
                p_equals_at(Some(d.p), alpha)
            ));
            let significant = d.p < alpha;
            // A test too weak to find the paper's effect cannot count against the claim.
            let weak = s5.power_at_paper_r.filter(|power| *power < DECISIVE_POWER);
            match (significant, d.z > 0.0 && effect > 0.0, weak) {
                (true, true, _) => Verdict::Supported,
                (true, false, _) => Verdict::Contradicted,
                (false, _, Some(power)) => {
                    evidence.push(format!(
                        "not assessable: with {} points the max-error test's power at the paper's r is {} (below {})",
                        s5.n,
                        fixed(power, 2),
                        fixed(DECISIVE_POWER, 1)
                    ));
                    Verdict::NotAssessable
                }
                (false, _, None) => Verdict::Inconclusive,
            }
        }
    };
    let analysis = Analysis {
        test: Some(DEPENDENT_CORRELATIONS_TEST.into()),
        equivalence_test: None,
        effect: Some(effect),
        effect_unit: Some("|r|".into()),
        interval: None,
        n_sites: None,
        adjusted_p: dependent.map(|d| d.p),
        adjusted_equivalence_p: None,
        holm_family: 1,
        contrasts: Vec::new(),
        correlations: Some(correlations),
        evidence,
    };
    (verdict, analysis)
}
