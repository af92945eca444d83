//! The robot models against Drake's reference values (pydrake 1.51.1). The iiwa
//! (`tests/data/iiwa/drake_reference.json`): FK of every link and of the gripper frame, the
//! link-7 Jacobian, collision flags and minimum signed distances on 50 configurations. Spot
//! with its arm on a planar base (`tests/data/spot/`): FK of the body, wrist, finger and tool
//! point on 10 configurations, and the clearances of the named configurations.

use gcs_planner::robot::{forward_kinematics, MeshResolver, RobotModel, RobotScene, SceneFile};
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;
use std::path::Path;

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn iiwa() -> RobotScene {
    let model = RobotModel::from_urdf_file(&repo("urdf/iiwa14.urdf")).unwrap();
    let scene = SceneFile::read(&repo("config/iiwa_scene.json")).unwrap();
    RobotScene::new(model, &scene, &MeshResolver::default()).unwrap()
}

/// A JSON file of `tests/data`; panics if it is missing.
fn data(rel: &str) -> Value {
    let p = repo("tests/data").join(rel);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("test data {}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn reference() -> Value {
    data("iiwa/drake_reference.json")
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

fn mat3(v: &Value) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| v[i][j].as_f64().unwrap())
}

fn q_of(c: &Value) -> Vec<f64> {
    c["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

#[test]
fn filtering_matches_drakes_checked_pairs() {
    let s = iiwa();
    let self_pairs: Vec<(String, String)> = s
        .pairs
        .iter()
        .filter(|p| p.self_pair)
        .map(|p| (s.bodies[p.a].name.clone(), s.bodies[p.b].name.clone()))
        .collect();
    assert_eq!(self_pairs.len(), 27, "{self_pairs:?}");
    let scene_bodies: std::collections::BTreeSet<&str> =
        s.pairs.iter().filter(|p| !p.self_pair).map(|p| s.bodies[p.a].name.as_str()).collect();
    assert!(!scene_bodies.contains("iiwa_link_0"));
    assert_eq!(scene_bodies.len(), 8);
    let drake = data("iiwa/scene.json");
    let mut expected: Vec<(String, String)> = drake["collision_filtering"]["self_collision_checked_pairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let (a, b) = (p[0].as_str().unwrap().to_string(), p[1].as_str().unwrap().to_string());
            if a < b {
                (a, b)
            } else {
                (b, a)
            }
        })
        .collect();
    let mut ours: Vec<(String, String)> =
        self_pairs.into_iter().map(|(a, b)| if a < b { (a, b) } else { (b, a) }).collect();
    expected.sort();
    ours.sort();
    assert_eq!(ours, expected);
}

#[test]
fn kinematics_match_drake_to_1e9() {
    let r = reference();
    let s = iiwa();
    let m = &s.model;
    let link7 = m.link("iiwa_link_7").unwrap();
    let configs = r["configurations"].as_array().unwrap();
    assert_eq!(configs.len(), 50);
    let mut worst: f64 = 0.0;
    for c in configs {
        let name = c["name"].as_str().unwrap();
        let k = forward_kinematics(m, &q_of(c)).unwrap();
        for (link, pose) in c["link_poses_world"].as_object().unwrap() {
            let x = &k.link_poses[m.link(link).unwrap()];
            let dp = (x.translation.vector - vec3(&pose["xyz"])).amax();
            let dr = (x.rotation.to_rotation_matrix().matrix() - mat3(&pose["R"])).amax();
            assert!(dp < 1e-9 && dr < 1e-9, "{name} {link}: position {dp:.1e}, rotation {dr:.1e}");
            worst = worst.max(dp).max(dr);
        }
        let (fl, fx) = s.frames["gripper_body"];
        let g = k.link_poses[fl] * fx;
        let gp = &c["gripper_body_pose_world"];
        assert!((g.translation.vector - vec3(&gp["xyz"])).amax() < 1e-9, "{name} gripper position");
        assert!(
            (g.rotation.to_rotation_matrix().matrix() - mat3(&gp["R"])).amax() < 1e-9,
            "{name} gripper R"
        );
        let j = k.jacobian(link7, &k.link_poses[link7].translation.vector);
        let jr = &c["jacobian_link7_origin_world"];
        for row in 0..6 {
            for col in 0..7 {
                let d = (j[(row, col)] - jr[row][col].as_f64().unwrap()).abs();
                assert!(d < 1e-9, "{name} J[{row},{col}] off by {d:.1e}");
                worst = worst.max(d);
            }
        }
    }
    eprintln!("largest FK/Jacobian difference from Drake: {worst:.1e}");
}

#[test]
fn collision_flags_and_signed_distances_match_drake() {
    let r = reference();
    let s = iiwa();
    let mut worst: f64 = 0.0;
    for c in r["configurations"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let q = q_of(c);
        let (scene, selfc) = s.in_collision(&q).unwrap();
        assert_eq!(scene, c["in_collision_scene"].as_bool().unwrap(), "{name}: scene flag");
        assert_eq!(selfc, c["in_collision_self"].as_bool().unwrap(), "{name}: self flag");
        let (cs, cc) = s.closest(&q).unwrap();
        for (ours, key, pair_key) in [
            (cs, "min_signed_distance_robot_scene", "closest_pair_robot_scene"),
            (cc, "min_signed_distance_self", "closest_pair_self"),
        ] {
            let ours = ours.expect("a closest pair");
            let drake = c[key].as_f64().unwrap();
            let d = (ours.distance - drake).abs();
            worst = worst.max(d);
            let (na, nb) = s.pair_names(&ours);
            let mut got = [na, nb];
            let mut want =
                [c[pair_key][0].as_str().unwrap().to_string(), c[pair_key][1].as_str().unwrap().to_string()];
            got.sort();
            want.sort();
            assert!(d < 1e-6, "{name} {key}: ours {} ({got:?}) vs Drake {drake} ({want:?})", ours.distance);
            // Equal distances may be attained by another pair (symmetric geometry).
            if got != want {
                eprintln!("{name} {key}: closest pair {got:?}, Drake {want:?} (distance agrees)");
            }
        }
    }
    eprintln!("largest signed-distance difference from Drake: {worst:.1e} m");
}

fn spot() -> RobotScene {
    let model = RobotModel::from_urdf_file(&repo("urdf/spot/spot_arm_planar_primitive.urdf")).unwrap();
    let scene = SceneFile::read(&repo("config/spot_scene.json")).unwrap();
    RobotScene::new(model, &scene, &MeshResolver::default()).unwrap()
}

#[test]
fn spot_planar_base_kinematics_match_drake_to_1e9() {
    let r = data("spot/reference_fk.json");
    let s = spot();
    let m = &s.model;
    assert_eq!(
        m.coordinate_names(),
        ["base_planar/x", "base_planar/y", "base_planar/yaw", "arm_sh0", "arm_sh1", "arm_el0", "arm_el1"]
            .into_iter()
            .chain(["arm_wr0", "arm_wr1", "arm_f1x"])
            .collect::<Vec<_>>()
    );
    assert!(m.coordinates[2].continuous, "the base yaw wraps around");
    let configs = r["configs"].as_array().unwrap();
    assert_eq!(configs.len(), 10);
    let (tool_link, tool_pose) = s.frames["tool"];
    let mut worst: f64 = 0.0;
    for (i, c) in configs.iter().enumerate() {
        let k = forward_kinematics(m, &q_of(c)).unwrap();
        for (key, link) in
            [("body", "body"), ("arm_link_wr1", "arm_link_wr1"), ("arm_link_fngr", "arm_link_fngr")]
        {
            let x = &k.link_poses[m.link(link).unwrap()];
            let dp = (x.translation.vector - vec3(&c[key]["p"])).amax();
            let dr = (x.rotation.to_rotation_matrix().matrix() - mat3(&c[key]["R"])).amax();
            assert!(dp < 1e-9 && dr < 1e-9, "config {i} {link}: position {dp:.1e}, rotation {dr:.1e}");
            worst = worst.max(dp).max(dr);
        }
        let tcp = &c["tcp_world"];
        let x = k.link_poses[tool_link] * tool_pose;
        let dp = (x.translation.vector - vec3(tcp)).amax();
        assert!(dp < 1e-9, "config {i} tool point: {dp:.1e}");
        worst = worst.max(dp);
    }
    eprintln!("largest Spot FK difference from Drake: {worst:.1e}");
}

#[test]
fn spot_named_configurations_have_drakes_clearances() {
    let r = data("spot/named_configs.json");
    let s = spot();
    for (name, c) in r["configs"].as_object().unwrap() {
        let checks = &c["checks"];
        let (scene, selfc) = s.closest(&q_of(c)).unwrap();
        for (ours, key) in [(scene, "primitive_min_dist_robot_scene"), (selfc, "primitive_min_dist_self")] {
            let ours = ours.expect("a closest pair");
            let drake = checks[key]["d"].as_f64().unwrap();
            // Drake's values are rounded to 0.1 mm.
            assert!(
                (ours.distance - drake).abs() <= 6e-5,
                "{name} {key}: ours {:.5} ({:?}) vs Drake {drake}",
                ours.distance,
                s.pair_names(&ours)
            );
        }
    }
}
