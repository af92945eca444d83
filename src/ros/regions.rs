//! Region files the node loads: named H-polytopes `{q : A q ≤ b}` in a joint order
//! (the format of `config/iiwa_regions.json`).

use super::files::{read_json, FileError};
use crate::geometry::{ConvexSet, HPolytope};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::path::Path;

/// Named convex regions in the joint space of `joint_order` (rad or m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RegionSet {
    /// Joint order of the coordinates.
    pub joint_order: Vec<String>,
    /// Region names.
    pub names: Vec<String>,
    /// The regions.
    pub regions: Vec<ConvexSet>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRegion {
    name: String,
    #[serde(default)]
    num_halfspaces: Option<usize>,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // provenance keys: accepted (unknown keys are not), not used
struct File {
    #[serde(default)]
    source: Option<String>,
    #[serde(default)]
    license: Option<String>,
    #[serde(default)]
    description: Option<String>,
    dimension: usize,
    joint_order: Vec<String>,
    regions: Vec<FileRegion>,
}

/// Reads and validates a region file: dimensions agree, every number is finite, every
/// region is a non-empty bounded polytope.
pub fn read_region_file(path: &Path) -> Result<RegionSet, FileError> {
    let f: File = read_json(path)?;
    let bad = |field: String, why: String| FileError::invalid(path, field, why);
    let n = f.dimension;
    if f.joint_order.len() != n {
        return Err(bad("joint_order".into(), format!("{} names for dimension {n}", f.joint_order.len())));
    }
    if f.regions.is_empty() {
        return Err(bad("regions".into(), "no region".into()));
    }
    let mut out = RegionSet { joint_order: f.joint_order, names: Vec::new(), regions: Vec::new() };
    for (k, r) in f.regions.into_iter().enumerate() {
        let at = |s: &str| format!("regions[{k}]{s}");
        if r.a.len() != r.b.len() || r.num_halfspaces.is_some_and(|m| m != r.b.len()) {
            return Err(bad(at(".A"), format!("{} rows for {} entries of b", r.a.len(), r.b.len())));
        }
        if let Some(i) = r.a.iter().position(|row| row.len() != n) {
            return Err(bad(at(&format!(".A[{i}]")), format!("{} columns for dimension {n}", r.a[i].len())));
        }
        let a = DMatrix::from_fn(r.a.len(), n, |i, j| r.a[i][j]);
        let h = HPolytope::new(a, DVector::from_vec(r.b)).map_err(|e| bad(at(""), e.to_string()))?;
        match h.is_bounded() {
            Ok(true) => {}
            Ok(false) => return Err(bad(at(""), "unbounded".into())),
            Err(e) => return Err(bad(at(""), e.to_string())),
        }
        if h.is_empty().unwrap_or(true) {
            return Err(bad(at(""), "empty".into()));
        }
        out.names.push(r.name);
        out.regions.push(ConvexSet::HPolytope(h));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_bundled_iiwa_regions() {
        let r = read_region_file(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/config/iiwa_regions.json")))
            .expect("bundled regions");
        assert_eq!(r.names, ["TS", "CS", "BS", "LB", "RB", "C", "L", "R", "AS"]);
        assert_eq!(r.joint_order.len(), 7);
    }

    #[test]
    fn bad_files_name_the_field() {
        let dir = std::env::temp_dir().join(format!("gcs-regions-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let write = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).expect("write");
            p
        };
        let base = r#"{"dimension": 1, "joint_order": ["j"], "regions": [{"name": "a", "A": [[1], [-1]], "b": [1, 1]}]}"#;
        assert!(read_region_file(&write("ok.json", base)).is_ok());
        let e = read_region_file(&write("cols.json", &base.replace("[[1], [-1]]", "[[1, 0], [-1]]")))
            .unwrap_err();
        assert!(e.to_string().contains("regions[0].A[0]"), "{e}");
        let e = read_region_file(&write("unb.json", &base.replace("[[1], [-1]]", "[[1], [1]]"))).unwrap_err();
        assert!(e.to_string().contains("unbounded"), "{e}");
        let e = read_region_file(&write("key.json", &base.replace("\"b\"", "\"c\""))).unwrap_err();
        assert!(e.to_string().contains("regions[0]"), "{e}");
        let e = read_region_file(&dir.join("missing.json")).unwrap_err();
        assert!(matches!(e, FileError::Read { .. }));
        std::fs::remove_dir_all(&dir).ok();
    }
}
