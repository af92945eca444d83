"""MoveIt's planning service (moveit_msgs/srv/GetMotionPlan on /plan_kinematic_path) from rclpy,
with moveit_msgs built from the vendored definitions (launch_scripts/install_ros.sh).

A joint goal (exact and with tolerances) and a pose goal of iiwa_link_7 are planned and checked:
the trajectory by check_trajectory of run_rclpy.py, the pose by this file's own forward
kinematics of the URDF; unsupported fields are refused with MoveIt's code and the field's name.
"""
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import rclpy
from geometry_msgs.msg import Pose, Quaternion
from moveit_msgs.msg import (BoundingVolume, Constraints, JointConstraint, MotionPlanRequest,
                             OrientationConstraint, PositionConstraint, RobotState,
                             VisibilityConstraint)
from moveit_msgs.srv import GetMotionPlan
from sensor_msgs.msg import JointState
from shape_msgs.msg import SolidPrimitive

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NAMES = [f"iiwa_joint_{i}" for i in range(1, 8)]
LINK = "iiwa_link_7"


def rot(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues)."""
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def origin(joint):
    o = joint.find("origin")
    xyz = np.array([float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()])
    r, p, y = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    t = np.eye(4)
    t[:3, :3] = rot(np.array([0, 0, 1.0]), y) @ rot(np.array([0, 1.0, 0]), p) @ rot(np.array([1.0, 0, 0]), r)
    t[:3, 3] = xyz
    return t


def fk(q, link=LINK):
    """World pose (4x4) of `link` at joint positions q (NAMES order), from the URDF's chain."""
    root = ET.parse(os.path.join(REPO, "urdf", "iiwa14.urdf")).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain = []
    while link in by_child:
        chain.append(by_child[link])
        link = by_child[link].find("parent").get("link")
    t = np.eye(4)
    for j in reversed(chain):
        t = t @ origin(j)
        if j.get("type") in ("revolute", "continuous"):
            m = np.eye(4)
            m[:3, :3] = rot(np.array([float(v) for v in j.find("axis").get("xyz").split()]), q[NAMES.index(j.get("name"))])
            t = t @ m
    return t


def quaternion(r):
    """A unit quaternion (x, y, z, w) of a rotation matrix."""
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return Quaternion(x=x, y=y, z=z, w=w)


def motion_request(start, constraints):
    req = GetMotionPlan.Request()
    m = MotionPlanRequest()
    m.start_state = RobotState(joint_state=JointState(name=NAMES, position=list(start)))
    m.goal_constraints = [constraints]
    m.group_name = "manipulator"
    m.allowed_planning_time = 30.0
    req.motion_plan_request = m
    return req


def joint_goal(goal, tol):
    return Constraints(joint_constraints=[
        JointConstraint(joint_name=n, position=float(p), tolerance_above=tol, tolerance_below=tol, weight=1.0)
        for n, p in zip(NAMES, goal)])


def pose_goal(pose, radius=1e-3, tol=1e-3):
    p = Pose()
    p.position.x, p.position.y, p.position.z = (float(v) for v in pose[:3, 3])
    region = BoundingVolume(primitives=[SolidPrimitive(type=SolidPrimitive.SPHERE, dimensions=[radius])],
                            primitive_poses=[p])
    c = Constraints()
    c.position_constraints = [PositionConstraint(link_name=LINK, constraint_region=region, weight=1.0)]
    c.position_constraints[0].header.frame_id = "base"
    c.orientation_constraints = [OrientationConstraint(
        link_name=LINK, orientation=quaternion(pose[:3, :3]), absolute_x_axis_tolerance=tol,
        absolute_y_axis_tolerance=tol, absolute_z_axis_tolerance=tol, weight=1.0)]
    c.orientation_constraints[0].header.frame_id = "base"
    return c


def check_motion_plan(check, node, call, start, goal, limits, check_trajectory):
    """GetMotionPlan's joint and pose goals and its refusals."""
    client = node.create_client(GetMotionPlan, "/plan_kinematic_path")
    check("GetMotionPlan served on /plan_kinematic_path", client.wait_for_service(timeout_sec=30.0))
    plan = lambda req: call(client, req)

    r = plan(motion_request(start, joint_goal(goal, 0.0)))
    m = None if r is None else r.motion_plan_response
    check("GetMotionPlan joint goal solved", m is not None and m.error_code.val == 1,
          "no answer" if m is None else f"{m.error_code.val}: {m.error_code.message}")
    if m is not None and m.error_code.val == 1:
        check_trajectory("GetMotionPlan joint goal", m.trajectory.joint_trajectory, start, [goal], limits)
        s = m.trajectory_start.joint_state
        check("GetMotionPlan: trajectory_start, group and planning time",
              list(s.name) == NAMES and max(abs(a - b) for a, b in zip(s.position, start)) < 1e-9
              and m.group_name == "manipulator" and m.planning_time > 0 and m.error_code.source == "gcs_planner",
              f"group {m.group_name!r}, planning_time {m.planning_time:.3f} s")

    tol = 0.02
    r = plan(motion_request(start, joint_goal(goal, tol)))
    m = None if r is None else r.motion_plan_response
    ok = m is not None and m.error_code.val == 1
    end = list(m.trajectory.joint_trajectory.points[-1].positions) if ok else []
    off = max(abs(a - b) for a, b in zip(end, goal)) if ok else math.inf
    check("GetMotionPlan joint goal with tolerances ends inside them", ok and off <= tol + 1e-9,
          f"{off:.4f} rad from the target, tolerance {tol}" if ok else str(None if m is None else m.error_code.message))

    target = fk(goal)
    r = plan(motion_request(start, pose_goal(target)))
    m = None if r is None else r.motion_plan_response
    check("GetMotionPlan pose goal solved", m is not None and m.error_code.val == 1,
          "no answer" if m is None else f"{m.error_code.val}: {m.error_code.message}")
    if m is not None and m.error_code.val == 1:
        traj = m.trajectory.joint_trajectory
        end = list(traj.points[-1].positions)
        check_trajectory("GetMotionPlan pose goal", traj, start, [end], limits)
        got = fk(end)
        dist = float(np.linalg.norm(got[:3, 3] - target[:3, 3]))
        angle = math.acos(max(-1.0, min(1.0, (np.trace(target[:3, :3].T @ got[:3, :3]) - 1) / 2)))
        check("GetMotionPlan pose goal: the link reaches the pose (this test's own FK)",
              dist <= 1e-3 + 1e-6 and angle <= math.sqrt(3) * 1e-3 + 1e-6, f"{dist:.2e} m, {angle:.2e} rad")

    refusals = []
    c = joint_goal(goal, 0.0)
    req = motion_request(start, c)
    req.motion_plan_request.path_constraints = joint_goal(goal, 0.1)
    refusals.append(("path constraints", req, -1, "path_constraints"))
    vis = joint_goal(goal, 0.0)
    vis.visibility_constraints = [VisibilityConstraint()]
    refusals.append(("visibility constraints", motion_request(start, vis), -16, "visibility_constraints"))
    req = motion_request(start, c)
    req.motion_plan_request.group_name = "arm"
    refusals.append(("an unknown group", req, -15, "group_name"))
    for what, req, code, field in refusals:
        r = plan(req)
        e = None if r is None else r.motion_plan_response.error_code
        check(f"GetMotionPlan refuses {what} with {code} naming {field}",
              e is not None and e.val == code and field in e.message,
              "no answer" if e is None else f"{e.val}: {e.message}")
