use super::*;
use crate::ros::msgs::Header;
use crate::ros::scene_msgs::{
    Mesh, MeshTriangle, Plane, Point, Point32, Polygon, Quaternion, SolidPrimitive,
};

fn frames() -> ObjectFrames {
    let mut statics = BTreeMap::new();
    statics.insert("table".to_string(), Isometry3::translation(1.0, 0.0, 0.5));
    ObjectFrames { base: "base".into(), statics }
}

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: Point { x, y, z }, orientation: Quaternion::default() }
}

fn boxed(id: &str, op: u8, pose: Pose, size: Vec<f64>) -> CollisionObject {
    CollisionObject {
        header: Header { frame_id: "base".into(), ..Header::default() },
        pose,
        id: id.into(),
        primitives: vec![SolidPrimitive {
            kind: primitive::BOX,
            dimensions: size,
            ..SolidPrimitive::default()
        }],
        primitive_poses: vec![Pose::default()],
        operation: op,
        ..CollisionObject::default()
    }
}

fn apply(w: &mut WorldObjects, m: &CollisionObject) -> Result<ObjectChange, ObjectError> {
    let reserved: HashSet<String> = ["link_1".to_string()].into();
    w.apply(m, &frames(), &reserved, &MeshResolver::default())
}

fn xyz(w: &WorldObjects, k: usize) -> [f64; 3] {
    w.obstacles()[k].pose.xyz
}

#[test]
fn add_replace_append_move_remove() {
    let mut w = WorldObjects::default();
    assert_eq!(
        apply(&mut w, &boxed("bin", operation::ADD, at(0.5, 0.0, 0.2), vec![0.2, 0.2, 0.1])),
        Ok(ObjectChange::Added(1))
    );
    assert_eq!(xyz(&w, 0), [0.5, 0.0, 0.2]);
    // ADD of the same id replaces it.
    apply(&mut w, &boxed("bin", operation::ADD, at(0.6, 0.0, 0.2), vec![0.2, 0.2, 0.1])).unwrap();
    assert_eq!((w.len(), w.obstacles().len()), (1, 1));
    assert_eq!(xyz(&w, 0), [0.6, 0.0, 0.2]);
    // APPEND keeps the new shape where the message puts it.
    apply(&mut w, &boxed("bin", operation::APPEND, at(0.6, 0.3, 0.2), vec![0.1, 0.1, 0.1])).unwrap();
    assert_eq!(w.obstacles().len(), 2);
    let p = xyz(&w, 1);
    assert!((p[1] - 0.3).abs() < 1e-12, "{p:?}");
    // MOVE shifts every shape with the object.
    let mut mv = boxed("bin", operation::MOVE, at(0.6, -0.1, 0.2), vec![]);
    mv.primitives.clear();
    mv.primitive_poses.clear();
    assert_eq!(apply(&mut w, &mv), Ok(ObjectChange::Moved));
    assert!((xyz(&w, 0)[1] + 0.1).abs() < 1e-12 && (xyz(&w, 1)[1] - 0.2).abs() < 1e-12);
    // A frame with a static transform.
    let mut t = boxed("cup", operation::ADD, at(0.0, 0.0, 0.1), vec![0.05, 0.05, 0.1]);
    t.header.frame_id = "/table".into();
    apply(&mut w, &t).unwrap();
    assert_eq!(w.obstacles().iter().find(|o| o.name == "cup#0").map(|o| o.pose.xyz), Some([1.0, 0.0, 0.6]));
    assert_eq!(
        apply(&mut w, &boxed("bin", operation::REMOVE, Pose::default(), vec![])),
        Ok(ObjectChange::Removed(1))
    );
    assert_eq!(
        apply(&mut w, &boxed("", operation::REMOVE, Pose::default(), vec![])),
        Ok(ObjectChange::Removed(1))
    );
    assert!(w.is_empty());
}

#[test]
fn other_primitives_and_meshes() {
    let mut w = WorldObjects::default();
    let mut m = boxed("things", operation::ADD, Pose::default(), vec![0.1, 0.1, 0.1]);
    for (kind, dims) in [
        (primitive::SPHERE, vec![0.1]),
        (primitive::CYLINDER, vec![0.2, 0.05]),
        (primitive::CONE, vec![0.2, 0.05]),
    ] {
        m.primitives.push(SolidPrimitive { kind, dimensions: dims, ..SolidPrimitive::default() });
        m.primitive_poses.push(Pose::default());
    }
    let square = [(0.0, 0.0), (0.1, 0.0), (0.1, 0.1), (0.0, 0.1)];
    m.primitives.push(SolidPrimitive {
        kind: primitive::PRISM,
        dimensions: vec![0.3],
        polygon: Polygon { points: square.iter().map(|&(x, y)| Point32 { x, y, z: 0.0 }).collect() },
    });
    m.primitive_poses.push(Pose::default());
    m.meshes.push(tetrahedron());
    m.mesh_poses.push(Pose::default());
    assert_eq!(apply(&mut w, &m), Ok(ObjectChange::Added(6)));
}

