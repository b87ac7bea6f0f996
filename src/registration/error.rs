//! Errors of fitting and evaluating registrations. Every message names the sites
//! involved and what was expected.

use thiserror::Error;

use crate::geometry::GeometryError;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum RegistrationError {
    #[error("{method} needs exactly {expected} training sites, got {got} ({sites})")]
    WrongSiteCount { method: &'static str, expected: usize, got: usize, sites: String },
    #[error("{method} needs at least {needed} training sites, got {got} ({sites})")]
    TooFewSites { method: &'static str, needed: usize, got: usize, sites: String },
    #[error("training sites {sites} are degenerate in {frame}: {source}")]
    DegenerateSites { sites: String, frame: &'static str, source: GeometryError },
    #[error("training sites {sites} are collinear: smallest triangle altitude {altitude_mm:.6} mm in {frame}, at least {min_altitude_mm} mm expected")]
    CollinearSites { sites: String, frame: &'static str, altitude_mm: f64, min_altitude_mm: f64 },
    #[error("no usable triple among training sites {sites}: every triple has a smallest altitude below {min_altitude_mm} mm")]
    NoValidTriple { sites: String, min_altitude_mm: f64 },
    #[error("clustering into k = {k} clusters needs 1 <= k <= {count}, the number of training sites ({sites})")]
    InvalidClusterCount { k: usize, count: usize, sites: String },
    #[error("clustering into k = {k} clusters needs {k} distinct site positions in N, training sites {sites} have {distinct}")]
    TooFewDistinctPositions { k: usize, distinct: usize, sites: String },
    #[error(
        "cluster kernel {kernel} (members {members}) has no pair of training sites ({sites}) forming a triangle with it of altitude at least {min_altitude_mm} mm"
    )]
    NoValidKernelPair { kernel: usize, members: String, sites: String, min_altitude_mm: f64 },
    #[error("least-squares fit over the training seatings of sites {sites} failed: {source}")]
    LeastSquares { sites: String, source: GeometryError },
    #[error("site {site} named in {context} is not a known site")]
    UnknownSite { site: String, context: String },
    #[error("training site {site} has no seatings; at least one is needed")]
    NoSeatings { site: String },
    #[error("training site {site} is listed more than once; each site once is expected")]
    DuplicateSite { site: String },
    #[error("a coordinate of site {site} is not finite; finite numbers are expected")]
    NonFinite { site: String },
    #[error("{method} needs training seatings, got none")]
    NoTrainingSeatings { method: &'static str },
    #[error("annealing base {base} ({method}) has no single R to N matrix; a three-point, combinatorial, least-squares or annealing base is expected")]
    BaseWithoutMatrix { base: String, method: &'static str },
    #[error("{name} = {value} is invalid; expected {expected}")]
    InvalidParameter { name: &'static str, value: String, expected: &'static str },
    #[error("{context}: {source}")]
    Geometry { context: String, source: GeometryError },
    #[error("{file}: no variant `{variant}` (expected one of: {known})")]
    UnknownVariant { file: String, variant: String, known: String },
    #[error("variant `{variant}` ({method}) cannot be exported as one transform: {reason}")]
    NotOneTransform { variant: String, method: &'static str, reason: String },
    /// `export` of a variant judged upside down (`orientation`), without `--accept-flipped`.
    #[error("not exported: {finding} To export variant `{variant}` anyway, pass --accept-flipped.")]
    Flipped { variant: String, finding: String },
    /// A link between a fit judged upside down and one that is not: every point handed
    /// across would be mirrored.
    #[error(
        "link `{link}`: the fit of variant `{flipped}` is upside down and that of `{upright}` is not, so the link would mirror every point handed from one robot to the other \
         (expected both fits to one site file to agree: check the site file's axes, or `[cell] board_up`, for the robot of `{flipped}`)"
    )]
    LinkHalfFlipped { link: String, flipped: String, upright: String },
}

/// Site ids joined for a message: "S01, S02, S05".
impl RegistrationError {
    /// Always bad input (exit 2): degenerate training data (coincident or collinear sites...),
    /// a bad parameter or variant name.
    pub fn is_input_error(&self) -> bool {
        true
    }
}

pub fn site_list<'a>(sites: impl IntoIterator<Item = &'a str>) -> String {
    sites.into_iter().collect::<Vec<_>>().join(", ")
}
