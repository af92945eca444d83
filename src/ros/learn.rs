//! The region graph learns obstacles that stay. Once the reported objects have not changed
//! for `obstacles.learn_after_s`, the regions they reach are carved in the background
//! ([`crate::regions::carve`]: regrown inside themselves, clear of the objects by the
//! planned minimum distance) and swapped in under the object set's key. The graphs of the
//! last few sets are kept, so removing an object brings the earlier graph back at once; with
//! no objects the configured graph is used.

use super::regions::RegionSet;
use crate::geometry::ConvexSet;
use crate::regions::carve::{carve, CarveSettings, Carved, ClearanceChecker};
use crate::regions::config::{fnv1a64, FNV_OFFSET};
use crate::regions::CollisionChecker;
use crate::robot::{RobotScene, ShapeEntry};
use nalgebra::DVector;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Learned graphs kept (the most recent object sets).
pub const MAX_GRAPHS: usize = 8;

/// Starts and goals of recent plans kept as anchors of the carve.
pub const MAX_ANCHORS: usize = 64;

/// The key of an object set (its shapes and poses); `None` for no objects.
pub fn objects_key(objects: &[ShapeEntry]) -> Option<u64> {
    if objects.is_empty() {
        return None;
    }
    Some(fnv1a64(FNV_OFFSET, format!("{objects:?}").as_bytes()))
}

/// The configured region graph and the graphs learned from object sets.
#[derive(Debug, Clone)]
pub struct Learner {
    base: Arc<RegionSet>,
    graphs: Vec<(u64, Arc<RegionSet>)>,
    running: Option<u64>,
    failed: Vec<u64>,
    anchors: Vec<DVector<f64>>,
}

impl Learner {
    /// A learner over the configured graph `base`.
    pub fn new(base: Arc<RegionSet>) -> Self {
        Self { base, graphs: Vec::new(), running: None, failed: Vec::new(), anchors: Vec::new() }
    }

    /// The configured graph.
    pub fn base(&self) -> &Arc<RegionSet> {
        &self.base
    }

    /// Takes a new configured graph (regions grown for a request): the learned ones are
    /// forgotten, since they were carved from the old one.
    pub fn rebase(&mut self, base: Arc<RegionSet>) {
        let anchors = std::mem::take(&mut self.anchors);
        *self = Self { anchors, ..Self::new(base) };
    }

    /// Remembers the start and goals of a plan (the most recent [`MAX_ANCHORS`]).
    pub fn remember(&mut self, points: impl IntoIterator<Item = DVector<f64>>) {
        for q in points {
            if !self.anchors.iter().any(|a| (a - &q).amax() < 1e-9) {
                if self.anchors.len() >= MAX_ANCHORS {
                    self.anchors.remove(0);
                }
                self.anchors.push(q);
            }
        }
    }

    /// The remembered starts and goals.
    pub fn anchors(&self) -> &[DVector<f64>] {
        &self.anchors
    }

    /// The graph for the object set `key`, and whether it learned them.
    pub fn graph(&self, key: Option<u64>) -> (Arc<RegionSet>, bool) {
        match key.and_then(|k| self.graphs.iter().find(|(g, _)| *g == k)) {
            Some((_, g)) => (g.clone(), true),
            None => (self.base.clone(), false),
        }
    }

    /// Whether carving the object set `key`, unchanged for `quiet_s`, should start now.
    pub fn due(&self, key: Option<u64>, quiet_s: f64, learn_after_s: f64) -> bool {
        let Some(k) = key else { return false };
        learn_after_s > 0.0
            && quiet_s >= learn_after_s
            && self.running.is_none()
            && !self.failed.contains(&k)
            && !self.graphs.iter().any(|(g, _)| *g == k)
    }

    /// Marks the carve of `key` as running.
    pub fn started(&mut self, key: u64) {
        self.running = Some(key);
    }

    /// Takes the carve of `key`: kept on success; a failed key is not tried again.
    pub fn finished(&mut self, key: u64, result: Option<Arc<RegionSet>>) {
        self.running = None;
        match result {
            Some(g) => {
                self.graphs.retain(|(k, _)| *k != key);
                if self.graphs.len() >= MAX_GRAPHS {
                    self.graphs.remove(0);
                }
                self.graphs.push((key, g));
            }
            None => self.failed.push(key),
        }
    }
}

/// What a carve did, for the log and `~/status`.
#[derive(Debug, Clone, PartialEq)]
pub struct CarveSummary {
    /// Regions cut.
    pub cut: usize,
    /// Regions before and after.
    pub regions: (usize, usize),
    /// Every piece passed IRIS-ZO's test.
    pub certified: bool,
    /// Wall time (s).
    pub secs: f64,
}

