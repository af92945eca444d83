//! Collision bodies of a robot in a static scene (parry3d-f64): shapes per link and per
//! attached body, obstacles with world poses, the checked pairs (Drake's default filtering:
//! no link welded to the root against obstacles; no adjacent links, no bodies welded
//! together, URDF filter groups, the scene's allowed pairs), collision checks, signed
//! distances with witness points, and their gradients in q.
//!
//! Broad phase: every shape has a bounding sphere; a pair whose spheres are farther apart
//! than the query needs is never handed to parry.

use super::error::RobotError;
use super::kinematics::{fk, Kinematics};
use super::mesh::{read_vertices, MeshResolver};
use super::model::{JointKind, RobotModel, ShapeSpec};
use super::scene::SceneFile;
use nalgebra::{DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::SharedShape;
use std::collections::{BTreeMap, HashSet};

/// A shape of a body, posed in its link frame (or in the world, for obstacles).
#[derive(Clone)]
pub struct PlacedShape {
    /// Its name (e.g. `iiwa_link_3[1]`).
    pub name: String,
    shape: SharedShape,
    /// Pose of the parry shape in the parent frame (cylinders and capsules are turned so
    /// that their axis is the frame's z).
    local: Isometry3<f64>,
    /// Bounding sphere: centre in the parent frame, radius (m).
    center: Vector3<f64>,
    radius: f64,
}

impl PlacedShape {
    /// The shape's surface as triangles in its parent frame (m): vertices and index triples
    /// (round shapes are faceted; a shape parry cannot mesh gives none).
    pub fn triangles(&self) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let s = &self.shape;
        let (v, i) = if let Some(b) = s.as_ball() {
            b.to_trimesh(24, 16)
        } else if let Some(c) = s.as_cuboid() {
            c.to_trimesh()
        } else if let Some(c) = s.as_cylinder() {
            c.to_trimesh(32)
        } else if let Some(c) = s.as_capsule() {
            c.to_trimesh(24, 16)
        } else if let Some(c) = s.as_cone() {
            c.to_trimesh(32)
        } else if let Some(c) = s.as_convex_polyhedron() {
            c.to_trimesh()
        } else if let Some(m) = s.as_trimesh() {
            (m.vertices().to_vec(), m.indices().to_vec())
        } else {
            (Vec::new(), Vec::new())
        };
        let v = v.iter().map(|p| (self.local * Point3::new(p.x, p.y, p.z)).coords).collect();
        (v, i)
    }
}

/// A rigid collision body: a link, or a body attached (welded) to one.
#[derive(Clone)]
pub struct Body {
    /// Link name or attachment name.
    pub name: String,
    /// The link it moves with.
    pub link: usize,
    /// Its shapes.
    pub shapes: Vec<PlacedShape>,
}

/// A checked pair: `b` is an obstacle index for robot-scene pairs, a body index for self pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pair {
    /// Robot body.
    pub a: usize,
    /// Obstacle or second body.
    pub b: usize,
    /// True for robot-robot pairs.
    pub self_pair: bool,
}

/// The signed distance of one checked pair, with witness points when computed exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct PairDistance {
    /// The pair.
    pub pair: Pair,
    /// Signed distance (m; negative = penetration depth). A lower bound when `witness` is none.
    pub distance: f64,
    /// The closest shapes and points; none when the pair was farther than the query's cutoff
    /// by bounding spheres alone.
    pub witness: Option<Witness>,
}

/// The closest points of a pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Witness {
    /// Shape index in body `a`.
    pub shape_a: usize,
    /// Shape index in `b`.
    pub shape_b: usize,
    /// Point on `a` (world, m).
    pub point_a: Vector3<f64>,
    /// Point on `b` (world, m).
    pub point_b: Vector3<f64>,
    /// Unit normal from `a` towards `b` (world): moving `a` along it decreases the distance.
    pub normal: Vector3<f64>,
}

/// A robot with its collision bodies in a static scene.
#[derive(Clone)]
pub struct RobotScene {
    /// The kinematic model.
    pub model: RobotModel,
    /// Collision bodies: links with geometry, then attachments.
    pub bodies: Vec<Body>,
    /// Static obstacles (each one shape, posed in the world).
    pub obstacles: Vec<PlacedShape>,
    /// Named frames: link and pose in the link.
    pub frames: BTreeMap<String, (usize, Isometry3<f64>)>,
    /// Checked robot-scene pairs, then checked self pairs, in a fixed order.
    pub pairs: Vec<Pair>,
    /// Per obstacle: parry pose and bounding-sphere centre (they never move).
    obstacle_poses: Vec<(Pose, Vector3<f64>)>,
}

