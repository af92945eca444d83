//! IRIS-ZO: a collision-free convex polytope around a seed configuration from a collision
//! checker alone, after Werner et al., "Faster algorithms for growing collision-free convex
//! polytopes in robot configuration space" (ISRR 2024).
//!
//! Outer iterations alternate between separating and inflating. Separation starts every time
//! from the domain (the joint limits) and repeats rounds: draw particles uniformly in the
//! current polytope (hit-and-run, [`super::sampling`]), check them in parallel; stop when the
//! one-sided binomial test of [`super::stats`] proves that at most a fraction `ε` of the
//! polytope collides at confidence `1 − δ`; else bisect every colliding particle toward the
//! ellipsoid centre to a point just inside the obstacle, sort those points by ellipsoidal
//! distance and, closest first, add the hyperplane tangent to the scaled ellipsoid through the
//! point, pulled in by the configuration-space margin; points already cut off by this round's
//! planes are skipped (their planes would be redundant). Inflation replaces the ellipsoid by
//! the maximum-volume ellipsoid inscribed in the new polytope ([`super::ellipsoid`]); the
//! iterations stop when its volume grows by less than `termination_threshold`.

use super::ellipsoid::{max_volume_inscribed, Ellipsoid};
use super::sampling::{hit_and_run, mix_seed, HitAndRun};
use super::stats::{binomial_threshold, particles_for, round_delta};
use super::{CollisionChecker, RegionError, WRAP_HALF_WIDTH};
use crate::geometry::HPolytope;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of [`grow_region`]; every field has a default (shown in brackets).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IrisZoSettings {
    /// Admissible fraction of the region in collision, `ε` [0.01].
    pub epsilon: f64,
    /// Probability that a region colliding more than `ε` is accepted, `δ` [0.05].
    pub delta: f64,
    /// Slack `τ ∈ (0, 1)` of the particle count `⌈2 ln(1/δ_j)/(ε τ²)⌉` [0.5].
    pub tau: f64,
    /// Particles per round; 0: from `epsilon`, `delta`, `tau` [0].
    pub num_particles: usize,
    /// Configuration-space margin (rad or m) between a hyperplane and the collision it
    /// separates [0.01].
    pub margin: f64,
    /// Bisection steps from a colliding particle toward the ellipsoid centre [10].
    pub bisection_steps: usize,
    /// Outer iterations (ellipsoid updates) at most [3].
    pub max_iterations: usize,
    /// Separating rounds per outer iteration at most; a region still failing the test then
    /// is returned as not certified [30].
    pub max_rounds: usize,
    /// Hyperplanes added per round at most [16].
    pub max_hyperplanes_per_round: usize,
    /// Stop when the ellipsoid volume grows by a smaller fraction [0.02].
    pub termination_threshold: f64,
    /// Hit-and-run steps between two particles (and twice this as burn-in) [10].
    pub mixing_steps: usize,
    /// Radius (rad or m) of the starting ball around the seed [0.01].
    pub initial_radius: f64,
    /// Never cut off the seed: a plane that would is replaced by the plane orthogonal to the
    /// seed-to-collision segment [true].
    pub require_seed_contained: bool,
    /// Random seed of all draws [1234].
    pub seed: u64,
}

impl Default for IrisZoSettings {
    fn default() -> Self {
        Self {
            epsilon: 0.01,
            delta: 0.05,
            tau: 0.5,
            num_particles: 0,
            margin: 0.01,
            bisection_steps: 10,
            max_iterations: 3,
            max_rounds: 30,
            max_hyperplanes_per_round: 16,
            termination_threshold: 0.02,
            mixing_steps: 10,
            initial_radius: 0.01,
            require_seed_contained: true,
            seed: 1234,
        }
    }
}

