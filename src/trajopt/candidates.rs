//! Refining the rounded candidates (NGCS, thesis 3.2): every candidate path is refined from
//! its convex restriction, in parallel, and the best feasible one once more with tighter
//! tolerances.
//!
//! A candidate that cannot win is abandoned once it is nearly feasible with an objective
//! clearly above the best of the *lead* candidates: the few cheapest by convex cost
//! ([`RefineSettings::leads`]),
//! and the path guessed from the regions' centers when the rounding drew it (its refinement
//! may be under way on a spare core since the relaxation started). Leads are never
//! abandoned and the others compare with the leads only, waiting for them when they need
//! the comparison, so the results depend neither on thread timing nor on the thread count.

use super::problem::Problem;
use super::refine::{point_obstacles, refine_path, RefineContext, RefineSettings, Refined, NEARLY_FEASIBLE};
use super::result::RefineStatus;
use super::transcribe::Transcription;
use crate::gcs::VertexId;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};

/// Threads refining candidates at most (a candidate waiting for the leads keeps its thread;
/// more candidates than this wait in the queue).
const MAX_THREADS: usize = 32;

/// The lead candidate chosen before the rounding: the guessed path.
pub struct Lead<'a> {
    /// Its index in the `paths` given to [`refine_all`].
    pub index: usize,
    /// Its refinement, when it was started already (by [`refine_alone`]).
    pub started: Option<Started<'a>>,
}

/// A refinement under way on another thread: waits for its result (`None` if it did not
/// produce one).
pub type Started<'a> = Box<dyn FnOnce() -> Option<Refined> + Send + 'a>;

/// Refines one path alone, never abandoned (unless `cancel` is set: then the result is
/// `Abandoned` and meant to be dropped). Gives the same result as [`refine_all`] gives a lead.
pub fn refine_alone(
    problem: &Problem,
    tr: &Transcription,
    vertices: &[VertexId],
    warm: &[Vec<f64>],
    settings: &RefineSettings,
    cancel: &AtomicBool,
) -> Refined {
    let obstacles = point_obstacles(problem);
    let ctx = RefineContext::new(problem, tr, &obstacles);
    refine_path(&ctx, vertices, warm, settings, &settings.scp, &[], &|_, _| cancel.load(Ordering::Relaxed))
}

type RefineFn<'a> = dyn Fn(usize, &dyn Fn() -> f64) -> Refined + Sync + 'a;

/// The `tighten` run of candidate `i` from its first result; `None` without `tighten`
/// settings or when the time left is too short for it.
type TightenFn<'a> = dyn Fn(usize, &Refined) -> Option<Refined> + Sync + 'a;

/// Refines the solved paths `paths` (vertices and warm-start values, convex restriction costs
/// `costs`): those within `settings.candidate_cost_ratio` of the cheapest and the guessed
/// path `lead` (if the rounding drew it), the others only if none of those gives a feasible
/// trajectory; then the best feasible one again with `settings.tighten`.
pub fn refine_all(
    problem: &Problem,
    tr: &Transcription,
    paths: &[(&[VertexId], &[Vec<f64>])],
    costs: &[f64],
    settings: &RefineSettings,
    lead: Option<Lead>,
) -> Vec<Refined> {
    let best_convex = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let cutoff = best_convex + (settings.candidate_cost_ratio - 1.0) * best_convex.abs();
    let start = std::time::Instant::now();
    let obstacles = point_obstacles(problem);
    let ctx = RefineContext::new(problem, tr, &obstacles);
    // One deadline for all candidates: later ones get what is left of the budget.
    let (margin, near) = (settings.abandon_margin, settings.abandon_violation);
    let refine = |i: usize, best: &dyn Fn() -> f64| {
        let mut s = settings.clone();
        s.time_limit_s = settings.time_limit_s - start.elapsed().as_secs_f64();
        let abandon =
            |objective: f64, violation: f64| violation <= near && objective > best() * (1.0 + margin);
        refine_path(&ctx, paths[i].0, paths[i].1, &s, &settings.scp, &[], &abandon)
    };
    let mut order: Vec<usize> = (0..paths.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    let (mut first, mut rest): (Vec<usize>, Vec<usize>) = order.iter().partition(|&&i| costs[i] <= cutoff);
    // The guessed path is refined with the first tier whatever its convex cost.
    let guess = lead.as_ref().map(|l| l.index);
    if let Some(g) = guess.filter(|g| rest.contains(g)) {
        rest.retain(|&i| i != g);
        first.push(g);
    }
    let mut leads: Vec<usize> = first.iter().take(settings.leads).copied().collect();
    leads.extend(guess.filter(|g| !leads.contains(g)));
    let started = lead.and_then(|l| Some((l.index, l.started?)));
    let tighten = |i: usize, prev: &Refined| tighten_one(&ctx, paths[i].0, prev, settings, start);
    let (mut out, early) = run(paths.len(), &first, &leads, started, &refine, Some(&tighten));
    // None of the first tier feasible: refine the rest too.
    if !out.iter().flatten().any(|r| r.feasible) {
        let leads: Vec<usize> = rest.iter().take(settings.leads).copied().collect();
        for (i, r) in run(paths.len(), &rest, &leads, None, &refine, None).0.into_iter().enumerate() {
            if r.is_some() {
                out[i] = r;
            }
        }
    }
    let ratio = settings.candidate_cost_ratio;
    let mut out: Vec<Refined> = out
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            r.unwrap_or_else(|| {
                Refined::skipped(RefineStatus::Outranked { convex_cost: costs[i], ratio, best: best_convex })
            })
        })
        .collect();
    tighten_best(&tighten, early, &mut out);
    out
}

