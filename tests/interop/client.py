#!/usr/bin/env python3
"""An independent ROS 2 peer for the gcs-planner node, on Eclipse Cyclone DDS's Python binding.

It speaks what an rclcpp/rclpy node on rmw_cyclonedds_cpp would put on the wire: the ROS 2 topic
and type names, the QoS of robot_state_publisher and of rmw's service default profile, and
rmw_cyclonedds's request/reply framing (a 16-byte `guid`, `seq` header before the fields; see
ros_types.py). It needs no ROS installation: `launch_scripts/install_interop_deps.sh` makes a venv.

Run it only inside the loopback-only network namespace:
    launch_scripts/netns.sh "$(launch_scripts/install_interop_deps.sh | tail -n1)" \
        tests/interop/client.py plan --goal 0.1,0.2,... [--goal ...] [--start q1,... --joint-names a,b,...]

Library use:
    c = Client()                       # domain from ROS_DOMAIN_ID, default 0
    c.publish_urdf(open(path).read())  # /robot_description, reliable + transient local, depth 1
    c.publish_joint_states(names, q)   # /joint_states, reliable, volatile
    resp = c.call_plan(goals=[[...], [...]], timeout_s=60)
    traj = c.wait_trajectory(5.0)      # /gcs_planner/trajectory
    status = c.wait_status(5.0)        # /gcs_planner/status
"""

import argparse
import itertools
import json
import os
import sys
import threading
import time
from typing import Iterable, List, Optional, Sequence, Union

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from cyclonedds.core import Qos, Policy  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

import ros_types as T  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Confinement guard: DDS discovery multicasts on every interface; on these machines it must stay
# on loopback. /proc/net/dev lists the interfaces of this process's network namespace.


def network_interfaces() -> List[str]:
    with open("/proc/net/dev") as f:
        lines = f.read().splitlines()[2:]
    return [line.split(":", 1)[0].strip() for line in lines if ":" in line]


def check_confined() -> None:
    """Refuses to start a participant outside a loopback-only network namespace."""
    if os.environ.get("GCS_ALLOW_HOST_NETWORK") == "1":
        return
    others = [i for i in network_interfaces() if i != "lo"]
    if others:
        raise SystemExit(
            "interop client: network interfaces other than lo are present (%s); run under "
            "launch_scripts/netns.sh (or set GCS_ALLOW_HOST_NETWORK=1 on a real robot network)"
            % ", ".join(others)
        )


# ---------------------------------------------------------------------------------------------
# QoS, as rmw_cyclonedds_cpp builds it (rmw_node.cpp create_readwrite_qos): no autodispose,
# history/reliability/durability from the rmw profile, durability service history = history
# for transient local, XCDR1 only (sertype_rmw allows DDS_DATA_REPRESENTATION_FLAG_XCDR1).

XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)


def ros_qos(depth: int = 10, reliable: bool = True, transient_local: bool = False,
            user_data: Optional[bytes] = None) -> Qos:
    policies = [
        Policy.History.KeepLast(depth),
        Policy.Reliability.Reliable(duration(infinite=True)) if reliable
        else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
        Policy.WriterDataLifecycle(autodispose=False),
        XCDR1,
    ]
    if transient_local:
        policies.append(Policy.DurabilityService(
            cleanup_delay=0, history=Policy.History.KeepLast(depth),
            max_samples=-1, max_instances=-1, max_samples_per_instance=-1))
    if user_data is not None:
        policies.append(Policy.Userdata(data=user_data))
    return Qos(*policies)


def reader_qos(qos: Qos) -> Qos:
    """The reader form of a read/write QoS (drops the writer-only policies)."""
    return Qos(*[p for p in qos if p.__scope__ not in ("WriterDataLifecycle", "DurabilityService")])


# robot_state_publisher: rclcpp::QoS(1).transient_local() (reliable).
QOS_ROBOT_DESCRIPTION = dict(depth=1, reliable=True, transient_local=True)
# rmw_qos_profile_default (rclcpp's QoS(10)): joint_state_publisher and most publishers.
QOS_DEFAULT = dict(depth=10, reliable=True, transient_local=False)
# rmw_qos_profile_services_default: keep last 10, reliable, volatile.
QOS_SERVICES = dict(depth=10, reliable=True, transient_local=False)


