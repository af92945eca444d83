//! The joints a plan is made for, from a URDF (as it arrives on `/robot_description`):
//! names in file order, position, velocity and acceleration limits.

use thiserror::Error;

/// The movable joints of a robot and their limits (rad or m; per s, per s²).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// Joint names, in the URDF's order.
    pub names: Vec<String>,
    /// Lower position limits (−∞ for continuous joints).
    pub lower: Vec<f64>,
    /// Upper position limits (+∞ for continuous joints).
    pub upper: Vec<f64>,
    /// Velocity limits (> 0).
    pub velocity: Vec<f64>,
    /// Acceleration limits (> 0; from `acceleration` / `drake:acceleration` attributes of
    /// `<limit>`, +∞ where the URDF has none).
    pub acceleration: Vec<f64>,
}

/// Why a URDF cannot give joint limits.
#[derive(Debug, Error, PartialEq)]
pub enum JointsError {
    /// Not a URDF.
    #[error("robot_description: not a URDF: {0}")]
    Parse(String),
    /// No movable joint.
    #[error("robot_description: no revolute, continuous or prismatic joint")]
    NoJoints,
    /// A joint kind the planner does not handle yet.
    #[error("robot_description: joint `{name}` is {kind}, which is not supported yet")]
    Unsupported {
        /// Joint name.
        name: String,
        /// Its kind.
        kind: String,
    },
    /// The robot model refused the URDF (loop, missing link, bad geometry, mimic joint, …).
    #[error("robot_description: {0}")]
    Model(String),
    /// A missing or invalid limit.
    #[error("robot_description: joint `{name}`: {why}")]
    BadLimit {
        /// Joint name.
        name: String,
        /// What is wrong.
        why: String,
    },
}

impl JointLimits {
    /// Index of joint `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when there is no joint.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Replaces infinite acceleration limits by `default` (per joint, by name; the URDF
    /// standard has no acceleration limit).
    pub fn with_accelerations(mut self, by_name: &[(String, f64)]) -> Self {
        for (name, a) in by_name {
            if let Some(i) = self.index(name) {
                self.acceleration[i] = *a;
            }
        }
        self
    }
}

/// The movable joints of the URDF `text`, read by the robot model
/// ([`RobotModel`](crate::robot::RobotModel)). The node plans only for revolute, continuous and
/// prismatic joints with a velocity limit: planar and floating joints are refused here.
pub fn joint_limits_from_urdf(text: &str) -> Result<JointLimits, JointsError> {
    use crate::robot::{JointKind, RobotError, RobotModel};
    let model = RobotModel::from_urdf_str(text).map_err(|e| match e {
        RobotError::Urdf(m) => JointsError::Parse(m),
        RobotError::BadLimit { joint, why } => JointsError::BadLimit { name: joint, why },
        other => JointsError::Model(other.to_string()),
    })?;
    let mut out = JointLimits {
        names: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
        velocity: Vec::new(),
        acceleration: Vec::new(),
    };
    for j in &model.joints {
        if matches!(j.kind, JointKind::Planar | JointKind::Floating) {
            return Err(JointsError::Unsupported { name: j.name.clone(), kind: format!("{:?}", j.kind) });
        }
    }
    for c in &model.coordinates {
        let bad = |why: String| JointsError::BadLimit { name: c.name.clone(), why };
        if !c.continuous && c.lower >= c.upper {
            return Err(bad(format!("position limits [{}, {}] are not an interval", c.lower, c.upper)));
        }
        if !c.velocity.is_finite() {
            return Err(bad("velocity limit is missing or not > 0 (must be finite and > 0)".into()));
        }
        out.names.push(c.name.clone());
        out.lower.push(c.lower);
        out.upper.push(c.upper);
        out.velocity.push(c.velocity);
        out.acceleration.push(c.acceleration);
    }
    if out.is_empty() {
        return Err(JointsError::NoJoints);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"<robot name="arm">
      <link name="base"/><link name="a"/><link name="b"/><link name="tool"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
        <limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
        <limit lower="0" upper="0.5" velocity="0.3" effort="1"/></joint>
      <joint name="fixed" type="fixed"><parent link="b"/><child link="tool"/></joint>
    </robot>"#;

    #[test]
    fn reads_movable_joints_in_order_with_limits() {
        let l = joint_limits_from_urdf(ARM).expect("parses");
        assert_eq!(l.names, ["j1", "j2"]);
        assert_eq!((l.lower[1], l.upper[1], l.velocity[1]), (0.0, 0.5, 0.3));
        assert!(l.acceleration.iter().all(|a| a.is_infinite()));
        let l = l.with_accelerations(&[("j2".into(), 4.0)]);
        assert_eq!(l.acceleration[1], 4.0);
    }

    #[test]
    fn bad_urdfs_give_specific_errors() {
        assert!(matches!(joint_limits_from_urdf("<robot"), Err(JointsError::Parse(_))));
        let none = r#"<robot name="r"><link name="a"/></robot>"#;
        assert_eq!(joint_limits_from_urdf(none), Err(JointsError::NoJoints));
        let bad = ARM.replace(r#"velocity="2""#, r#"velocity="0""#);
        assert!(
            matches!(joint_limits_from_urdf(&bad), Err(JointsError::BadLimit { name, .. }) if name == "j1")
        );
        let swapped = ARM.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
        assert!(matches!(joint_limits_from_urdf(&swapped), Err(JointsError::BadLimit { .. })));
        let floating = ARM.replace(r#"type="prismatic""#, r#"type="floating""#);
        assert!(matches!(joint_limits_from_urdf(&floating), Err(JointsError::Unsupported { .. })));
    }

    #[test]
    fn reads_the_bundled_iiwa() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/iiwa14.urdf"))
            .expect("bundled urdf");
        let l = joint_limits_from_urdf(&text).expect("iiwa parses");
        assert_eq!(l.len(), 7);
        assert_eq!(l.names[0], "iiwa_joint_1");
        assert!((l.velocity[0] - 1.4835298641951802).abs() < 1e-15);
        assert!((l.upper[1] - 2.09439510239).abs() < 1e-12);
        // urdf-rs reads Drake's `drake:acceleration` attribute as the acceleration limit.
        assert_eq!(l.acceleration, [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]);
    }
}
