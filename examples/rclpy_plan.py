# Plans from the iiwa's AS to CS on a running node (service_mapping: enhanced) from rclpy:
#   eval "$(launch_scripts/install_ros.sh)"; $GCS_ROS_PYTHON examples/rclpy_plan.py
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from gcs_planner_msgs.msg import JointGoal
from gcs_planner_msgs.srv import PlanTrajectory

rclpy.init()
node = Node("plan_example")
client = node.create_client(PlanTrajectory, "/gcs_planner/plan")
client.wait_for_service(timeout_sec=30.0)
req = PlanTrajectory.Request(joint_names=[f"iiwa_joint_{i}" for i in range(1, 8)])
req.start = JointState(name=req.joint_names, position=[0.0001, 0.472, -0.0001, -0.6717, 0.0002, 0.4262, 1.5707])
req.goals = [JointGoal(positions=[-0.0002, 0.683, 0.0002, -1.6478, 0.0, -0.7591, 1.5706], stop=True)]
future = client.call_async(req)
rclpy.spin_until_future_complete(node, future, timeout_sec=60.0)
r = future.result()
print(f"error_code {r.error_code} ({r.message}), cost {r.cost:.3f}, {len(r.trajectory.points)} points")
