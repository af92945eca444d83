//! The robot's collision model (from the robot description and the configured scene's
//! attachments) and the collision objects reported on the topic, as the robot setup the
//! planner's minimum-distance constraints and the node's trajectory checks use.
//!
//! The configured scene's static obstacles are part of it only with `scene_obstacles`: regions
//! certified against them keep the robot clear (thesis 4.3.2: minimum-distance constraints are
//! for what the regions don't know); regions built here are only probabilistically free.

use super::config::{NodeConfig, ObstacleSettings};
use super::objects::{ObjectChange, ObjectError, ObjectFrames, WorldObjects};
use super::scene_msgs::CollisionObject;
use crate::robot::{MeshResolver, RobotModel, RobotScene, SceneFile};
use crate::trajopt::RobotSetup;
use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;

/// The minimum distance is planned to `PLAN_MARGIN · min_distance_m` at the samples.
pub const PLAN_MARGIN: f64 = 1.05;

/// The robot and the reported obstacles.
#[derive(Debug, Clone)]
pub struct CollisionWorld {
    model: RobotModel,
    scene: SceneFile,
    meshes: MeshResolver,
    reserved: HashSet<String>,
    frames: ObjectFrames,
    /// The reported objects.
    pub objects: WorldObjects,
    min_distance_m: f64,
    influence_m: f64,
    check_dt_s: f64,
}

/// Reads the configured scene file: attachments, frames and allowed collisions, and its
/// obstacles only with `keep_obstacles` (regions that are not certified against them).
pub fn node_scene(path: Option<&Path>, keep_obstacles: bool) -> Result<SceneFile, String> {
    let Some(path) = path else {
        return SceneFile::parse(r#"{"format": "gcs-planner/scene@1"}"#, "empty scene")
            .map_err(|e| e.to_string());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut scene = SceneFile::parse(&text, &path.display().to_string()).map_err(|e| e.to_string())?;
    if keep_obstacles {
        return Ok(scene);
    }
    let statics: HashSet<String> = scene.obstacles.drain(..).map(|o| o.name).collect();
    scene.allowed_collisions.retain(|[a, b]| !statics.contains(a) && !statics.contains(b));
    for a in &mut scene.attachments {
        a.allowed_collisions.retain(|n| !statics.contains(n));
    }
    Ok(scene)
}

impl CollisionWorld {
    /// The collision model of the URDF `text` (meshes looked up in `cfg.mesh_roots` and next
    /// to `cfg.robot_description_file`) with the attachments of `scene`; keeps `objects`.
    pub fn new(
        text: &str,
        scene: &SceneFile,
        cfg: &NodeConfig,
        objects: WorldObjects,
    ) -> Result<Self, String> {
        let model = RobotModel::from_urdf_str(text).map_err(|e| e.to_string())?;
        let mut meshes = MeshResolver::default();
        if let Some(dir) = cfg.robot_description_file.as_deref().and_then(Path::parent) {
            meshes.roots.push(dir.to_path_buf());
        }
        meshes.roots.extend(cfg.mesh_roots.iter().cloned());
        // Builds once to check the model and the attachments.
        let robot = RobotScene::new(model.clone(), scene, &meshes).map_err(|e| e.to_string())?;
        let reserved = robot
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .chain(model.links.iter().map(|l| l.name.clone()))
            .collect();
        let base = cfg.base_frame.clone().unwrap_or_else(|| model.links[model.root].name.clone());
        let frames = ObjectFrames { base, statics: cfg.static_transforms.clone() };
        let o = &cfg.obstacles;
        Ok(Self {
            model,
            scene: scene.clone(),
            meshes,
            reserved,
            frames,
            objects,
            min_distance_m: o.min_distance_m,
            influence_m: o.influence_m,
            check_dt_s: o.check_dt_s,
        })
    }

    /// Takes the minimum distance, influence and check period of `o`; whether they changed.
    pub fn retune(&mut self, o: &ObstacleSettings) -> bool {
        let next = (o.min_distance_m, o.influence_m, o.check_dt_s);
        let changed = next != (self.min_distance_m, self.influence_m, self.check_dt_s);
        (self.min_distance_m, self.influence_m, self.check_dt_s) = next;
        changed
    }

    /// Applies a collision object message (nothing changes on error).
    pub fn apply(&mut self, msg: &CollisionObject) -> Result<ObjectChange, ObjectError> {
        self.objects.apply(msg, &self.frames, &self.reserved, &self.meshes)
    }

    /// The base frame objects are posed in.
    pub fn base_frame(&self) -> &str {
        &self.frames.base
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// Every obstacle the robot is kept from: the reported objects' shapes (`id#k`) and the
    /// scene's obstacles when they are kept.
    pub fn obstacle_entries(&self) -> Vec<crate::robot::ShapeEntry> {
        let mut all = self.scene.obstacles.clone();
        all.extend(self.objects.obstacles());
        all
    }

    /// The pose of `frame` (the base frame or a static transform) in the base frame.
    pub fn to_base(&self, frame: &str) -> Option<nalgebra::Isometry3<f64>> {
        self.frames.to_base(frame)
    }

    /// The robot among the reported objects (and the scene's obstacles, when kept) with
    /// their minimum distance; `None` without any (the regions alone then).
    pub fn setup(&self) -> Result<Option<Arc<RobotSetup>>, String> {
        self.setup_of(true)
    }

    /// The robot among the scene's obstacles when they are kept, without the reported
    /// objects (what plans on regions that learned every object need rows to).
    pub fn static_setup(&self) -> Result<Option<Arc<RobotSetup>>, String> {
        self.setup_of(false)
    }

    /// The robot among the reported objects alone (no static obstacles) and the clearance
    /// regions keep from them (m): what carving regions checks.
    pub fn objects_scene(&self) -> Result<(RobotScene, f64), String> {
        let mut scene = self.scene.clone();
        scene.obstacles = self.objects.obstacles();
        let robot = RobotScene::new(self.model.clone(), &scene, &self.meshes).map_err(|e| e.to_string())?;
        Ok((robot, self.min_distance_m * PLAN_MARGIN))
    }

    fn setup_of(&self, objects: bool) -> Result<Option<Arc<RobotSetup>>, String> {
        if (!objects || self.objects.is_empty()) && self.scene.obstacles.is_empty() {
            return Ok(None);
        }
        let mut scene = self.scene.clone();
        if objects {
            scene.obstacles.extend(self.objects.obstacles());
        }
        let robot = RobotScene::new(self.model.clone(), &scene, &self.meshes).map_err(|e| e.to_string())?;
        Ok(Some(Arc::new(RobotSetup {
            // Planned to 5 % more at the samples, so that min_distance holds between them too
            // (the dense samples alone still leave small dips).
            min_distance: Some(self.min_distance_m * PLAN_MARGIN),
            influence_m: self.influence_m,
            check_dt_s: self.check_dt_s,
            // The node promises min_distance along the whole trajectory, not only at samples.
            dense_fraction: 1.0,
            ..RobotSetup::new(Arc::new(robot))
        })))
    }
}
