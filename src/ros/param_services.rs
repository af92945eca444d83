//! The node's six `rcl_interfaces` parameter services (`/<node>/list_parameters`,
//! `get_parameters`, `get_parameter_types`, `describe_parameters`, `set_parameters`,
//! `set_parameters_atomically`) over the node's service framing, answered from
//! [`super::params`], and `/parameter_events` after every change.

use super::config::NodeConfig;
use super::params::{self, Kind, ParamError, Spec};
use super::reply_wait::{reply_topic, wait_for_reply_reader};
use futures::stream::{select_all, LocalBoxStream, StreamExt};
use ros2_client::builtin_interfaces::Time;
use ros2_client::dds::rustdds::DomainParticipant;
use ros2_client::parameters::{raw, ParameterValue};
use ros2_client::rcl_interfaces::*;
use ros2_client::{
    Message, Name, Node, Publisher, QosProfile, RmwRequestId, Server, ServiceMapping, ServiceTypeName,
};
use tracing::{info, warn};

/// A parameter service request.
pub enum ParamCall {
    /// `list_parameters`.
    List(RmwRequestId, ListParametersRequest),
    /// `get_parameters`.
    Get(RmwRequestId, GetParametersRequest),
    /// `get_parameter_types`.
    Types(RmwRequestId, GetParameterTypesRequest),
    /// `describe_parameters`.
    Describe(RmwRequestId, DescribeParametersRequest),
    /// `set_parameters` (each on its own).
    Set(RmwRequestId, SetParametersRequest),
    /// `set_parameters_atomically` (all or none).
    SetAtomically(RmwRequestId, SetParametersRequest),
    /// A request that could not be read.
    Unreadable(String),
}

/// The parameter services and the parameter event publisher.
pub struct ParamServers {
    list: Server<ListParametersRequest, ListParametersResponse>,
    get: Server<GetParametersRequest, GetParametersResponse>,
    types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    atomic: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    events: Publisher<raw::ParameterEvent>,
    node_name: String,
    participant: DomainParticipant,
    mapping: ServiceMapping,
    /// The reply topics of the six services, in [`SERVICES`] order.
    reply_topics: Vec<String>,
}

/// The six services: name and type.
const SERVICES: [(&str, &str); 6] = [
    ("list_parameters", "ListParameters"),
    ("get_parameters", "GetParameters"),
    ("get_parameter_types", "GetParameterTypes"),
    ("describe_parameters", "DescribeParameters"),
    ("set_parameters", "SetParameters"),
    ("set_parameters_atomically", "SetParametersAtomically"),
];

fn service_name(node_name: &str, service: &str) -> Result<Name, String> {
    Name::new(&format!("/{node_name}"), service).map_err(|e| format!("{service}: {e:?}"))
}

fn server<Q: Message + Clone + 'static, S: Message + 'static>(
    node: &mut Node,
    mapping: ServiceMapping,
    node_name: &str,
    (service, ty): (&str, &str),
    qos: &QosProfile,
) -> Result<Server<Q, S>, String> {
    let name = service_name(node_name, service)?;
    node.create_server(mapping, &name, &ServiceTypeName::new("rcl_interfaces", ty), qos.clone(), qos.clone())
        .map_err(|e| format!("{service}: {e:?}"))
}

