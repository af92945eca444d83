//! The ROS 2 node (ros2-client, pure Rust): subscribes to the robot description and joint
//! states, serves `/<node>/plan` (`gcs_planner_msgs/srv/PlanTrajectory`), publishes each
//! planned trajectory on `/<node>/trajectory` and its state on `/<node>/status`. Planning runs
//! on blocking worker threads; the message loop never waits for it.

use super::config::{Mapping, NodeConfig};
use super::joints::{joint_limits_from_urdf, JointLimits};
use super::msgs::*;
use super::regions::{read_region_file, RegionSet};
use super::request::{problem_for_request, response_for_result, start_configuration};
use crate::trajopt::{plan, PlannerSettings};
use futures::stream::{FuturesUnordered, StreamExt};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, Message, MessageTypeName, Name, NodeName, NodeOptions, QosProfile, RmwRequestId, ServiceMapping,
    ServiceTypeName,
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

/// What the node knows.
struct State {
    limits: Option<JointLimits>,
    latest: Option<JointState>,
    regions: RegionSet,
    last_error: String,
    served: u64,
}

impl State {
    fn status(&self, node: &str) -> StringMsg {
        let robot = match &self.limits {
            Some(l) => format!("\"{} joints\"", l.len()),
            None => "null".into(),
        };
        let ready = self.limits.is_some();
        StringMsg {
            data: format!(
                "{{\"node\": \"{node}\", \"ready\": {ready}, \"robot\": {robot}, \"regions\": {}, \"served\": {}, \"last_error\": {:?}}}",
                self.regions.regions.len(),
                self.served,
                self.last_error
            ),
        }
    }

    fn set_robot(&mut self, text: &str, source: &str) {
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
            }
            Err(e) => {
                self.last_error = format!("{source}: {e}; description ignored");
                warn!("{}", self.last_error);
            }
        }
    }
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

/// Answers a request at once when it cannot be planned, else plans it on a worker thread.
fn prepare(
    state: &State,
    req: &PlanTrajectoryRequest,
    defaults: &super::request::PlannerDefaults,
) -> Result<(crate::trajopt::Problem, Vec<String>), Box<PlanTrajectoryResponse>> {
    let fail = |code: i32, message: String| {
        Box::new(PlanTrajectoryResponse {
            request_id: req.request_id.clone(),
            error_code: code,
            message,
            ..Default::default()
        })
    };
    let Some(limits) = &state.limits else {
        return Err(fail(error_codes::FAILURE, "no robot description yet".into()));
    };
    let q0 = start_configuration(req, state.latest.as_ref(), limits).map_err(|r| fail(r.code, r.message))?;
    let problem = problem_for_request(req, &q0, limits, &state.regions.regions, defaults)
        .map_err(|r| fail(r.code, r.message))?;
    Ok((problem, limits.names.clone()))
}

/// Runs the node until Ctrl-C.
pub fn run_node(cfg: &NodeConfig) -> Result<(), NodeError> {
    let regions = read_region_file(&cfg.regions_file).map_err(|e| NodeError::Data(e.to_string()))?;
    let mut state = State { limits: None, latest: None, regions, last_error: String::new(), served: 0 };
    if let Some(f) = &cfg.robot_description_file {
        let text =
            std::fs::read_to_string(f).map_err(|e| NodeError::Data(format!("{}: {e}", f.display())))?;
        state.set_robot(&text, &f.display().to_string());
    }
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(ros)?;
    let local = tokio::task::LocalSet::new();
    local.block_on(&rt, serve(cfg, state))
}

