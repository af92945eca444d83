//! The ROS 2 node (ros2-client, pure Rust): subscribes to the robot description, joint
//! states and collision objects, serves `/<node>/plan` (`gcs_planner_msgs/srv/PlanTrajectory`)
//! and MoveIt's `GetMotionPlan` (on `/plan_kinematic_path`), publishes each planned trajectory on `/<node>/trajectory` and its state on `/<node>/status`.
//! After obstacle updates (coalesced) it checks the active trajectory and replans it when an
//! obstacle comes within `min_distance`. Planning runs on blocking worker threads; the
//! message loop never waits for it, and at most one check or replan runs at a time.

use super::config::{Mapping, NodeConfig, RegionSource};
use super::display::display_trajectory;
use super::grower::Grower;
use super::jobs::{build_problem, outside_points, plan_or_fall_back, plan_problem, PlanContext, Planned};
use super::learn::Learning;
use super::motion_plan::{motion_response, refusal};
use super::moveit_msgs::DisplayTrajectory;
use super::moveit_msgs::{GetMotionPlanRequest, GetMotionPlanResponse};
use super::msgs::*;
use super::param_services::ParamServers;
use super::regions::read_region_file;
use super::reply_wait::{reply_topic, wait_for_reply_reader};
use super::response::error_response;
use super::scene_msgs::*;
use super::state::State;
use super::viz_msgs::MarkerArray;
use super::watch::{watch, Watch};
use super::world::node_scene;
use futures::stream::{FuturesUnordered, StreamExt};
use ros2_client::dds::rustdds::DomainParticipant;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, Message, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    RmwRequestId, Server, ServiceMapping, ServiceTypeName, Subscription,
};
use std::time::Instant;
use thiserror::Error;
use tracing::{info, warn};

impl Message for Time {}
impl Message for Duration {}
impl Message for Header {}
impl Message for StringMsg {}
impl Message for JointState {}
impl Message for JointTrajectoryPoint {}
impl Message for JointTrajectory {}
impl Message for JointGoal {}
impl Message for BezierSegment {}
impl Message for BezierTrajectory {}
impl Message for PlanTrajectoryRequest {}
impl Message for PlanTrajectoryResponse {}
impl Message for CollisionObject {}
impl Message for GetMotionPlanRequest {}
impl Message for GetMotionPlanResponse {}
impl Message for DisplayTrajectory {}
impl Message for MarkerArray {}

/// Why the node could not start.
#[derive(Debug, Error)]
pub enum NodeError {
    /// The bundled data could not be read.
    #[error("{0}")]
    Data(String),
    /// DDS setup failed.
    #[error("ROS 2 setup: {0}")]
    Ros(String),
}

fn ros<E: std::fmt::Debug>(e: E) -> NodeError {
    NodeError::Ros(format!("{e:?}"))
}

fn reliable(depth: usize, durability: Durability) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(durability)
        .history(History::KeepLast { depth })
}

fn abs_name(full: &str) -> Result<Name, NodeError> {
    Name::parse(full).map_err(|e| NodeError::Ros(format!("topic name `{full}`: {e:?}")))
}

/// A subscription to the absolute topic `name` of ROS type `(package, Type)`.
fn subscribe<M: 'static>(
    node: &mut Node,
    name: &str,
    (package, ty): (&str, &str),
    qos: &QosProfile,
) -> Result<Subscription<M>, NodeError> {
    let topic = node.create_topic(&abs_name(name)?, MessageTypeName::new(package, ty), qos).map_err(ros)?;
    node.create_subscription::<M>(&topic, Some(qos.clone())).map_err(ros)
}

/// A publisher on `name` of ROS type `(package, Type)`.
fn publisher<M: serde::Serialize>(
    node: &mut Node,
    name: &Name,
    (package, ty): (&str, &str),
    qos: &QosProfile,
) -> Result<Publisher<M>, NodeError> {
    let topic = node.create_topic(name, MessageTypeName::new(package, ty), qos).map_err(ros)?;
    node.create_publisher::<M>(&topic, Some(qos.clone())).map_err(ros)
}

