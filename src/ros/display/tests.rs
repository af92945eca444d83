use super::*;
use crate::robot::PoseFile;
use crate::ros::msgs::{Duration, JointTrajectoryPoint};

fn entry(name: &str, shape: ShapeSpec, xyz: [f64; 3]) -> ShapeEntry {
    ShapeEntry { name: name.into(), shape, pose: PoseFile { xyz, rpy: None, r: None } }
}

#[test]
fn the_display_trajectory_starts_at_the_first_point() {
    let msg = JointTrajectory {
        joint_names: vec!["a".into(), "b".into()],
        points: vec![
            JointTrajectoryPoint {
                positions: vec![0.1, 0.2],
                velocities: vec![0.0, 0.0],
                ..Default::default()
            },
            JointTrajectoryPoint {
                positions: vec![0.3, 0.4],
                time_from_start: Duration::from_secs_f64(1.0),
                ..Default::default()
            },
        ],
        ..JointTrajectory::default()
    };
    let d = display_trajectory("iiwa14", &msg);
    assert_eq!(d.model_id, "iiwa14");
    assert_eq!(d.trajectory.len(), 1);
    assert_eq!(d.trajectory[0].joint_trajectory, msg);
    assert_eq!(d.trajectory_start.joint_state.name, ["a", "b"]);
    assert_eq!(d.trajectory_start.joint_state.position, [0.1, 0.2]);
}

#[test]
fn markers_show_the_trace_the_obstacles_and_the_closest_pair() {
    let trace = [
        TracePoint { position: Vector3::new(0.0, 0.0, 1.0), segment: 0 },
        TracePoint { position: Vector3::new(0.1, 0.0, 1.0), segment: 1 },
    ];
    let obstacles = [
        entry("bin#0", ShapeSpec::Box { size: [0.2, 0.3, 0.4] }, [0.5, 0.0, 0.2]),
        entry("ball#0", ShapeSpec::Sphere { radius: 0.1 }, [0.0, 0.5, 0.2]),
        entry(
            "rock#0",
            ShapeSpec::Convex { points: vec![[0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]] },
            [0.0; 3],
        ),
    ];
    let closest = Closest {
        distance: 0.031,
        names: ("iiwa_link_7".into(), "bin#0".into()),
        points: Some((Vector3::new(0.3, 0.0, 0.5), Vector3::new(0.4, 0.0, 0.4))),
    };
    let scene = MarkerScene {
        frame: "base",
        stamp: Time::default(),
        trace: &trace,
        obstacles: &obstacles,
        closest: Some(&closest),
    };
    let m = markers(&scene).markers;
    assert_eq!(m[0].action, marker::DELETEALL);
    assert!(m.iter().all(|x| x.header.frame_id == "base"));
    let trace_m = m.iter().find(|x| x.ns == "trace").expect("trace");
    assert_eq!((trace_m.kind, trace_m.points.len(), trace_m.colors.len()), (marker::LINE_STRIP, 2, 2));
    assert_ne!(trace_m.colors[0], trace_m.colors[1], "segments in different colours");
    let bin = m.iter().find(|x| x.text == "bin#0").expect("bin");
    assert_eq!((bin.kind, bin.ns.as_str()), (marker::CUBE, "obstacles (closest)"));
    assert_eq!((bin.scale.x, bin.scale.y, bin.scale.z), (0.2, 0.3, 0.4));
    assert_eq!(bin.pose.position, Point { x: 0.5, y: 0.0, z: 0.2 });
    let ball = m.iter().find(|x| x.text == "ball#0").expect("ball");
    assert_eq!((ball.kind, ball.ns.as_str(), ball.scale.x), (marker::SPHERE, "obstacles", 0.2));
    let rock = m.iter().find(|x| x.text == "rock#0").expect("rock");
    assert_eq!((rock.kind, rock.points.len()), (marker::TRIANGLE_LIST, 12), "a tetrahedron's 4 triangles");
    let line = m.iter().find(|x| x.ns == "closest" && x.kind == marker::LINE_LIST).expect("line");
    assert_eq!(line.points, [Point { x: 0.3, y: 0.0, z: 0.5 }, Point { x: 0.4, y: 0.0, z: 0.4 }]);
    let text = m.iter().find(|x| x.kind == marker::TEXT_VIEW_FACING).expect("text");
    assert!(text.text.starts_with("0.031 m"), "{}", text.text);
}
