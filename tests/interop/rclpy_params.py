"""The node's ROS 2 parameters from rclpy's parameter client (rclpy.parameter_client).

Called by run_rclpy.py with a running node on the bundled configuration: lists, gets and
describes the parameters, sets run-time ones and sees them take effect on the next plan (the
sampling period of the published trajectory; the time weight in the cost), has bad values,
read-only and unknown parameters refused with a reason and nothing changed, sets atomically,
and receives the change on /parameter_events. `started_with_params` checks a node started with
a standard ROS parameter file and -p overrides through --ros-args.
"""
import os
import subprocess
import tempfile
import time

import rclpy
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rcl_interfaces.msg import ParameterEvent, ParameterType


def wait(node, fut, timeout=15.0):
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    return fut.result()


def values(node, client, names):
    r = wait(node, client.get_parameters(names))
    return None if r is None else [parameter_value_to_python(v) for v in r.values]


def check_parameters(check, node, plan, request, start, goal):
    """`plan(req)` answers a plan request; `request(start, goals)` builds one."""
    client = AsyncParameterClient(node, "gcs_planner")
    check("parameter services visible", client.wait_for_services(timeout_sec=30.0))
    listed = wait(node, client.list_parameters())
    names = [] if listed is None else list(listed.result.names)
    want = {"planner.time_weight", "planner.order", "obstacles.min_distance_m", "trajectory_period_s",
            "service_mapping", "node_name", "use_sim_time"}
    check("list_parameters names the configuration", want <= set(names), f"{len(names)} parameters")
    check("list_parameters gives the prefixes", listed is not None and
          {"planner", "obstacles"} <= set(listed.result.prefixes), "" if listed is None else str(listed.result.prefixes))
    got = values(node, client, ["planner.time_weight", "node_name", "trajectory_max_points", "planner.nonlinear"])
    check("get_parameters reads the configuration", got == [1.0, "gcs_planner", 200, True], str(got))
    d = wait(node, client.describe_parameters(["planner.h_min", "node_name"]))
    ok = d is not None and len(d.descriptors) == 2
    if ok:
        h, n = d.descriptors
        ok = (h.type == ParameterType.PARAMETER_DOUBLE and bool(h.description) and not h.read_only
              and len(h.floating_point_range) == 1 and h.floating_point_range[0].from_value == 0.0
              and n.read_only and n.type == ParameterType.PARAMETER_STRING)
    check("describe_parameters gives descriptions, ranges and read-only", ok,
          "" if d is None else "; ".join(f"{x.name}: {x.description} {list(x.floating_point_range)} ro={x.read_only}"
                                         for x in d.descriptors))

    events = []
    node.create_subscription(ParameterEvent, "/parameter_events", events.append, 10)
    before = plan(request(start, [goal]))
    r = wait(node, client.set_parameters([Parameter("trajectory_period_s", value=0.05),
                                          Parameter("planner.time_weight", value=4.0)]))
    check("run-time parameters set", r is not None and all(x.successful for x in r.results),
          "" if r is None else str([x.reason for x in r.results]))
    after = plan(request(start, [goal]))
    ok = before is not None and after is not None and before.error_code == after.error_code == 1
    if ok:
        t = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in after.trajectory.points]
        steps = sorted(b - a for a, b in zip(t, t[1:]))
        median = steps[len(steps) // 2]
        t0, t1 = secs(before.duration), secs(after.duration)
        check("the next plan samples at the new period", abs(median - 0.05) < 1e-6 or
              (t1 / 0.05 > 200 and median > 0.05), f"median step {median:.4f} s")
        check("the next plan weighs time by the new weight", t1 <= t0 + 1e-6 and abs(after.cost - before.cost) > 1e-3,
              f"duration {t0:.3f} -> {t1:.3f} s, cost {before.cost:.3f} -> {after.cost:.3f}")
    else:
        check("plans before and after the set", False,
              f"{getattr(before, 'message', None)} / {getattr(after, 'message', None)}")
    deadline = time.time() + 5.0
    seen = lambda: [p.name for e in events if e.node == "/gcs_planner" for p in e.changed_parameters]
    while "planner.time_weight" not in seen() and time.time() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    check("/parameter_events carries the change", "planner.time_weight" in seen(), str(seen()))

    bad = [Parameter("planner.h_min", value=-1.0), Parameter("node_name", value="other"),
           Parameter("planner.bogus", value=1.0), Parameter("obstacles.replan", value="yes")]
    r = wait(node, client.set_parameters(bad))
    reasons = [] if r is None else [x.reason for x in r.results]
    check("bad values are refused with a reason", r is not None and not any(x.successful for x in r.results)
          and "planner.h_min" in reasons[0] and "read-only" in reasons[1] and "unknown" in reasons[2]
          and "bool" in reasons[3], str(reasons))
    r = wait(node, client.set_parameters_atomically([Parameter("planner.time_weight", value=9.0),
                                                     Parameter("trajectory_max_points", value=1)]))
    check("an atomic set with a bad value is refused", r is not None and not r.result.successful,
          "" if r is None else r.result.reason)
    got = values(node, client, ["planner.h_min", "node_name", "planner.time_weight", "trajectory_max_points"])
    check("refused sets change nothing", got == [0.001, "gcs_planner", 4.0, 200], str(got))
    r = wait(node, client.set_parameters([Parameter("trajectory_period_s", value=0.01),
                                          Parameter("planner.time_weight", value=1.0)]))
    check("parameters set back", r is not None and all(x.successful for x in r.results))


def secs(d):
    """A builtin_interfaces/Duration in seconds."""
    return d.sec + 1e-9 * d.nanosec


def started_with_params(check, node, binary, config, env):
    """A node started as launch files start it: --ros-args with -r, --params-file and -p."""
    with tempfile.TemporaryDirectory() as tmp:
        params = os.path.join(tmp, "params.yaml")
        with open(params, "w") as f:
            f.write("/**:\n  ros__parameters:\n    planner:\n      time_weight: 2.5\n"
                    "gcs_planner_params:\n  ros__parameters:\n    obstacles.coalesce_s: 0.02\n    planner.order: 6\n")
        log = open(os.path.join(tmp, "node.log"), "w")
        proc = subprocess.Popen([binary, "node", "--config", config, "--ros-args", "-r", "__node:=gcs_planner_params",
                                 "--params-file", params, "-p", "planner.order:=7"], stdout=log, stderr=log, env=env)
        try:
            client = AsyncParameterClient(node, "gcs_planner_params")
            up = client.wait_for_services(timeout_sec=30.0)
            got = values(node, client, ["planner.time_weight", "obstacles.coalesce_s", "planner.order", "node_name"]) \
                if up else None
            check("--params-file and -p set the parameters at start", got == [2.5, 0.02, 7, "gcs_planner_params"],
                  str(got))
        finally:
            proc.terminate()
            proc.wait(timeout=15)
        bad = subprocess.run([binary, "node", "--config", config, "-p", "planner.order:=0"],
                             capture_output=True, text=True, timeout=30, env=env)
        check("a bad -p is refused at start", bad.returncode == 2 and "planner.order" in bad.stderr,
              f"exit {bad.returncode}: {bad.stderr.strip()[-200:]}")
