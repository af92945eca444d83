//! Errors of the robot model, its scene and its queries: each names the element and the value.

use thiserror::Error;

/// Why a URDF, a scene or a query was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RobotError {
    /// The URDF is not well-formed XML or does not follow the URDF schema.
    #[error("URDF: {0}")]
    Urdf(String),
    /// A joint names a link the URDF does not define.
    #[error("URDF joint '{joint}': {role} link '{link}' is not defined")]
    MissingLink {
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link is the child of two joints, or the joints form a loop.
    #[error("URDF: link '{link}' {why} (a URDF describes a tree)")]
    NotATree {
        /// The link.
        link: String,
        /// What is wrong.
        why: String,
    },
    /// A joint this model cannot represent.
    #[error("URDF joint '{joint}': {why}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// What is unsupported.
        why: String,
    },
    /// A joint's position limits are not a finite interval.
    #[error("URDF joint '{joint}' limit: {why}")]
    BadLimit {
        /// The joint.
        joint: String,
        /// What is wrong, with the values.
        why: String,
    },
    /// A non-finite or out-of-range number.
    #[error("{field}: {value} {why}")]
    BadNumber {
        /// Where (e.g. `joint 'j1' origin xyz[0]`).
        field: String,
        /// The value as read.
        value: String,
        /// Why it is refused.
        why: String,
    },
    /// A collision geometry that cannot be used.
    #[error("{owner}: {why}")]
    BadGeometry {
        /// The link, attachment or obstacle.
        owner: String,
        /// What is wrong.
        why: String,
    },
    /// A name (link, joint, frame, obstacle) that the model does not know.
    #[error("unknown {kind} '{name}'{hint}")]
    UnknownName {
        /// "link", "joint", "frame", …
        kind: &'static str,
        /// The name.
        name: String,
        /// Known names, or empty.
        hint: String,
    },
    /// A configuration of the wrong size or with non-finite entries.
    #[error("configuration: {0}")]
    BadConfiguration(String),
    /// A scene file that cannot be used.
    #[error("scene: {0}")]
    Scene(String),
}

impl RobotError {
    /// An unknown-name error listing up to 12 known names.
    pub fn unknown<'a>(kind: &'static str, name: &str, known: impl Iterator<Item = &'a str>) -> Self {
        let known: Vec<&str> = known.collect();
        let hint = if known.is_empty() {
            String::new()
        } else {
            let more = if known.len() > 12 { ", …" } else { "" };
            format!(" (known: {}{more})", known[..known.len().min(12)].join(", "))
        };
        RobotError::UnknownName { kind, name: name.to_string(), hint }
    }
}

/// `Ok(v)` if `v` is finite, else a [`RobotError::BadNumber`] for `field`.
pub fn finite(field: impl FnOnce() -> String, v: f64) -> Result<f64, RobotError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RobotError::BadNumber { field: field(), value: v.to_string(), why: "must be finite".into() })
    }
}
