"""ROS 2 launch file for users with a ROS 2 installation (the tests start the node directly).
Starts the gcs-planner node on a configuration:

    ros2 launch launch_scripts/gcs_planner.launch.py config:=/path/to/config.yaml

Build the node first (`cargo build --release`) and the interfaces (`colcon build` with the
`msg/` package `gcs_planner_msgs` in the workspace) so that rclpy clients can call
/gcs_planner/plan. The node speaks rmw_fastrtps_cpp's service framing (Jazzy's default) unless
the configuration says `service_mapping: cyclone`, for clients on rmw_cyclonedds_cpp.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("config", default_value=os.path.join(REPO, "config", "iiwa.yaml")),
        ExecuteProcess(
            cmd=[os.path.join(REPO, "target", "release", "gcs-planner"), "node", "--config",
                 LaunchConfiguration("config")],
            output="screen",
        ),
    ])