/// Refines the candidates `ids`, as many at a time as rayon has threads: the `leads` first
/// and never abandoned, the others against the best feasible lead; `started` is a lead
/// refined elsewhere. With `tighten`, the thread that finishes the last lead goes on to
/// tighten the best feasible lead while the others finish (returned beside the results):
/// the final tightening usually goes to it, and then need not wait for the losers.
fn run(
    n: usize,
    ids: &[usize],
    leads: &[usize],
    started: Option<(usize, Started)>,
    refine: &RefineFn,
    tighten: Option<&TightenFn>,
) -> (Vec<Option<Refined>>, Option<(usize, Refined)>) {
    // Queue positions: the lead refined elsewhere, the other leads, then the rest.
    let mut queue: Vec<usize> = started.iter().map(|s| s.0).collect();
    for &i in leads.iter().chain(ids) {
        if !queue.contains(&i) {
            queue.push(i);
        }
    }
    let pool = Pool {
        done: Mutex::new(vec![None; n]),
        ready: Condvar::new(),
        leads,
        lead_best: OnceLock::new(),
        cores: Cores::new(rayon::current_num_threads().max(1)),
        started: Mutex::new(started.map(|st| st.1)),
        refine,
        tighten,
        early_claimed: AtomicBool::new(false),
        early: Mutex::new(None),
    };
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..queue.len().min(MAX_THREADS) {
            s.spawn(|| loop {
                // Queue position k, taken in order.
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = queue.get(k) else { break };
                pool.candidate(k, i);
            });
        }
    });
    let early = pool.early.into_inner().unwrap_or_else(|e| e.into_inner());
    (pool.done.into_inner().unwrap_or_else(|e| e.into_inner()), early)
}

/// What the threads of one [`run`] share.
struct Pool<'a> {
    /// The results so far.
    done: Mutex<Vec<Option<Refined>>>,
    /// Notified at every result.
    ready: Condvar,
    leads: &'a [usize],
    /// The best feasible lead's objective, once every lead is done.
    lead_best: OnceLock<f64>,
    cores: Cores,
    /// The lead refined elsewhere, until queue position 0 takes it.
    started: Mutex<Option<Started<'a>>>,
    refine: &'a RefineFn<'a>,
    tighten: Option<&'a TightenFn<'a>>,
    /// Whether a thread has taken on the early tightening, and its result.
    early_claimed: AtomicBool,
    early: Mutex<Option<(usize, Refined)>>,
}