/// Runs the node until Ctrl-C.
pub fn run_node(cfg: &NodeConfig) -> Result<(), NodeError> {
    let attachments =
        node_scene(cfg.scene_file.as_deref(), cfg.obstacles.scene_obstacles).map_err(NodeError::Data)?;
    let mut state = match &cfg.regions {
        RegionSource::File(p) => {
            let regions = read_region_file(p).map_err(|e| NodeError::Data(e.to_string()))?;
            State::new(regions, attachments)
        }
        RegionSource::Build(p) => {
            let t0 = Instant::now();
            let (grower, outcome) =
                Grower::load(p).map_err(|e| NodeError::Data(format!("{}: {e}", p.display())))?;
            info!(?outcome, seconds = t0.elapsed().as_secs_f64(), "region graph ready");
            let mut s = State::new(grower.region_set(), attachments);
            s.grower = Some(std::sync::Arc::new(std::sync::Mutex::new(grower)));
            s
        }
    };
    if let Some(f) = &cfg.robot_description_file {
        let text =
            std::fs::read_to_string(f).map_err(|e| NodeError::Data(format!("{}: {e}", f.display())))?;
        state.set_robot(&text, &f.display().to_string(), cfg);
    }
    // The DDS context outlives the task set: tasks still holding DDS entities (the node's
    // spinner) are dropped with the set, and their entities leave while DDS still runs.
    let context = Context::new().map_err(ros)?;
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(ros)?;
    let local = tokio::task::LocalSet::new();
    local.block_on(&rt, serve(cfg, state, &context))
}

/// Who asked for a plan: where its answer goes.
#[derive(Debug, Clone, Copy)]
enum Caller {
    /// `/<node>/plan`.
    Plan(RmwRequestId),
    /// MoveIt's `GetMotionPlan`.
    Motion(RmwRequestId),
}

/// The node's services, and what replying needs.
struct Servers {
    plan: Server<PlanTrajectoryRequest, PlanTrajectoryResponse>,
    motion: Option<Server<GetMotionPlanRequest, GetMotionPlanResponse>>,
    group: String,
    participant: DomainParticipant,
    mapping: ServiceMapping,
    /// The reply topics of `plan` and `motion`.
    reply_topics: [String; 2],
}

impl Servers {
    /// Sends `resp` to `caller`, as MoveIt's response to a `GetMotionPlan` call, once the
    /// caller's reply reader is known.
    async fn reply(&self, caller: Caller, resp: PlanTrajectoryResponse) {
        let (id, topic) = match caller {
            Caller::Plan(id) => (id, &self.reply_topics[0]),
            Caller::Motion(id) => (id, &self.reply_topics[1]),
        };
        wait_for_reply_reader(&self.participant, topic, &id, self.mapping).await;
        let sent = match (caller, &self.motion) {
            (Caller::Plan(id), _) => self.plan.async_send_response(id, resp).await,
            (Caller::Motion(id), Some(m)) => {
                let r = GetMotionPlanResponse { motion_plan_response: motion_response(&resp, &self.group) };
                m.async_send_response(id, r).await
            }
            (Caller::Motion(_), None) => return,
        };
        if let Err(e) = sent {
            warn!("response not sent: {e:?}");
        }
    }

    /// Answers a `GetMotionPlan` call that cannot be planned.
    async fn refuse(&self, id: RmwRequestId, r: &super::request::Rejection) {
        let Some(m) = &self.motion else { return };
        wait_for_reply_reader(&self.participant, &self.reply_topics[1], &id, self.mapping).await;
        let resp = GetMotionPlanResponse { motion_plan_response: refusal(r, &self.group) };
        if let Err(e) = m.async_send_response(id, resp).await {
            warn!("response not sent: {e:?}");
        }
    }
}

/// Shortest time between two `~/markers` messages after checks and obstacle updates.
const MARKERS_PERIOD: std::time::Duration = std::time::Duration::from_millis(250);

