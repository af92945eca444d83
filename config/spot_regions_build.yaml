# Region build of Spot with its arm on a planar base (x, y, yaw) in the fulfilment-centre scene
# (gcs-planner regions build). Hand seeds: the data set's named configurations (IK solutions,
# tests/data/spot/named_configs.json; the closed gripper f1x = 0 is its limit, so seeds hold it
# 0.01 rad open), the grasp with the gripper closed and the pre-drop pose with it open, and the
# ready arm over the base positions between them.
urdf: ../urdf/spot/spot_arm_planar_primitive.urdf
scene: spot_scene.json
bounds:
  base_planar/x: [-1.0, 2.45]
  base_planar/y: [-0.95, 0.95]
seeds:
  - {name: start, q: [0, 0, 0, 0, -0.9, 1.8, 0, -0.9, 0, -0.01]}
  - {name: grasp_top_rack_left, q: [1.099776, 0.19303, 1.570802, 2.8e-05, -1.400215, 1.463944, -1e-06, -0.072457, 1e-06, -0.8]}
  - {name: grasp_closed, q: [1.099776, 0.19303, 1.570802, 2.8e-05, -1.400215, 1.463944, -1e-06, -0.072457, 1e-06, -0.01]}
  - {name: scan_in_station, q: [1.701276, 8.1e-05, 5.7e-05, -6e-06, -1.263388, 1.618441, 0.00014, -0.363782, 6.8e-05, -0.01]}
  - {name: pre_drop_right_bin, q: [2.01081, -0.145206, -1.308581, 0.0, -1.214363, 2.000996, 4e-06, 0.775436, 0.0, -0.01]}
  - {name: drop_right_bin, q: [2.01081, -0.145206, -1.308581, 0.0, -1.214363, 2.000996, 4e-06, 0.775436, 0.0, -0.8]}
  - {name: ready_at_left_shelf, q: [1.1, -0.15, 1.5708, 0, -0.9, 1.8, 0, -0.9, 0, -0.4]}
  - {name: ready_in_aisle, q: [0.8, 0, 0.5, 0, -0.9, 1.8, 0, -0.9, 0, -0.01]}
  - {name: ready_before_station, q: [1.3, 0, 0, 0, -0.9, 1.8, 0, -0.9, 0, -0.01]}
  - {name: ready_at_right_bin, q: [2.0, -0.15, -1.3, 0, -0.9, 1.8, 0, -0.9, 0, -0.01]}
iris: {epsilon: 0.01, delta: 0.05, margin: 0.01, max_iterations: 4, seed: 1234}
coverage: {target: 0.3, samples: 2000, max_regions: 18, seed: 7}
min_overlap: 0.001
cache: spot_regions.cache.json