impl Pool<'_> {
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Option<Refined>>> {
        self.done.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn store(&self, i: usize, r: Refined) {
        self.lock()[i] = Some(r);
        self.ready.notify_all();
    }

    fn all_leads_done(&self, g: &[Option<Refined>]) -> bool {
        self.leads.iter().all(|&l| g[l].is_some())
    }

    /// The feasible lead of least objective.
    fn best_lead(&self, g: &[Option<Refined>]) -> Option<(usize, Refined)> {
        let feasible =
            (self.leads.iter().filter_map(|&l| Some((l, g[l].as_ref()?)))).filter(|(_, r)| r.feasible);
        feasible.min_by(|a, b| a.1.objective.total_cmp(&b.1.objective)).map(|(l, r)| (l, r.clone()))
    }

    fn wait_for_leads(&self) -> f64 {
        *self.lead_best.get_or_init(|| {
            let mut g = self.lock();
            while !self.all_leads_done(&g) {
                g = self.ready.wait(g).unwrap_or_else(|e| e.into_inner());
            }
            self.best_lead(&g).map_or(f64::INFINITY, |(_, r)| r.objective)
        })
    }

    /// Refines candidate `i`, at queue position `k`: the leads never abandoned, the others
    /// against the best feasible lead; after a lead, the best lead's early tightening.
    fn candidate(&self, k: usize, i: usize) {
        let store = |i: usize, r: Refined| self.store(i, r);
        let _unwind = OnUnwind { i, store: &store, cores: &self.cores };
        self.cores.acquire(k);
        let never = || f64::INFINITY;
        let st = if k == 0 { self.started.lock().unwrap_or_else(|e| e.into_inner()).take() } else { None };
        let r = match st {
            // The core is held while the refinement under way elsewhere uses it.
            Some(wait) => wait().unwrap_or_else(|| (self.refine)(i, &never)),
            None if self.leads.contains(&i) => (self.refine)(i, &never),
            None => {
                // A candidate waiting for the leads gives its core to another meanwhile.
                let best = || {
                    if let Some(&b) = self.lead_best.get() {
                        return b;
                    }
                    self.cores.release();
                    let b = self.wait_for_leads();
                    self.cores.acquire(k);
                    b
                };
                (self.refine)(i, &best)
            }
        };
        self.store(i, r);
        if let Some(t) = self.tighten.filter(|_| self.leads.contains(&i)) {
            // The core is still held: the best lead's tightening is the critical path.
            let best = Some(self.lock()).filter(|g| self.all_leads_done(g)).and_then(|g| self.best_lead(&g));
            if let Some((b, prev)) = best.filter(|_| !self.early_claimed.swap(true, Ordering::AcqRel)) {
                if let Some(r) = t(b, &prev) {
                    *self.early.lock().unwrap_or_else(|e| e.into_inner()) = Some((b, r));
                }
            }
        }
        self.cores.release();
    }
}

/// Should a refinement panic, stores a placeholder for its candidate and frees a core, so that
/// no other candidate waits for it forever (the panic reaches the caller when the scope ends).
struct OnUnwind<'a> {
    i: usize,
    store: &'a (dyn Fn(usize, Refined) + Sync),
    cores: &'a Cores,
}

impl Drop for OnUnwind<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            (self.store)(self.i, Refined::skipped(RefineStatus::Panicked));
            self.cores.release();
        }
    }
}

/// At most `free` candidates compute at a time. Queue positions start in order (a position
/// waits for every earlier one to have started, whichever thread comes first); a candidate
/// resuming after a wait goes before those not yet started.
struct Cores {
    state: Mutex<CoreState>,
    changed: Condvar,
}

struct CoreState {
    free: usize,
    /// Positions waiting for a core.
    waiting: BTreeSet<usize>,
    /// Positions below this one have started.
    next: usize,
}

impl Cores {
    fn new(free: usize) -> Self {
        let state = CoreState { free, waiting: BTreeSet::new(), next: 0 };
        Cores { state: Mutex::new(state), changed: Condvar::new() }
    }

    /// Waits for a core for queue position `k`: the lowest waiting position gets it, and a
    /// position not yet started counts as waiting.
    fn acquire(&self, k: usize) {
        let mut g = self.state.lock().unwrap_or_else(|e| e.into_inner());
        g.waiting.insert(k);
        while !(g.free > 0 && g.waiting.first().map_or(g.next, |&w| w.min(g.next)) == k) {
            g = self.changed.wait(g).unwrap_or_else(|e| e.into_inner());
        }
        g.waiting.remove(&k);
        g.next = g.next.max(k + 1);
        g.free -= 1;
        self.changed.notify_all();
    }

    fn release(&self) {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).free += 1;
        self.changed.notify_all();
    }
}

/// The final, longer `tighten` run goes to: a nearly feasible candidate cheaper than every
/// feasible one (task-space and distance rows can stop just short of the tolerance), then
/// the best feasible one; with none feasible, to the least violating one (minimum-distance
/// rows can need more iterations than the loose budget).
///
/// `early` is a tightening already made (of the best lead, by [`run`]): reused when the same
/// candidate's turn comes, so the result is the same as without it.
fn tighten_best(tighten: &TightenFn, mut early: Option<(usize, Refined)>, out: &mut [Refined]) {
    let usable = |r: &Refined| r.finished && r.violation.is_finite() && !r.values.is_empty();
    let min_by = |keep: &dyn Fn(&Refined) -> bool, key: fn(&Refined) -> f64| {
        (0..out.len()).filter(|&i| keep(&out[i])).min_by(|&a, &b| key(&out[a]).total_cmp(&key(&out[b])))
    };
    let best = min_by(&|r| r.feasible, |r| r.objective);
    let best_objective = best.map_or(f64::INFINITY, |i| out[i].objective);
    let cheaper = min_by(
        &|r| usable(r) && !r.feasible && r.violation <= NEARLY_FEASIBLE && r.objective < best_objective,
        |r| r.objective,
    );
    let closest = min_by(&usable, |r| r.violation);
    let attempts: Vec<usize> = match best {
        Some(b) => cheaper.into_iter().chain([b]).collect(),
        None => closest.into_iter().collect(),
    };
    for i in attempts {
        let made = match early.take() {
            Some((j, r)) if j == i => Some(r),
            other => {
                early = other;
                tighten(i, &out[i])
            }
        };
        let Some(r) = made else { continue };
        let prev = &out[i];
        let better = r.feasible && (!prev.feasible || r.objective <= prev.objective);
        if better || best.is_none() {
            let verb = if prev.feasible { "tightened" } else { "continued" };
            let detail = format!("{} ({}); {verb}: {}", prev.status, prev.detail, r.detail);
            out[i] = Refined { detail, solves: prev.solves + r.solves, time_s: prev.time_s + r.time_s, ..r };
        }
        if better {
            break;
        }
    }
}

