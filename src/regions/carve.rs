//! Carving new obstacles out of a region graph: every region that sampled configurations
//! show reaching the obstacles is replaced by regions grown inside it (IRIS-ZO with the
//! region as the domain) by a checker that knows them; the other regions stay as they are.
//!
//! A carved piece lies inside the region it came from, so it keeps what that region was
//! free of, and it is free of the new obstacles in the probabilistic sense of IRIS-ZO.

use super::ellipsoid::max_volume_inscribed;
use super::iris::{grow_region, IrisZoSettings};
use super::sampling::{hit_and_run, mix_seed, HitAndRun};
use super::{CollisionChecker, RegionError};
use crate::geometry::HPolytope;
use crate::robot::RobotScene;
use nalgebra::DVector;
use rayon::prelude::*;

/// How regions are carved.
#[derive(Debug, Clone, PartialEq)]
pub struct CarveSettings {
    /// Configurations sampled per region to tell whether the obstacles reach it [3000: a region
    /// that collides in more than 0.1 % of its volume is found with 95 % probability].
    pub samples: usize,
    /// Regions grown inside one cut region at most, besides those at anchors and overlaps [1].
    pub max_pieces: usize,
    /// Pieces are added until they hold this fraction of the cut region's free samples [0.9].
    pub piece_coverage: f64,
    /// IRIS-ZO for the pieces [the defaults with ε = 0.001: plans run along the pieces'
    /// faces next to the obstacle, where the colliding fraction would sit].
    pub iris: IrisZoSettings,
    /// Seed of the sampling [7].
    pub seed: u64,
}

impl Default for CarveSettings {
    fn default() -> Self {
        let iris = IrisZoSettings { epsilon: 0.001, ..IrisZoSettings::default() };
        Self { samples: 3000, max_pieces: 1, piece_coverage: 0.9, iris, seed: 7 }
    }
}

impl CarveSettings {
    /// Refuses settings that cannot carve.
    pub fn validate(&self) -> Result<(), RegionError> {
        if self.samples == 0 {
            return Err(RegionError::invalid("carve.samples", "must be at least 1"));
        }
        if self.max_pieces == 0 {
            return Err(RegionError::invalid("carve.max_pieces", "must be at least 1"));
        }
        if !(self.piece_coverage > 0.0 && self.piece_coverage <= 1.0) {
            return Err(RegionError::invalid(
                "carve.piece_coverage",
                format!("{} is not in (0, 1]", self.piece_coverage),
            ));
        }
        self.iris.validate()
    }
}

/// What became of one region.
#[derive(Debug, Clone, PartialEq)]
pub enum CarveOutcome {
    /// No sample reached an obstacle: the region stays.
    Kept,
    /// Replaced by this many pieces (0: no sample of it was free).
    Cut {
        /// Pieces grown.
        pieces: usize,
        /// Sampled fraction of the region that collides.
        colliding: f64,
        /// Fraction of the region's free samples that the pieces hold.
        covered: f64,
    },
}

/// A carved region graph's regions: `(name, polytope)` in order, each original region's
/// outcome, and whether every piece passed IRIS-ZO's test.
#[derive(Debug, Clone)]
pub struct Carved {
    /// The regions: kept ones under their names, pieces as `NAME/K`.
    pub regions: Vec<(String, HPolytope)>,
    /// One outcome per input region.
    pub outcomes: Vec<CarveOutcome>,
    /// Every piece passed the statistical test.
    pub certified: bool,
}

impl Carved {
    /// Regions cut (replaced).
    pub fn cut(&self) -> usize {
        self.outcomes.iter().filter(|o| matches!(o, CarveOutcome::Cut { .. })).count()
    }
}

/// One region's outcome and its pieces `(name, polytope, certified)`.
type OneCarved = (CarveOutcome, Vec<(String, HPolytope, bool)>);

