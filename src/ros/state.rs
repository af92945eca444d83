//! What the node knows between messages: the robot, the latest joint state, the regions, the
//! reported obstacles, the active trajectory, and the status it reports on `~/status`.

use super::config::NodeConfig;
use super::display::{markers, tool_trace, MarkerScene};
use super::grower::Grower;
use super::jobs::{build_problem, PlanContext};
use super::joints::{joint_limits_from_urdf, JointLimits};
use super::learn::{carve_regions, objects_key, Busy, Learner, Learning};
use super::motion_plan::{plan_request, MotionContext};
use super::moveit_msgs::MotionPlanRequest;
use super::msgs::{error_codes, JointState, PlanTrajectoryRequest, PlanTrajectoryResponse, StringMsg};
use super::objects::WorldObjects;
use super::regions::RegionSet;
use super::replan::ActivePlan;
use super::request::{point_goals, Rejection};
use super::response::error_response;
use super::scene_msgs::CollisionObject;
use super::viz_msgs::MarkerArray;
use super::world::CollisionWorld;
use crate::robot::SceneFile;
use crate::trajopt::Problem;
use crate::trajopt::RobotSetup;
use std::sync::Arc;
use std::time::Instant;
use tracing::{info, warn};

/// Most collision objects kept while there is no collision model yet.
pub const MAX_PENDING_OBJECTS: usize = 10_000;

/// The node's state.
pub struct State {
    /// The robot's joints, once a description was read.
    pub limits: Option<JointLimits>,
    /// The latest `/joint_states`.
    pub latest: Option<JointState>,
    /// The region graph plans use: the configured one, or the one that learned the objects.
    pub regions: Arc<RegionSet>,
    /// The configured region graph and the ones learned from object sets.
    pub learner: Learner,
    /// Plan and watch jobs running (a carve waits for them).
    pub busy: Busy,
    /// What the last carve did or is doing, for `~/status` (events are about the active plan).
    pub learning: String,
    /// The key of the objects `setup` holds (None: no objects) and since when they are these.
    objects_key: (Option<u64>, Instant),
    /// The robot among the obstacles that plans keep rows to: `setup`, or without the
    /// objects when `regions` learned them.
    pub plan_setup: Option<Arc<RobotSetup>>,
    /// With `regions_build`: grows regions at starts and goals no region holds.
    pub grower: Option<Arc<std::sync::Mutex<Grower>>>,
    /// The configured attachments (scene file without its obstacles).
    pub attachments: SceneFile,
    /// The robot's collision model and the reported objects.
    pub world: Option<CollisionWorld>,
    /// The robot among the objects, as of the last handled update (None: no objects).
    pub setup: Option<Arc<RobotSetup>>,
    /// The first obstacle update not yet handled.
    pub changed_at: Option<Instant>,
    /// When the updates were last handled.
    pub settled_at: Option<Instant>,
    /// The latest obstacle update.
    pub last_update: Option<Instant>,
    /// Collision objects received before there was a collision model, in order.
    pub pending_objects: Vec<CollisionObject>,
    /// Versions of the objects (bumped by every applied update) and of `setup`.
    versions: (u64, u64),
    /// The trajectory being watched.
    pub active: Option<ActivePlan>,
    /// A watch (check or replan) job is running.
    pub watching: bool,
    /// Watches started (after coalescing: at most one per `coalesce_s` of updates).
    pub checks: u64,
    /// Plan ids handed out.
    pub next_id: u64,
    /// The last error, for `~/status`.
    pub last_error: String,
    /// The closest robot-obstacle pair of the last check, for `~/markers`.
    pub last_closest: Option<crate::trajopt::Closest>,
    /// Requests answered.
    pub served: u64,
    /// Obstacle updates applied and refused.
    pub updates: (u64, u64),
    /// The last event (replanned, replan failed, blocked, clear) and how many so far.
    pub event: (String, u64),
}