/// Tightens candidate `prev` (on `vertices`) with `settings.tighten`, from its result and
/// with the distance samples its first run added; `None` without the time for it (from an
/// infeasible point only with most of the budget left: that is a long run).
fn tighten_one(
    ctx: &RefineContext,
    vertices: &[VertexId],
    prev: &Refined,
    settings: &RefineSettings,
    start: std::time::Instant,
) -> Option<Refined> {
    let tight = settings.tighten.as_ref()?;
    let mut s = settings.clone();
    s.time_limit_s -= start.elapsed().as_secs_f64();
    let enough = if prev.feasible {
        s.time_limit_s > 0.0
    } else {
        !settings.time_limit_s.is_finite() || s.time_limit_s > 0.5 * settings.time_limit_s
    };
    enough.then(|| refine_path(ctx, vertices, &prev.values, &s, tight, &prev.dense, &|_, _| false))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Takes a core for position `k` and notes the order in which positions got one.
    fn take(cores: &Cores, order: &Mutex<Vec<usize>>, k: usize) {
        cores.acquire(k);
        order.lock().expect("lock").push(k);
    }

    /// `free` cores with position 0 holding one, and an empty record of who got one.
    fn held(free: usize) -> (Cores, Mutex<Vec<usize>>) {
        let cores = Cores::new(free);
        cores.acquire(0);
        (cores, Mutex::new(Vec::new()))
    }

    /// A finished candidate result with objective `objective`.
    fn result(feasible: bool, objective: f64) -> Refined {
        Refined {
            feasible,
            objective,
            violation: 0.0,
            values: vec![vec![objective]],
            ..Refined::skipped(RefineStatus::Solved)
        }
    }

    #[test]
    fn an_early_tightening_is_used_only_for_the_candidate_it_was_made_for() {
        let calls = Mutex::new(Vec::new());
        let tighten = |i: usize, prev: &Refined| {
            calls.lock().expect("lock").push(i);
            Some(result(true, prev.objective - 1.0))
        };
        // Candidate 1 is the best feasible: an early tightening of candidate 0 is not used.
        let mut out = vec![result(true, 10.0), result(true, 9.0)];
        tighten_best(&tighten, Some((0, result(true, 2.0))), &mut out);
        assert_eq!(*calls.lock().expect("lock"), vec![1]);
        assert_eq!((out[0].objective, out[1].objective), (10.0, 8.0));
        // An early tightening of candidate 1 is used instead of tightening it again.
        calls.lock().expect("lock").clear();
        let mut out = vec![result(true, 10.0), result(true, 9.0)];
        tighten_best(&tighten, Some((1, result(true, 7.5))), &mut out);
        assert!(calls.lock().expect("lock").is_empty());
        assert_eq!(out[1].objective, 7.5);
    }

    #[test]
    fn cores_go_to_queue_positions_in_order() {
        // One core, taken by position 0; positions 3, 1, 2 arrive in that order.
        let (cores, order) = held(1);
        std::thread::scope(|s| {
            for k in [3, 1, 2] {
                let (cores, order) = (&cores, &order);
                s.spawn(move || {
                    take(cores, order, k);
                    cores.release();
                });
            }
            while cores.state.lock().expect("lock").waiting.len() < 3 {
                std::thread::yield_now();
            }
            cores.release();
        });
        assert_eq!(order.into_inner().expect("lock"), vec![1, 2, 3]);
    }

    #[test]
    fn a_later_position_does_not_overtake_one_not_yet_arrived() {
        // Two cores, one free: position 2 arrives first but must leave it to position 1.
        let (cores, order) = held(2);
        std::thread::scope(|s| {
            let (c, o) = (&cores, &order);
            s.spawn(move || take(c, o, 2));
            std::thread::sleep(std::time::Duration::from_millis(50));
            assert!(order.lock().expect("lock").is_empty(), "position 2 started before position 1");
            take(&cores, &order, 1);
            cores.release();
        });
        assert_eq!(order.into_inner().expect("lock"), vec![1, 2]);
    }
}