/// A finished blocking job.
enum Done {
    /// A planned request.
    Plan {
        caller: Caller,
        req: Box<PlanTrajectoryRequest>,
        planned: Box<Planned>,
        received: Instant,
        /// The regions after growing some for the request.
        regions: Option<std::sync::Arc<super::regions::RegionSet>>,
        /// The regions it was planned on.
        planned_on: std::sync::Arc<super::regions::RegionSet>,
    },
    /// A watch of plan `plan_id` (answering the obstacle update at `update`).
    Watch { plan_id: u64, watch: Box<Watch>, update: Option<Instant> },
    /// The objects of key `key` carved into the regions.
    Learned { key: u64, result: Learning },
}

async fn serve(cfg: &NodeConfig, mut state: State, context: &Context) -> Result<(), NodeError> {
    let mut node = context
        .new_node(
            NodeName::new("/", &cfg.node_name).map_err(ros)?,
            NodeOptions::new().enable_rosout(true).start_parameter_services(false),
        )
        .map_err(ros)?;
    tokio::task::spawn_local(node.spinner().map_err(ros)?.spin());
    let node = &mut node;
    // The configuration as it is now: the run-time parameters change it.
    let mut live = cfg.clone();
    let latched = reliable(1, Durability::TransientLocal);
    // Outputs are volatile, as RViz and MoveIt subscribe by default: a transient-local writer
    // keeps every sample while no reliable reader acknowledges them.
    let output = reliable(1, Durability::Volatile);
    let desc_sub: Subscription<StringMsg> =
        subscribe(node, &cfg.robot_description_topic, ("std_msgs", "String"), &latched)?;
    let js_qos =
        QosProfile::subscription_default().reliability_best_effort().history(History::KeepLast { depth: 10 });
    let js_sub: Subscription<JointState> =
        subscribe(node, &cfg.joint_states_topic, ("sensor_msgs", "JointState"), &js_qos)?;
    let private = |base: &str| Name::new(&format!("/{}", cfg.node_name), base).map_err(ros);
    let traj_pub: Publisher<JointTrajectory> =
        publisher(node, &private("trajectory")?, ("trajectory_msgs", "JointTrajectory"), &output)?;
    let display_pub: Option<Publisher<DisplayTrajectory>> = match cfg.display_topic.as_str() {
        "" => None,
        t => Some(publisher(node, &abs_name(t)?, ("moveit_msgs", "DisplayTrajectory"), &output)?),
    };
    let markers_pub: Publisher<MarkerArray> =
        publisher(node, &private("markers")?, ("visualization_msgs", "MarkerArray"), &output)?;
    let status_pub: Publisher<StringMsg> =
        publisher(node, &private("status")?, ("std_msgs", "String"), &output)?;
    let mapping = match cfg.service_mapping {
        Mapping::Cyclone => ServiceMapping::Cyclone,
        Mapping::Enhanced => ServiceMapping::Enhanced,
        Mapping::Basic => ServiceMapping::Basic,
    };
    let service_qos = reliable(10, Durability::Volatile);
    let server = node
        .create_server::<PlanTrajectoryRequest, PlanTrajectoryResponse>(
            mapping,
            &private("plan")?,
            &ServiceTypeName::new("gcs_planner_msgs", "PlanTrajectory"),
            service_qos.clone(),
            service_qos.clone(),
        )
        .map_err(ros)?;
    let motion = if cfg.motion_plan_service.is_empty() {
        None
    } else {
        let m = node
            .create_server::<GetMotionPlanRequest, GetMotionPlanResponse>(
                mapping,
                &abs_name(&cfg.motion_plan_service)?,
                &ServiceTypeName::new("moveit_msgs", "GetMotionPlan"),
                service_qos.clone(),
                service_qos.clone(),
            )
            .map_err(ros)?;
        info!(
            service = cfg.motion_plan_service.as_str(),
            group = cfg.planning_group.as_str(),
            "serving GetMotionPlan"
        );
        Some(m)
    };
    let motion_topic = match &motion {
        Some(_) => reply_topic(&abs_name(&cfg.motion_plan_service)?),
        None => String::new(),
    };
    let servers = std::rc::Rc::new(Servers {
        plan: server,
        motion,
        group: cfg.planning_group.clone(),
        participant: context.domain_participant(),
        mapping,
        reply_topics: [reply_topic(&private("plan")?), motion_topic],
    });
    // Replies wait for the caller's reply reader off the message loop.
    let reply = |caller: Caller, resp: PlanTrajectoryResponse| {
        let s = servers.clone();
        tokio::task::spawn_local(async move { s.reply(caller, resp).await });
    };
    let params = ParamServers::new(node, &cfg.node_name, mapping, &service_qos, context.domain_participant())
        .map_err(NodeError::Ros)?;
    info!(node = cfg.node_name.as_str(), mapping = ?cfg.service_mapping, "serving /{}/plan", cfg.node_name);
    let publish_status = |state: &State| {
        if let Err(e) = status_pub.publish(state.status(&cfg.node_name)) {
            warn!("status publish failed: {e:?}");
        }
    };
    publish_status(&state);

    let obj_sub: Subscription<CollisionObject> = subscribe(
        node,
        &cfg.collision_object_topic,
        ("moveit_msgs", "CollisionObject"),
        &reliable(100, Durability::Volatile),
    )?;

    let mut desc_stream = std::pin::pin!(desc_sub.async_stream());
    let mut js_stream = std::pin::pin!(js_sub.async_stream());
    let mut obj_stream = std::pin::pin!(obj_sub.async_stream());
    let mut requests = std::pin::pin!(servers.plan.receive_request_stream());
    let mut motion_requests = std::pin::pin!(
        futures::stream::iter(servers.motion.as_ref()).flat_map(|m| m.receive_request_stream())
    );
    let mut param_calls = params.calls();
    let mut pending = FuturesUnordered::new();
    let mut tick = tokio::time::interval(std::time::Duration::from_secs(1));
    let mut fast = tokio::time::interval(std::time::Duration::from_millis(10));
    let publish_traj = |msg: JointTrajectory, model_id: &str| {
        if let Some(p) = &display_pub {
            if let Err(e) = p.publish(display_trajectory(model_id, &msg)) {
                warn!("display trajectory publish failed: {e:?}");
            }
        }
        if let Err(e) = traj_pub.publish(msg) {
            warn!("trajectory publish failed: {e:?}");
        }
    };
    // `~/markers` at once after every plan; after checks, replans and obstacle updates at most
    // every MARKERS_PERIOD (checks run up to every `coalesce_s` under a stream of updates).
    let markers_of = std::cell::Cell::new(None);
    let (markers_at, markers_due) = (std::cell::Cell::new(None::<Instant>), std::cell::Cell::new(false));
    let publish_markers = |state: &State, tool_link: &str| {
        if let Some(m) = state.markers(tool_link) {
            if let Err(e) = markers_pub.publish(m) {
                warn!("markers publish failed: {e:?}");
            }
        }
        markers_of.set(Some(state.obstacle_version()));
        markers_at.set(Some(Instant::now()));
        markers_due.set(false);
    };
    // SIGTERM (systemd, launch, `kill`) ends the node as Ctrl-C does: the node leaves DDS cleanly.
    let mut terminate = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        .map_err(|e| NodeError::Ros(format!("SIGTERM handler: {e}")))?;
    loop {
        tokio::select! {
            Some(msg) = desc_stream.next() => match msg {
                Ok((m, _)) => {
                    state.set_robot(&m.data, &cfg.robot_description_topic, &live);
                    publish_status(&state);
                }
                Err(e) => warn!("robot_description: unreadable sample: {e:?}"),
            },
            Some(msg) = js_stream.next() => match msg {
                Ok((m, _)) => state.latest = Some(m),
                Err(e) => warn!("joint_states: unreadable sample: {e:?}"),
            },
            Some(msg) = obj_stream.next() => match msg {
                Ok((m, _)) => state.apply_object(&m),
                Err(e) => {
                    state.updates.1 += 1;
                    warn!("collision_object: unreadable sample: {e:?}");
                }
            },
            Some(req) = requests.next() => match req {
                Ok((id, req)) => {
                    if let Some(resp) = accept(&mut state, &live, Caller::Plan(id), req, &mut pending) {
                        reply(Caller::Plan(id), resp);
                    }
                }
                Err(e) => warn!("plan: unreadable request: {e:?}"),
            },
            Some(req) = motion_requests.next() => match req {
                Ok((id, req)) => match state.motion_request(&req.motion_plan_request, &live.planning_group) {
                    Ok(plan) => {
                        if let Some(resp) = accept(&mut state, &live, Caller::Motion(id), plan, &mut pending) {
                            reply(Caller::Motion(id), resp);
                        }
                    }
                    Err(r) => {
                        warn!(code = r.code, "GetMotionPlan refused: {}", r.message);
                        state.last_error.clone_from(&r.message);
                        state.served += 1;
                        let s = servers.clone();
                        tokio::task::spawn_local(async move { s.refuse(id, &r).await });
                    }
                },
                Err(e) => warn!("GetMotionPlan: unreadable request: {e:?}"),
            },
            Some(call) = param_calls.next() => {
                if params.answer(call, &mut live).await {
                    state.retune(&live);
                }
            },
            Some(done) = pending.next(), if !pending.is_empty() => {
                let Ok(done) = done else {
                    warn!("a planning job panicked");
                    state.watching = false;
                    continue;
                };
                match done {
                    Done::Plan { caller, req, planned, received, regions, planned_on } => {
                        if let Some(r) = regions {
                            state.rebase_regions(r);
                        }
                        let resp = planned.response;
                        info!(
                            request = resp.request_id.as_str(),
                            code = resp.error_code,
                            solve_s = resp.planning_time,
                            total_s = received.elapsed().as_secs_f64(),
                            "{}", resp.message
                        );
                        if let Some(traj) = planned.trajectory {
                            publish_traj(resp.trajectory.clone(), &state.model_id());
                            state.activate_on(*req, traj, Instant::now(), 0, planned_on);
                            state.last_closest = None;
                            publish_markers(&state, &live.tool_link);
                        } else {
                            state.last_error.clone_from(&resp.message);
                        }
                        state.served += 1;
                        reply(caller, resp);
                    }
                    Done::Watch { plan_id, watch, update } => {
                        state.watching = false;
                        handle_watch(&mut state, plan_id, *watch, update, &publish_traj);
                        markers_due.set(true);
                    }
                    Done::Learned { key, result } => state.learned(key, result),
                }
                publish_status(&state);
            },
            _ = fast.tick() => {
                if markers_due.get() && markers_at.get().is_none_or(|t| t.elapsed() >= MARKERS_PERIOD) {
                    publish_markers(&state, &live.tool_link);
                }
                if !state.watching && state.settle(live.obstacles.coalesce_s, Instant::now()) {
                    if let (Some(plan), Some(mut ctx)) = (state.active.clone(), state.context(&live)) {
                        // Replans keep to the graph the plan's region indices are into.
                        ctx.regions = plan.regions.clone();
                        state.watching = true;
                        state.checks += 1;
                        let (setup, settings, latest) = (state.setup.clone(), live.obstacles.clone(), state.latest.clone());
                        let update = state.last_update;
                        let busy = state.busy.guard();
                        let job = tokio::task::spawn_blocking(move || {
                            let _busy = busy;
                            let w = watch(&plan, setup.as_ref(), &ctx, &settings, latest.as_ref(), Instant::now());
                            Done::Watch { plan_id: plan.id, watch: Box::new(w), update }
                        });
                        pending.push(job);
                    }
                    publish_status(&state);
                }
            },
            _ = tick.tick() => {
                if let Some(job) = state.learn_job(&live, Instant::now()) {
                    pending.push(tokio::task::spawn_blocking(move || {
                        let (key, result) = job();
                        Done::Learned { key, result }
                    }));
                }
                publish_status(&state);
                if markers_of.get() != Some(state.obstacle_version()) {
                    markers_due.set(true);
                }
            },
            _ = tokio::signal::ctrl_c() => {
                info!("SIGINT: shutting down");
                return Ok(());
            }
            _ = terminate.recv() => {
                info!("SIGTERM: shutting down");
                return Ok(());
            }
        }
    }
}