impl IrisZoSettings {
    /// Checks ranges; errors name `iris.<field>`.
    pub fn validate(&self) -> Result<(), RegionError> {
        let bad = |f: &str, why: String| Err(RegionError::invalid(format!("iris.{f}"), why));
        let open01 = |v: f64| v > 0.0 && v < 1.0;
        if !open01(self.epsilon) {
            return bad("epsilon", format!("{} is not in (0, 1)", self.epsilon));
        }
        if !open01(self.delta) {
            return bad("delta", format!("{} is not in (0, 1)", self.delta));
        }
        if !open01(self.tau) {
            return bad("tau", format!("{} is not in (0, 1)", self.tau));
        }
        if !(self.margin >= 0.0 && self.margin.is_finite()) {
            return bad("margin", format!("{} is not a finite value ≥ 0", self.margin));
        }
        if !(self.initial_radius > 0.0 && self.initial_radius.is_finite()) {
            return bad("initial_radius", format!("{} is not a finite value > 0", self.initial_radius));
        }
        if !(self.termination_threshold >= 0.0 && self.termination_threshold.is_finite()) {
            return bad("termination_threshold", format!("{} is not ≥ 0", self.termination_threshold));
        }
        for (f, v) in [
            ("max_iterations", self.max_iterations),
            ("max_rounds", self.max_rounds),
            ("max_hyperplanes_per_round", self.max_hyperplanes_per_round),
            ("mixing_steps", self.mixing_steps),
        ] {
            if v == 0 {
                return bad(f, "must be at least 1".into());
            }
        }
        let m = self.particles(1);
        if binomial_threshold(m, self.epsilon, round_delta(self.delta, 1)).is_none() {
            return bad(
                "num_particles",
                format!("{m} particles cannot prove ε = {} at δ = {}", self.epsilon, self.delta),
            );
        }
        Ok(())
    }

    /// Particles of test round `j ≥ 1`.
    fn particles(&self, j: usize) -> usize {
        if self.num_particles > 0 {
            self.num_particles
        } else {
            particles_for(self.epsilon, round_delta(self.delta, j), self.tau)
        }
    }
}

/// A grown region and how it was obtained.
#[derive(Debug, Clone, PartialEq)]
pub struct GrownRegion {
    /// The polytope `{q : A q ≤ b}` (redundant rows removed), in the checker's coordinates.
    pub polytope: HPolytope,
    /// The last inscribed ellipsoid.
    pub ellipsoid: Ellipsoid,
    /// True when the final polytope passed the statistical test.
    pub certified: bool,
    /// Outer iterations run.
    pub iterations: usize,
    /// Test rounds run over all iterations.
    pub rounds: usize,
    /// Collision checks made (particles and bisection).
    pub checks: usize,
    /// Colliding particles / particles in the last test.
    pub last_test: (usize, usize),
}