impl std::fmt::Debug for RobotScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotScene")
            .field("robot", &self.model.name)
            .field("bodies", &self.bodies.len())
            .field("obstacles", &self.obstacles.len())
            .field("pairs", &self.pairs.len())
            .finish()
    }
}

fn to_parry(x: &Isometry3<f64>) -> Pose {
    let t = &x.translation.vector;
    let q = x.rotation.quaternion();
    Pose::from_parts(Vector::new(t.x, t.y, t.z), Rotation::from_xyzw(q.i, q.j, q.k, q.w))
}

fn from_parry(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The parry shape of `spec` and the rotation that puts its axis on z.
fn build_shape(
    owner: &str,
    spec: &ShapeSpec,
    meshes: &MeshResolver,
) -> Result<(SharedShape, Isometry3<f64>), RobotError> {
    spec.validate(owner)?;
    let y_to_z = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    Ok(match spec {
        ShapeSpec::Box { size } => {
            (SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0), Isometry3::identity())
        }
        ShapeSpec::Sphere { radius } => (SharedShape::ball(*radius), Isometry3::identity()),
        ShapeSpec::Cylinder { radius, length } => (SharedShape::cylinder(length / 2.0, *radius), y_to_z),
        ShapeSpec::Capsule { radius, length } => {
            (SharedShape::capsule_z(length / 2.0, *radius), Isometry3::identity())
        }
        ShapeSpec::Cone { radius, length } => (SharedShape::cone(length / 2.0, *radius), y_to_z),
        ShapeSpec::Convex { points } => (convex_hull(owner, points, "the points")?, Isometry3::identity()),
        ShapeSpec::Mesh { filename, scale } => {
            let path = meshes.resolve(filename)?;
            let what = path.display().to_string();
            (convex_hull(owner, &read_vertices(&path, *scale)?, &what)?, Isometry3::identity())
        }
    })
}

/// The convex hull of `points` (of `what`), refused when it has no volume.
fn convex_hull(owner: &str, points: &[[f64; 3]], what: &str) -> Result<SharedShape, RobotError> {
    let points: Vec<Vector> = points.iter().map(|p| Vector::new(p[0], p[1], p[2])).collect();
    let degenerate = || RobotError::BadGeometry {
        owner: owner.to_string(),
        why: format!("the convex hull of {what} is degenerate (flat or a single point)"),
    };
    let hull = SharedShape::convex_hull(&points).ok_or_else(degenerate)?;
    // parry accepts coplanar points; a hull without volume cannot be checked.
    let extent = points.iter().fold(0.0_f64, |m, p| m.max(p.abs().max_element()));
    if hull.mass_properties(1.0).mass() <= 1e-12 * extent.powi(3).max(f64::MIN_POSITIVE) {
        return Err(degenerate());
    }
    Ok(hull)
}

/// Checks that `spec` makes a collision shape (dimensions, mesh file, a hull with volume)
/// without building a scene; `owner` names it in the error.
pub fn check_shape(owner: &str, spec: &ShapeSpec, meshes: &MeshResolver) -> Result<(), RobotError> {
    build_shape(owner, spec, meshes).map(|_| ())
}

fn place(
    name: String,
    owner: &str,
    spec: &ShapeSpec,
    pose: &Isometry3<f64>,
    meshes: &MeshResolver,
) -> Result<PlacedShape, RobotError> {
    let (shape, turn) = build_shape(owner, spec, meshes)?;
    let local = pose * turn;
    let bs = shape.compute_local_bounding_sphere();
    let center = (local * Point3::new(bs.center.x, bs.center.y, bs.center.z)).coords;
    Ok(PlacedShape { name, shape, local, center, radius: bs.radius })
}

/// One side of a pair: its shapes and their world poses and bounding-sphere centres.
type Side<'a> = (&'a [PlacedShape], &'a [(Pose, Vector3<f64>)]);