def topic_name(ros_name: str) -> str:
    """ROS 2 topic '/a/b' -> DDS topic 'rt/a/b'."""
    return "rt/" + ros_name.lstrip("/")


def service_topics(service: str):
    """ROS 2 service '/a/s' -> ('rq/a/sRequest', 'rr/a/sReply')."""
    s = service.lstrip("/")
    return "rq/" + s + "Request", "rr/" + s + "Reply"


def csid_to_string(data: bytes) -> str:
    """rmw_cyclonedds's csid_to_string: hex, first byte in a width of 2, the rest joined by '.'."""
    return "%2x" % data[0] + "".join(".%x" % b for b in data[1:])


# Process-wide request counter, like rmw_cyclonedds (a static atomic, first request is 1).
_next_request_id = itertools.count(1)
_next_csid = itertools.count(1)


class PlanError(RuntimeError):
    pass


class Client:
    """A participant with the gcs_planner node's topics and its plan service.

    node: the planner's node name (its private names are /<node>/...); service: the plan
    service's name relative to the node (`~/plan`) or absolute ('/x/plan').
    """

    def __init__(self, domain_id: Optional[int] = None, node: str = "gcs_planner",
                 service: str = "plan", namespace: str = "/",
                 trajectory_topic: str = "trajectory", status_topic: str = "status",
                 output_reliable: bool = True, output_transient_local: bool = False):
        check_confined()
        if domain_id is None:
            domain_id = int(os.environ.get("ROS_DOMAIN_ID", "0"))
        self.domain_id = domain_id
        self.dp = DomainParticipant(domain_id)
        ns = "/" + namespace.strip("/")
        self.node_fqn = (ns.rstrip("/") + "/" + node).replace("//", "/")
        self.service_name = self._resolve(service)
        self.trajectory_topic = self._resolve(trajectory_topic)
        self.status_topic = self._resolve(status_topic)
        self._lock = threading.Lock()
        self._topics = {}
        self._writers = {}

        # The client's id as rmw_cyclonedds makes it (participant GUID prefix + counter), in
        # the user data of its request writer and reply reader: an rmw_cyclonedds service waits
        # (up to 100 ms) until it has matched the reader with the request writer's clientid
        # before it answers, so the first reply is not lost to discovery.
        prefix = self.dp.get_guid().bytes[:12]
        self.client_id = prefix + next(_next_csid).to_bytes(4, "big")
        user_data = ("clientid=" + csid_to_string(self.client_id) + ";").encode()
        rq_name, rr_name = service_topics(self.service_name)
        svc_qos = ros_qos(**QOS_SERVICES, user_data=user_data)
        self.request_writer = DataWriter(self.dp, self._topic(rq_name, T.PlanTrajectory_Request), svc_qos)
        self.reply_reader = DataReader(self.dp, self._topic(rr_name, T.PlanTrajectory_Response),
                                       reader_qos(svc_qos))
        # rmw_cyclonedds's header.guid is the request writer's instance handle (pubiid); replies
        # carry it back and the client keeps only those with its own.
        self.guid = self.request_writer.get_instance_handle() & 0xFFFFFFFFFFFFFFFF
        self._ready_since = None

        # Output readers exist from the start so that what the node publishes while a request
        # is being served is buffered for wait_trajectory()/wait_status().
        out_qos = reader_qos(ros_qos(depth=10, reliable=output_reliable,
                                     transient_local=output_transient_local))
        self.trajectory_reader = DataReader(
            self.dp, self._topic(topic_name(self.trajectory_topic), T.JointTrajectory), out_qos)
        self.status_reader = DataReader(
            self.dp, self._topic(topic_name(self.status_topic), T.String), out_qos)

    # -- names ------------------------------------------------------------------------------

    def _resolve(self, name: str) -> str:
        if name.startswith("/"):
            return name
        if name.startswith("~/"):
            name = name[2:]
        return self.node_fqn + "/" + name

    def _topic(self, dds_name: str, data_type) -> Topic:
        key = (dds_name, data_type)
        if key not in self._topics:
            self._topics[key] = Topic(self.dp, dds_name, data_type)
        return self._topics[key]

    def _writer(self, dds_name: str, data_type, qos: Qos) -> DataWriter:
        key = (dds_name, data_type)
        if key not in self._writers:
            self._writers[key] = DataWriter(self.dp, self._topic(dds_name, data_type), qos)
        return self._writers[key]

    # -- inputs -----------------------------------------------------------------------------

    def publish_urdf(self, text: str, topic: str = "/robot_description") -> None:
        """Publishes the URDF as robot_state_publisher does (std_msgs/String, reliable,
        transient local, depth 1): readers that join later still get it while this client
        lives."""
        w = self._writer(topic_name(topic), T.String, ros_qos(**QOS_ROBOT_DESCRIPTION))
        w.write(T.String(data=text))

    def publish_collision_object(self, obj: "T.CollisionObject", topic: str = "/collision_object") -> None:
        """Publishes a moveit_msgs/CollisionObject as MoveIt's planning scene interface does
        (reliable, volatile)."""
        w = self._writer(topic_name(topic), T.CollisionObject, ros_qos(depth=100))
        w.write(obj)

    def publish_joint_states(self, names: Sequence[str], positions: Sequence[float],
                             velocities: Sequence[float] = (), efforts: Sequence[float] = (),
                             topic: str = "/joint_states", frame_id: str = "") -> None:
        if len(names) != len(positions):
            raise ValueError("names and positions differ in length")
        w = self._writer(topic_name(topic), T.JointState, ros_qos(**QOS_DEFAULT))
        w.write(T.JointState(header=T.Header(stamp=T.time_now(), frame_id=frame_id),
                             name=list(names), position=[float(x) for x in positions],
                             velocity=[float(x) for x in velocities],
                             effort=[float(x) for x in efforts]))

    # -- the plan service -------------------------------------------------------------------

    def service_ready(self) -> bool:
        """True once the request writer and the reply reader have each matched a peer."""
        return (len(self.request_writer.get_matched_subscriptions()) > 0
                and len(self.reply_reader.get_matched_publications()) > 0)

    def wait_for_service(self, timeout_s: float, settle_s: float = 0.2) -> bool:
        """Waits until the service's endpoints are matched on this side, then until settle_s
        has passed since that was first seen: the server learns of our reply reader about as
        fast as we learn of its writer, and a reply written before it has matched the reader is
        lost (reliable, volatile)."""
        end = time.monotonic() + timeout_s
        while True:
            if self.service_ready():
                if self._ready_since is None:
                    self._ready_since = time.monotonic()
                wait = self._ready_since + settle_s - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                return True
            if time.monotonic() >= end:
                return False
            time.sleep(0.02)

    def make_request(self, goals: Iterable[Union[Sequence[float], "T.JointGoal"]],
                     start: Optional[Sequence[float]] = None,
                     start_names: Optional[Sequence[str]] = None,
                     joint_names: Sequence[str] = (), request_id: str = "",
                     velocity_scaling: float = 0.0, acceleration_scaling: float = 0.0,
                     time_weight: float = 0.0, path_length_weight: float = 0.0,
                     smoothness_weight: float = 0.0,
                     allowed_planning_time: float = 0.0) -> "T.PlanTrajectory_Request":
        """A PlanTrajectory request (header not yet set). Goals are joint vectors (point goals;
        all stop=False but the last, which the node always stops at) or JointGoal structs."""
        gl = []
        goals = list(goals)
        for i, g in enumerate(goals):
            if isinstance(g, T.JointGoal):
                gl.append(g)
            else:
                gl.append(T.JointGoal(positions=[float(x) for x in g], stop=(i == len(goals) - 1)))
        st = T.JointState()
        if start is not None:
            names = list(start_names if start_names is not None else joint_names)
            if len(names) != len(start):
                raise ValueError("a start state needs its joint names (as many as positions)")
            st = T.JointState(header=T.Header(stamp=T.time_now()), name=names,
                              position=[float(x) for x in start])
        return T.PlanTrajectory_Request(
            request_id=request_id, start=st, joint_names=list(joint_names), goals=gl,
            velocity_scaling=float(velocity_scaling),
            acceleration_scaling=float(acceleration_scaling),
            time_weight=float(time_weight), path_length_weight=float(path_length_weight),
            smoothness_weight=float(smoothness_weight),
            allowed_planning_time=T.duration_from_seconds(allowed_planning_time))

    def send_request(self, request: "T.PlanTrajectory_Request") -> int:
        """Writes the request with this client's header; returns its sequence number."""
        seq = next(_next_request_id)
        request.guid = self.guid
        request.seq = seq
        self.request_writer.write(request)
        return seq

    def wait_response(self, seq: int, timeout_s: float) -> "T.PlanTrajectory_Response":
        """The reply with this client's guid and the given seq; others are dropped."""
        end = time.monotonic() + timeout_s
        while True:
            for s in self.reply_reader.take(N=16):
                if not hasattr(s, "guid"):
                    continue  # an invalid sample (instance state change)
                if s.guid == self.guid and s.seq == seq:
                    return s
            left = end - time.monotonic()
            if left <= 0:
                raise TimeoutError("no reply to request %d within %.1f s" % (seq, timeout_s))
            time.sleep(min(0.0002, left))  # fine polling: the latency measured is the node's

    def call(self, request: "T.PlanTrajectory_Request", timeout_s: float = 60.0,
             discovery_timeout_s: float = 10.0) -> "T.PlanTrajectory_Response":
        t0 = time.monotonic()
        if not self.wait_for_service(min(discovery_timeout_s, timeout_s)):
            raise TimeoutError("service %s not available (no matched reader and writer on %s)"
                               % (self.service_name, " and ".join(service_topics(self.service_name))))
        seq = self.send_request(request)
        return self.wait_response(seq, max(0.0, timeout_s - (time.monotonic() - t0)))

    def call_plan(self, goals, start=None, start_names=None, joint_names=(), request_id="",
                  velocity_scaling=0.0, acceleration_scaling=0.0, time_weight=0.0,
                  path_length_weight=0.0, smoothness_weight=0.0, allowed_planning_time=0.0,
                  timeout_s: float = 60.0,
                  discovery_timeout_s: float = 10.0) -> "T.PlanTrajectory_Response":
        req = self.make_request(goals, start=start, start_names=start_names,
                                joint_names=joint_names, request_id=request_id,
                                velocity_scaling=velocity_scaling,
                                acceleration_scaling=acceleration_scaling,
                                time_weight=time_weight, path_length_weight=path_length_weight,
                                smoothness_weight=smoothness_weight,
                                allowed_planning_time=allowed_planning_time)
        return self.call(req, timeout_s=timeout_s, discovery_timeout_s=discovery_timeout_s)

    # -- outputs ----------------------------------------------------------------------------

    @staticmethod
    def _wait_take(reader: DataReader, timeout_s: float):
        end = time.monotonic() + timeout_s
        while True:
            for s in reader.take(N=1):
                if hasattr(s, "sample_info") and s.sample_info.valid_data:
                    return s
            if time.monotonic() >= end:
                return None
            time.sleep(0.005)

    def wait_trajectory(self, timeout_s: float = 5.0) -> Optional["T.JointTrajectory"]:
        """The next JointTrajectory on /<node>/trajectory (oldest buffered first), or None."""
        return self._wait_take(self.trajectory_reader, timeout_s)

    def wait_status(self, timeout_s: float = 5.0) -> Optional[str]:
        """The next std_msgs/String on /<node>/status (its data), or None."""
        s = self._wait_take(self.status_reader, timeout_s)
        return None if s is None else s.data

    def close(self) -> None:
        self._writers.clear()
        self._topics.clear()
        self.dp = None