impl ParamServers {
    /// The services of the node `/<node_name>` in `mapping`'s framing; replies wait for the
    /// caller's reply reader in `participant`'s discovery.
    pub fn new(
        node: &mut Node,
        node_name: &str,
        mapping: ServiceMapping,
        qos: &QosProfile,
        participant: DomainParticipant,
    ) -> Result<Self, String> {
        let topic = node.create_topic(
            &Name::new("/", "parameter_events").map_err(|e| format!("{e:?}"))?,
            ros2_client::MessageTypeName::new("rcl_interfaces", "ParameterEvent"),
            qos,
        );
        let events = node
            .create_publisher(&topic.map_err(|e| format!("{e:?}"))?, None)
            .map_err(|e| format!("{e:?}"))?;
        let reply_topics = SERVICES
            .iter()
            .map(|(s, _)| service_name(node_name, s).map(|n| reply_topic(&n)))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            list: server(node, mapping, node_name, SERVICES[0], qos)?,
            get: server(node, mapping, node_name, SERVICES[1], qos)?,
            types: server(node, mapping, node_name, SERVICES[2], qos)?,
            describe: server(node, mapping, node_name, SERVICES[3], qos)?,
            set: server(node, mapping, node_name, SERVICES[4], qos)?,
            atomic: server(node, mapping, node_name, SERVICES[5], qos)?,
            events,
            node_name: format!("/{node_name}"),
            participant,
            mapping,
            reply_topics,
        })
    }

    /// The requests of all six services, as they arrive.
    pub fn calls(&self) -> LocalBoxStream<'_, ParamCall> {
        fn each<'a, Q: 'a>(
            s: impl futures::Stream<Item = ros2_client::ReadResult<(RmwRequestId, Q)>> + 'a,
            f: fn(RmwRequestId, Q) -> ParamCall,
        ) -> LocalBoxStream<'a, ParamCall> {
            s.map(move |r| match r {
                Ok((id, q)) => f(id, q),
                Err(e) => ParamCall::Unreadable(format!("{e:?}")),
            })
            .boxed_local()
        }
        select_all([
            each(self.list.receive_request_stream(), ParamCall::List),
            each(self.get.receive_request_stream(), ParamCall::Get),
            each(self.types.receive_request_stream(), ParamCall::Types),
            each(self.describe.receive_request_stream(), ParamCall::Describe),
            each(self.set.receive_request_stream(), ParamCall::Set),
            each(self.atomic.receive_request_stream(), ParamCall::SetAtomically),
        ])
        .boxed_local()
    }

    /// Answers `call` from `cfg`; sets change `cfg` and are announced on `/parameter_events`.
    /// Returns whether `cfg` changed.
    pub async fn answer(&self, call: ParamCall, cfg: &mut NodeConfig) -> bool {
        let caller = match &call {
            ParamCall::List(id, _) => Some((0, id)),
            ParamCall::Get(id, _) => Some((1, id)),
            ParamCall::Types(id, _) => Some((2, id)),
            ParamCall::Describe(id, _) => Some((3, id)),
            ParamCall::Set(id, _) => Some((4, id)),
            ParamCall::SetAtomically(id, _) => Some((5, id)),
            ParamCall::Unreadable(_) => None,
        };
        if let Some((i, id)) = caller {
            wait_for_reply_reader(&self.participant, &self.reply_topics[i], id, self.mapping).await;
        }
        let sent = match call {
            ParamCall::List(id, q) => {
                let (names, prefixes) = params::list(&q.prefixes, q.depth);
                let result = ListParametersResult { names, prefixes };
                self.list.async_send_response(id, ListParametersResponse { result }).await
            }
            ParamCall::Get(id, q) => {
                let values = q
                    .names
                    .iter()
                    .map(|n| params::get(cfg, n).unwrap_or(ParameterValue::NotSet).into())
                    .collect();
                self.get.async_send_response(id, GetParametersResponse { values }).await
            }
            ParamCall::Types(id, q) => {
                let values = q
                    .names
                    .iter()
                    .map(|n| {
                        ParameterValue::to_parameter_type_raw(
                            &params::get(cfg, n).unwrap_or(ParameterValue::NotSet),
                        )
                    })
                    .collect();
                self.types.async_send_response(id, GetParameterTypesResponse { values }).await
            }
            ParamCall::Describe(id, q) => {
                let values = q.names.iter().map(|n| descriptor(cfg, n)).collect();
                self.describe.async_send_response(id, DescribeParametersResponse { values }).await
            }
            ParamCall::Set(id, q) => {
                let mut changed = Vec::new();
                let results = q
                    .parameter
                    .into_iter()
                    .map(|p| {
                        let change = (p.name, ParameterValue::from(p.value));
                        let r = params::set(cfg, std::slice::from_ref(&change), false);
                        if r.is_ok() {
                            changed.push(change);
                        }
                        outcome(r)
                    })
                    .collect();
                let sent = self.set.async_send_response(id, SetParametersResponse { results }).await;
                self.announce(&changed);
                return finish(sent, !changed.is_empty());
            }
            ParamCall::SetAtomically(id, q) => {
                let changes: Vec<_> =
                    q.parameter.into_iter().map(|p| (p.name, ParameterValue::from(p.value))).collect();
                let r = params::set(cfg, &changes, false);
                let ok = r.is_ok();
                let sent = self
                    .atomic
                    .async_send_response(id, SetParametersAtomicallyResponse { result: outcome(r) })
                    .await;
                if ok {
                    self.announce(&changes);
                }
                return finish(sent, ok && !changes.is_empty());
            }
            ParamCall::Unreadable(e) => {
                warn!("parameters: unreadable request: {e}");
                return false;
            }
        };
        finish(sent, false)
    }

    /// Publishes the changed parameters on `/parameter_events`.
    fn announce(&self, changed: &[(String, ParameterValue)]) {
        if changed.is_empty() {
            return;
        }
        for (name, value) in changed {
            info!(parameter = name.as_str(), ?value, "parameter set");
        }
        let event = raw::ParameterEvent {
            stamp: Time::now(),
            node: self.node_name.clone(),
            new_parameters: Vec::new(),
            changed_parameters: changed
                .iter()
                .map(|(name, value)| raw::Parameter { name: name.clone(), value: value.clone().into() })
                .collect(),
            deleted_parameters: Vec::new(),
        };
        if let Err(e) = self.events.publish(event) {
            warn!("parameter event not published: {e:?}");
        }
    }
}

