#!/usr/bin/env python3
"""Self-test of the interop client (tests/interop/client.py), without the Rust node.

    launch_scripts/netns.sh "$(launch_scripts/install_interop_deps.sh | tail -n1)" tests/interop/selftest.py

Checks that the IDL types mirror the .msg/.srv field lists; that a request serializes to
rmw_cyclonedds's framing (XCDR1, then guid and seq, then the fields); and, with a fake
PlanTrajectory server that behaves like an rmw_cyclonedds service (takes the request, waits for
the client's reply reader by its clientid user data, answers with the header echoed), that the
client's call gets its reply, drops replies meant for others, and reads the node's outputs. The
server runs first in this process (a second participant) and then in a child process, so that
discovery over loopback multicast inside the namespace is exercised too. Last, that the URDF
reaches a transient-local reader created after the write.
Prints one line per check and 'N passed, N failed'; exits non-zero on a failure.
"""

import dataclasses
import os
import re
import subprocess
import sys
import threading
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

from cyclonedds.core import Policy  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

import client as C  # noqa: E402
import ros_types as T  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Fake server


def _user_data_value(qos, key: str):
    """The value of `key=value;` in an endpoint's user data, like rmw's get_user_data_key."""
    try:
        ud = qos[Policy.Userdata]
    except Exception:
        return None
    if ud is None:
        return None
    for part in ud.data.decode(errors="replace").split(";"):
        if part.startswith(key + "="):
            return part[len(key) + 1:]
    return None


class FakeServer:
    """Answers PlanTrajectory requests as an rmw_cyclonedds service would frame them."""

    def __init__(self, domain_id: int = 0, node: str = "gcs_planner", service: str = "plan",
                 decoy: bool = True):
        self.dp = DomainParticipant(domain_id)
        fq = "/" + node + "/" + service
        rq, rr = C.service_topics(fq)
        # user data as rmw_cyclonedds puts on a service's endpoints
        svc_qos = C.ros_qos(**C.QOS_SERVICES, user_data=b"serviceid= 1.2.3;")
        self.req_reader = DataReader(self.dp, Topic(self.dp, rq, T.PlanTrajectory_Request),
                                     C.reader_qos(svc_qos))
        self.rep_writer = DataWriter(self.dp, Topic(self.dp, rr, T.PlanTrajectory_Response), svc_qos)
        out_qos = C.ros_qos(**C.QOS_DEFAULT)
        self.traj_writer = DataWriter(
            self.dp, Topic(self.dp, C.topic_name("/" + node + "/trajectory"), T.JointTrajectory), out_qos)
        self.status_writer = DataWriter(
            self.dp, Topic(self.dp, C.topic_name("/" + node + "/status"), T.String), out_qos)
        self.js_reader = DataReader(
            self.dp, Topic(self.dp, C.topic_name("/joint_states"), T.JointState),
            C.reader_qos(C.ros_qos(**C.QOS_DEFAULT)))
        self.decoy = decoy
        self.served = []
        self.log = []
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def start(self):
        self.thread.start()
        return self

    def stop(self):
        self._stop.set()
        self.thread.join(5)

    def _client_reader_matched(self, request_writer_handle: int) -> str:
        """rmw_node.cpp check_for_response_reader: 'gone' / 'yes' / 'maybe'."""
        ep = self.req_reader.get_matched_publication_data(request_writer_handle)
        if ep is None:
            return "gone"
        cid = _user_data_value(ep.qos, "clientid")
        if cid is None:
            return "yes-no-clientid"  # backwards compatibility: a client without a client id
        for h in self.rep_writer.get_matched_subscriptions():
            rd = self.rep_writer.get_matched_subscription_data(h)
            if rd is not None and _user_data_value(rd.qos, "clientid") == cid:
                return "yes"
        return "maybe"

    def respond(self, req: "T.PlanTrajectory_Request") -> "T.PlanTrajectory_Response":
        names = list(req.joint_names) or ["j%d" % i for i in range(len(req.goals[0].positions))]
        pts = [T.JointTrajectoryPoint(positions=list(g.positions),
                                      velocities=[0.0] * len(g.positions),
                                      time_from_start=T.duration_from_seconds(0.5 * (i + 1)))
               for i, g in enumerate(req.goals)]
        traj = T.JointTrajectory(header=T.Header(stamp=T.time_now(), frame_id="world"),
                                 joint_names=names, points=pts)
        seg = T.BezierSegment(t_start=T.Duration(), duration=T.duration_from_seconds(0.5),
                              dimension=len(names), control_points=[0.0] * (2 * len(names)),
                              subgraph="main", region=3)
        return T.PlanTrajectory_Response(
            guid=req.guid, seq=req.seq, request_id=req.request_id, error_code=T.SUCCESS,
            message="fake plan of %d goals" % len(req.goals), trajectory=traj,
            bezier=T.BezierTrajectory(header=traj.header, joint_names=names, segments=[seg]),
            duration=T.duration_from_seconds(0.5 * len(req.goals)), cost=1.25,
            planning_time=0.001, region_path=["main[3]"] * len(req.goals))

    def _run(self):
        while not self._stop.is_set():
            reqs = self.req_reader.take(N=8)
            if not reqs:
                time.sleep(0.002)
                continue
            for req in reqs:
                if not hasattr(req, "guid"):
                    continue
                h = req.sample_info.publication_handle
                end = time.monotonic() + 0.1  # rmw_send_response waits up to 100 ms
                st = self._client_reader_matched(h)
                while st == "maybe" and time.monotonic() < end:
                    time.sleep(0.01)
                    st = self._client_reader_matched(h)
                self.log.append(("match", st))
                if not st.startswith("yes"):
                    continue
                resp = self.respond(req)
                # publish the outputs before the reply, as the node does
                self.traj_writer.write(resp.trajectory)
                self.status_writer.write(T.String(data="served %s" % req.request_id))
                if self.decoy:
                    # replies for another client and for another request: must be dropped
                    self.rep_writer.write(dataclasses.replace(resp, guid=req.guid ^ 0x5A5A,
                                                              error_code=T.FAILURE))
                    self.rep_writer.write(dataclasses.replace(resp, seq=req.seq + 1000,
                                                              error_code=T.FAILURE))
                self.rep_writer.write(resp)
                self.served.append((req.guid, req.seq, req.request_id))


