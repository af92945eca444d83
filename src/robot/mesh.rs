//! Mesh collision geometry: file names resolved (`package://pkg/rel`, `file:///abs`, plain
//! paths) against configurable roots, STL (binary or ASCII) and OBJ vertices read, used as
//! their convex hull.

use super::error::RobotError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where mesh files are looked up.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshResolver {
    /// `package://NAME/…` → this directory.
    pub packages: BTreeMap<String, PathBuf>,
    /// Searched in order for relative paths and for `package://NAME/rel` as `ROOT/NAME/rel`
    /// and `ROOT/rel` (e.g. the URDF's directory, a workspace `share/`).
    pub roots: Vec<PathBuf>,
}

impl MeshResolver {
    /// The existing file `filename` refers to.
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, RobotError> {
        let mut tried = Vec::new();
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(rest) = filename.strip_prefix("package://") {
            let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some(dir) = self.packages.get(pkg) {
                candidates.push(dir.join(rel));
            }
            for r in &self.roots {
                candidates.push(r.join(pkg).join(rel));
                candidates.push(r.join(rel));
            }
        } else if let Some(abs) = filename.strip_prefix("file://") {
            candidates.push(PathBuf::from(abs));
        } else if Path::new(filename).is_absolute() {
            candidates.push(PathBuf::from(filename));
        } else {
            candidates.extend(self.roots.iter().map(|r| r.join(filename)));
        }
        for c in candidates {
            if c.is_file() {
                return Ok(c);
            }
            tried.push(c.display().to_string());
        }
        Err(RobotError::BadGeometry {
            owner: format!("mesh '{filename}'"),
            why: if tried.is_empty() {
                "no mesh root or package directory is configured to look it up".into()
            } else {
                format!("not found (tried {})", tried.join(", "))
            },
        })
    }
}

/// The vertices (m, scaled) of the STL or OBJ file at `path`.
pub fn read_vertices(path: &Path, scale: [f64; 3]) -> Result<Vec<[f64; 3]>, RobotError> {
    let bad = |why: String| RobotError::BadGeometry { owner: format!("mesh {}", path.display()), why };
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let points = match ext.as_str() {
        "stl" => stl_vertices(&bytes).map_err(bad)?,
        "obj" => text_vertices(&bytes, "v").map_err(bad)?,
        other => return Err(bad(format!("format '.{other}' is not supported (use STL or OBJ)"))),
    };
    if points.len() < 4 {
        return Err(bad(format!("has {} vertices; a solid needs at least 4", points.len())));
    }
    Ok(points.into_iter().map(|p| [p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]]).collect())
}

fn stl_vertices(bytes: &[u8]) -> Result<Vec<[f64; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                for v in 0..3 {
                    let mut p = [0.0; 3];
                    for (k, pk) in p.iter_mut().enumerate() {
                        let o = base + 12 * v + 4 * k;
                        *pk = f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
                    }
                    out.push(p);
                }
            }
            return finite_points(out);
        }
    }
    text_vertices(bytes, "vertex")
}

/// Points of the lines `KEY x y z` of a text file.
fn text_vertices(bytes: &[u8], key: &str) -> Result<Vec<[f64; 3]>, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "is neither binary STL nor text".to_string())?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() != Some(key) {
            continue;
        }
        let mut p = [0.0; 3];
        for pk in &mut p {
            *pk = it
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("line {}: '{line}' is not '{key} x y z'", i + 1))?;
        }
        out.push(p);
    }
    finite_points(out)
}

fn finite_points(p: Vec<[f64; 3]>) -> Result<Vec<[f64; 3]>, String> {
    match p.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
        Some(i) => Err(format!("vertex {i} is not finite")),
        None => Ok(p),
    }
}