fn finish<E: std::fmt::Debug>(sent: Result<(), E>, changed: bool) -> bool {
    if let Err(e) = sent {
        warn!("parameter response not sent: {e:?}");
    }
    changed
}

fn outcome(r: Result<(), ParamError>) -> raw::SetParametersResult {
    match r {
        Ok(()) => raw::SetParametersResult { successful: true, reason: String::new() },
        Err(e) => {
            warn!("parameter refused: {e}");
            raw::SetParametersResult { successful: false, reason: e.to_string() }
        }
    }
}

/// The `rcl_interfaces/ParameterDescriptor` of parameter `name`.
fn descriptor(cfg: &NodeConfig, name: &str) -> raw::ParameterDescriptor {
    let Some(spec) = params::find(name) else {
        return raw::ParameterDescriptor {
            name: name.into(),
            r#type: 0,
            description: "unknown parameter".into(),
            additional_constraints: String::new(),
            read_only: true,
            dynamic_typing: false,
            floating_point_range: Vec::new(),
            integer_range: Vec::new(),
        };
    };
    let value = params::get(cfg, name).unwrap_or(ParameterValue::NotSet);
    let (floating_point_range, integer_range, additional_constraints) = ranges(spec);
    raw::ParameterDescriptor {
        name: name.into(),
        r#type: ParameterValue::to_parameter_type_raw(&value),
        description: spec.description.into(),
        additional_constraints,
        read_only: spec.read_only,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

/// A spec's ranges as ROS describes them, and its other constraints in words.
fn ranges(spec: &Spec) -> (Vec<raw::FloatingPointRange>, Vec<raw::IntegerRange>, String) {
    match spec.kind {
        Kind::Double { min, max, min_open } => (
            vec![raw::FloatingPointRange { from_value: min, to_value: max, step: 0.0 }],
            Vec::new(),
            if min_open { format!("> {min}") } else { String::new() },
        ),
        Kind::Integer { min, max } => {
            (Vec::new(), vec![raw::IntegerRange { from_value: min, to_value: max, step: 1 }], String::new())
        }
        Kind::Text { choices } if !choices.is_empty() => {
            (Vec::new(), Vec::new(), format!("one of: {}", choices.join(", ")))
        }
        _ => (Vec::new(), Vec::new(), String::new()),
    }
}
