# gcs-planner node: KUKA iiwa 14 among the shelves and bins of the GCS paper (9 IRIS regions).
node_name: gcs_planner
robot_description_file: ../urdf/iiwa14.urdf   # used until /robot_description arrives
regions_file: iiwa_regions.json
service_mapping: enhanced                     # enhanced (rmw_fastrtps, Jazzy's default) | cyclone (rmw_cyclonedds) | basic
trajectory_period_s: 0.01
trajectory_max_points: 200                    # messages stay < 64 KiB (RustDDS -> Cyclone limit, measured)
joint_states_topic: /joint_states
robot_description_topic: /robot_description
motion_plan_service: /plan_kinematic_path      # MoveIt's GetMotionPlan, as move_group serves it ('' : off)
planning_group: manipulator                   # its group_name (empty also means this group)
display_topic: /display_planned_path          # moveit_msgs/DisplayTrajectory for RViz ('' : off)
planner:
  order: 5
  h_min: 0.001
  h_max: 20.0
  continuity_order: 2
  time_weight: 1.0
  path_length_weight: 1.0
  smoothness_weight: 0.0
  time_limit_s: 30.0
  max_rounded_paths: 5
  local_search: 2                              # rounds around the best rounded path (non-stop tours: 24.69 -> 21.73)
  nonlinear: true
# Obstacles the regions don't know (moveit_msgs/CollisionObject on collision_object_topic):
scene_file: iiwa_scene.json                   # its attachments (the WSG-50 gripper) join the robot's collision model
collision_object_topic: /collision_object
obstacles:
  min_distance_m: 0.02                        # robot to reported obstacles, m
  check_dt_s: 0.005                           # clearance checks of trajectories, s
  replan: true
  replan_from: trajectory                     # trajectory (its state latency_s ahead) | joint_state
  latency_s: 1.0                              # a replan starts this far ahead on the trajectory, s
  stop_latency_s: 0.1                         # a stop starts at least this far ahead, s
  coalesce_s: 0.05                            # obstacle updates are handled at most once per 50 ms
  learn_after_s: 5.0                          # obstacles unchanged this long are carved into the regions, s (0 never)