/// Starts planning `req` for `caller` on a worker thread (growing regions first where the
/// start or a goal is outside them); the answer at once when it cannot be planned.
fn accept(
    state: &mut State,
    live: &NodeConfig,
    caller: Caller,
    req: PlanTrajectoryRequest,
    pending: &mut FuturesUnordered<tokio::task::JoinHandle<Done>>,
) -> Option<PlanTrajectoryResponse> {
    let received = Instant::now();
    state.refresh_setup();
    match (state.prepare(&req, live), state.context(live)) {
        (Ok(problem), Some(ctx)) => {
            let fallback = state.prepare_fallback(&req, live);
            let busy = state.busy.guard();
            let (current, base) = (state.regions.clone(), state.learner.base().clone());
            pending.push(tokio::task::spawn_blocking(move || {
                let _busy = busy;
                let (planned, fell_back) =
                    plan_or_fall_back(&req, &problem, fallback.as_ref(), &ctx, Header::default());
                let planned_on = if fell_back { base } else { current };
                Done::Plan {
                    caller,
                    req: Box::new(req),
                    planned: Box::new(planned),
                    received,
                    regions: None,
                    planned_on,
                }
            }));
            None
        }
        (Err(resp), Some(ctx))
            if state.grower.is_some()
                && [error_codes::START_STATE_INVALID, error_codes::GOAL_STATE_INVALID]
                    .contains(&resp.error_code)
                && !outside_points(&req, &ctx, state.latest.as_ref()).is_empty() =>
        {
            let (grower, latest, setup) = (state.grower.clone(), state.latest.clone(), state.setup.clone());
            let busy = state.busy.guard();
            pending.push(tokio::task::spawn_blocking(move || {
                let _busy = busy;
                grow_and_plan(caller, req, ctx, grower, latest, setup, received)
            }));
            None
        }
        (Err(resp), _) => {
            warn!(request = req.request_id.as_str(), code = resp.error_code, "{}", resp.message);
            state.last_error.clone_from(&resp.message);
            state.served += 1;
            Some(*resp)
        }
        (Ok(_), None) => {
            warn!("no planning context (no robot)");
            None
        }
    }
}

