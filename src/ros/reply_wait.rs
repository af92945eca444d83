//! Service replies wait for the caller's reply reader. A client may send its request as soon
//! as it has discovered the service, before the node has discovered the client's reply
//! reader; a reply written then is lost (the reply writer is volatile), and the client waits
//! forever. As rmw_cyclonedds does, the node waits, before it replies, until it has discovered
//! a reader of the reply topic in the caller's participant.

use ros2_client::dds::rustdds::DomainParticipant;
use ros2_client::{Name, NodeName, RmwRequestId, ServiceMapping};
use std::time::{Duration, Instant};
use tracing::warn;

/// Longest wait for a caller's reply reader; the reply is sent anyway after it.
pub const REPLY_WAIT: Duration = Duration::from_secs(5);

/// The DDS topic of a service's replies (`rr/<name>Reply`).
pub fn reply_topic(service: &Name) -> String {
    // Absolute service names do not depend on the node's namespace.
    let node = NodeName::new("/", "n").ok();
    node.map_or_else(String::new, |n| service.to_dds_name("rr", &n, "Reply"))
}

/// How many leading bytes of the caller's id are its participant's GUID prefix: all 12 where
/// the request carries the client's GUID, the first 8 with rmw_cyclonedds's framing (whose
/// header carries only the GUID's last 8 bytes; the first 8 come from the DDS writer).
fn prefix_len(mapping: ServiceMapping) -> usize {
    match mapping {
        ServiceMapping::Cyclone => 8,
        _ => 12,
    }
}

/// Whether `participant` has discovered a reader of `topic` in the participant of `caller`.
pub fn reply_reader_known(
    participant: &DomainParticipant,
    topic: &str,
    caller: &RmwRequestId,
    mapping: ServiceMapping,
) -> bool {
    let n = prefix_len(mapping);
    let want = caller.writer_gid.to_bytes16();
    participant.discovered_readers().iter().any(|r| {
        r.subscription_topic_data.topic_name == topic
            && r.reader_proxy.remote_reader_guid.to_bytes()[..n] == want[..n]
    })
}

/// Waits (polling every 2 ms, at most [`REPLY_WAIT`]) until the caller's reply reader is
/// known; whether it is.
pub async fn wait_for_reply_reader(
    participant: &DomainParticipant,
    topic: &str,
    caller: &RmwRequestId,
    mapping: ServiceMapping,
) -> bool {
    let t0 = Instant::now();
    loop {
        if reply_reader_known(participant, topic, caller, mapping) {
            return true;
        }
        if t0.elapsed() >= REPLY_WAIT {
            warn!(topic, "no reply reader of the caller discovered after {:?}; replying anyway", REPLY_WAIT);
            return false;
        }
        tokio::time::sleep(Duration::from_millis(2)).await;
    }
}