/// Signed distance (m), witness points on a and b (world), unit normal a → b.
type ShapeDistance = (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// World poses of every shape at one configuration.
pub struct Posed {
    /// Per body, per shape: parry pose and bounding-sphere centre (world).
    bodies: Vec<Vec<(Pose, Vector3<f64>)>>,
    /// The kinematics they came from.
    pub kinematics: Kinematics,
}

impl RobotScene {
    /// The robot `model` in `scene` (`meshes` resolves mesh files of both).
    pub fn new(model: RobotModel, scene: &SceneFile, meshes: &MeshResolver) -> Result<Self, RobotError> {
        let mut bodies = Vec::new();
        for (li, l) in model.links.iter().enumerate() {
            if l.collisions.is_empty() {
                continue;
            }
            let mut shapes = Vec::new();
            for (i, g) in l.collisions.iter().enumerate() {
                let owner = format!("link '{}' collision {i}", l.name);
                shapes.push(place(g.name.clone(), &owner, &g.shape, &g.origin, meshes)?);
            }
            bodies.push(Body { name: l.name.clone(), link: li, shapes });
        }
        let n_links = bodies.len();
        let mut names: HashSet<String> = model.links.iter().map(|l| l.name.clone()).collect();
        for a in &scene.attachments {
            let link = model.link(&a.link)?;
            if !names.insert(a.name.clone()) {
                return Err(RobotError::Scene(format!("attachment '{}': the name is already taken", a.name)));
            }
            if a.shapes.is_empty() {
                return Err(RobotError::Scene(format!("attachment '{}' has no shapes", a.name)));
            }
            let mut shapes = Vec::new();
            for s in &a.shapes {
                let owner = format!("attachment '{}' shape '{}'", a.name, s.name);
                shapes.push(place(s.name.clone(), &owner, &s.shape, &s.pose.to_isometry(&owner)?, meshes)?);
            }
            bodies.push(Body { name: a.name.clone(), link, shapes });
        }
        let mut obstacles = Vec::new();
        for o in &scene.obstacles {
            let owner = format!("obstacle '{}'", o.name);
            if !names.insert(o.name.clone()) {
                return Err(RobotError::Scene(format!("{owner}: the name is already taken")));
            }
            obstacles.push(place(o.name.clone(), &owner, &o.shape, &o.pose.to_isometry(&owner)?, meshes)?);
        }
        let mut frames = BTreeMap::new();
        for (name, f) in &scene.frames {
            let owner = format!("frame '{name}'");
            frames.insert(name.clone(), (model.link(&f.link)?, f.pose.to_isometry(&owner)?));
        }
        // Allowed pairs by name, both orders.
        let mut allowed: HashSet<(String, String)> = HashSet::new();
        let mut allow = |a: &str, b: &str| {
            allowed.insert((a.to_string(), b.to_string()));
            allowed.insert((b.to_string(), a.to_string()));
        };
        for [a, b] in &scene.allowed_collisions {
            for n in [a, b] {
                if !names.contains(n) {
                    return Err(RobotError::unknown(
                        "body in allowed_collisions",
                        n,
                        names.iter().map(|s| s.as_str()),
                    ));
                }
            }
            allow(a, b);
        }
        for a in &scene.attachments {
            allow(&a.name, &a.link);
            for other in &a.allowed_collisions {
                if !names.contains(other) {
                    return Err(RobotError::unknown(
                        "body in an attachment's allowed_collisions",
                        other,
                        names.iter().map(|s| s.as_str()),
                    ));
                }
                allow(&a.name, other);
            }
        }
        for g in &model.filter_groups {
            for ignored in &g.ignores {
                let Some(h) = model.filter_groups.iter().find(|h| &h.name == ignored) else {
                    return Err(RobotError::unknown(
                        "collision filter group",
                        ignored,
                        model.filter_groups.iter().map(|g| g.name.as_str()),
                    ));
                };
                for a in &g.members {
                    for b in &h.members {
                        allow(a, b);
                    }
                }
            }
        }
        let weld = weld_groups(&model);
        let mut adjacent = HashSet::new();
        for j in model.joints.iter().filter(|j| j.kind != JointKind::Fixed) {
            adjacent.insert((j.parent.min(j.child), j.parent.max(j.child)));
        }
        let mut pairs = Vec::new();
        for (a, body) in bodies.iter().enumerate() {
            if weld[body.link] == weld[model.root] {
                continue; // welded to the world, like the obstacles
            }
            for (b, o) in obstacles.iter().enumerate() {
                if !allowed.contains(&(body.name.clone(), o.name.clone())) {
                    pairs.push(Pair { a, b, self_pair: false });
                }
            }
        }
        for a in 0..bodies.len() {
            for b in a + 1..bodies.len() {
                let (la, lb) = (bodies[a].link, bodies[b].link);
                let both_links = a < n_links && b < n_links;
                if weld[la] == weld[lb]
                    || (both_links && adjacent.contains(&(la.min(lb), la.max(lb))))
                    || allowed.contains(&(bodies[a].name.clone(), bodies[b].name.clone()))
                {
                    continue;
                }
                pairs.push(Pair { a, b, self_pair: true });
            }
        }
        let obstacle_poses = obstacles.iter().map(|o| (to_parry(&o.local), o.center)).collect();
        Ok(RobotScene { model, bodies, obstacles, frames, pairs, obstacle_poses })
    }

    /// World poses of every shape at `q` (checked).
    pub fn pose(&self, q: &[f64]) -> Result<Posed, RobotError> {
        self.model.check_configuration(q)?;
        Ok(self.pose_unchecked(q))
    }

    /// [`Self::pose`] without checking `q`.
    pub fn pose_unchecked(&self, q: &[f64]) -> Posed {
        let kinematics = fk(&self.model, q);
        let bodies = self
            .bodies
            .iter()
            .map(|b| {
                let x = &kinematics.link_poses[b.link];
                b.shapes
                    .iter()
                    .map(|s| (to_parry(&(x * s.local)), (x * Point3::from(s.center)).coords))
                    .collect()
            })
            .collect();
        Posed { bodies, kinematics }
    }

    /// The two sides of `pair` at `posed`.
    fn sides<'a>(&'a self, posed: &'a Posed, p: &Pair) -> (Side<'a>, Side<'a>) {
        let a = (&self.bodies[p.a].shapes[..], &posed.bodies[p.a][..]);
        let b = if p.self_pair {
            (&self.bodies[p.b].shapes[..], &posed.bodies[p.b][..])
        } else {
            (std::slice::from_ref(&self.obstacles[p.b]), std::slice::from_ref(&self.obstacle_poses[p.b]))
        };
        (a, b)
    }

    /// True when `pair` penetrates at `posed` (touching is not a collision).
    pub fn pair_collides(&self, posed: &Posed, pair: &Pair) -> bool {
        let (a, b) = self.sides(posed, pair);
        for (sa, (xa, ca)) in a.0.iter().zip(a.1) {
            for (sb, (xb, cb)) in b.0.iter().zip(b.1) {
                if (ca - cb).norm() < sa.radius + sb.radius
                    && shape_distance(xa, sa, xb, sb).is_some_and(|d| d.0 < 0.0)
                {
                    return true;
                }
            }
        }
        false
    }

    /// (robot-scene, self) collision at `q` (checked).
    pub fn in_collision(&self, q: &[f64]) -> Result<(bool, bool), RobotError> {
        let posed = self.pose(q)?;
        let mut out = (false, false);
        for p in &self.pairs {
            let hit = if p.self_pair { &mut out.1 } else { &mut out.0 };
            if !*hit && self.pair_collides(&posed, p) {
                *hit = true;
            }
        }
        Ok(out)
    }

    /// The signed distance of `pair` at `posed`: exact when it is at most `cutoff` (m),
    /// else possibly only a bounding-sphere lower bound above `cutoff` (no witness).
    pub fn pair_distance(&self, posed: &Posed, pair: &Pair, cutoff: f64) -> PairDistance {
        let (a, b) = self.sides(posed, pair);
        let mut best = PairDistance { pair: *pair, distance: f64::INFINITY, witness: None };
        let mut bound = f64::INFINITY;
        for (ia, (sa, (xa, ca))) in a.0.iter().zip(a.1).enumerate() {
            for (ib, (sb, (xb, cb))) in b.0.iter().zip(b.1).enumerate() {
                let lb = (ca - cb).norm() - sa.radius - sb.radius;
                if lb > cutoff.min(best.distance) {
                    bound = bound.min(lb);
                    continue;
                }
                if let Some((d, pa, pb, n)) = shape_distance(xa, sa, xb, sb) {
                    if d < best.distance {
                        best.distance = d;
                        best.witness =
                            Some(Witness { shape_a: ia, shape_b: ib, point_a: pa, point_b: pb, normal: n });
                    }
                }
            }
        }
        if best.witness.is_none() {
            // Nothing within the cutoff: the bound holds for every shape pair.
            best.distance = bound;
        }
        best
    }

    /// The closest of `pairs` at `posed` (exact; pairs prune each other by bounding spheres).
    pub fn closest_of<'p>(
        &self,
        posed: &Posed,
        pairs: impl IntoIterator<Item = &'p Pair>,
    ) -> Option<PairDistance> {
        let mut best: Option<PairDistance> = None;
        for p in pairs {
            let cutoff = best.as_ref().map_or(f64::INFINITY, |b| b.distance);
            let d = self.pair_distance(posed, p, cutoff);
            if d.witness.is_some() && d.distance < cutoff {
                best = Some(d);
            }
        }
        best
    }

    /// The closest robot-scene pair and the closest self pair at `q` (exact).
    pub fn closest(&self, q: &[f64]) -> Result<(Option<PairDistance>, Option<PairDistance>), RobotError> {
        let posed = self.pose(q)?;
        Ok((
            self.closest_of(&posed, self.pairs.iter().filter(|p| !p.self_pair)),
            self.closest_of(&posed, self.pairs.iter().filter(|p| p.self_pair)),
        ))
    }

    /// ∂distance/∂q of `d` (zero without a witness).
    pub fn gradient(&self, posed: &Posed, d: &PairDistance) -> DVector<f64> {
        let mut g = vec![0.0; self.model.dof()];
        if let Some(w) = &d.witness {
            let k = &posed.kinematics;
            k.add_point_gradient(self.bodies[d.pair.a].link, &w.point_a, &w.normal, -1.0, &mut g);
            if d.pair.self_pair {
                k.add_point_gradient(self.bodies[d.pair.b].link, &w.point_b, &w.normal, 1.0, &mut g);
            }
        }
        DVector::from_vec(g)
    }

    /// Human-readable names of `pair`'s closest shapes (or bodies without a witness).
    pub fn pair_names(&self, d: &PairDistance) -> (String, String) {
        let p = &d.pair;
        let b_name = |i: Option<usize>| {
            if p.self_pair {
                let b = &self.bodies[p.b];
                i.map_or(b.name.clone(), |i| b.shapes[i].name.clone())
            } else {
                self.obstacles[p.b].name.clone()
            }
        };
        let a = &self.bodies[p.a];
        match &d.witness {
            Some(w) => (a.shapes[w.shape_a].name.clone(), b_name(Some(w.shape_b))),
            None => (a.name.clone(), b_name(None)),
        }
    }
}

