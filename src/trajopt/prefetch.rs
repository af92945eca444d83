//! Restrictions of likely paths, solved on a spare core while the relaxation runs (convex
//! plans). The likely paths are the `k` shortest through the regions' Chebyshev centers
//! ([`guess_paths`]), which often include several of the paths the rounding draws.
//!
//! Once the rounding has drawn its paths, the spare thread and the planning thread (and on
//! more than two cores, further workers) solve the drawn paths not solved yet; a
//! speculative solve of a path that was not drawn is stopped. The results are those of
//! solving every drawn path afresh: a restriction does not depend on the thread it runs on.

use super::chord::ChordBound;
use super::speculate::guess_paths;
use super::transcribe::{IntersectionCache, Transcription};
use super::Problem;
use crate::conic::{AbortFlag, ConicSettings};
use crate::gcs::{path_vertices, solve_restriction, EdgeId, Graph, Restriction};
use std::collections::{HashMap, HashSet, VecDeque};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::{Scope, ScopedJoinHandle};

/// Who solves a path: the spare thread, or a worker started after the draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    Spare,
    Other,
}

/// The work of one plan's restrictions.
#[derive(Default)]
struct State {
    /// Guessed paths not started yet (emptied by the draw).
    guesses: VecDeque<Vec<EdgeId>>,
    /// The drawn paths, once drawn.
    wanted: Option<Vec<Vec<EdgeId>>>,
    /// Drawn paths nobody has started.
    queue: VecDeque<Vec<EdgeId>>,
    /// Solves under way.
    running: Vec<(Vec<EdgeId>, AbortFlag, Owner)>,
    /// Finished solves that were not stopped.
    done: HashMap<Vec<EdgeId>, Restriction>,
    /// Paths started before the draw.
    speculated: HashSet<Vec<EdgeId>>,
    /// The guesses have been made (or never will be).
    guessed: bool,
    /// The first guess, the shortest path through the centers.
    first_guess: Option<Vec<EdgeId>>,
    /// The chord bound has been built (or never will be).
    chord_done: bool,
    /// The chord bound, when asked for and applicable.
    chord: Option<Arc<ChordBound>>,
}

struct Shared {
    state: Mutex<State>,
    changed: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // A worker that panicked leaves consistent state behind (see `SpareGone`).
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Solves paths until none is left to start. Before the draw, `spare` takes guesses and
    /// waits for the draw when they run out; other workers return when the queue is empty.
    fn work(&self, g: &Graph, settings: &ConicSettings, owner: Owner) {
        loop {
            let mut st = self.lock();
            let (path, flag) = loop {
                if let Some(p) = st.queue.pop_front() {
                    break (p, AbortFlag::default());
                }
                if owner == Owner::Other || st.wanted.is_some() {
                    return;
                }
                if let Some(p) = st.guesses.pop_front() {
                    st.speculated.insert(p.clone());
                    break (p, AbortFlag::default());
                }
                st = self.changed.wait(st).unwrap_or_else(|p| p.into_inner());
            };
            st.running.push((path.clone(), flag.clone(), owner));
            drop(st);
            let s = ConicSettings { abort: Some(flag.clone()), ..settings.clone() };
            let r = solve_restriction(g, &path, &s);
            let mut st = self.lock();
            st.running.retain(|(_, f, _)| *f != flag);
            if !flag.is_raised() {
                st.done.insert(path, r);
            }
            self.changed.notify_all();
        }
    }
}

/// Clears the spare thread's solves when it ends, even by a panic, so that nobody waits for
/// them.
struct SpareGone<'a>(&'a Shared);

impl Drop for SpareGone<'_> {
    fn drop(&mut self) {
        let mut st = self.0.lock();
        st.running.retain(|(_, _, o)| *o != Owner::Spare);
        st.guesses.clear();
        st.guessed = true;
        st.chord_done = true;
        self.0.changed.notify_all();
    }
}

/// Restrictions of guessed paths under way on a spare thread.
pub struct Prefetch<'s> {
    shared: Arc<Shared>,
    _spare: ScopedJoinHandle<'s, ()>,
}