/// Carves `checker`'s obstacles out of `regions` (named H-polytopes in the checker's
/// coordinates). Each free configuration of `anchors` (starts and goals that plans use) in a
/// cut region seeds a piece of its own, so that it stays in a region, and so does the
/// Chebyshev centre of each overlap with another region, so that the edges stay.
pub fn carve(
    checker: &dyn CollisionChecker,
    regions: &[(String, HPolytope)],
    anchors: &[DVector<f64>],
    settings: &CarveSettings,
) -> Result<Carved, RegionError> {
    settings.validate()?;
    let n = checker.dim();
    if let Some((name, _)) = regions.iter().find(|(_, p)| p.dim() != n) {
        return Err(RegionError::invalid(format!("regions.{name}"), format!("not of dimension {n}")));
    }
    let overlaps = overlap_centres(regions);
    let done: Vec<Result<OneCarved, RegionError>> = regions
        .par_iter()
        .enumerate()
        .map(|(k, (name, p))| {
            let inside: Vec<&DVector<f64>> = anchors
                .iter()
                .filter(|q| q.len() == n && p.contains(q, 0.0))
                .chain(overlaps.iter().filter(|(i, j, _)| *i == k || *j == k).map(|(_, _, c)| c))
                .collect();
            carve_one(checker, name, p, &inside, settings, mix_seed(settings.seed, k as u64))
        })
        .collect();
    let mut out = Carved { regions: Vec::new(), outcomes: Vec::new(), certified: true };
    for ((name, p), r) in regions.iter().zip(done) {
        let (outcome, pieces) = r?;
        if outcome == CarveOutcome::Kept {
            out.regions.push((name.clone(), p.clone()));
        }
        for (piece, poly, certified) in pieces {
            out.certified &= certified;
            out.regions.push((piece, poly));
        }
        out.outcomes.push(outcome);
    }
    Ok(out)
}

/// The Chebyshev centre of each pair of regions whose overlap holds a ball: `(i, j, centre)`.
fn overlap_centres(regions: &[(String, HPolytope)]) -> Vec<(usize, usize, DVector<f64>)> {
    let pairs: Vec<(usize, usize)> =
        (0..regions.len()).flat_map(|i| (i + 1..regions.len()).map(move |j| (i, j))).collect();
    pairs
        .into_par_iter()
        .filter_map(|(i, j)| {
            let both = regions[i].1.intersection(&regions[j].1).ok()?;
            let (c, r) = both.chebyshev_center().ok()??;
            (r > 1e-6).then_some((i, j, c))
        })
        .collect()
}

/// Samples drawn to tell whether a region is reached: a short burn-in from the Chebyshev
/// centre, 20 chains.
const PROBE: HitAndRun = HitAndRun { burn_in: 100, thin: 5, chains: 20 };

/// One region: kept, or its pieces `(name, polytope, certified)`.
fn carve_one(
    checker: &dyn CollisionChecker,
    name: &str,
    p: &HPolytope,
    anchors: &[&DVector<f64>],
    settings: &CarveSettings,
    seed: u64,
) -> Result<OneCarved, RegionError> {
    let Some((centre, _)) = p.chebyshev_center()?.filter(|(_, r)| *r > 0.0) else {
        return Ok((CarveOutcome::Kept, Vec::new()));
    };
    let w = max_volume_inscribed(p).ok().map(|e| e.l);
    let mut qs = hit_and_run(p, &centre, w.as_ref(), settings.samples, &PROBE, seed)?;
    qs.push(centre);
    let free: Vec<bool> = qs.iter().map(|q| checker.is_free(q.as_slice())).collect();
    let hits = free.iter().filter(|f| !**f).count();
    if hits == 0 {
        return Ok((CarveOutcome::Kept, Vec::new()));
    }
    let colliding: Vec<&DVector<f64>> = qs.iter().zip(&free).filter(|(_, f)| !**f).map(|(q, _)| q).collect();
    let mut open: Vec<&DVector<f64>> = qs.iter().zip(&free).filter(|(_, f)| **f).map(|(q, _)| q).collect();
    let total = open.len();
    let mut pieces: Vec<(String, HPolytope, bool)> = Vec::new();
    for q in anchors.iter().filter(|q| checker.is_free(q.as_slice())) {
        if pieces.iter().any(|(_, piece, _)| piece.contains(q, 0.0)) {
            continue;
        }
        let piece = format!("{name}/{}", pieces.len());
        let grown = grow_region(checker, &piece, q, Some(p), &settings.iris)?;
        open.retain(|q| !grown.polytope.contains(q, 0.0));
        pieces.push((piece, grown.polytope, grown.certified));
    }
    let anchored = pieces.len();
    while !open.is_empty() && pieces.len() < anchored + settings.max_pieces {
        if (total - open.len()) as f64 >= settings.piece_coverage * total as f64 {
            break;
        }
        // The free sample farthest from every colliding one seeds the next piece.
        let clearance =
            |q: &DVector<f64>| colliding.iter().map(|c| (*c - q).norm()).fold(f64::INFINITY, f64::min);
        let Some(at) = (0..open.len()).max_by(|&a, &b| clearance(open[a]).total_cmp(&clearance(open[b])))
        else {
            break;
        };
        let piece = format!("{name}/{}", pieces.len());
        let grown = grow_region(checker, &piece, open[at], Some(p), &settings.iris)?;
        // The seed leaves the open set even if the piece came out without it.
        open.swap_remove(at);
        open.retain(|q| !grown.polytope.contains(q, 0.0));
        pieces.push((piece, grown.polytope, grown.certified));
    }
    let covered = if total == 0 { 0.0 } else { (total - open.len()) as f64 / total as f64 };
    let outcome =
        CarveOutcome::Cut { pieces: pieces.len(), colliding: hits as f64 / qs.len() as f64, covered };
    Ok((outcome, pieces))
}

