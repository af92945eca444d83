# gcs-planner node: the KUKA iiwa 14 among the shelves and bins on regions it builds itself
# (IRIS-ZO from iiwa_regions_build.yaml: built at the first start, ~35 s on 2 cores, then loaded
# from its cache iiwa_regions.cache.json; regions are grown at starts and goals none holds).
# Built regions are only probabilistically collision-free, so the scene's shelves and bins join
# the minimum-distance rows (obstacles.scene_obstacles, the default with regions_build).
node_name: gcs_planner
robot_description_file: ../urdf/iiwa14.urdf
regions_build: iiwa_regions_build.yaml
scene_file: iiwa_scene.json
service_mapping: enhanced
trajectory_period_s: 0.01
trajectory_max_points: 200
planner:
  order: 5
  continuity_order: 2
  time_limit_s: 60.0
  max_rounded_paths: 5
  local_search: 2
  nonlinear: true
obstacles:
  min_distance_m: 0.02
  check_dt_s: 0.005
  scene_obstacles: true
