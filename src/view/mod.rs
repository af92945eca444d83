//! A 3-D page of a plan: one self-contained HTML file (three.js embedded, so that it opens from
//! the file system with no network) showing the robot's collision model posed along the
//! trajectory by the planner's own kinematics, the scene's obstacles, the tool point's trace, a
//! time slider with a play button, and the velocity and acceleration against their bounds. A
//! problem without a robot shows its curve and control points (the first three coordinates).
//! The page reads `#t=SECONDS` or `#t=end` from its address.

use crate::geometry::ConvexSet;
use crate::robot::{fk, PlacedShape, RobotModel, RobotScene};
use crate::trajopt::{Problem, Trajectory};
use nalgebra::{DVector, Isometry3, Vector3};
use serde::Serialize;

const PAGE: &str = include_str!("page.html");
const THREE: &str = include_str!("vendor/three.module.min.js");
const ORBIT: &str = include_str!("vendor/OrbitControls.js");

/// A triangle mesh (m): flat vertex coordinates and vertex indices, three per triangle.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Mesh {
    /// x, y, z of each vertex.
    pub v: Vec<f32>,
    /// Vertex indices.
    pub i: Vec<u32>,
}

/// A robot body: its mesh in its own frame and its world pose at every frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Colour (r, g, b, a in [0, 1]).
    pub color: [f32; 4],
    /// The mesh.
    pub mesh: Mesh,
    /// x, y, z, qx, qy, qz, qw per frame.
    pub poses: Vec<f32>,
}

/// A static obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Obstacle {
    /// Name.
    pub name: String,
    /// Colour.
    pub color: [f32; 4],
    /// The mesh in its frame.
    pub mesh: Mesh,
    /// x, y, z, qx, qy, qz, qw.
    pub pose: [f32; 7],
}

/// Velocity and acceleration over time, each coordinate divided by its bound.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Plots {
    /// Times (s).
    pub t: Vec<f32>,
    /// Per coordinate: velocity / bound.
    pub v: Vec<Vec<f32>>,
    /// Per coordinate: acceleration / bound.
    pub a: Vec<Vec<f32>>,
}

/// Everything the page draws.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ViewScene {
    /// Frame times (s), uniform.
    pub frames: Vec<f64>,
    /// Robot bodies.
    pub bodies: Vec<Body>,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The tool point at every frame (x, y, z).
    pub tool: Vec<f32>,
    /// The tool point's trace, densely (x, y, z per point).
    pub trace: Vec<f32>,
    /// Traces of more links' origins (x, y, z per point), such as a mobile base's.
    pub traces: Vec<Vec<f32>>,
    /// A curve without a robot (x, y, z per point).
    pub curve: Vec<f32>,
    /// Its control points.
    pub control: Vec<f32>,
    /// Radius of the marker at the tool point (m).
    pub marker_radius: f64,
    /// The time plots.
    pub plots: Plots,
    /// Still poses of the robot, drawn translucent: per pose, x, y, z, qx, qy, qz, qw of every
    /// body in the order of `bodies`.
    pub ghosts: Vec<Vec<f32>>,
}

fn mesh_of(shape: &PlacedShape) -> Mesh {
    let (v, i) = shape.triangles();
    Mesh {
        v: v.iter().flat_map(|p| [p.x as f32, p.y as f32, p.z as f32]).collect(),
        i: i.into_iter().flatten().collect(),
    }
}

fn pose7(x: &Isometry3<f64>) -> [f32; 7] {
    let (t, q) = (x.translation.vector, x.rotation);
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w].map(|v| v as f32)
}

fn push3(out: &mut Vec<f32>, p: &Vector3<f64>) {
    out.extend([p.x as f32, p.y as f32, p.z as f32]);
}

/// `n + 1` uniform times over the trajectory, about `per_s` a second (at least 2, at most 20,000).
fn times(traj: &Trajectory, per_s: f64) -> Vec<f64> {
    let (t0, t1) = (traj.start_time(), traj.end_time());
    let n = ((t1 - t0) * per_s).ceil().clamp(1.0, 20_000.0) as usize;
    (0..=n).map(|k| t0 + (t1 - t0) * k as f64 / n as f64).collect()
}

/// A coordinate's derivative over time, with its bound where the problem gives one.
type Series = Vec<(f64, Option<f64>)>;

/// The origin of `link` (world, m) and the segment it is on, along `traj` at about `per_s`
/// uniform times a second, both ends included.
pub fn link_positions(
    model: &RobotModel,
    link: usize,
    traj: &Trajectory,
    per_s: f64,
) -> Vec<(Vector3<f64>, usize)> {
    times(traj, per_s)
        .into_iter()
        .filter_map(|t| {
            let (segment, _) = traj.locate(t)?;
            let q = traj.position(t)?;
            Some((fk(model, q.as_slice()).link_poses[link].translation.vector, segment))
        })
        .collect()
}