fn tetrahedron() -> Mesh {
    let v = [(0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.0, 0.1, 0.0), (0.0, 0.0, 0.1)];
    Mesh {
        vertices: v.iter().map(|&(x, y, z)| Point { x, y, z }).collect(),
        triangles: [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
            .map(|t| MeshTriangle { vertex_indices: t })
            .to_vec(),
    }
}

#[test]
fn malformed_objects_are_refused_and_change_nothing() {
    let mut w = WorldObjects::default();
    apply(&mut w, &boxed("kept", operation::ADD, at(0.5, 0.0, 0.2), vec![0.2, 0.2, 0.1])).unwrap();
    let before = w.clone();
    let good = || boxed("new", operation::ADD, at(0.1, 0.1, 0.1), vec![0.1, 0.1, 0.1]);
    let mut cases: Vec<(&str, CollisionObject)> = Vec::new();
    let mut m = good();
    m.pose.position.x = f64::NAN;
    cases.push(("pose", m));
    let mut m = good();
    m.primitive_poses[0].orientation.w = f64::INFINITY;
    cases.push(("primitive_poses[0]", m));
    cases.push((
        "primitives[0].dimensions[1]",
        boxed("new", operation::ADD, Pose::default(), vec![0.1, -0.2, 0.1]),
    ));
    cases.push(("primitives[0].dimensions", boxed("new", operation::ADD, Pose::default(), vec![0.1])));
    let mut m = good();
    m.primitives[0].kind = 9;
    cases.push(("primitives[0].type", m));
    let mut m = good();
    m.meshes.push(Mesh::default());
    m.mesh_poses.push(Pose::default());
    cases.push(("meshes[0]", m));
    let mut m = good();
    let mut flat = tetrahedron();
    flat.vertices[3].z = 0.0;
    m.meshes.push(flat);
    m.mesh_poses.push(Pose::default());
    cases.push(("shape 1", m));
    let mut m = good();
    let mut bad = tetrahedron();
    bad.triangles[2].vertex_indices[1] = 7;
    m.meshes.push(bad);
    m.mesh_poses.push(Pose::default());
    cases.push(("meshes[0].triangles[2]", m));
    let mut m = good();
    m.header.frame_id = "camera".into();
    cases.push(("header.frame_id", m));
    let mut m = good();
    m.planes.push(Plane { coef: [0.0, 0.0, 1.0, 0.0] });
    m.plane_poses.push(Pose::default());
    cases.push(("planes", m));
    let mut m = good();
    m.primitive_poses.clear();
    cases.push(("primitive_poses", m));
    let mut m = good();
    m.operation = 7;
    cases.push(("operation", m));
    cases.push(("id", boxed("", operation::ADD, Pose::default(), vec![0.1, 0.1, 0.1])));
    cases.push(("id", boxed("link_1", operation::ADD, Pose::default(), vec![0.1, 0.1, 0.1])));
    cases.push(("id", boxed("ghost", operation::MOVE, Pose::default(), vec![])));
    cases.push(("id", boxed("ghost", operation::REMOVE, Pose::default(), vec![])));
    let mut m = good();
    m.primitives.clear();
    m.primitive_poses.clear();
    cases.push(("primitives", m));
    for (field, m) in cases {
        let e = apply(&mut w, &m).expect_err(field);
        assert_eq!(e.field, field, "{e}");
        assert_eq!(w, before, "{field}: the world changed");
    }
}

#[test]
fn a_zero_quaternion_is_the_identity_and_others_are_normalized() {
    let mut w = WorldObjects::default();
    let mut m = boxed("b", operation::ADD, at(0.0, 0.0, 0.0), vec![0.1, 0.2, 0.3]);
    m.pose.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
    m.primitive_poses[0].orientation = Quaternion { x: 0.0, y: 0.0, z: 2.0, w: 2.0 };
    apply(&mut w, &m).unwrap();
    let r = w.obstacles()[0].pose.r.expect("a rotation");
    // 90° about z.
    assert!((r[0][1] + 1.0).abs() < 1e-12 && (r[1][0] - 1.0).abs() < 1e-12, "{r:?}");
}