async fn serve(cfg: &NodeConfig, mut state: State) -> Result<(), NodeError> {
    let context = Context::new().map_err(ros)?;
    let mut node = context
        .new_node(NodeName::new("/", &cfg.node_name).map_err(ros)?, NodeOptions::new().enable_rosout(true))
        .map_err(ros)?;
    tokio::task::spawn_local(node.spinner().map_err(ros)?.spin());
    let latched = reliable(1, Durability::TransientLocal);
    let desc_topic = node
        .create_topic(
            &abs_name(&cfg.robot_description_topic)?,
            MessageTypeName::new("std_msgs", "String"),
            &latched,
        )
        .map_err(ros)?;
    let desc_sub = node.create_subscription::<StringMsg>(&desc_topic, Some(latched.clone())).map_err(ros)?;
    let js_qos =
        QosProfile::subscription_default().reliability_best_effort().history(History::KeepLast { depth: 10 });
    let js_topic = node
        .create_topic(
            &abs_name(&cfg.joint_states_topic)?,
            MessageTypeName::new("sensor_msgs", "JointState"),
            &js_qos,
        )
        .map_err(ros)?;
    let js_sub = node.create_subscription::<JointState>(&js_topic, Some(js_qos)).map_err(ros)?;
    let private = |base: &str| Name::new(&format!("/{}", cfg.node_name), base).map_err(ros);
    let traj_topic = node
        .create_topic(
            &private("trajectory")?,
            MessageTypeName::new("trajectory_msgs", "JointTrajectory"),
            &latched,
        )
        .map_err(ros)?;
    let traj_pub =
        node.create_publisher::<JointTrajectory>(&traj_topic, Some(latched.clone())).map_err(ros)?;
    let status_topic = node
        .create_topic(&private("status")?, MessageTypeName::new("std_msgs", "String"), &latched)
        .map_err(ros)?;
    let status_pub = node.create_publisher::<StringMsg>(&status_topic, Some(latched.clone())).map_err(ros)?;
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
            service_qos,
        )
        .map_err(ros)?;
    info!(node = cfg.node_name.as_str(), mapping = ?cfg.service_mapping, "serving /{}/plan", cfg.node_name);
    let publish_status = |state: &State| {
        if let Err(e) = status_pub.publish(state.status(&cfg.node_name)) {
            warn!("status publish failed: {e:?}");
        }
    };
    publish_status(&state);

    let mut desc_stream = std::pin::pin!(desc_sub.async_stream());
    let mut js_stream = std::pin::pin!(js_sub.async_stream());
    let mut requests = std::pin::pin!(server.receive_request_stream());
    let mut pending = FuturesUnordered::new();
    let mut tick = tokio::time::interval(std::time::Duration::from_secs(1));
    loop {
        tokio::select! {
            Some(msg) = desc_stream.next() => match msg {
                Ok((m, _)) => {
                    state.set_robot(&m.data, &cfg.robot_description_topic);
                    publish_status(&state);
                }
                Err(e) => warn!("robot_description: unreadable sample: {e:?}"),
            },
            Some(msg) = js_stream.next() => match msg {
                Ok((m, _)) => state.latest = Some(m),
                Err(e) => warn!("joint_states: unreadable sample: {e:?}"),
            },
            Some(req) = requests.next() => match req {
                Ok((id, req)) => {
                    let received = Instant::now();
                    match prepare(&state, &req, &cfg.planner) {
                        Err(resp) => {
                            warn!(request = req.request_id.as_str(), code = resp.error_code, "{}", resp.message);
                            state.last_error.clone_from(&resp.message);
                            state.served += 1;
                            if let Err(e) = server.async_send_response(id, *resp).await {
                                warn!("response not sent: {e:?}");
                            }
                        }
                        Ok((problem, names)) => {
                            let (period, max_points) = (cfg.trajectory_period_s, cfg.trajectory_max_points);
                            let job = tokio::task::spawn_blocking(move || {
                                let result = plan(&problem, &PlannerSettings::default());
                                // Keep messages under 64 KiB (see `trajectory_max_points`).
                                let duration = result.trajectory.as_ref().map_or(0.0, |t| t.duration());
                                let period = period.max(duration / max_points as f64);
                                let resp = response_for_result(&req, &result, &problem, &names, period, Header::default());
                                (id, resp)
                            });
                            pending.push(async move { (job.await, received) });
                        }
                    }
                }
                Err(e) => warn!("plan: unreadable request: {e:?}"),
            },
            Some((done, received)) = pending.next(), if !pending.is_empty() => {
                let Ok((id, resp)): Result<(RmwRequestId, PlanTrajectoryResponse), _> = done else {
                    warn!("a planning job panicked");
                    continue;
                };
                info!(
                    request = resp.request_id.as_str(),
                    code = resp.error_code,
                    solve_s = resp.planning_time,
                    total_s = received.elapsed().as_secs_f64(),
                    "{}", resp.message
                );
                if resp.error_code == error_codes::SUCCESS {
                    if let Err(e) = traj_pub.publish(resp.trajectory.clone()) {
                        warn!("trajectory publish failed: {e:?}");
                    }
                } else {
                    state.last_error.clone_from(&resp.message);
                }
                state.served += 1;
                if let Err(e) = server.async_send_response(id, resp).await {
                    warn!("response not sent: {e:?}");
                }
                publish_status(&state);
            },
            _ = tick.tick() => publish_status(&state),
            _ = tokio::signal::ctrl_c() => {
                info!("shutting down");
                return Ok(());
            }
        }
    }
}