/// The velocity and acceleration of `traj` over `ts`, divided by the bounds of each sample's
/// subgraph in `problem` (by the largest magnitude where a bound is missing).
pub fn plots(traj: &Trajectory, problem: &Problem, ts: &[f64]) -> Plots {
    let n = traj.dim();
    let mut out =
        Plots { t: ts.iter().map(|&t| t as f32).collect(), v: vec![Vec::new(); n], a: vec![Vec::new(); n] };
    // Per derivative (velocity, acceleration), per coordinate: (value, its bound if any).
    let mut raw: [Vec<Series>; 2] = [vec![Vec::new(); n], vec![Vec::new(); n]];
    for &t in ts {
        let Some((seg, _)) = traj.locate(t) else { continue };
        let sg = problem.subgraphs.get(traj.segments[seg].subgraph);
        for (k, series) in raw.iter_mut().enumerate() {
            let Some(d) = traj.derivative(k + 1, t) else { continue };
            let bounds = sg.and_then(|s| match k {
                0 => s.velocity_bounds.as_ref(),
                _ => s.derivative_bounds.iter().find(|b| b.order == 2).map(|b| &b.bounds),
            });
            for i in 0..n {
                let bound = bounds
                    .map(|b| if d[i] >= 0.0 { b.ub[i] } else { -b.lb[i] })
                    .filter(|b| b.is_finite() && *b > 0.0);
                series[i].push((d[i], bound));
            }
        }
    }
    for (k, series) in raw.iter().enumerate() {
        for (i, s) in series.iter().enumerate() {
            let scale = s.iter().fold(1e-12_f64, |m, (x, _)| m.max(x.abs()));
            let norm = s.iter().map(|&(x, b)| (x / b.unwrap_or(scale)) as f32).collect();
            if k == 0 {
                out.v[i] = norm;
            } else {
                out.a[i] = norm;
            }
        }
    }
    out
}

const ROBOT_COLOR: [f32; 4] = [0.93, 0.55, 0.16, 1.0];
const OBSTACLE_COLOR: [f32; 4] = [0.45, 0.5, 0.58, 0.55];

/// The scene of `traj` for the robot of `scene` (tool point: `tool_link`'s origin), with its
/// obstacles, `per_s` frames a second.
pub fn robot_view(
    scene: &RobotScene,
    traj: &Trajectory,
    problem: &Problem,
    tool_link: usize,
    per_s: f64,
) -> ViewScene {
    let frames = times(traj, per_s);
    let mut bodies: Vec<Body> = Vec::new();
    for b in &scene.bodies {
        for s in &b.shapes {
            bodies.push(Body {
                name: s.name.clone(),
                color: ROBOT_COLOR,
                mesh: mesh_of(s),
                poses: Vec::new(),
            });
        }
    }
    let mut tool = Vec::new();
    for &t in &frames {
        let Some(q) = traj.position(t) else { continue };
        let k = fk(&scene.model, q.as_slice());
        for (body, pose) in bodies.iter_mut().zip(shape_poses(scene, &k.link_poses)) {
            body.poses.extend(pose);
        }
        push3(&mut tool, &k.link_poses[tool_link].translation.vector);
    }
    let trace = link_trace(&scene.model, tool_link, traj);
    let obstacles = scene
        .obstacles
        .iter()
        .map(|o| Obstacle {
            name: o.name.clone(),
            color: OBSTACLE_COLOR,
            mesh: mesh_of(o),
            pose: pose7(&Isometry3::identity()),
        })
        .collect();
    let plots = plots(traj, problem, &frames);
    ViewScene { frames, bodies, obstacles, tool, trace, marker_radius: 0.02, plots, ..ViewScene::default() }
}

/// The dense trace of `link`'s origin along `traj` (x, y, z per point), for [`ViewScene::traces`].
pub fn link_trace(model: &RobotModel, link: usize, traj: &Trajectory) -> Vec<f32> {
    let mut out = Vec::new();
    for (p, _) in link_positions(model, link, traj, 200.0) {
        push3(&mut out, &p);
    }
    out
}

/// The poses of `scene`'s bodies at each configuration of `configs`, for [`ViewScene::ghosts`].
pub fn ghost_poses(scene: &RobotScene, configs: &[DVector<f64>]) -> Vec<Vec<f32>> {
    configs
        .iter()
        .map(|q| shape_poses(scene, &fk(&scene.model, q.as_slice()).link_poses).flatten().collect())
        .collect()
}

/// The pose of every shape of `scene`'s bodies (in the order of [`ViewScene::bodies`]), from
/// the links' world poses.
fn shape_poses<'a>(
    scene: &'a RobotScene,
    link_poses: &'a [Isometry3<f64>],
) -> impl Iterator<Item = [f32; 7]> + 'a {
    scene.bodies.iter().flat_map(move |b| b.shapes.iter().map(move |_| pose7(&link_poses[b.link])))
}

