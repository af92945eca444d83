//! The region build configuration (YAML or JSON; unknown keys are errors; relative paths
//! are relative to the file's directory). Example: `config/iiwa_regions_build.yaml`.
//!
//! ```yaml
//! urdf: ../urdf/iiwa14.urdf          # the robot
//! scene: iiwa_scene.json             # static scene (gcs-planner/scene@1); optional
//! mesh_roots: []                     # extra mesh directories; optional
//! packages: {}                       # package://NAME → directory; optional
//! bounds: {base/x: [-1, 3]}          # replace these coordinates' limits (m or rad); optional
//! seeds:                             # hand seeds, in order (rad or m)
//!   - {name: AS, q: [0, 0.47, 0, -0.67, 0, 0.43, 1.57]}
//! iris: {epsilon: 0.01, delta: 0.05} # IrisZoSettings; every key optional
//! coverage: {target: 0.7}            # CoverageSettings; every key optional
//! min_overlap: 0.001                 # rad; adjacency threshold
//! cache: iiwa_regions.cache.json     # default: <config name>.cache.json beside the file
//! ```

use super::iris::IrisZoSettings;
use super::sampling::mix_seed;
use super::seeding::CoverageSettings;
use super::{CollisionChecker, RegionError};
use crate::robot::{MeshResolver, RobotModel, RobotScene, SceneFile, ShapeSpec};
use nalgebra::DVector;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A named hand seed.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedSeed {
    /// Its name (becomes the region's name).
    pub name: String,
    /// The configuration (rad or m), in the robot's coordinate order.
    pub q: Vec<f64>,
}

fn default_overlap() -> f64 {
    super::graph::DEFAULT_MIN_OVERLAP
}

/// The build configuration, paths resolved.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildConfig {
    /// The robot's URDF.
    pub urdf: PathBuf,
    /// The static scene; none: the robot alone.
    #[serde(default)]
    pub scene: Option<PathBuf>,
    /// Extra directories searched for meshes (the URDF's own is always searched).
    #[serde(default)]
    pub mesh_roots: Vec<PathBuf>,
    /// Where `package://NAME/` points.
    #[serde(default)]
    pub packages: BTreeMap<String, PathBuf>,
    /// Limits `[lower, upper]` (rad or m) that replace the URDF's for the named coordinates:
    /// the region box of a planar or floating base, whose URDF joint has none.
    #[serde(default)]
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Hand seeds.
    #[serde(default)]
    pub seeds: Vec<NamedSeed>,
    /// IRIS-ZO settings.
    #[serde(default)]
    pub iris: IrisZoSettings,
    /// Automatic seeding.
    #[serde(default)]
    pub coverage: CoverageSettings,
    /// Minimum overlap of adjacent regions (Chebyshev radius of the intersection, rad or m).
    #[serde(default = "default_overlap")]
    pub min_overlap: f64,
    /// The cache file.
    #[serde(default)]
    pub cache: Option<PathBuf>,
    /// The file it was read from (set by [`BuildConfig::read`]).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

/// The robot of a configuration and the fingerprint of everything its collisions depend on.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    /// The robot in its scene (a [`CollisionChecker`]).
    pub scene: RobotScene,
    /// FNV-1a 64 of the URDF text, the scene text and every collision mesh file.
    pub fingerprint: u64,
}

/// FNV-1a 64 (stable across platforms and Rust versions, unlike std's `DefaultHasher`).
pub fn fnv1a64(state: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(state, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3))
}

/// The FNV-1a 64 offset basis.
pub const FNV_OFFSET: u64 = 0xCBF2_9CE4_8422_2325;

/// Feeds `bytes` with its length in front (so that field boundaries are unambiguous).
pub(crate) fn feed(h: u64, bytes: &[u8]) -> u64 {
    fnv1a64(fnv1a64(h, &(bytes.len() as u64).to_le_bytes()), bytes)
}

impl BuildConfig {
    /// Reads, resolves relative paths against the file's directory and checks ranges.
    pub fn read(path: &Path) -> Result<Self, RegionError> {
        let text = std::fs::read_to_string(path).map_err(|e| RegionError::io(path, e))?;
        let mut c = Self::parse(&text, path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let fix = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        fix(&mut c.urdf);
        c.scene.as_mut().map(fix);
        c.mesh_roots.iter_mut().for_each(fix);
        c.packages.values_mut().for_each(fix);
        c.cache.as_mut().map(fix);
        c.source = Some(path.to_path_buf());
        Ok(c)
    }

    /// Parses YAML or JSON text (paths as written) and checks ranges.
    pub fn parse(text: &str, path: &Path) -> Result<Self, RegionError> {
        let perr = |at: String, why: String| RegionError::Parse { path: path.to_path_buf(), at, why };
        let c: BuildConfig = serde_path_to_error::deserialize(serde_yaml_ng::Deserializer::from_str(text))
            .map_err(|e| perr(e.path().to_string(), e.inner().to_string()))?;
        c.iris.validate()?;
        c.coverage.validate()?;
        if !(c.min_overlap >= 0.0 && c.min_overlap.is_finite()) {
            return Err(RegionError::invalid("min_overlap", format!("{} is not ≥ 0", c.min_overlap)));
        }
        for (name, [lo, hi]) in &c.bounds {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(RegionError::invalid(
                    format!("bounds.{name}"),
                    format!("[{lo}, {hi}] is not a finite interval with lower < upper"),
                ));
            }
        }
        let mut names = std::collections::HashSet::new();
        for (i, s) in c.seeds.iter().enumerate() {
            if s.name.is_empty() || !names.insert(s.name.as_str()) {
                return Err(RegionError::invalid(
                    format!("seeds[{i}].name"),
                    format!("'{}' is empty or repeated", s.name),
                ));
            }
        }
        Ok(c)
    }