/// A robot scene seen through a clearance: a configuration is free when every robot-obstacle
/// pair is at least `margin_m` apart (self pairs are not checked).
pub struct ClearanceChecker<'a> {
    /// The robot and the obstacles.
    pub scene: &'a RobotScene,
    /// The clearance (m).
    pub margin_m: f64,
}

impl CollisionChecker for ClearanceChecker<'_> {
    fn dim(&self) -> usize {
        self.scene.dim()
    }

    fn limits(&self) -> (DVector<f64>, DVector<f64>) {
        self.scene.limits()
    }

    fn is_free(&self, q: &[f64]) -> bool {
        let posed = self.scene.pose_unchecked(q);
        self.scene
            .pairs
            .iter()
            .filter(|p| !p.self_pair)
            .all(|p| self.scene.pair_distance(&posed, p, self.margin_m).distance >= self.margin_m)
    }

    fn coordinate_names(&self) -> Vec<String> {
        self.scene.coordinate_names()
    }

    fn wraps(&self, i: usize) -> bool {
        self.scene.wraps(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Free outside the disc of radius 0.3 at (0.5, 0.5).
    struct Disc;

    impl CollisionChecker for Disc {
        fn dim(&self) -> usize {
            2
        }
        fn limits(&self) -> (DVector<f64>, DVector<f64>) {
            (DVector::from_element(2, -2.0), DVector::from_element(2, 2.0))
        }
        fn is_free(&self, q: &[f64]) -> bool {
            (q[0] - 0.5).hypot(q[1] - 0.5) > 0.3
        }
        fn coordinate_names(&self) -> Vec<String> {
            vec!["x".into(), "y".into()]
        }
        fn wraps(&self, _: usize) -> bool {
            false
        }
    }

    fn square(lo: f64, hi: f64) -> HPolytope {
        HPolytope::from_box(DVector::from_element(2, lo), DVector::from_element(2, hi)).unwrap()
    }

    #[test]
    fn a_reached_region_is_cut_and_the_others_stay() {
        let regions = vec![("far".to_string(), square(-2.0, -1.0)), ("hit".to_string(), square(0.0, 1.0))];
        let anchor = DVector::from_vec(vec![0.9, 0.1]);
        let carved =
            carve(&Disc, &regions, std::slice::from_ref(&anchor), &CarveSettings::default()).unwrap();
        assert_eq!(carved.outcomes[0], CarveOutcome::Kept);
        assert_eq!(carved.regions[0], regions[0]);
        let CarveOutcome::Cut { pieces, colliding, covered } = carved.outcomes[1] else {
            panic!("the region under the disc was kept: {:?}", carved.outcomes[1]);
        };
        assert!(pieces >= 1 && colliding > 0.1 && covered > 0.3, "{pieces} {colliding} {covered}");
        assert!(carved.regions[1].1.contains(&anchor, 0.0), "the anchor seeds the first piece");
        // Independent check: the pieces lie in the square and are (nearly) free of the disc.
        for (name, p) in &carved.regions[1..] {
            assert!(name.starts_with("hit/"));
            let (lo, hi) = Disc.limits();
            let qs = crate::regions::sampling::uniform_in_box(&lo, &hi, 40_000, 3);
            let inside: Vec<_> = qs.iter().filter(|q| p.contains(q, 0.0)).collect();
            let bad = inside.iter().filter(|q| !Disc.is_free(q.as_slice())).count();
            assert!(!inside.is_empty());
            assert!((bad as f64) < 0.02 * inside.len() as f64, "{name}: {bad} of {} collide", inside.len());
            let in_square = |q: &DVector<f64>| q.iter().all(|v| (-1e-9..=1.0 + 1e-9).contains(v));
            assert!(inside.iter().all(|q| in_square(q)), "{name} leaves the square it was cut from");
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        let s = CarveSettings { piece_coverage: 1.5, ..CarveSettings::default() };
        let e = carve(&Disc, &[], &[], &s).unwrap_err().to_string();
        assert!(e.contains("piece_coverage"), "{e}");
    }
}