/// The Chebyshev centre of every region that `traj` passes through, in the order of the path,
/// each once (a region shared by several subgraphs too; points and empty regions are left out).
pub fn visited_region_centres(traj: &Trajectory, problem: &Problem) -> Vec<DVector<f64>> {
    let mut out: Vec<DVector<f64>> = Vec::new();
    for s in &traj.segments {
        let region = problem.subgraphs.get(s.subgraph).and_then(|g| g.regions.get(s.region));
        if let Some(Ok(Some((c, r)))) = region.map(ConvexSet::chebyshev_center) {
            if r > 0.0 && !out.iter().any(|o| (o - &c).amax() <= 1e-9) {
                out.push(c);
            }
        }
    }
    out
}

/// The first three coordinates of `q` (missing ones 0).
fn xyz(q: &[f64]) -> Vector3<f64> {
    Vector3::new(
        q.first().copied().unwrap_or(0.0),
        q.get(1).copied().unwrap_or(0.0),
        q.get(2).copied().unwrap_or(0.0),
    )
}

/// The scene of `traj` without a robot: its curve and control points in the first three
/// coordinates, and a marker moving along it.
pub fn curve_view(traj: &Trajectory, problem: &Problem, per_s: f64) -> ViewScene {
    let frames = times(traj, per_s);
    let mut view = ViewScene { marker_radius: 0.0, ..ViewScene::default() };
    for &t in &frames {
        if let Some(q) = traj.position(t) {
            push3(&mut view.tool, &xyz(q.as_slice()));
        }
    }
    for t in times(traj, 200.0) {
        if let Some(q) = traj.position(t) {
            push3(&mut view.curve, &xyz(q.as_slice()));
        }
    }
    for s in &traj.segments {
        for c in s.curve.control_points.column_iter() {
            push3(&mut view.control, &xyz(c.as_slice()));
        }
    }
    let extent = view.curve.chunks(3).fold(0.0_f32, |m, p| p.iter().fold(m, |m, v| m.max(v.abs())));
    view.marker_radius = (0.02 * extent.max(1e-3)) as f64;
    view.obstacles = box_regions(traj, problem);
    view.plots = plots(traj, problem, &frames);
    view.frames = frames;
    view
}

/// The problem's box regions (first three coordinates; a thin slab for 2-D ones), those the
/// trajectory passes through less transparent.
fn box_regions(traj: &Trajectory, problem: &Problem) -> Vec<Obstacle> {
    let used: std::collections::HashSet<(usize, usize)> =
        traj.segments.iter().map(|s| (s.subgraph, s.region)).collect();
    let mut out = Vec::new();
    for (g, sg) in problem.subgraphs.iter().enumerate() {
        for (r, region) in sg.regions.iter().enumerate() {
            let ConvexSet::Box(b) = region else { continue };
            let corner = |v: &nalgebra::DVector<f64>, hi: bool| {
                let z = if hi { 0.01 } else { -0.01 };
                [
                    v.get(0).copied().unwrap_or(0.0),
                    v.get(1).copied().unwrap_or(0.0),
                    v.get(2).copied().unwrap_or(z),
                ]
            };
            let (lo, hi) = (corner(&b.lb, false), corner(&b.ub, true));
            let v: Vec<f32> = (0..8)
                .flat_map(|k| [0, 1, 2].map(|d| if k >> d & 1 == 1 { hi[d] as f32 } else { lo[d] as f32 }))
                .collect();
            let i = vec![
                0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1,
                3, 5, 3, 7, 5,
            ];
            let alpha = if used.contains(&(g, r)) { 0.22 } else { 0.07 };
            out.push(Obstacle {
                name: format!("{}[{r}]", sg.name),
                color: [0.2, 0.45, 0.8, alpha],
                mesh: Mesh { v, i },
                pose: pose7(&Isometry3::identity()),
            });
        }
    }
    out
}

/// Standard base64 (RFC 4648, with padding), for the page's `data:` URLs.
pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], chunk.get(1).copied().unwrap_or(0), chunk.get(2).copied().unwrap_or(0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The page of `view`, titled `title`.
pub fn page(title: &str, view: &ViewScene) -> Result<String, serde_json::Error> {
    // `</` inside the JSON would end its script element.
    let scene = serde_json::to_string(view)?.replace("</", "<\\/");
    let title = title.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    Ok(PAGE
        .replace("__THREE__", &base64(THREE.as_bytes()))
        .replace("__ORBIT__", &base64(ORBIT.as_bytes()))
        .replace("__TITLE__", &title)
        .replace("__SCENE__", &scene))
}

#[cfg(test)]
mod tests;