impl State {
    /// A state with the regions and the configured attachments.
    pub fn new(regions: RegionSet, attachments: SceneFile) -> Self {
        State {
            limits: None,
            latest: None,
            learner: Learner::new(Arc::new(regions.clone())),
            busy: Busy::default(),
            learning: String::new(),
            regions: Arc::new(regions),
            objects_key: (None, Instant::now()),
            plan_setup: None,
            grower: None,
            attachments,
            world: None,
            setup: None,
            changed_at: None,
            settled_at: None,
            last_update: None,
            pending_objects: Vec::new(),
            versions: (0, 0),
            active: None,
            watching: false,
            checks: 0,
            next_id: 0,
            last_error: String::new(),
            last_closest: None,
            served: 0,
            updates: (0, 0),
            event: (String::new(), 0),
        }
    }

    /// The `~/status` message (JSON).
    pub fn status(&self, node: &str) -> StringMsg {
        let robot = match &self.limits {
            Some(l) => serde_json::json!(format!("{} joints", l.len())),
            None => serde_json::Value::Null,
        };
        let active = self.active.as_ref().map(|p| {
            serde_json::json!({"id": p.id, "request_id": p.request.request_id, "safe": p.safe, "replans": p.replans,
                "duration_s": p.trajectory.duration()})
        });
        let v = serde_json::json!({
            "node": node,
            "ready": self.limits.is_some(),
            "robot": robot,
            "regions": self.regions.regions.len(),
            "regions_learned": self.regions_learned(),
            "regions_learning": self.learning,
            "served": self.served,
            "last_error": self.last_error,
            "collision_model": self.world.is_some(),
            "obstacles": self.world.as_ref().map_or(0, |w| w.objects.len()),
            "obstacle_updates_waiting": self.pending_objects.len(),
            "obstacle_updates": self.updates.0,
            "obstacle_updates_refused": self.updates.1,
            "checks": self.checks,
            "active_plan": active,
            "event": self.event.0,
            "events": self.event.1,
        });
        StringMsg { data: v.to_string() }
    }

    /// Records an event for `~/status`.
    pub fn set_event(&mut self, e: String) {
        info!(event = e.as_str(), "event");
        self.event = (e, self.event.1 + 1);
    }

    /// Reads a robot description (joints, and the collision model for obstacles).
    pub fn set_robot(&mut self, text: &str, source: &str, cfg: &NodeConfig) {
        match joint_limits_from_urdf(text) {
            Ok(l) if l.names == self.regions.joint_order => {
                info!(joints = l.len(), source, "robot description loaded");
                self.limits = Some(l);
            }
            Ok(l) => {
                self.last_error = format!(
                    "{source}: joints {:?} do not match the regions' joint order {:?}; description ignored",
                    l.names, self.regions.joint_order
                );
                warn!("{}", self.last_error);
                return;
            }
            Err(e) => {
                self.last_error = format!("{source}: {e}; description ignored");
                warn!("{}", self.last_error);
                return;
            }
        }
        let objects = self.world.take().map(|w| w.objects).unwrap_or_default();
        match CollisionWorld::new(text, &self.attachments, cfg, objects) {
            Ok(w) => {
                info!(base_frame = w.base_frame(), "collision model ready");
                if !cfg.tool_link.is_empty() && w.model().link(&cfg.tool_link).is_err() {
                    self.last_error = format!(
                        "tool_link: `{}` is not a link of the robot; ~/markers shows no trace",
                        cfg.tool_link
                    );
                    warn!("{}", self.last_error);
                }
                self.world = Some(w);
                // Graphs learned with another robot model no longer hold.
                let base = self.learner.base().clone();
                self.rebase_regions(base);
                self.mark_changed();
                for m in std::mem::take(&mut self.pending_objects) {
                    self.apply_object(&m);
                }
            }
            Err(e) => {
                self.last_error =
                    format!("{source}: no collision model ({e}); collision objects are refused");
                warn!("{}", self.last_error);
            }
        }
    }

    fn mark_changed(&mut self) {
        self.versions.0 += 1;
        let now = Instant::now();
        self.changed_at.get_or_insert(now);
        self.last_update = Some(now);
    }

