//! The scipy reference vectors (tests/fixtures/stats/reference.json) and the
//! tolerances the tests hold them to: p-values 1e-9 relative (1e-15 absolute near
//! zero), statistics 1e-12 relative.

use serde::Deserialize;

const REFERENCE_JSON: &str = include_str!("../../tests/fixtures/stats/reference.json");

pub const P_RELATIVE: f64 = 1e-9;
pub const P_ABSOLUTE: f64 = 1e-15;
pub const STATISTIC_RELATIVE: f64 = 1e-12;

#[derive(Deserialize)]
pub struct Reference {
    pub descriptive: Vec<DescriptiveCase>,
    pub pearson: Vec<PearsonCase>,
    pub ks_2samp: Vec<KsCase>,
    pub kstwo_sf: Vec<KstwoCase>,
    pub levene: Vec<LeveneCase>,
    pub ttest: Vec<TtestCase>,
    pub clopper_pearson: Vec<ClopperPearsonCase>,
    pub conover: Vec<ConoverCase>,
    pub ttest_rel: Vec<PairedCase>,
    pub wilcoxon: Vec<WilcoxonCase>,
    pub holm: Vec<HolmCase>,
    pub normal_quantile: Vec<NormalQuantileCase>,
    pub student_t_quantile: Vec<StudentQuantileCase>,
    pub fisher_z: Vec<FisherZCase>,
    pub pearson_power: Vec<PowerCase>,
    pub t_interval: Vec<TIntervalCase>,
    pub t_prediction: Vec<TPredictionCase>,
    pub clopper_pearson_two_sided: Vec<ClopperPearsonTwoSidedCase>,
    pub percentile: Vec<PercentileCase>,
    pub spearman: Vec<SpearmanCase>,
    pub meng_rosenthal_rubin: Vec<MrrCase>,
    pub tost_paired: Vec<TostCase>,
    pub paired_t_interval: Vec<PairedIntervalCase>,
    pub mrr_power: Vec<MrrPowerCase>,
}

#[derive(Deserialize)]
pub struct PairedIntervalCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub confidence: f64,
    pub interval: Option<[f64; 2]>,
}

#[derive(Deserialize)]
pub struct MrrPowerCase {
    pub name: String,
    pub r1: f64,
    pub r2: f64,
    pub r_x: f64,
    pub n: usize,
    pub alpha: f64,
    pub draws: usize,
    pub power: Option<f64>,
}

#[derive(Deserialize)]
pub struct MrrCase {
    pub name: String,
    pub r1: f64,
    pub r2: f64,
    pub r_x: f64,
    pub n: usize,
    pub z: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct TostCase {
    pub name: String,
    pub d: Vec<f64>,
    pub delta: f64,
    pub t_lower: Option<f64>,
    pub t_upper: Option<f64>,
    pub p_lower: Option<f64>,
    pub p_upper: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct SpearmanCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub rho: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct PairedCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub statistic: Option<f64>,
    pub p: Option<f64>,
    pub df: Option<f64>,
}

#[derive(Deserialize)]
pub struct WilcoxonCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub method: String,
    pub statistic: f64,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct HolmCase {
    pub name: String,
    pub p: Vec<f64>,
    pub adjusted: Vec<f64>,
}

#[derive(Deserialize)]
pub struct NormalQuantileCase {
    pub p: f64,
    pub x: f64,
}

#[derive(Deserialize)]
pub struct StudentQuantileCase {
    pub p: f64,
    pub df: f64,
    pub t: f64,
}

#[derive(Deserialize)]
pub struct FisherZCase {
    pub r: f64,
    pub n: usize,
    pub confidence: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Deserialize)]
pub struct PowerCase {
    pub r: f64,
    pub n: usize,
    pub level: f64,
    pub power: f64,
}

#[derive(Deserialize)]
pub struct TPredictionCase {
    pub name: String,
    pub x: Vec<f64>,
    pub confidence: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Debug, Deserialize)]
pub struct TIntervalCase {
    pub name: String,
    pub x: Vec<f64>,
    pub confidence: f64,
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Deserialize)]
pub struct ClopperPearsonTwoSidedCase {
    pub trials: usize,
    pub successes: usize,
    pub confidence: f64,
    pub binomtest_lo: f64,
    pub binomtest_hi: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Deserialize)]
