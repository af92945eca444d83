//! The robot model on its own: bad URDFs refused with clear errors, multi-DOF joints,
//! distance gradients against finite differences, the `robot check` command.

use gcs_planner::robot::{MeshResolver, RobotError, RobotModel, RobotScene, SceneFile};
use std::path::Path;

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn iiwa_text() -> String {
    std::fs::read_to_string(repo("urdf/iiwa14.urdf")).unwrap()
}

fn err(text: &str) -> String {
    match RobotModel::from_urdf_str(text) {
        Ok(_) => panic!("accepted a bad URDF"),
        Err(e) => e.to_string(),
    }
}

const TWO: &str = r#"<robot name="two"><link name="a"/><link name="b"><collision><geometry>GEOM</geometry></collision></link>
<joint name="j" type="TYPE"><parent link="a"/><child link="b"/><origin xyz="ORIGIN" rpy="0 0 0"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;

fn two(geom: &str, kind: &str, origin: &str) -> String {
    TWO.replace("GEOM", geom).replace("TYPE", kind).replace("ORIGIN", origin)
}

#[test]
fn bad_urdfs_give_clear_errors() {
    let text = iiwa_text();
    let truncated = &text[..text.len() / 2];
    let e = err(truncated);
    assert!(e.starts_with("URDF"), "{e}");

    let e = err(&two("<sphere radius=\"0.1\"/>", "helical", "0 0 0"));
    assert!(e.contains("URDF") && e.to_lowercase().contains("helical"), "{e}");

    let missing = two("<sphere radius=\"0.1\"/>", "revolute", "0 0 0")
        .replace("<child link=\"b\"/>", "<child link=\"c\"/>");
    let e = err(&missing);
    assert!(e.contains("child link 'c' is not defined"), "{e}");

    let e = err(&two("<box size=\"0.1 0 0.1\"/>", "revolute", "0 0 0"));
    assert!(e.contains("box size 0") && e.contains("zero-volume"), "{e}");
    let e = err(&two("<sphere radius=\"0\"/>", "revolute", "0 0 0"));
    assert!(e.contains("sphere radius 0"), "{e}");

    let e = err(&two("<sphere radius=\"0.1\"/>", "revolute", "0 NaN 0"));
    assert!(e.contains("joint 'j' origin xyz[1]") && e.contains("NaN") && e.contains("finite"), "{e}");

    let e = err(&two("<sphere radius=\"0.1\"/>", "revolute", "0 0 0")
        .replace("</joint>", "<mimic joint=\"j\"/></joint>"));
    assert!(e.contains("mimic"), "{e}");

    let looped = two("<sphere radius=\"0.1\"/>", "revolute", "0 0 0").replace(
        "</robot>",
        "<joint name=\"back\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>",
    );
    let e = err(&looped);
    assert!(e.contains("loop") || e.contains("tree"), "{e}");

    let e = err(&two("<sphere radius=\"0.1\"/>", "revolute", "0 0 0")
        .replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\""));
    assert!(e.contains("joint 'j' limit") && e.contains("lower ≤ upper"), "{e}");
}

#[test]
fn multi_dof_joints_expand_to_coordinates() {
    let planar = two("<sphere radius=\"0.1\"/>", "planar", "0 0 0");
    let m = RobotModel::from_urdf_str(&planar).unwrap();
    assert_eq!(m.coordinate_names(), ["j/x", "j/y", "j/yaw"]);
    let k = gcs_planner::robot::fk(&m, &[0.3, -0.2, 0.5]);
    let p = k.link_poses[m.link("b").unwrap()].translation.vector;
    assert!((p - nalgebra::Vector3::new(0.3, -0.2, 0.0)).norm() < 1e-12, "{p}");
    let floating = two("<sphere radius=\"0.1\"/>", "floating", "0 0 0");
    let m = RobotModel::from_urdf_str(&floating).unwrap();
    assert_eq!(m.coordinate_names(), ["j/x", "j/y", "j/z", "j/roll", "j/pitch", "j/yaw"]);
    let k = gcs_planner::robot::fk(&m, &[1.0, 2.0, 3.0, 0.1, 0.2, 0.3]);
    let x = k.link_poses[m.link("b").unwrap()];
    let want = gcs_planner::robot::model::pose_xyz_rpy(&[1.0, 2.0, 3.0], &[0.1, 0.2, 0.3]);
    assert!((x.to_homogeneous() - want.to_homogeneous()).amax() < 1e-12);
}