def serve_main(seconds: float):
    """Child-process mode: serve until stdin closes or `seconds` pass."""
    srv = FakeServer().start()
    print("READY", flush=True)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(0.05)
        js = srv.js_reader.take(N=8)
        for s in js:
            if hasattr(s, "name"):
                print("JOINT_STATES %s" % ",".join(s.name), flush=True)
        if srv.served and srv.served[-1][2] == "quit":
            break
    print("SERVED %d" % len(srv.served), flush=True)
    srv.stop()


# ---------------------------------------------------------------------------------------------
# Checks

results = []


def check(name):
    def deco(fn):
        t0 = time.monotonic()
        try:
            detail = fn()
            results.append((name, True))
            print("PASS %s (%.2f s)%s" % (name, time.monotonic() - t0, (": " + detail) if detail else ""),
                  flush=True)
        except Exception as e:  # noqa: BLE001
            results.append((name, False))
            print("FAIL %s: %s" % (name, e), flush=True)
            traceback.print_exc()
        return fn
    return deco


def parse_fields(path: str, part: int = 0):
    """Field names of a .msg (part 0) or one part of a .srv (0 request, 1 response)."""
    with open(path) as f:
        parts = f.read().split("\n---\n")
    names = []
    for line in parts[part].splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        toks = line.split()
        if "=" in line and re.match(r"^\S+\s+[A-Z0-9_]+\s*=", line):
            continue  # constant
        names.append(toks[1])
    return names


def idl_fields(cls):
    return [f.name for f in dataclasses.fields(cls)]