/// Grows a region around `seed` (collision-free, inside `domain`) with `checker`.
/// `domain` defaults to the checker's limits, narrowed to `seed ± WRAP_HALF_WIDTH` on the
/// coordinates that wrap around. `name` labels errors.
pub fn grow_region(
    checker: &dyn CollisionChecker,
    name: &str,
    seed: &DVector<f64>,
    domain: Option<&HPolytope>,
    settings: &IrisZoSettings,
) -> Result<GrownRegion, RegionError> {
    settings.validate()?;
    let n = checker.dim();
    if seed.len() != n || domain.is_some_and(|d| d.dim() != n) {
        return Err(RegionError::invalid(
            format!("seeds.{name}"),
            format!("{} values for {n} coordinates", seed.len()),
        ));
    }
    let domain = match domain {
        Some(d) => d.clone(),
        None => {
            let (mut lb, mut ub) = checker.limits();
            for i in (0..n).filter(|&i| checker.wraps(i)) {
                lb[i] = lb[i].max(seed[i] - WRAP_HALF_WIDTH);
                ub[i] = ub[i].min(seed[i] + WRAP_HALF_WIDTH);
            }
            HPolytope::from_box(lb, ub)?
        }
    };
    let depth = (0..domain.num_faces())
        .map(|i| (domain.b[i] - (domain.a.row(i) * seed)[0]) / domain.a.row(i).norm())
        .fold(f64::INFINITY, f64::min);
    if depth.is_nan() || depth <= 0.0 {
        return Err(RegionError::invalid(format!("seeds.{name}"), "not strictly inside the joint limits"));
    }
    if !checker.is_free(seed.as_slice()) {
        return Err(RegionError::SeedInCollision { name: name.to_string() });
    }
    let stream = seed.iter().fold(settings.seed, |h, v| mix_seed(h, v.to_bits()));
    let mut ellipsoid = Ellipsoid::ball(seed.clone(), settings.initial_radius.min(0.5 * depth));
    let mut out = GrownRegion {
        polytope: domain.clone(),
        ellipsoid: ellipsoid.clone(),
        certified: false,
        iterations: 0,
        rounds: 0,
        checks: 1,
        last_test: (0, 0),
    };
    for iteration in 0..settings.max_iterations {
        out.iterations = iteration + 1;
        let anchor = if checker.is_free(ellipsoid.center.as_slice()) {
            ellipsoid.center.clone()
        } else {
            seed.clone()
        };
        out.checks += 1;
        let t0 = std::time::Instant::now();
        let (p, certified) = separate(
            checker,
            &domain,
            Around { ellipsoid: &ellipsoid, anchor: &anchor, seed },
            settings,
            stream,
            &mut out,
        )?;
        let t_separate = t0.elapsed().as_secs_f64();
        out.polytope = p;
        out.certified = certified;
        let t1 = std::time::Instant::now();
        let next = match max_volume_inscribed(&out.polytope) {
            Ok(e) => e,
            Err(e) => {
                tracing::warn!(region = name, "inscribed ellipsoid failed ({e}); keeping the previous one");
                break;
            }
        };
        let growth = (next.log_det() - ellipsoid.log_det()).exp() - 1.0;
        let t_mvie = t1.elapsed().as_secs_f64();
        tracing::debug!(
            region = name,
            iteration,
            faces = out.polytope.num_faces(),
            growth,
            rounds = out.rounds,
            t_separate,
            t_mvie,
            "IRIS-ZO iteration"
        );
        ellipsoid = next;
        out.ellipsoid = ellipsoid.clone();
        if growth < settings.termination_threshold {
            break;
        }
    }
    if !out.certified {
        tracing::warn!(
            region = name,
            "not certified after {} rounds: {} of {} particles collide",
            out.rounds,
            out.last_test.0,
            out.last_test.1
        );
    }
    let t2 = std::time::Instant::now();
    out.polytope = out.polytope.remove_redundant(1e-9).unwrap_or(out.polytope);
    tracing::debug!(
        region = name,
        faces = out.polytope.num_faces(),
        t_redundant = t2.elapsed().as_secs_f64(),
        "IRIS-ZO done"
    );
    Ok(out)
}

/// Where a separation phase grows: around `ellipsoid`, from `anchor` (inside the region and
/// collision-free) and the region's `seed`.
struct Around<'a> {
    ellipsoid: &'a Ellipsoid,
    anchor: &'a DVector<f64>,
    seed: &'a DVector<f64>,
}