#[test]
fn bad_configurations_are_refused() {
    let m = RobotModel::from_urdf_str(&iiwa_text()).unwrap();
    let s = RobotScene::new(m, &SceneFile::empty(), &MeshResolver::default()).unwrap();
    assert!(matches!(s.in_collision(&[0.0; 6]), Err(RobotError::BadConfiguration(_))));
    let e = s.in_collision(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("iiwa_joint_3") && e.contains("NaN"), "{e}");
}

#[test]
fn scene_errors_name_the_field() {
    let bad = |text: &str| {
        SceneFile::parse(text, "s.json").and_then(|f| {
            let m = RobotModel::from_urdf_str(&iiwa_text())?;
            RobotScene::new(m, &f, &MeshResolver::default()).map(|_| ())
        })
    };
    let e = bad(r#"{"format": "gcs-planner/scene@1", "obstacles": [{"name": "b", "shape": {"box": {"size": [1, -1, 1]}}}]}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacle 'b'") && e.contains("-1"), "{e}");
    let e = bad(r#"{"format": "gcs-planner/scene@1", "obstacles": [{"name": "b", "shape": {"cone": {"radius": 1}}}]}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cone") && e.contains("obstacles[0]"), "{e}");
    let e = bad(
        r#"{"format": "gcs-planner/scene@1", "attachments": [{"name": "g", "link": "nope", "shapes": []}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown link 'nope'"), "{e}");
    let e = bad(r#"{"format": "gcs-planner/scene@1", "obstacles": [{"name": "b", "shape": {"sphere": {"radius": 1}}, "pose": {"xyz": [0, 0, 0], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}}]}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a rotation"), "{e}");
}

#[test]
fn distance_gradients_match_finite_differences() {
    let m = RobotModel::from_urdf_file(&repo("urdf/iiwa14.urdf")).unwrap();
    let scene = SceneFile::read(&repo("config/iiwa_scene.json")).unwrap();
    let s = RobotScene::new(m, &scene, &MeshResolver::default()).unwrap();
    let configs = [
        [0.0, 0.3, 0.0, -1.8, 0.0, 1.0, 1.57],
        [0.8, 0.7, 0.0, -1.6, 0.0, 0.0, 1.55],
        [0.3031, 0.7092, -0.1284, -1.605, 0.3039, -0.7443, 1.4296],
        [0.81, -0.96, -2.72, -2.03, 1.86, 1.73, 0.65],
    ];
    let mut checked = 0;
    for q in configs {
        let posed = s.pose(&q).unwrap();
        for p in &s.pairs {
            let d = s.pair_distance(&posed, p, 0.3);
            if d.witness.is_none() {
                continue;
            }
            let g = s.gradient(&posed, &d);
            for c in 0..7 {
                let eps = 1e-6;
                let (mut qp, mut qm) = (q, q);
                qp[c] += eps;
                qm[c] -= eps;
                let dp = s.pair_distance(&s.pose(&qp).unwrap(), p, f64::INFINITY).distance;
                let dm = s.pair_distance(&s.pose(&qm).unwrap(), p, f64::INFINITY).distance;
                let fd = (dp - dm) / (2.0 * eps);
                // Where the closest shapes switch the distance is not differentiable; skip
                // those (rare) by requiring one-sided agreement.
                let one_sided =
                    ((dp - d.distance) / eps - g[c]).abs().min(((d.distance - dm) / eps - g[c]).abs());
                assert!(
                    (fd - g[c]).abs() < 1e-4 || one_sided < 1e-4,
                    "{:?} q{c}: fd {fd} vs gradient {}",
                    s.pair_names(&d),
                    g[c]
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} pairs within 0.3 m");
}

#[test]
fn robot_check_prints_json() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .args(["robot", "check", "--urdf"])
        .arg(repo("urdf/iiwa14.urdf"))
        .arg("--scene")
        .arg(repo("config/iiwa_scene.json"))
        .args(["--q", "0,0.3,0,-1.8,0,1,1.57"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["in_collision"], false);
    assert_eq!(v["checked_pairs"]["self"], 27);
    assert_eq!(v["closest_scene"]["b"], "shelves::shelf_upper");
    let d = v["closest_scene"]["signed_distance_m"].as_f64().unwrap();
    assert!((d - 0.17069836501928926).abs() < 1e-6, "{d}"); // Drake, ik_q0
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .args(["robot", "check", "--urdf"])
        .arg(repo("urdf/iiwa14.urdf"))
        .args(["--q", "0,0.3"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(e.contains("2 values given") && e.contains("7 coordinates"), "{e}");
}

#[test]
fn mesh_collision_geometry_is_loaded_as_its_convex_hull() {
    let dir = std::env::temp_dir().join(format!("gcs-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // A unit cube [0, 1]³ as OBJ vertices (faces are not needed for a hull) and as ASCII STL.
    let corners: Vec<[f64; 3]> =
        (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
    let obj: String = corners.iter().map(|c| format!("v {} {} {}\n", c[0], c[1], c[2])).collect();
    std::fs::write(dir.join("meshes/cube.obj"), obj).unwrap();
    let stl: String = std::iter::once("solid cube\n".to_string())
        .chain(corners.chunks(2).map(|p| {
            format!(
                "facet normal 0 0 1\nouter loop\nvertex {} {} {}\nvertex {} {} {}\nvertex 0 0 0\nendloop\nendfacet\n",
                p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2]
            )
        }))
        .chain(std::iter::once("endsolid cube\n".to_string()))
        .collect();
    std::fs::write(dir.join("meshes/cube.stl"), stl).unwrap();
    for file in ["package://testpkg/meshes/cube.obj", "package://testpkg/meshes/cube.stl"] {
        let urdf = format!(
            r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry><mesh filename="{file}" scale="0.2 0.2 0.2"/></geometry></collision></link>
            <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#
        );
        let m = RobotModel::from_urdf_str(&urdf).unwrap();
        let scene = SceneFile::parse(
            r#"{"format": "gcs-planner/scene@1", "obstacles": [{"name": "ball", "shape": {"sphere": {"radius": 0.1}}, "pose": {"xyz": [0.5, 0.1, 0.1]}}]}"#,
            "inline",
        )
        .unwrap();
        let mut meshes = MeshResolver::default();
        let missing = RobotScene::new(m.clone(), &scene, &meshes).expect_err("unresolved mesh").to_string();
        assert!(missing.contains("cube"), "{missing}");
        meshes.packages.insert("testpkg".into(), dir.clone());
        let s = RobotScene::new(m.clone(), &scene, &meshes).unwrap();
        // Cube [0, 0.2]³ at x = q; ball at x = 0.5 with radius 0.1: distance 0.5 − 0.1 − (q + 0.2).
        for q in [0.0, 0.1, 0.25] {
            let (d, _) = s.closest(&[q]).unwrap();
            let d = d.unwrap().distance;
            assert!((d - (0.2 - q)).abs() < 1e-6, "{file} q={q}: {d}");
        }
    }
    // A flat mesh (all vertices in z = 0) has no volume: refused, not checked.
    std::fs::write(dir.join("meshes/cube.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0.5 0.5 0\n").unwrap();
    let urdf = r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry><mesh filename="package://testpkg/meshes/cube.obj"/></geometry></collision></link>
        <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;
    let mut meshes = MeshResolver::default();
    meshes.packages.insert("testpkg".into(), dir.clone());
    let e = RobotScene::new(RobotModel::from_urdf_str(urdf).unwrap(), &SceneFile::empty(), &meshes)
        .expect_err("flat mesh")
        .to_string();
    assert!(e.contains("degenerate"), "{e}");
}
