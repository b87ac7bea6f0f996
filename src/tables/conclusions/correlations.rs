//! Conclusion 4: Section V's two correlations over the same variants, compared by Meng,
//! Rosenthal & Rubin's test of dependent correlations.

use super::{Analysis, Conclusion, ConclusionsInput, Correlations, Section5Source, Verdict, not_assessable};
use crate::format::{fixed, p_equals_at};
use crate::random::Stream;
use crate::stats::{MrrPower, mrr_power};
use crate::tables::Section5;
use crate::tables::section5::DEPENDENT_CORRELATIONS_TEST;

/// Draws of the power simulation: a Monte Carlo standard error of at most
/// sqrt(0.25 / 10 000) = 0.005, so the power is known to ±0.01 (95 %).
pub const POWER_DRAWS: usize = 10_000;
/// The power simulation's stream.
const POWER_STREAM: &str = "conclusions/mrr-power";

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
    let cites = ["r_max_error", "r_mean_error", "dependent_correlations.r_max_mean", "dependent_correlations.z", "dependent_correlations.p"]
        .map(|f| format!("{source}.{f}"))
        .to_vec();
    let held_out = not_assessable("Section V correlates the variants' errors with their success: held-out scoring does not apply".into());
    let (verdict, primary) = match s5 {
        None => (Verdict::NotAssessable, not_assessable("no peg-in-hole trials (no Section V)".into())),
        Some(s5) => correlations_analysis(source, s5, alpha, input.section5_source == Section5Source::Section5Model, input.paper_r, power(input, s5, alpha)),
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

/// The Meng-Rosenthal-Rubin test's power at the paper's two r and this run's r_x and n;
/// none without published r, without r_x, or with no intervals asked for (an ensemble
/// member, which keeps only its verdicts: the power decides none).
fn power(input: &ConclusionsInput, s5: &Section5, alpha: f64) -> Option<MrrPower> {
    let [r_max, r_mean] = input.paper_r?;
    let r_x = s5.dependent_correlations.as_ref()?.r_max_mean;
    if input.resamples == 0 {
        return None;
    }
    // Valid correlations and level (checked where they are read): a failure leaves no power.
    mrr_power(r_max, r_mean, r_x, s5.n, alpha, POWER_DRAWS, &mut Stream::for_node(input.seed, POWER_STREAM)).ok().flatten()
}

fn correlations_analysis(
    source: &str,
    s5: &Section5,
    alpha: f64,
    model_outcomes: bool,
    paper_r: Option<[f64; 2]>,
    power: Option<MrrPower>,
) -> (Verdict, Analysis) {
    let dependent = s5.dependent_correlations.as_ref();
    let correlations = Correlations {
        source: source.to_string(),
        n_variants: s5.n,
        r_max_error: s5.r_max_error,
        r_mean_error: s5.r_mean_error,
        r_max_mean: dependent.map(|d| d.r_max_mean),
        z: dependent.map(|d| d.z),
        p: dependent.map(|d| d.p),
        paper_r_max_error: paper_r.map(|r| r[0]),
        paper_r_mean_error: paper_r.map(|r| r[1]),
        mrr_power: power.map(|p| p.power),
        mrr_power_draws: power.map(|p| p.draws),
        mrr_power_monte_carlo_se: power.map(|p| p.monte_carlo_se),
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
            // Section V's z compares strengths (|r|): positive when max error's is larger.
            match (significant, d.z > 0.0 && effect > 0.0) {
                (true, true) => Verdict::Supported,
                (true, false) => Verdict::Contradicted,
                (false, _) => Verdict::Inconclusive,
            }
        }
    };
    if let (Some(p), Some(d), Some([paper_max, paper_mean])) = (power, dependent, paper_r) {
        evidence.push(format!(
            "as a design figure: were the correlations the paper's (r = {} with max error, {} with mean error) and max and mean error \
             correlated as here (r = {}), this test over \
             {} variants would be significant at α = {} in the paper's direction with probability {} (Meng, Rosenthal & Rubin's \
             power by simulation, {} draws, Monte Carlo standard error {})",
            fixed(paper_max, 3),
            fixed(paper_mean, 3),
            fixed(d.r_max_mean, 3),
            s5.n,
            fixed(alpha, 3),
            fixed(p.power, 3),
            p.draws,
            fixed(p.monte_carlo_se, 3)
        ));
    }
    let analysis = Analysis {
        test: Some(DEPENDENT_CORRELATIONS_TEST.into()),
        equivalence_test: None,
        effect: Some(effect),
        effect_unit: Some("|r|".into()),
        verdict_text: verdict.text().into(),
        level: alpha,
        interval: None,
        interval_confidence: None,
        n_sites: None,
        adjusted_p: dependent.map(|d| d.p),
        adjusted_equivalence_p: None,
        sensitivity_test: None,
        adjusted_t_p: None,
        holm_family: 1,
        contrasts: Vec::new(),
        correlations: Some(correlations),
        evidence,
    };
    (verdict, analysis)
}
