#!/usr/bin/env python3
"""Writes config/spot_scene.json (gcs-planner/scene@1) from the Spot data set's scene.json and
planar_base_arm.json: the 28 scene boxes, a floor slab that only the arm can touch, the tool
point as a frame, and the self-collision exclusions as allowed pairs.

Usage: python3 config/tools/make_spot_scene.py DATA_DIR > config/spot_scene.json
"""
import json
import sys

data = sys.argv[1]
scene = json.load(open(f"{data}/scene.json"))
model = json.load(open(f"{data}/planar_base_arm.json"))

obstacles = [
    {"name": b["name"], "shape": {"box": {"size": b["size"]}}, "pose": {"xyz": b["center"], "rpy": b["rpy"]}}
    for b in scene["boxes"]
]
# The floor: a 20 x 20 x 0.1 m slab with its top at z = 0. The feet stand on it, so the body and
# the (welded) legs may touch it; the arm may not.
obstacles.append({"name": "floor", "shape": {"box": {"size": [20.0, 20.0, 0.1]}},
                  "pose": {"xyz": [0.0, 0.0, -0.05]}})
legs = [f"{s}_{p}_leg" for s in ("front_left", "front_right", "rear_left", "rear_right") for p in ("upper", "lower")]
allowed = [["body", "floor"]] + [[leg, "floor"] for leg in legs]
allowed += [e["links"] for e in model["self_collision_exclusions"]]
tool = model["tool_point"]
out = {
    "format": "gcs-planner/scene@1",
    "description": "Spot fulfilment-centre scene: two shelves with three racks, a scan station, two bins, "
    "and a floor slab (top at z = 0) that only the arm is checked against. Converted from the Spot data "
    "set's scene.json by config/tools/make_spot_scene.py. The tool frame is the data set's tool point.",
    "obstacles": obstacles,
    "frames": {"tool": {"link": tool["link"], "pose": {"xyz": tool["xyz"]}}},
    "allowed_collisions": allowed,
}
json.dump(out, sys.stdout, indent=1)
print()