    /// Applies a collision object update (logged; refused updates change nothing).
    pub fn apply_object(&mut self, msg: &CollisionObject) {
        let Some(world) = &mut self.world else {
            // Kept in order until the robot description gives a collision model to check them
            // against (a planning scene is often published before the robot is up).
            if self.pending_objects.len() >= MAX_PENDING_OBJECTS {
                self.updates.1 += 1;
                self.last_error = format!(
                    "collision object `{}`: refused, no collision model yet and {MAX_PENDING_OBJECTS} updates waiting",
                    msg.id
                );
                warn!("{}", self.last_error);
            } else {
                info!(id = msg.id.as_str(), "collision object kept until the robot description arrives");
                self.pending_objects.push(msg.clone());
            }
            return;
        };
        match world.apply(msg) {
            Ok(change) => {
                self.updates.0 += 1;
                info!(id = msg.id.as_str(), ?change, "collision object");
                self.mark_changed();
            }
            Err(e) => {
                self.updates.1 += 1;
                self.last_error = format!("{e}; refused");
                warn!("{}", self.last_error);
            }
        }
    }

    /// Rebuilds the robot setup from the objects when there are unhandled updates and the last
    /// rebuild is at least `coalesce_s` ago: the first update after a quiet spell is handled
    /// at once, and a burst at most once per `coalesce_s`. True when it did (a check of the
    /// active trajectory is then due).
    pub fn settle(&mut self, coalesce_s: f64, now: Instant) -> bool {
        if self.changed_at.is_none() {
            return false;
        }
        if self.settled_at.is_some_and(|s| now.saturating_duration_since(s).as_secs_f64() < coalesce_s) {
            return false;
        }
        self.changed_at = None;
        self.settled_at = Some(now);
        self.refresh_setup();
        true
    }

    /// Takes the obstacle settings of `cfg` (set while running): the robot's setup is rebuilt
    /// with them and the active trajectory checked again.
    pub fn retune(&mut self, cfg: &NodeConfig) {
        if self.world.as_mut().is_some_and(|w| w.retune(&cfg.obstacles)) {
            self.versions.0 += 1;
            if self.active.is_some() {
                self.changed_at.get_or_insert(Instant::now());
            }
        }
    }

    /// Rebuilds the robot setup if objects changed since it was built (plan requests use the
    /// objects as they are, not as of the last coalesced check).
    pub fn refresh_setup(&mut self) {
        if self.versions.1 == self.versions.0 {
            return;
        }
        let Some(world) = &self.world else { return };
        match world.setup() {
            Ok(s) => {
                self.setup = s;
                self.versions.1 = self.versions.0;
                let key = objects_key(&world.objects.obstacles());
                if key != self.objects_key.0 {
                    self.objects_key = (key, Instant::now());
                }
                self.follow_objects();
            }
            Err(e) => {
                // The shapes were checked one by one; a scene that still fails keeps the old one.
                self.last_error = format!("obstacles: {e}; the previous obstacle set is kept");
                warn!("{}", self.last_error);
            }
        }
    }

    /// True when the region graph plans use learned the current objects.
    pub fn regions_learned(&self) -> bool {
        self.learner.graph(self.objects_key.0).1
    }

    /// Takes the region graph of the current objects (learned, or the configured one) and the
    /// rows plans keep.
    fn follow_objects(&mut self) {
        let (regions, learned) = self.learner.graph(self.objects_key.0);
        self.regions = regions;
        self.plan_setup = self.setup.clone();
        if !learned {
            return;
        }
        match self.world.as_ref().map(|w| w.static_setup()) {
            Some(Ok(s)) => self.plan_setup = s,
            Some(Err(e)) => warn!("the static obstacles: {e}; plans keep rows to every obstacle"),
            None => {}
        }
    }

    /// Takes new configured regions (grown for a request); learning starts over from them.
    pub fn rebase_regions(&mut self, regions: Arc<RegionSet>) {
        self.learner.rebase(regions);
        self.follow_objects();
    }