/// One separation phase from `domain` `around` its centre; returns the polytope and whether
/// its last test passed.
fn separate(
    checker: &dyn CollisionChecker,
    domain: &HPolytope,
    around: Around,
    settings: &IrisZoSettings,
    stream: u64,
    out: &mut GrownRegion,
) -> Result<(HPolytope, bool), RegionError> {
    let Around { ellipsoid, anchor, seed } = around;
    let n = seed.len();
    let mut rows: Vec<(DVector<f64>, f64)> =
        (0..domain.num_faces()).map(|i| (domain.a.row(i).transpose(), domain.b[i])).collect();
    let how = HitAndRun { burn_in: 2 * settings.mixing_steps, thin: settings.mixing_steps, chains: 16 };
    for _ in 0..settings.max_rounds {
        out.rounds += 1;
        let j = out.rounds;
        let p = to_polytope(&rows, n);
        let start = interior_start(&p, anchor, seed)?;
        let m = settings.particles(j);
        let threshold = binomial_threshold(m, settings.epsilon, round_delta(settings.delta, j)).unwrap_or(0);
        let particles = hit_and_run(&p, &start, Some(&ellipsoid.l), m, &how, mix_seed(stream, j as u64))?;
        let colliding: Vec<&DVector<f64>> =
            particles.par_iter().filter(|q| !checker.is_free(q.as_slice())).collect();
        out.checks += m;
        out.last_test = (colliding.len(), m);
        if colliding.len() <= threshold {
            return Ok((p, true));
        }
        // Bisection toward the round's anchor (inside the polytope and collision-free): the
        // colliding side of a free/colliding transition on the segment, to 2^-steps of its length.
        let anchor = if &start == anchor || checker.is_free(start.as_slice()) { &start } else { anchor };
        let steps = settings.bisection_steps;
        let mut boundary: Vec<DVector<f64>> = colliding
            .par_iter()
            .map(|q| {
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..steps {
                    let mid = 0.5 * (lo + hi);
                    let x = anchor + (*q - anchor) * mid;
                    if checker.is_free(x.as_slice()) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                anchor + (*q - anchor) * hi
            })
            .collect();
        out.checks += colliding.len() * steps;
        let key = |x: &DVector<f64>| ellipsoid.metric(x);
        boundary.sort_by(|a, b| key(a).total_cmp(&key(b)));
        let mut added = 0;
        for x in &boundary {
            if added == settings.max_hyperplanes_per_round {
                break;
            }
            let inside = rows.iter().all(|(a, b)| a.dot(x) <= *b);
            if !inside {
                continue; // cut off by a plane of this round already
            }
            if let Some(plane) = plane_for(ellipsoid, x, anchor, seed, settings) {
                rows.push(plane);
                added += 1;
            }
        }
        if added == 0 {
            return Ok((to_polytope(&rows, n), false));
        }
    }
    Ok((to_polytope(&rows, n), false))
}

/// The separating plane `(a, b)` (unit `a`) at the colliding point `x`: tangent to the scaled
/// ellipsoid through `x`, pulled in by the margin but never past half the distance to the
/// `anchor` (the round's collision-free interior point). When that plane would cut off the
/// anchor, or the seed that must stay inside, the plane orthogonal to the segment from the
/// seed (or the anchor) to `x` is used instead. `None` only when `x` is that point itself.
fn plane_for(
    e: &Ellipsoid,
    x: &DVector<f64>,
    anchor: &DVector<f64>,
    seed: &DVector<f64>,
    s: &IrisZoSettings,
) -> Option<(DVector<f64>, f64)> {
    let place = |a: DVector<f64>, keep: &DVector<f64>| {
        let gap = a.dot(x) - a.dot(keep);
        (gap > 0.0).then(|| {
            let b = a.dot(x) - s.margin.min(0.5 * gap);
            (a, b)
        })
    };
    let keeps_seed = |p: &(DVector<f64>, f64)| !s.require_seed_contained || p.0.dot(seed) < p.1;
    if let Some(p) = e.normal_at(x).and_then(|a| place(a, anchor)).filter(keeps_seed) {
        return Some(p);
    }
    let keep = if s.require_seed_contained { seed } else { anchor };
    let d = x - keep;
    let norm = d.norm();
    (norm > 0.0).then(|| place(d / norm, keep)).flatten()
}

fn to_polytope(rows: &[(DVector<f64>, f64)], n: usize) -> HPolytope {
    let a = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    HPolytope { a, b: DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1)) }
}

/// A start point strictly inside `p`: the anchor, else the seed, else the Chebyshev centre.
fn interior_start(
    p: &HPolytope,
    anchor: &DVector<f64>,
    seed: &DVector<f64>,
) -> Result<DVector<f64>, RegionError> {
    let strictly = |x: &DVector<f64>| (0..p.num_faces()).all(|i| (p.a.row(i) * x)[0] < p.b[i]);
    if strictly(anchor) {
        return Ok(anchor.clone());
    }
    if strictly(seed) {
        return Ok(seed.clone());
    }
    match p.chebyshev_center()? {
        Some((c, r)) if r > 0.0 => Ok(c),
        _ => Err(RegionError::Solver { what: "IRIS-ZO", detail: "the polytope became empty".into() }),
    }
}