impl<'s> Prefetch<'s> {
    /// Starts guessing `k` paths (see [`guess_paths`]), building the chord bound when
    /// `chord` gives the intersection tests to reuse, and solving the guesses' restrictions
    /// with `settings`, least length first.
    pub fn start<'e: 's>(
        scope: &'s Scope<'s, 'e>,
        (problem, tr, active): (&'e Problem, &'e Transcription, &'e [bool]),
        settings: ConicSettings,
        k: usize,
        chord: Option<&'e IntersectionCache>,
    ) -> Self {
        let shared = Arc::new(Shared { state: Mutex::new(State::default()), changed: Condvar::new() });
        let mine = Arc::clone(&shared);
        let spare = scope.spawn(move || {
            let _gone = SpareGone(&mine);
            // Paths that only swap identical regions are one guess.
            let mut seen = HashSet::new();
            let guesses: VecDeque<Vec<EdgeId>> = guess_paths(problem, tr, active, k)
                .into_iter()
                .filter(|p| {
                    seen.insert(path_vertices(&tr.graph, p).iter().map(|&v| tr.twin[v]).collect::<Vec<_>>())
                })
                .collect();
            {
                let mut st = mine.lock();
                st.first_guess = guesses.front().cloned();
                st.guessed = true;
                if st.wanted.is_none() {
                    st.guesses = guesses;
                }
                mine.changed.notify_all();
            }
            // Built here, beside the relaxation, since on large graphs it is a costly second
            // transcription.
            let bound = chord.and_then(|cache| ChordBound::new(problem, tr, &Default::default(), cache));
            {
                let mut st = mine.lock();
                (st.chord, st.chord_done) = (bound.map(Arc::new), true);
                mine.changed.notify_all();
            }
            mine.work(&tr.graph, &settings, Owner::Spare);
        });
        Prefetch { shared, _spare: spare }
    }

    /// The shortest path through the regions' centers (waits for the guesses; `None`
    /// without one).
    pub fn first_guess(&self) -> Option<Vec<EdgeId>> {
        let mut st = self.shared.lock();
        while !st.guessed {
            st = self.shared.changed.wait(st).unwrap_or_else(|p| p.into_inner());
        }
        st.first_guess.clone()
    }

    /// The chord bound asked for at the start (waits for it; `None` when not asked for or not
    /// applicable).
    pub fn chord_bound(&self) -> Option<Arc<ChordBound>> {
        let mut st = self.shared.lock();
        while !st.chord_done {
            st = self.shared.changed.wait(st).unwrap_or_else(|p| p.into_inner());
        }
        st.chord.clone()
    }

    /// Declares `paths` the only ones wanted: speculation ends, and a solve under way on
    /// another path is stopped.
    pub fn claim(&self, paths: &[Vec<EdgeId>]) {
        let mut st = self.shared.lock();
        st.wanted = Some(paths.to_vec());
        st.guesses.clear();
        st.queue.retain(|p| paths.contains(p));
        for (p, flag, _) in &st.running {
            if !paths.contains(p) {
                flag.raise();
            }
        }
        self.shared.changed.notify_all();
    }

    /// The restriction of `path`: finished, waited for while under way, or else solved here.
    pub fn get(&self, g: &Graph, path: &[EdgeId], settings: &ConicSettings) -> Restriction {
        let mut st = self.shared.lock();
        loop {
            if let Some(r) = st.done.get(path) {
                return r.clone();
            }
            if !st.running.iter().any(|(q, _, _)| q == path) {
                break;
            }
            st = self.shared.changed.wait(st).unwrap_or_else(|p| p.into_inner());
        }
        drop(st);
        let r = solve_restriction(g, path, settings);
        self.shared.lock().done.insert(path.to_vec(), r.clone());
        r
    }

    /// The restrictions of `paths` (in their order) solved with `settings`, and how many of
    /// them were started before the first [`claim`](Self::claim) or this call.
    pub fn restrictions(
        &self,
        g: &Graph,
        paths: &[Vec<EdgeId>],
        settings: &ConicSettings,
    ) -> (Vec<Restriction>, usize) {
        self.claim(paths);
        {
            let mut st = self.shared.lock();
            let mut queue: Vec<Vec<EdgeId>> = paths
                .iter()
                .filter(|p| !st.done.contains_key(*p) && !st.running.iter().any(|(q, _, _)| q == *p))
                .cloned()
                .collect();
            // Longer paths are larger programs: they start first.
            queue.sort_by_key(|p| std::cmp::Reverse(p.len()));
            st.queue = queue.into();
            self.shared.changed.notify_all();
        }
        let extra = rayon::current_num_threads().saturating_sub(2);
        if extra > 0 {
            rayon::scope(|s| {
                for _ in 0..extra {
                    s.spawn(|_| self.shared.work(g, settings, Owner::Other));
                }
                self.shared.work(g, settings, Owner::Other);
            });
        } else {
            self.shared.work(g, settings, Owner::Other);
        }
        let out = paths.iter().map(|p| self.get(g, p, settings)).collect();
        let st = self.shared.lock();
        let reused = paths.iter().filter(|p| st.speculated.contains(*p)).count();
        (out, reused)
    }
}

impl Drop for Prefetch<'_> {
    /// Stops the spare thread: nothing it would solve is wanted any more.
    fn drop(&mut self) {
        let mut st = self.shared.lock();
        st.wanted.get_or_insert_with(Vec::new);
        st.guesses.clear();
        st.queue.clear();
        for (_, flag, _) in &st.running {
            flag.raise();
        }
        self.shared.changed.notify_all();
    }
}