/// Grows regions at the request's start and goals that no region holds, then plans it.
fn grow_and_plan(
    caller: Caller,
    req: PlanTrajectoryRequest,
    mut ctx: PlanContext,
    grower: Option<std::sync::Arc<std::sync::Mutex<Grower>>>,
    latest: Option<JointState>,
    setup: Option<std::sync::Arc<crate::trajopt::RobotSetup>>,
    received: Instant,
) -> Done {
    let points = outside_points(&req, &ctx, latest.as_ref());
    let grown = grower.as_ref().map(|g| match g.lock() {
        Ok(mut g) => g.grow(&points).map(|n| (n, g.region_set())),
        Err(_) => Err("the region grower failed earlier".into()),
    });
    let fail = |message: String| Planned {
        response: error_response(&req, error_codes::START_STATE_INVALID, message),
        trajectory: None,
    };
    let (planned, regions) = match grown {
        Some(Ok((n, regions))) => {
            info!(request = req.request_id.as_str(), grown = n, "regions grown for a request");
            let regions = std::sync::Arc::new(regions);
            ctx.regions = regions.clone();
            let planned = match build_problem(&req, &ctx, latest.as_ref(), setup.as_ref()) {
                Ok(problem) => plan_problem(&req, &problem, &ctx, Header::default()),
                Err(resp) => Planned { response: *resp, trajectory: None },
            };
            (planned, Some(regions))
        }
        Some(Err(e)) => {
            (fail(format!("no region holds a start or goal and none could be grown there: {e}")), None)
        }
        None => (fail("no region holds a start or goal".into()), None),
    };
    let planned_on = regions.clone().unwrap_or(ctx.regions);
    Done::Plan { caller, req: Box::new(req), planned: Box::new(planned), received, regions, planned_on }
}

