//! The scene file (`gcs-planner/scene@1`, JSON or YAML): static obstacles with world poses,
//! bodies attached to robot links (a gripper, a held object), named frames on links for
//! task-space constraints, and pairs allowed to collide.
//!
//! ```json
//! { "format": "gcs-planner/scene@1",
//!   "obstacles": [ { "name": "table", "shape": { "box": { "size": [1.0, 0.6, 0.05] } },
//!                    "pose": { "xyz": [0.4, 0, -0.025], "rpy": [0, 0, 0] } } ],
//!   "attachments": [ { "name": "gripper", "link": "iiwa_link_7",
//!                      "shapes": [ { "name": "palm", "shape": { "sphere": { "radius": 0.05 } },
//!                                    "pose": { "xyz": [0, 0, 0.1] } } ],
//!                      "allowed_collisions": ["iiwa_link_7"] } ],
//!   "frames": { "tool": { "link": "iiwa_link_7", "pose": { "xyz": [0, 0, 0.2] } } },
//!   "allowed_collisions": [["iiwa_link_0", "table"]] }
//! ```
//! Shapes: `box {size}` (full sides, m), `sphere {radius}`, `cylinder {radius, length}` and
//! `capsule {radius, length}` along z, `mesh {filename, scale}` (convex hull). A pose is `xyz`
//! (m) with either `rpy` (rad, R = Rz·Ry·Rx) or `R` (row-major rotation matrix); default
//! identity. Unknown keys are errors.

use super::error::RobotError;
use super::model::{pose_xyz_rpy, ShapeSpec};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The format tag of scene files.
pub const SCENE_FORMAT: &str = "gcs-planner/scene@1";

/// A pose as written in a scene file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseFile {
    /// Position (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Fixed-axis roll, pitch, yaw (rad).
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    /// Rotation matrix, row-major.
    #[serde(default, rename = "R")]
    pub r: Option<[[f64; 3]; 3]>,
}

impl PoseFile {
    /// The pose, checked (finite; `R` orthonormal with determinant 1 to 1e-6; not both).
    pub fn to_isometry(&self, owner: &str) -> Result<Isometry3<f64>, RobotError> {
        let bad = |why: String| RobotError::Scene(format!("{owner}: pose {why}"));
        if self
            .xyz
            .iter()
            .chain(self.rpy.iter().flatten())
            .chain(self.r.iter().flatten().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(bad(format!("has a non-finite value ({self:?})")));
        }
        match (&self.rpy, &self.r) {
            (Some(_), Some(_)) => Err(bad("gives both rpy and R; give one".into())),
            (None, Some(r)) => {
                let m = Matrix3::from_fn(|i, j| r[i][j]);
                let err = (m.transpose() * m - Matrix3::identity()).amax();
                if err > 1e-6 || m.determinant() < 0.0 {
                    return Err(bad(format!(
                        "R is not a rotation (|RᵀR − I| = {err:.1e}, det {:.3})",
                        m.determinant()
                    )));
                }
                let rot = Rotation3::from_matrix_unchecked(m);
                Ok(Isometry3::from_parts(
                    Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
                    UnitQuaternion::from_rotation_matrix(&rot),
                ))
            }
            (rpy, None) => Ok(pose_xyz_rpy(&self.xyz, &rpy.unwrap_or([0.0; 3]))),
        }
    }
}

/// A named shape with a pose (in the world for obstacles, in the link for attachments).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeEntry {
    /// Unique name.
    pub name: String,
    /// The shape.
    pub shape: ShapeSpec,
    /// Its pose.
    #[serde(default)]
    pub pose: PoseFile,
}

/// A body welded to a robot link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttachmentFile {
    /// Unique body name.
    pub name: String,
    /// The link it is welded to.
    pub link: String,
    /// Its shapes, posed in the link frame.
    pub shapes: Vec<ShapeEntry>,
    /// Links, attachments or obstacles it may touch (its own link always may).
    #[serde(default)]
    pub allowed_collisions: Vec<String>,
}

/// A named frame on a link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFile {
    /// The link.
    pub link: String,
    /// The frame's pose in the link.
    #[serde(default)]
    pub pose: PoseFile,
}

/// A scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Must be [`SCENE_FORMAT`].
    pub format: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Static obstacles, posed in the world (the robot's root link frame).
    #[serde(default)]
    pub obstacles: Vec<ShapeEntry>,
    /// Bodies welded to links.
    #[serde(default)]
    pub attachments: Vec<AttachmentFile>,
    /// Named frames on links.
    #[serde(default)]
    pub frames: BTreeMap<String, FrameFile>,
    /// Pairs of bodies (links, attachments, obstacles) that are not checked.
    #[serde(default)]
    pub allowed_collisions: Vec<[String; 2]>,
}

impl SceneFile {
    /// Parses a scene from JSON or YAML text (`what` names the source in errors).
    pub fn parse(text: &str, what: &str) -> Result<Self, RobotError> {
        let trimmed = text.trim_start();
        let scene: SceneFile = if trimmed.starts_with('{') {
            let de = &mut serde_json::Deserializer::from_str(text);
            serde_path_to_error::deserialize(de)
                .map_err(|e| RobotError::Scene(format!("{what}: {} at {}", e.inner(), e.path())))?
        } else {
            let de = serde_yaml_ng::Deserializer::from_str(text);
            serde_path_to_error::deserialize(de)
                .map_err(|e| RobotError::Scene(format!("{what}: {} at {}", e.inner(), e.path())))?
        };
        if scene.format != SCENE_FORMAT {
            return Err(RobotError::Scene(format!(
                "{what}: format '{}' is not '{SCENE_FORMAT}'",
                scene.format
            )));
        }
        Ok(scene)
    }

    /// Reads a scene file.
    pub fn read(path: &Path) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| RobotError::Scene(format!("cannot read {}: {e}", path.display())))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// An empty scene.
    pub fn empty() -> Self {
        SceneFile {
            format: SCENE_FORMAT.into(),
            description: None,
            obstacles: Vec::new(),
            attachments: Vec::new(),
            frames: BTreeMap::new(),
            allowed_collisions: Vec::new(),
        }
    }
}