    /// The carve of the current objects, when they stayed unchanged for `learn_after_s`: a
    /// blocking job that returns their key and the learned graph.
    pub fn learn_job(
        &mut self,
        cfg: &NodeConfig,
        now: Instant,
    ) -> Option<impl FnOnce() -> (u64, Learning) + Send + 'static> {
        self.refresh_setup();
        let (key, since) = self.objects_key;
        let quiet_s = now.saturating_duration_since(since).as_secs_f64();
        if self.changed_at.is_some() || !self.learner.due(key, quiet_s, cfg.obstacles.learn_after_s) {
            return None;
        }
        let key = key?;
        let base = self.learner.base().clone();
        let anchors = self.learner.anchors().to_vec();
        let busy = self.busy.clone();
        let made = self.world.as_ref()?.objects_scene();
        self.learner.started(key);
        let objects = self.world.as_ref().map_or(0, |w| w.objects.len());
        self.learning = format!("carving {objects} objects into the regions");
        info!(objects, "carving the objects into the regions");
        Some(move || {
            (key, made.and_then(|(scene, margin)| carve_regions(&base, &scene, margin, &anchors, &busy)))
        })
    }

    /// Takes a finished carve of the objects `key`: swapped in when they are still the
    /// current ones.
    pub fn learned(&mut self, key: u64, result: Learning) {
        match result {
            Ok((set, s)) => {
                self.learner.finished(key, Some(Arc::new(set)));
                let current = self.objects_key.0 == Some(key);
                self.learning = format!(
                    "regions learned the objects: {} of {} regions cut, {} now, in {:.2} s{}{}",
                    s.cut,
                    s.regions.0,
                    s.regions.1,
                    s.secs,
                    if s.certified { "" } else { " (some pieces not certified)" },
                    if current { "" } else { "; the objects changed since, kept for later" }
                );
                info!("{}", self.learning);
                if current {
                    self.follow_objects();
                }
            }
            Err(e) => {
                self.learner.finished(key, None);
                self.last_error = format!("the regions could not learn the objects: {e}");
                self.learning.clone_from(&self.last_error);
                warn!("{}", self.last_error);
            }
        }
    }

    /// The planning context.
    pub fn context(&self, cfg: &NodeConfig) -> Option<PlanContext> {
        Some(PlanContext {
            limits: self.limits.clone()?,
            regions: self.regions.clone(),
            checked: self.setup.clone(),
            defaults: cfg.planner.clone(),
            period_s: cfg.trajectory_period_s,
            max_points: cfg.trajectory_max_points,
            min_distance_m: cfg.obstacles.min_distance_m,
        })
    }

    /// The problem of a request, or its answer when it cannot be planned.
    pub fn prepare(
        &self,
        req: &PlanTrajectoryRequest,
        cfg: &NodeConfig,
    ) -> Result<Problem, Box<PlanTrajectoryResponse>> {
        let Some(ctx) = self.context(cfg) else {
            return Err(Box::new(error_response(
                req,
                error_codes::FAILURE,
                "no robot description yet".into(),
            )));
        };
        match build_problem(req, &ctx, self.latest.as_ref(), self.plan_setup.as_ref()) {
            Err(_) if self.regions_learned() => self.fallback_problem(req, cfg).ok_or_else(|| {
                Box::new(error_response(req, error_codes::FAILURE, "no robot description yet".into()))
            })?,
            r => r,
        }
    }

    /// With learned regions: the request on the configured regions with rows to every
    /// obstacle (what a plan on the learned ones falls back to); `None` otherwise.
    pub fn prepare_fallback(&self, req: &PlanTrajectoryRequest, cfg: &NodeConfig) -> Option<Problem> {
        if !self.regions_learned() {
            return None;
        }
        self.fallback_problem(req, cfg)?.ok()
    }

    fn fallback_problem(
        &self,
        req: &PlanTrajectoryRequest,
        cfg: &NodeConfig,
    ) -> Option<Result<Problem, Box<PlanTrajectoryResponse>>> {
        let ctx = PlanContext { regions: self.learner.base().clone(), ..self.context(cfg)? };
        Some(build_problem(req, &ctx, self.latest.as_ref(), self.setup.as_ref()))
    }

    /// The node's request for MoveIt's `req` in planning group `group`, or why it cannot be
    /// planned.
    pub fn motion_request(
        &self,
        req: &MotionPlanRequest,
        group: &str,
    ) -> Result<PlanTrajectoryRequest, Rejection> {
        let Some(limits) = &self.limits else {
            return Err(Rejection { code: error_codes::FAILURE, message: "no robot description yet".into() });
        };
        let to_base = |f: &str| self.world.as_ref().and_then(|w| w.to_base(f));
        let ctx = MotionContext {
            group,
            limits,
            latest: self.latest.as_ref(),
            model: self.world.as_ref().map(|w| w.model()),
            regions: &self.regions.regions,
            to_base: &to_base,
        };
        plan_request(req, &ctx)
    }

    /// Makes a solved plan the active one (planned on the current regions).
    pub fn activate(
        &mut self,
        request: PlanTrajectoryRequest,
        trajectory: crate::trajopt::Trajectory,
        origin: Instant,
        replans: u32,
    ) -> u64 {
        let regions = self.regions.clone();
        self.activate_on(request, trajectory, origin, replans, regions)
    }

    /// Makes a solved plan, planned on `regions`, the active one.
    pub fn activate_on(
        &mut self,
        request: PlanTrajectoryRequest,
        trajectory: crate::trajopt::Trajectory,
        origin: Instant,
        replans: u32,
        regions: Arc<RegionSet>,
    ) -> u64 {
        self.next_id += 1;
        // Its start and goals stay in regions when obstacles are carved out of them.
        let start = trajectory.position(trajectory.start_time());
        let goals = self.limits.as_ref().and_then(|l| point_goals(&request, l).ok()).unwrap_or_default();
        self.learner.remember(start.into_iter().chain(goals));
        let names = self.limits.as_ref().map(|l| l.names.clone()).unwrap_or_default();
        self.active = Some(ActivePlan {
            id: self.next_id,
            request,
            names,
            trajectory,
            origin,
            safe: true,
            replans,
            regions,
        });
        // Obstacles may have changed while it was planned: check it once.
        if self.world.as_ref().is_some_and(|w| !w.objects.is_empty()) {
            self.changed_at.get_or_insert(Instant::now());
        }
        self.next_id
    }

    /// The closest robot-obstacle pair of the active trajectory at its time `t_s`.
    pub fn closest_at(&self, t_s: f64) -> Option<crate::trajopt::Closest> {
        let q = self.active.as_ref()?.trajectory.position(t_s)?;
        self.setup.as_ref()?.closest(q.as_slice())
    }

    /// A number that changes whenever the obstacles do.
    pub fn obstacle_version(&self) -> u64 {
        self.versions.0
    }

    /// The robot's name (`DisplayTrajectory.model_id`).
    pub fn model_id(&self) -> String {
        self.world.as_ref().map(|w| w.model().name.clone()).unwrap_or_default()
    }

    /// `~/markers`: the tool trace of the active plan (link `tool_link`, or the deepest one),
    /// the obstacles and the last check's closest pair; none without a collision model.
    pub fn markers(&self, tool_link: &str) -> Option<MarkerArray> {
        let w = self.world.as_ref()?;
        let model = w.model();
        let link = if tool_link.is_empty() { Some(model.deepest_link()) } else { model.link(tool_link).ok() };
        let trace = match (&self.active, link) {
            (Some(p), Some(l)) => tool_trace(model, l, &p.trajectory, 0.02),
            _ => Vec::new(),
        };
        let obstacles = w.obstacle_entries();
        Some(markers(&MarkerScene {
            frame: w.base_frame(),
            stamp: Default::default(),
            trace: &trace,
            obstacles: &obstacles,
            closest: self.last_closest.as_ref(),
        }))
    }

    /// Objects known (for tests and status).
    pub fn objects(&self) -> Option<&WorldObjects> {
        self.world.as_ref().map(|w| &w.objects)
    }
}