# ---------------------------------------------------------------------------------------------
# JSON view of a response


def response_summary(r: "T.PlanTrajectory_Response") -> dict:
    return {
        "request_id": r.request_id,
        "error_code": r.error_code,
        "error_name": T.ERROR_CODE_NAMES.get(r.error_code, "UNKNOWN"),
        "message": r.message,
        "duration": T.duration_to_seconds(r.duration),
        "cost": r.cost,
        "planning_time": r.planning_time,
        "points": len(r.trajectory.points),
        "joint_names": list(r.trajectory.joint_names),
        "bezier_segments": len(r.bezier.segments),
        "region_path": list(r.region_path),
    }


def _floats(s: str) -> List[float]:
    return [float(x) for x in s.split(",") if x.strip() != ""]


def _names(s: str) -> List[str]:
    return [x.strip() for x in s.split(",") if x.strip() != ""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--domain-id", type=int, default=None, help="default: $ROS_DOMAIN_ID or 0")
    ap.add_argument("--node", default="gcs_planner", help="planner node name (default gcs_planner)")
    ap.add_argument("--namespace", default="/", help="planner node namespace (default /)")
    ap.add_argument("--service", default="plan",
                    help="plan service, relative to the node or absolute (default: ~/plan)")
    sub = ap.add_subparsers(dest="cmd", required=True)

    p = sub.add_parser("plan", help="call the plan service, print the response as JSON")
    p.add_argument("--goal", action="append", required=True, type=_floats,
                   help="joint vector q1,q2,...; repeat for waypoints (the last is the goal)")
    p.add_argument("--start", type=_floats, help="start joint vector (needs --joint-names)")
    p.add_argument("--joint-names", type=_names, default=[],
                   help="joint order of --goal/--start (default: the robot's order)")
    p.add_argument("--request-id", default="cli")
    p.add_argument("--velocity-scaling", type=float, default=0.0)
    p.add_argument("--acceleration-scaling", type=float, default=0.0)
    p.add_argument("--allowed-planning-time", type=float, default=0.0, help="seconds, 0 = default")
    p.add_argument("--urdf", help="also publish this URDF file on /robot_description first")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds to wait for the reply")
    p.add_argument("--discovery-timeout", type=float, default=15.0)
    p.add_argument("--trajectory", action="store_true",
                   help="include the sampled trajectory's points in the JSON")

    u = sub.add_parser("publish-urdf", help="publish a URDF on /robot_description and hold it")
    u.add_argument("file")
    u.add_argument("--hold", type=float, default=3600.0, help="seconds to stay alive")

    # '--goal -0.5,1' would read as an option: join such values to their flag.
    argv = list(sys.argv[1:] if argv is None else argv)
    for i in range(len(argv) - 1):
        if argv[i] in ("--goal", "--start") and argv[i + 1].startswith("-"):
            argv[i:i + 2] = [argv[i] + "=" + argv[i + 1], ""]
    args = ap.parse_args([a for a in argv if a != ""])
    c = Client(domain_id=args.domain_id, node=args.node, namespace=args.namespace,
               service=args.service)

    if args.cmd == "publish-urdf":
        with open(args.file) as f:
            c.publish_urdf(f.read())
        print("published %s on /robot_description; holding %.0f s" % (args.file, args.hold),
              file=sys.stderr)
        time.sleep(args.hold)
        return 0

    if args.urdf:
        with open(args.urdf) as f:
            c.publish_urdf(f.read())
    if args.start is not None and len(args.joint_names) != len(args.start):
        ap.error("--start needs --joint-names with as many names as positions")
    try:
        r = c.call_plan(args.goal, start=args.start, joint_names=args.joint_names,
                        request_id=args.request_id, velocity_scaling=args.velocity_scaling,
                        acceleration_scaling=args.acceleration_scaling,
                        allowed_planning_time=args.allowed_planning_time,
                        timeout_s=args.timeout, discovery_timeout_s=args.discovery_timeout)
    except TimeoutError as e:
        print(json.dumps({"error": str(e)}))
        return 2
    out = response_summary(r)
    if args.trajectory:
        out["trajectory"] = [
            {"t": T.duration_to_seconds(pt.time_from_start), "positions": list(pt.positions)}
            for pt in r.trajectory.points
        ]
    print(json.dumps(out))
    return 0 if r.error_code == T.SUCCESS else 1


if __name__ == "__main__":
    sys.exit(main())
