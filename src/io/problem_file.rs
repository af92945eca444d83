//! The serde image of a problem file (format 1), before any semantic check.
//!
//! Every struct denies unknown keys; every number goes through [`Num`], which rejects NaN and
//! infinities at parse time so that the error carries the JSON path of the value.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// The only problem format string accepted.
pub const PROBLEM_FORMAT: &str = "gcs-planner/problem@1";

/// A finite `f64` (NaN and ±∞, e.g. YAML `.nan`/`.inf`, are parse errors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Num(pub f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v.is_finite() {
            Ok(Num(v))
        } else {
            Err(de::Error::custom(format_args!("{v} is not a finite number")))
        }
    }
}

/// Plain values of a slice of [`Num`].
pub(crate) fn nums(v: &[Num]) -> Vec<f64> {
    v.iter().map(|x| x.0).collect()
}

/// Just the `"format"` key, read leniently before the strict parse so that a file of another
/// format is reported as such rather than by its first unknown key.
#[derive(Debug, Deserialize)]
pub(crate) struct FormatProbe {
    /// The format string, if present and a string.
    pub format: Option<String>,
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ProblemFile {
    pub format: String,
    pub dimension: usize,
    #[serde(default)]
    pub defaults: Option<DefaultsFile>,
    pub subgraphs: Vec<SubgraphFile>,
    #[serde(default)]
    pub connections: Vec<ConnectionFile>,
    pub source: String,
    pub target: String,
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    pub min_distance: Option<Num>,
    #[serde(default)]
    pub sample_step: Option<Num>,
    #[serde(default)]
    pub solver: Option<SolverFile>,
    #[serde(default)]
    pub robot: Option<super::robot::RobotFile>,
}

/// Top-level `"defaults"`: values for subgraphs (of order ≥ 1) that do not set their own.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DefaultsFile {
    #[serde(default)]
    pub h_min: Option<Num>,
    #[serde(default)]
    pub h_max: Option<Num>,
    #[serde(default)]
    pub costs: Option<CostsFile>,
    #[serde(default)]
    pub velocity_bounds: Option<BoundsFile>,
    #[serde(default)]
    pub derivative_bounds: Option<Vec<DerivativeBoundFile>>,
    #[serde(default)]
    pub continuity_order: Option<usize>,
}

/// One subgraph.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SubgraphFile {
    pub name: String,
    pub order: usize,
    #[serde(default)]
    pub h_min: Option<Num>,
    #[serde(default)]
    pub h_max: Option<Num>,
    pub regions: Vec<RegionFile>,
    #[serde(default)]
    pub edges: Option<EdgesFile>,
    #[serde(default)]
    pub costs: Option<CostsFile>,
    #[serde(default)]
    pub velocity_bounds: Option<BoundsFile>,
    #[serde(default)]
    pub derivative_bounds: Option<Vec<DerivativeBoundFile>>,
    #[serde(default)]
    pub continuity_order: Option<usize>,
}

/// A convex set in one of four forms; exactly one must be given (checked later).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegionFile {
    #[serde(default)]
    pub point: Option<Vec<Num>>,
    #[serde(default)]
    pub vertices: Option<Vec<Vec<Num>>>,
    #[serde(default, rename = "A")]
    pub a: Option<Vec<Vec<Num>>>,
    #[serde(default)]
    pub b: Option<Vec<Num>>,
    #[serde(default)]
    pub lb: Option<Vec<Num>>,
    #[serde(default)]
    pub ub: Option<Vec<Num>>,
}

/// An obstacle: a polytope form (`vertices`, `A`+`b`, `lb`+`ub`) or a ball (`center`+`radius`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleFile {
    #[serde(default)]
    pub vertices: Option<Vec<Vec<Num>>>,
    #[serde(default, rename = "A")]
    pub a: Option<Vec<Vec<Num>>>,
    #[serde(default)]
    pub b: Option<Vec<Num>>,
    #[serde(default)]
    pub lb: Option<Vec<Num>>,
    #[serde(default)]
    pub ub: Option<Vec<Num>>,
    #[serde(default)]
    pub center: Option<Vec<Num>>,
    #[serde(default)]
    pub radius: Option<Num>,
}

/// `"edges"`: the string `"intersecting"` or a list of directed `[i, j]` pairs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum EdgesFile {
    /// `"intersecting"`.
    Intersecting,
    /// Explicit pairs (each entry's length is checked later, with its path).
    Explicit(Vec<Vec<usize>>),
}

impl<'de> Deserialize<'de> for EdgesFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(EdgesVisitor)
    }
}

/// Visitor of [`EdgesFile`].
struct EdgesVisitor;

impl<'de> Visitor<'de> for EdgesVisitor {
    type Value = EdgesFile;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("\"intersecting\" or a list of [i, j] region index pairs")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<EdgesFile, E> {
        if v == "intersecting" {
            Ok(EdgesFile::Intersecting)
        } else {
            Err(E::invalid_value(de::Unexpected::Str(v), &self))
        }
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<EdgesFile, A::Error> {
        let mut pairs = Vec::new();
        while let Some(pair) = seq.next_element::<Vec<usize>>()? {
            pairs.push(pair);
        }
        Ok(EdgesFile::Explicit(pairs))
    }
}

/// `"costs"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CostsFile {
    #[serde(default)]
    pub time: Option<Num>,
    #[serde(default)]
    pub path_length: Option<Num>,
    #[serde(default)]
    pub derivative_regularization: Option<Vec<RegularizationFile>>,
}

/// One `derivative_regularization` term.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegularizationFile {
    pub order: usize,
    pub weight: Num,
}

/// `{ "lb": [...], "ub": [...] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoundsFile {
    pub lb: Vec<Num>,
    pub ub: Vec<Num>,
}

/// One `derivative_bounds` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DerivativeBoundFile {
    pub order: usize,
    pub lb: Vec<Num>,
    pub ub: Vec<Num>,
    #[serde(default)]
    pub h0: Option<Num>,
}

/// One connection between subgraphs.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ConnectionFile {
    pub from: String,
    pub to: String,
    #[serde(default)]
    pub zero_derivatives: Option<usize>,
    #[serde(default)]
    pub subspace: Option<RegionFile>,
    #[serde(default)]
    pub velocity_bounds: Option<BoundsFile>,
    #[serde(default)]
    pub continuity_order: Option<usize>,
}

/// `"solver"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolverFile {
    #[serde(default)]
    pub nonlinear: Option<bool>,
    #[serde(default)]
    pub max_rounded_paths: Option<usize>,
    #[serde(default)]
    pub max_rounding_trials: Option<usize>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub time_limit_s: Option<Num>,
    /// `"fast"` (default) or `"tight"`: which convex relaxation (an extension of format 1).
    #[serde(default)]
    pub relaxation: Option<String>,
    /// Rounds of local search on the best rounded path (an extension of format 1).
    #[serde(default)]
    pub local_search: Option<usize>,
    /// `"h0"` (default) or `"mccormick"`: the derivative-bound surrogate (an extension).
    #[serde(default)]
    pub derivative_surrogate: Option<String>,
    /// Copies per region of the McCormick surrogate (default 3; an extension).
    #[serde(default)]
    pub mccormick_pieces: Option<usize>,
}