/// Link index → id of its group of links welded together (fixed joints).
fn weld_groups(model: &RobotModel) -> Vec<usize> {
    let mut group: Vec<usize> = (0..model.links.len()).collect();
    for j in &model.joints {
        if j.kind == JointKind::Fixed {
            group[j.child] = group[j.parent]; // joints are in topological order
        }
    }
    group
}

/// Signed distance, witness points and unit normal (a → b) of two posed shapes.
fn shape_distance(xa: &Pose, a: &PlacedShape, xb: &Pose, b: &PlacedShape) -> Option<ShapeDistance> {
    match query::closest_points(xa, a.shape.as_ref(), xb, b.shape.as_ref(), f64::MAX).ok()? {
        ClosestPoints::WithinMargin(pa, pb) => {
            let (pa, pb) = (from_parry(pa), from_parry(pb));
            let d = (pb - pa).norm();
            if d > 1e-12 {
                return Some((d, pa, pb, (pb - pa) / d));
            }
            contact(xa, a, xb, b)
        }
        ClosestPoints::Intersecting => contact(xa, a, xb, b),
        ClosestPoints::Disjoint => None,
    }
}

fn contact(xa: &Pose, a: &PlacedShape, xb: &Pose, b: &PlacedShape) -> Option<ShapeDistance> {
    let c = query::contact(xa, a.shape.as_ref(), xb, b.shape.as_ref(), 0.0).ok()??;
    Some((c.dist, from_parry(c.point1), from_parry(c.point2), from_parry(c.normal1)))
}