    /// The cache file: `cache`, else `<config stem>.cache.json` beside the configuration.
    pub fn cache_path(&self) -> PathBuf {
        self.cache.clone().unwrap_or_else(|| match &self.source {
            Some(p) => p.with_extension("cache.json"),
            None => PathBuf::from("regions.cache.json"),
        })
    }

    /// Loads the URDF and the scene and fingerprints them.
    pub fn load_robot(&self) -> Result<LoadedRobot, RegionError> {
        let urdf_text = std::fs::read_to_string(&self.urdf).map_err(|e| RegionError::io(&self.urdf, e))?;
        let mut model = RobotModel::from_urdf_str(&urdf_text)?;
        self.apply_bounds(&mut model)?;
        let (scene, scene_text) = match &self.scene {
            Some(p) => {
                let t = std::fs::read_to_string(p).map_err(|e| RegionError::io(p, e))?;
                (SceneFile::parse(&t, &p.display().to_string())?, t)
            }
            None => (SceneFile::empty(), String::new()),
        };
        let mut meshes = MeshResolver::default();
        if let Some(dir) = self.urdf.parent() {
            meshes.roots.push(dir.to_path_buf());
        }
        meshes.roots.extend(self.mesh_roots.iter().cloned());
        meshes.packages.extend(self.packages.clone());
        let mut h = feed(feed(FNV_OFFSET, urdf_text.as_bytes()), scene_text.as_bytes());
        let mesh_files = model
            .links
            .iter()
            .flat_map(|l| l.collisions.iter().map(|g| &g.shape))
            .chain(scene.obstacles.iter().map(|o| &o.shape))
            .chain(scene.attachments.iter().flat_map(|a| a.shapes.iter().map(|s| &s.shape)));
        for shape in mesh_files {
            if let ShapeSpec::Mesh { filename, .. } = shape {
                let p = meshes.resolve(filename)?;
                h = feed(h, &std::fs::read(&p).map_err(|e| RegionError::io(&p, e))?);
            }
        }
        let scene = RobotScene::new(model, &scene, &meshes)?;
        Ok(LoadedRobot { scene, fingerprint: h })
    }

    /// The hand seeds as configurations, checked against `checker`: length, finiteness,
    /// strictly inside the limits. Errors name `seeds.<name>`.
    pub fn seed_configurations(
        &self,
        checker: &dyn CollisionChecker,
    ) -> Result<Vec<(String, DVector<f64>)>, RegionError> {
        let (lb, ub) = checker.limits();
        let n = checker.dim();
        self.seeds
            .iter()
            .map(|s| {
                let field = format!("seeds.{}", s.name);
                if s.q.len() != n {
                    return Err(RegionError::invalid(
                        field,
                        format!("{} values for {n} coordinates", s.q.len()),
                    ));
                }
                if let Some(i) = (0..n).find(|&i| !(s.q[i] > lb[i] && s.q[i] < ub[i])) {
                    let c = checker.coordinate_names().get(i).cloned().unwrap_or_default();
                    return Err(RegionError::invalid(
                        field,
                        format!("{c} = {} is not strictly inside its limits [{}, {}]", s.q[i], lb[i], ub[i]),
                    ));
                }
                Ok((s.name.clone(), DVector::from_column_slice(&s.q)))
            })
            .collect()
    }

    /// The hash of what the regions depend on besides the robot: seeds and settings.
    /// Replaces the limits of the coordinates named in `bounds`; an unknown name is an error.
    fn apply_bounds(&self, model: &mut RobotModel) -> Result<(), RegionError> {
        for (name, &[lo, hi]) in &self.bounds {
            let c = model.coordinates.iter_mut().find(|c| &c.name == name).ok_or_else(|| {
                RegionError::invalid(format!("bounds.{name}"), "the robot has no coordinate of this name")
            })?;
            (c.lower, c.upper) = (lo, hi);
        }
        Ok(())
    }

    pub(crate) fn settings_hash(&self) -> u64 {
        let mut h = FNV_OFFSET;
        for (name, b) in &self.bounds {
            h = feed(h, name.as_bytes());
            h = b.iter().fold(h, |h, v| mix_seed(h, v.to_bits()));
        }
        for s in &self.seeds {
            h = feed(h, s.name.as_bytes());
            h = s.q.iter().fold(h, |h, v| mix_seed(h, v.to_bits()));
        }
        // serde_json writes fields in declaration order: a canonical form.
        h = feed(h, serde_json::to_string(&self.iris).unwrap_or_default().as_bytes());
        h = feed(h, serde_json::to_string(&self.coverage).unwrap_or_default().as_bytes());
        feed(h, &self.min_overlap.to_bits().to_le_bytes())
    }
}
