# Region build of the planar two-link arm among three boxes (tests/regions.rs).
urdf: planar2.urdf
scene: planar2_boxes.json
seeds:
  - {name: home, q: [0.0, 0.3]}
  - {name: up, q: [1.6, 0.2]}
coverage: {target: 0.8, samples: 2000, max_regions: 30}
min_overlap: 0.001
