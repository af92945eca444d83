"""What RViz sees of a plan, from rclpy: moveit_msgs/DisplayTrajectory on /display_planned_path
and visualization_msgs/MarkerArray on /gcs_planner/markers, with a collision object sent as
moveit_msgs/CollisionObject (built from the vendored definitions).

The trace is checked against this test's own forward kinematics of the URDF (rclpy_moveit.fk).
"""
import time

import numpy as np
import rclpy
from geometry_msgs.msg import Pose
from moveit_msgs.msg import CollisionObject, DisplayTrajectory
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from shape_msgs.msg import SolidPrimitive
from visualization_msgs.msg import Marker, MarkerArray

from rclpy_moveit import fk

# The node's outputs are reliable and volatile, as RViz's displays subscribe by default.
OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def latest(node, msgs, until, timeout=10.0):
    """Spins until `until(msgs[-1])` or the timeout; the last message or None."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if msgs and until(msgs[-1]):
            return msgs[-1]
        rclpy.spin_once(node, timeout_sec=0.05)
    return msgs[-1] if msgs else None


def box(object_id, xyz, size, operation=CollisionObject.ADD):
    o = CollisionObject()
    o.header.frame_id = "base"
    o.id = object_id
    o.operation = operation
    if operation == CollisionObject.ADD:
        p = Pose()
        p.position.x, p.position.y, p.position.z = xyz
        o.primitives = [SolidPrimitive(type=SolidPrimitive.BOX, dimensions=list(size))]
        o.primitive_poses = [p]
    return o


def subscribe_displays(node):
    """Subscribes to the display topics before a plan (they are volatile); (displays, arrays)."""
    displays, arrays = [], []
    node.create_subscription(DisplayTrajectory, "/display_planned_path", displays.append, OUTPUT_QOS)
    node.create_subscription(MarkerArray, "/gcs_planner/markers", arrays.append, OUTPUT_QOS)
    return displays, arrays


def check_displays(check, node, subs, plan, start):
    """`subs`: from subscribe_displays; `plan`: the PlanTrajectory response just received."""
    displays, arrays = subs
    d = latest(node, displays, lambda m: True)
    ok = d is not None and d.model_id == "iiwa14" and len(d.trajectory) == 1 and \
        [list(p.positions) for p in d.trajectory[0].joint_trajectory.points] == \
        [list(p.positions) for p in plan.trajectory.points] and \
        list(d.trajectory_start.joint_state.name) == list(plan.trajectory.joint_names) and \
        max(abs(a - b) for a, b in zip(d.trajectory_start.joint_state.position, start)) < 1e-9
    check("DisplayTrajectory on /display_planned_path: the plan, its model and start state", ok,
          "none received" if d is None else f"model_id {d.model_id!r}, {len(d.trajectory)} trajectory")

    m = latest(node, arrays, lambda a: any(x.ns == "trace" for x in a.markers))
    trace = None if m is None else next((x for x in m.markers if x.ns == "trace"), None)
    ok = m is not None and m.markers[0].action == Marker.DELETEALL and trace is not None and \
        trace.type == Marker.LINE_STRIP and len(trace.points) > 10 and len(trace.colors) == len(trace.points) and \
        all(x.header.frame_id == "base" for x in m.markers)
    check("MarkerArray on /gcs_planner/markers: a tool trace in the base frame, coloured per point", ok,
          "none received" if m is None else f"{len(m.markers)} markers, trace {None if trace is None else len(trace.points)} points")
    if trace is not None and trace.points:
        want = fk(start, "iiwa_link_ee")[:3, 3]
        got = np.array([trace.points[0].x, trace.points[0].y, trace.points[0].z])
        end = fk(list(plan.trajectory.points[-1].positions), "iiwa_link_ee")[:3, 3]
        got_end = np.array([trace.points[-1].x, trace.points[-1].y, trace.points[-1].z])
        err = max(float(np.linalg.norm(got - want)), float(np.linalg.norm(got_end - end)))
        check("the trace starts and ends at the tool's pose (this test's own FK)", err < 1e-6, f"{err:.2e} m")

    # An obstacle away from the plan: drawn, and the closest pair of the check that follows.
    pub = node.create_publisher(CollisionObject, "/collision_object", 10)
    arrays.clear()
    far = box("display_box", (0.0, -1.2, 0.4), (0.2, 0.2, 0.2))
    for _ in range(3):
        pub.publish(far)
        rclpy.spin_once(node, timeout_sec=0.05)
    has = lambda a: any(x.text == "display_box#0" for x in a.markers) and any(x.ns == "closest" for x in a.markers)
    m = latest(node, arrays, has, timeout=15.0)
    shown = None if m is None else next((x for x in m.markers if x.text == "display_box#0"), None)
    line = None if m is None else next((x for x in m.markers if x.ns == "closest" and x.type == Marker.LINE_LIST), None)
    ok = shown is not None and shown.type == Marker.CUBE and abs(shown.scale.x - 0.2) < 1e-12 and \
        abs(shown.pose.position.y + 1.2) < 1e-12 and line is not None and len(line.points) == 2
    dist = None
    if line is not None and len(line.points) == 2:
        a, b = (np.array([p.x, p.y, p.z]) for p in line.points)
        dist = float(np.linalg.norm(a - b))
        # The obstacle's side of the line lies on the box's surface.
        on_box = max(abs(b[0]), abs(b[1] + 1.2), abs(b[2] - 0.4)) - 0.1
        ok = ok and abs(on_box) < 1e-6 and shown.ns == "obstacles (closest)"
    check("a collision object is drawn, with the closest pair as a line to its surface", ok,
          "no markers" if m is None else f"box {shown is not None}, line {dist}")
    pub.publish(box("display_box", None, None, CollisionObject.REMOVE))
    rclpy.spin_once(node, timeout_sec=0.2)