/// How many plan and watch jobs are running: a carve waits while any is, so that it never
/// slows a replan down.
#[derive(Debug, Clone, Default)]
pub struct Busy(Arc<AtomicUsize>);

impl Busy {
    /// Counts a job as running until the guard is dropped (also when the job panics).
    pub fn guard(&self) -> BusyGuard {
        self.0.fetch_add(1, Ordering::SeqCst);
        BusyGuard(self.0.clone())
    }

    /// True while a job runs.
    pub fn is_busy(&self) -> bool {
        self.0.load(Ordering::SeqCst) > 0
    }
}

/// A running job (see [`Busy::guard`]).
#[derive(Debug)]
pub struct BusyGuard(Arc<AtomicUsize>);

impl Drop for BusyGuard {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A checker that waits, before each check, while the node plans.
struct Yielding<'a> {
    inner: ClearanceChecker<'a>,
    busy: &'a Busy,
}

impl CollisionChecker for Yielding<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn limits(&self) -> (DVector<f64>, DVector<f64>) {
        self.inner.limits()
    }
    fn is_free(&self, q: &[f64]) -> bool {
        while self.busy.is_busy() {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        self.inner.is_free(q)
    }
    fn coordinate_names(&self) -> Vec<String> {
        self.inner.coordinate_names()
    }
    fn wraps(&self, i: usize) -> bool {
        self.inner.wraps(i)
    }
}

/// A carve's result: the learned graph and what the carve did, or why it failed.
pub type Learning = Result<(RegionSet, CarveSummary), String>;

/// Carves the obstacles of `scene` out of `base`, keeping `margin_m` from them and the free
/// configurations of `anchors` in regions (a blocking job, paused while `busy`).
pub fn carve_regions(
    base: &RegionSet,
    scene: &RobotScene,
    margin_m: f64,
    anchors: &[DVector<f64>],
    busy: &Busy,
) -> Learning {
    let t0 = std::time::Instant::now();
    let checker = Yielding { inner: ClearanceChecker { scene, margin_m }, busy };
    let names = checker.coordinate_names();
    if names != base.joint_order {
        return Err(format!(
            "the regions' joints [{}] are not the robot's [{}]",
            base.joint_order.join(", "),
            names.join(", ")
        ));
    }
    let regions: Vec<_> =
        base.names.iter().cloned().zip(base.regions.iter().map(ConvexSet::to_hpolytope)).collect();
    // A pool of its own: a paused carve holds its threads, which must not be the planner's.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(rayon::current_num_threads())
        .thread_name(|i| format!("carve-{i}"))
        .build()
        .map_err(|e| format!("carve threads: {e}"))?;
    let carved: Carved = pool
        .install(|| carve(&checker, &regions, anchors, &CarveSettings::default()))
        .map_err(|e| e.to_string())?;
    let summary = CarveSummary {
        cut: carved.cut(),
        regions: (regions.len(), carved.regions.len()),
        certified: carved.certified,
        secs: t0.elapsed().as_secs_f64(),
    };
    let (names, polytopes): (Vec<_>, Vec<_>) = carved.regions.into_iter().unzip();
    let set = RegionSet {
        joint_order: base.joint_order.clone(),
        names,
        regions: polytopes.into_iter().map(ConvexSet::HPolytope).collect(),
    };
    Ok((set, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(n: usize) -> Arc<RegionSet> {
        Arc::new(RegionSet { joint_order: vec![], names: vec![String::new(); n], regions: vec![] })
    }

    #[test]
    fn a_learned_graph_is_used_for_its_objects_only_and_kept() {
        let mut l = Learner::new(set(1));
        assert!(!l.due(None, 10.0, 5.0), "no objects, nothing to learn");
        assert!(!l.due(Some(1), 4.0, 5.0), "not quiet for long enough");
        assert!(!l.due(Some(1), 10.0, 0.0), "learning is off");
        assert!(l.due(Some(1), 10.0, 5.0));
        l.started(1);
        assert!(!l.due(Some(2), 10.0, 5.0), "one carve at a time");
        l.finished(1, Some(set(3)));
        assert_eq!(l.graph(Some(1)).0.names.len(), 3);
        assert!(l.graph(Some(1)).1);
        assert_eq!(l.graph(None).0.names.len(), 1, "objects removed: the configured graph");
        assert!(!l.graph(Some(2)).1);
        assert!(!l.due(Some(1), 10.0, 5.0), "already learned");
        l.started(2);
        l.finished(2, None);
        assert!(!l.due(Some(2), 10.0, 5.0), "a failed carve is not retried");
        l.rebase(set(2));
        assert!(!l.graph(Some(1)).1, "a new configured graph forgets the learned ones");
    }
}
