#!/usr/bin/env python3
"""Writes config/iiwa_scene.json (format gcs-planner/scene@1) from ../shared/data/iiwa/scene.json.

The shelves, bins and table of the GCS paper's prm_comparison scene (16 world boxes) and the
WSG-50 gripper (3 boxes welded to iiwa_link_7, a separate body so that it stays checked against
iiwa_link_6, as in Drake). Poses keep the source's rotation matrices (authoritative there).
Run from the repository root: python3 config/tools/make_iiwa_scene.py
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SRC = os.path.join(REPO, "..", "shared", "data", "iiwa", "scene.json")


def shape(s):
    if s["shape"] == "box":
        return {"box": {"size": s["size"]}}
    if s["shape"] == "sphere":
        return {"sphere": {"radius": s["radius"]}}
    if s["shape"] == "cylinder":
        return {"cylinder": {"radius": s["radius"], "length": s["length"]}}
    raise SystemExit(f"unknown shape {s['shape']}")


def pose(p):
    return {"xyz": p["xyz"], "R": p["R"]}


def main():
    s = json.load(open(SRC))
    out = {
        "format": "gcs-planner/scene@1",
        "description": "Shelves, two bins and a table (gcs-science-robotics prm_comparison scene) and the "
        "welded WSG-50 gripper of the iiwa14. Converted from shared/data/iiwa/scene.json by "
        "config/tools/make_iiwa_scene.py. BSD-3-Clause: see config/LICENSES.",
        "obstacles": [
            {"name": o["name"], "shape": shape(o), "pose": pose(o["pose_in_world"])}
            for o in s["static_obstacles"]
        ],
        "attachments": [
            {
                "name": "gripper",
                "link": s["gripper"]["attached_to_link"],
                "shapes": [
                    {"name": c["name"], "shape": shape(c), "pose": pose(c["pose_in_iiwa_link_7"])}
                    for c in s["gripper"]["collision_shapes"]
                ],
                "allowed_collisions": [s["gripper"]["attached_to_link"]],
            }
        ],
        "frames": {
            "gripper_body": {"link": "iiwa_link_7", "pose": pose(s["gripper"]["X_iiwa_link_7_gripper_body"])}
        },
        "allowed_collisions": [],
    }
    path = os.path.join(REPO, "config", "iiwa_scene.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {path}: {len(out['obstacles'])} obstacles, {len(out['attachments'][0]['shapes'])} gripper shapes")


if __name__ == "__main__":
    main()