def run_checks():
    msgs = os.path.join(ROOT, "tests", "data", "ros_interfaces")
    pkg = os.path.join(ROOT, "msg")

    @check("types mirror the .msg/.srv field lists")
    def _():
        table = [
            (T.Time, os.path.join(msgs, "builtin_interfaces", "Time.msg"), 0, 0),
            (T.Duration, os.path.join(msgs, "builtin_interfaces", "Duration.msg"), 0, 0),
            (T.Header, os.path.join(msgs, "std_msgs", "Header.msg"), 0, 0),
            (T.String, os.path.join(msgs, "std_msgs", "String.msg"), 0, 0),
            (T.JointState, os.path.join(msgs, "sensor_msgs", "JointState.msg"), 0, 0),
            (T.JointTrajectoryPoint, os.path.join(msgs, "trajectory_msgs", "JointTrajectoryPoint.msg"), 0, 0),
            (T.JointTrajectory, os.path.join(msgs, "trajectory_msgs", "JointTrajectory.msg"), 0, 0),
            (T.JointGoal, os.path.join(pkg, "msg", "JointGoal.msg"), 0, 0),
            (T.BezierSegment, os.path.join(pkg, "msg", "BezierSegment.msg"), 0, 0),
            (T.BezierTrajectory, os.path.join(pkg, "msg", "BezierTrajectory.msg"), 0, 0),
            (T.Point, os.path.join(msgs, "geometry_msgs", "Point.msg"), 0, 0),
            (T.Point32, os.path.join(msgs, "geometry_msgs", "Point32.msg"), 0, 0),
            (T.Quaternion, os.path.join(msgs, "geometry_msgs", "Quaternion.msg"), 0, 0),
            (T.Pose, os.path.join(msgs, "geometry_msgs", "Pose.msg"), 0, 0),
            (T.Polygon, os.path.join(msgs, "geometry_msgs", "Polygon.msg"), 0, 0),
            (T.SolidPrimitive, os.path.join(msgs, "shape_msgs", "SolidPrimitive.msg"), 0, 0),
            (T.MeshTriangle, os.path.join(msgs, "shape_msgs", "MeshTriangle.msg"), 0, 0),
            (T.Mesh, os.path.join(msgs, "shape_msgs", "Mesh.msg"), 0, 0),
            (T.Plane, os.path.join(msgs, "shape_msgs", "Plane.msg"), 0, 0),
            (T.ObjectType, os.path.join(msgs, "object_recognition_msgs", "ObjectType.msg"), 0, 0),
            (T.CollisionObject, os.path.join(msgs, "moveit_msgs", "CollisionObject.msg"), 0, 0),
            (T.PlanTrajectory_Request, os.path.join(pkg, "srv", "PlanTrajectory.srv"), 0, 2),
            (T.PlanTrajectory_Response, os.path.join(pkg, "srv", "PlanTrajectory.srv"), 1, 2),
        ]
        for cls, path, part, skip in table:
            got = idl_fields(cls)
            if skip:
                assert tuple(got[:skip]) == T.SERVICE_HEADER_FIELDS, (cls, got[:skip])
            want = parse_fields(path, part)
            assert got[skip:] == want, "%s: %s != %s" % (cls.__name__, got[skip:], want)
            tn = cls.__idl_typename__
            assert re.match(r"^\w+::(msg|srv)::dds_::\w+_$", tn), tn
        return "%d types" % len(table)

    @check("request bytes follow rmw_cyclonedds framing (XCDR1 LE, guid, seq, fields)")
    def _():
        req = T.PlanTrajectory_Request(guid=0x1122334455667788, seq=7, request_id="abc",
                                       goals=[T.JointGoal(positions=[0.5], stop=True)])
        b = req.serialize(use_version_2=False)
        assert b[0:4] == b"\x00\x01\x00\x00", b[0:4].hex()  # CDR_LE, options 0
        assert b[4:12] == (0x1122334455667788).to_bytes(8, "little"), b[4:12].hex()
        assert b[12:20] == (7).to_bytes(8, "little"), b[12:20].hex()
        assert b[20:24] == (4).to_bytes(4, "little") and b[24:28] == b"abc\x00", b[20:28].hex()
        # the body after the header equals the fields alone serialized at offset 16
        resp = T.PlanTrajectory_Response(guid=1, seq=2, error_code=T.SUCCESS, cost=2.0)
        rb = resp.serialize(use_version_2=False)
        assert rb[4:20] == (1).to_bytes(8, "little") + (2).to_bytes(8, "little")
        back = T.PlanTrajectory_Response.deserialize(rb)
        assert back == resp
        return "header bytes %s" % b[4:20].hex()

    @check("writers use XCDR1 (rmw_cyclonedds accepts only XCDR1)")
    def _():
        c = C.Client()
        assert c.request_writer._use_version_2 is False, c.request_writer._use_version_2
        w = c._writer(C.topic_name("/robot_description"), T.String,
                      C.ros_qos(**C.QOS_ROBOT_DESCRIPTION))
        assert w._use_version_2 is False
        return "guid %#x, clientid %r" % (c.guid, C.csid_to_string(c.client_id))

    def service_round_trip(client, label):
        req_ids = []
        for k in range(3):
            rid = "%s-%d" % (label, k)
            t0 = time.monotonic()
            r = client.call_plan([[0.0, 0.1], [0.2, 0.3]], start=[0.0, 0.0],
                                 joint_names=["a", "b"], request_id=rid, timeout_s=10)
            dt = time.monotonic() - t0
            assert r.guid == client.guid and r.request_id == rid, (r.guid, r.request_id)
            assert r.error_code == T.SUCCESS, r.error_code
            assert len(r.trajectory.points) == 2 and r.region_path == ["main[3]", "main[3]"]
            assert abs(T.duration_to_seconds(r.duration) - 1.0) < 1e-9
            assert r.bezier.segments[0].subgraph == "main"
            req_ids.append((r.seq, "%.0f ms" % (dt * 1e3)))
            traj = client.wait_trajectory(2.0)
            assert traj is not None and traj.joint_names == ["a", "b"], traj
            st = client.wait_status(2.0)
            assert st == "served " + rid, st
        seqs = [s for s, _ in req_ids]
        assert seqs == sorted(seqs) and len(set(seqs)) == 3, seqs
        return "seq/latency %s; summary %s" % (req_ids, C.response_summary(r))

    @check("service call against an in-process fake rmw_cyclonedds server")
    def _():
        srv = FakeServer().start()
        try:
            c = C.Client()
            out = service_round_trip(c, "inproc")
            # the fake server found the client's reply reader by its clientid user data
            assert srv.log and all(m == ("match", "yes") for m in srv.log), srv.log
            c.publish_joint_states(["a", "b"], [0.1, 0.2])
            end = time.monotonic() + 2
            got = []
            while not got and time.monotonic() < end:
                got = [s for s in srv.js_reader.take(N=4) if hasattr(s, "name")]
                time.sleep(0.01)
            assert got and got[0].name == ["a", "b"] and got[0].position == [0.1, 0.2], got
            return out
        finally:
            srv.stop()

    @check("unmatched service: call times out cleanly")
    def _():
        c = C.Client(node="no_such_node")
        try:
            c.call_plan([[0.0]], timeout_s=0.5, discovery_timeout_s=0.5)
        except TimeoutError as e:
            return str(e)
        raise AssertionError("no timeout")

    @check("service call against a fake server in a child process (discovery over lo)")
    def _():
        child = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--serve", "30"],
                                 stdout=subprocess.PIPE, text=True)
        try:
            line = child.stdout.readline().strip()
            assert line == "READY", line
            c = C.Client()
            t0 = time.monotonic()
            assert c.wait_for_service(10), "no discovery within 10 s"
            disc = time.monotonic() - t0
            out = service_round_trip(c, "child")
            c.publish_joint_states(["x"], [1.0])
            time.sleep(0.3)
            c.call_plan([[0.0]], request_id="quit", timeout_s=5)
            rest = child.communicate(timeout=10)[0]
            assert "JOINT_STATES x" in rest and "SERVED 4" in rest, rest
            return "discovery %.2f s; %s" % (disc, out)
        finally:
            if child.poll() is None:
                child.kill()
                child.wait()

    @check("robot_description is transient local: a reader created after the write gets it")
    def _():
        c = C.Client()
        c.publish_urdf("<robot name='old'/>")
        c.publish_urdf("<robot name='r'/>")  # depth 1: only the last one is kept
        time.sleep(0.2)
        dp = DomainParticipant(c.domain_id)
        rd = DataReader(dp, Topic(dp, "rt/robot_description", T.String),
                        C.reader_qos(C.ros_qos(**C.QOS_ROBOT_DESCRIPTION)))
        end = time.monotonic() + 5
        got = []
        while time.monotonic() < end:
            got += [s.data for s in rd.take(N=4) if hasattr(s, "data")]
            if got:
                time.sleep(0.2)
                got += [s.data for s in rd.take(N=4) if hasattr(s, "data")]
                break
            time.sleep(0.01)
        assert got == ["<robot name='r'/>"], got
        # a volatile reader joining late gets nothing (so the test above is meaningful)
        rv = DataReader(dp, Topic(dp, "rt/robot_description", T.String),
                        C.reader_qos(C.ros_qos(depth=1)))
        time.sleep(0.3)
        assert not [s for s in rv.take(N=4) if hasattr(s, "data")]
        return "late transient-local reader got %r; late volatile reader got nothing" % got[0]

    @check("CLI: client.py plan prints the response as JSON")
    def _():
        import json
        srv = FakeServer(decoy=False).start()
        try:
            out = subprocess.run(
                [sys.executable, os.path.join(HERE, "client.py"), "plan", "--goal", "-0.5,0.25",
                 "--goal", "0.1,-0.2", "--start", "0,0", "--joint-names", "a,b",
                 "--timeout", "10"], capture_output=True, text=True, timeout=30)
            assert out.returncode == 0, (out.returncode, out.stdout, out.stderr)
            j = json.loads(out.stdout.strip().splitlines()[-1])
            for k in ("error_code", "message", "duration", "cost", "points", "region_path"):
                assert k in j, (k, j)
            assert j["error_code"] == T.SUCCESS and j["points"] == 2, j
            return out.stdout.strip()
        finally:
            srv.stop()

    @check("running inside a loopback-only namespace, Cyclone pinned to lo")
    def _():
        assert C.network_interfaces() == ["lo"], C.network_interfaces()
        uri = os.environ.get("CYCLONEDDS_URI", "")
        assert 'NetworkInterface name="lo"' in uri, uri
        return "interfaces %s" % C.network_interfaces()


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == "--serve":
        serve_main(float(sys.argv[2]) if len(sys.argv) > 2 else 30.0)
        return 0
    C.check_confined()
    import importlib.metadata as md
    print("cyclonedds %s, ROS_DOMAIN_ID=%s" % (md.version("cyclonedds"), os.environ.get("ROS_DOMAIN_ID")))
    run_checks()
    npass = sum(1 for _, ok in results if ok)
    nfail = len(results) - npass
    print("%d passed, %d failed" % (npass, nfail))
    return 0 if nfail == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