pub struct PercentileCase {
    pub name: String,
    pub x: Vec<f64>,
    pub q: Vec<f64>,
    pub values: Vec<f64>,
}

#[derive(Deserialize)]
pub struct DescriptiveCase {
    pub name: String,
    pub x: Vec<f64>,
    pub mean: f64,
    pub variance: Option<f64>,
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

#[derive(Deserialize)]
pub struct PearsonCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub r: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct Weyl {
    pub n: usize,
    pub start: f64,
    pub alpha: f64,
    pub offset: f64,
    pub scale: f64,
}

impl Weyl {
    /// offset + scale * frac(start + i * alpha), as the fixture script computes it.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let t = self.start + i as f64 * self.alpha;
                self.offset + self.scale * (t - t.floor())
            })
            .collect()
    }
}

#[derive(Deserialize)]
pub struct KsCase {
    pub name: String,
    pub x: Option<Vec<f64>>,
    pub y: Option<Vec<f64>>,
    pub x_weyl: Option<Weyl>,
    pub y_weyl: Option<Weyl>,
    pub statistic: f64,
    pub p: f64,
    pub method: String,
}

impl KsCase {
    pub fn samples(&self) -> (Vec<f64>, Vec<f64>) {
        let pick = |lit: &Option<Vec<f64>>, generator: &Option<Weyl>| match (lit, generator) {
            (Some(v), _) => v.clone(),
            (None, Some(g)) => g.values(),
            (None, None) => Vec::new(),
        };
        (pick(&self.x, &self.x_weyl), pick(&self.y, &self.y_weyl))
    }
}

#[derive(Deserialize)]
pub struct KstwoCase {
    pub n: u64,
    pub d: f64,
    pub sf: f64,
}

#[derive(Deserialize)]
pub struct LeveneCase {
    pub name: String,
    pub groups: Vec<Vec<f64>>,
    pub statistic: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Deserialize)]
pub struct TtestCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub equal_var: bool,
    pub statistic: Option<f64>,
    pub p: Option<f64>,
    pub df: Option<f64>,
}

#[derive(Deserialize)]
pub struct ClopperPearsonCase {
    pub trials: usize,
    pub successes: usize,
    pub confidence: f64,
    pub ps: f64,
    pub ps_display: String,
}

#[derive(Deserialize)]
pub struct ConoverCase {
    pub name: String,
    pub support: Vec<f64>,
    pub probabilities: Vec<f64>,
    pub sample: Vec<f64>,
    pub statistic: f64,
    pub p: f64,
}

pub fn load() -> Reference {
    match serde_json::from_str(REFERENCE_JSON) {
        Ok(r) => r,
        Err(e) => panic!("tests/fixtures/stats/reference.json does not parse: {e}"),
    }
}

/// |got - want| <= rel * |want|, or both exactly equal (also for infinities).
pub fn assert_close(name: &str, got: f64, want: f64, rel: f64) {
    let ok = got == want || (got - want).abs() <= rel * want.abs();
    assert!(ok, "{name}: got {got:e}, want {want:e} (relative tolerance {rel:e})");
}

/// A p-value: 1e-9 relative, or 1e-15 absolute near zero.
pub fn assert_p_close(name: &str, got: f64, want: f64) {
    let ok = got == want || (got - want).abs() <= (P_RELATIVE * want.abs()).max(P_ABSOLUTE);
    assert!(ok, "{name}: p got {got:e}, want {want:e}");
}

pub fn assert_opt_close(name: &str, got: Option<f64>, want: Option<f64>, rel: f64) {
    match (got, want) {
        (Some(g), Some(w)) => assert_close(name, g, w, rel),
        (None, None) => {}
        _ => panic!("{name}: got {got:?}, want {want:?}"),
    }
}

pub fn assert_opt_p_close(name: &str, got: Option<f64>, want: Option<f64>) {
    match (got, want) {
        (Some(g), Some(w)) => assert_p_close(name, g, w),
        (None, None) => {}
        _ => panic!("{name}: p got {got:?}, want {want:?}"),
    }
}
