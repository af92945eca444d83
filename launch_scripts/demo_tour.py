"""The demo client: asks the running node for the five-goal tour of the iiwa's shelves-and-bins
scene (AS -> TS -> CS -> LB -> RB -> AS, waypoints passed without stopping) from rclpy, and
prints the response. Run by launch_scripts/demo.sh."""
import json
import os

import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from gcs_planner_msgs.msg import JointGoal
from gcs_planner_msgs.srv import PlanTrajectory

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
seeds = json.load(open(os.path.join(REPO, "tests", "data", "iiwa", "milestones.json")))["milestones_iris_seeds"]
q = {k: v["q"] for k, v in seeds.items()}
rclpy.init()
node = Node("gcs_planner_demo")
client = node.create_client(PlanTrajectory, "/gcs_planner/plan")
if not client.wait_for_service(timeout_sec=30.0):
    raise SystemExit("no /gcs_planner/plan service (is launch_scripts/run_node.sh running?)")
req = PlanTrajectory.Request(joint_names=[f"iiwa_joint_{i}" for i in range(1, 8)])
req.start = JointState(name=req.joint_names, position=q["AS"])
tour = ["TS", "CS", "LB", "RB", "AS"]
req.goals = [JointGoal(positions=q[k], stop=(k == tour[-1])) for k in tour]
future = client.call_async(req)
rclpy.spin_until_future_complete(node, future, timeout_sec=90.0)
r = future.result()
if r is None:
    raise SystemExit("no answer within 90 s")
print(json.dumps({
    "error_code": r.error_code, "message": r.message, "cost": r.cost,
    "duration_s": r.duration.sec + 1e-9 * r.duration.nanosec,
    "planning_time_s": r.planning_time,
    "points": len(r.trajectory.points), "region_path": list(r.region_path),
}, indent=1))