/// Acts on a finished watch of plan `plan_id`.
fn handle_watch(
    state: &mut State,
    plan_id: u64,
    w: Watch,
    update: Option<Instant>,
    publish: &impl Fn(JointTrajectory, &str),
) {
    if state.active.as_ref().is_none_or(|p| p.id != plan_id) {
        info!(plan_id, "a watch finished for a plan that is no longer active; ignored");
        return;
    }
    // The pair the check found closest, on the plan it checked (for `~/markers`).
    let worst = match &w {
        Watch::Clear(c) => c.as_ref().map(|c| c.at_s),
        Watch::Blocked(c, _) => Some(c.at_s),
        Watch::Replanned { clearance, .. } => Some(clearance.at_s),
        _ => None,
    };
    state.last_closest = worst.and_then(|t| state.closest_at(t));
    let model_id = state.model_id();
    let Some(active) = state.active.as_mut() else { return };
    match w {
        Watch::Clear(c) => {
            if !active.safe {
                active.safe = true;
                state.set_event(format!("clear: plan {plan_id} is clear of the obstacles again"));
            }
            if let Some(c) = c {
                info!(plan_id, min_m = c.min_m, at_s = c.at_s, "active trajectory clear");
            }
        }
        Watch::Blocked(c, why) => {
            active.safe = false;
            let e = format!(
                "unsafe: plan {plan_id} comes within {:.4} m of an obstacle at t = {:.3} s and was not replanned: {why}",
                c.min_m, c.at_s
            );
            state.last_error.clone_from(&e);
            state.set_event(e);
        }
        Watch::Replanned { clearance, request, planned, from_s } => {
            let Some(traj) = planned.trajectory else { return };
            let (origin, replans) =
                (active.origin + std::time::Duration::from_secs_f64(from_s), active.replans + 1);
            let mut msg = planned.response.trajectory;
            // The new trajectory starts where the old one is at `from_s`.
            msg.header.stamp = wall_time_at(origin);
            publish(msg, &model_id);
            let latency = update.map_or(0.0, |u| u.elapsed().as_secs_f64());
            let late = Instant::now().saturating_duration_since(origin).as_secs_f64();
            let regions = active.regions.clone();
            let id = state.activate_on(*request, traj, origin, replans, regions);
            state.set_event(format!(
                "replanned: plan {plan_id} came within {:.4} m of an obstacle at t = {:.3} s; plan {id} starts at its t = {from_s:.3} s; \
                 solve {:.3} s, {latency:.3} s after the update{}",
                clearance.min_m,
                clearance.at_s,
                planned.response.planning_time,
                if late > 0.0 { format!(", {late:.3} s after its start (late)") } else { String::new() }
            ));
        }
        Watch::Stopped { clearance, trajectory, mut message, from_s, rest_at_s, why } => {
            let (origin, replans) =
                (active.origin + std::time::Duration::from_secs_f64(from_s), active.replans + 1);
            let request = active.request.clone();
            message.header.stamp = wall_time_at(origin);
            publish(*message, &model_id);
            let latency = update.map_or(0.0, |u| u.elapsed().as_secs_f64());
            let regions = active.regions.clone();
            let id = state.activate_on(request, trajectory, origin, replans, regions);
            let e = format!(
                "unsafe: plan {plan_id} comes within {:.4} m of an obstacle at t = {:.3} s and could not be replanned: {why}; \
                 stopped: plan {id} leaves it at its t = {from_s:.3} s and is at rest at its t = {rest_at_s:.3} s, {latency:.3} s after the update",
                clearance.min_m, clearance.at_s
            );
            warn!(plan_id, "{e}");
            state.last_error.clone_from(&e);
            state.set_event(e);
        }
    }
}

/// The wall-clock time of `at`.
fn wall_time_at(at: Instant) -> Time {
    let now = std::time::SystemTime::now();
    let t = match at.checked_duration_since(Instant::now()) {
        Some(ahead) => now + ahead,
        None => now - Instant::now().saturating_duration_since(at),
    };
    let d = t.duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    Time { sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX), nanosec: d.subsec_nanos() }
}
