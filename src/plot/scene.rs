//! The 2-D scene panel: regions, obstacles, the chosen path's regions, `q(t)` and the
//! Bézier control points.

use super::polygon::{self, View, P2};
use super::{draw_legend, draw_mesh, errs, Area, Chart, DrawResult};
use crate::geometry::ConvexSet;
use crate::trajopt::{Obstacle, PlanResult, Problem, Trajectory};
use plotters::prelude::*;

/// Outer margin of a chart, pixels.
pub(super) const MARGIN: u32 = 12;
/// Height of the x tick-label area, pixels.
pub(super) const X_LABELS: u32 = 40;
/// Width of the y tick-label area, pixels.
pub(super) const Y_LABELS: u32 = 60;
/// Points sampled per segment when drawing `q(t)`.
const SAMPLES: usize = 100;
/// Half-size of the clip square used to bound unbounded polytopes when measuring extents.
const FAR: f64 = 1e6;

/// What a convex set looks like in the plane.
enum Shape {
    /// A single point.
    Dot(P2),
    /// A convex polygon, counter-clockwise (fewer than 3 points when degenerate).
    Polygon(Vec<P2>),
}

impl Shape {
    /// The points of the shape.
    fn points(&self) -> &[P2] {
        match self {
            Shape::Dot(p) => std::slice::from_ref(p),
            Shape::Polygon(v) => v,
        }
    }
}

/// The set's shape within `clip`; None for sets that are not 2-D or lie outside `clip`.
fn shape(set: &ConvexSet, clip: &View) -> Option<Shape> {
    match set {
        ConvexSet::Point(p) => (p.len() == 2).then(|| Shape::Dot((p[0], p[1]))),
        ConvexSet::Box(b) => {
            (b.dim() == 2).then(|| Shape::Polygon(polygon::box_vertices(&b.lb, &b.ub, clip)))
        }
        ConvexSet::HPolytope(h) => Some(Shape::Polygon(polygon::halfplane_vertices(&h.a, &h.b, clip))),
    }
    .filter(|s| !s.points().is_empty())
}

/// The obstacle's shape within `clip`.
fn obstacle_shape(o: &Obstacle, clip: &View) -> Option<Shape> {
    match o {
        Obstacle::Polytope(set) => shape(set, clip),
        Obstacle::Ball { center, radius } if center.len() == 2 && radius.is_finite() && *radius >= 0.0 => {
            Some(Shape::Polygon(polygon::circle((center[0], center[1]), *radius, 64)))
        }
        Obstacle::Ball { .. } => None,
    }
}

/// Every region of the problem with its subgraph index and region index.
fn regions(problem: &Problem) -> impl Iterator<Item = (usize, usize, &ConvexSet)> {
    problem
        .subgraphs
        .iter()
        .enumerate()
        .flat_map(|(g, sub)| sub.regions.iter().enumerate().map(move |(r, set)| (g, r, set)))
}

/// `q(s)` of every 2-D segment at `SAMPLES` parameters, one run of finite points per
/// segment.
fn curve_runs(traj: &Trajectory) -> Vec<Vec<P2>> {
    traj.segments
        .iter()
        .filter(|seg| seg.curve.dim() == 2)
        .map(|seg| {
            (0..SAMPLES)
                .map(|i| seg.curve.eval(i as f64 / (SAMPLES - 1) as f64))
                .map(|q| (q[0], q[1]))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect()
        })
        .collect()
}

/// Control points of every 2-D segment.
fn control_polygons(traj: &Trajectory) -> Vec<Vec<P2>> {
    traj.segments
        .iter()
        .filter(|seg| seg.curve.dim() == 2)
        .map(|seg| {
            let c = &seg.curve.control_points;
            (0..c.ncols())
                .map(|j| (c[(0, j)], c[(1, j)]))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect()
        })
        .collect()
}

/// The extent of everything drawable (unbounded polytopes count with their bounded part).
pub(super) fn extent(problem: &Problem, traj: Option<&Trajectory>) -> View {
    let far = View { x0: -FAR, x1: FAR, y0: -FAR, y1: FAR };
    let mut v = View::empty();
    let mut add = |pts: &[P2]| {
        for &p in pts {
            if p.0.abs() < 0.999 * FAR && p.1.abs() < 0.999 * FAR {
                v.include(p);
            }
        }
    };
    for (_, _, set) in regions(problem) {
        if let Some(s) = shape(set, &far) {
            add(s.points());
        }
    }
    for o in &problem.obstacles {
        if let Some(s) = obstacle_shape(o, &far) {
            add(s.points());
        }
    }
    if let Some(t) = traj {
        curve_runs(t).iter().chain(control_polygons(t).iter()).for_each(|r| add(r));
    }
    v
}

/// Fill hue of subgraph `g` (golden-ratio spacing of hues).
fn hue(g: usize) -> HSLColor {
    HSLColor((0.58 + 0.618_034 * g as f64).fract(), 0.65, 0.45)
}

/// Source green, target red, other point subgraphs gray.
fn terminal_color(problem: &Problem, g: usize) -> RGBColor {
    if g == problem.source {
        RGBColor(0, 150, 0)
    } else if g == problem.target {
        RGBColor(210, 0, 0)
    } else {
        RGBColor(90, 90, 90)
    }
}

/// Draws the scene into `area` with view `view` (already fitted to the pixel aspect).
pub(super) fn draw(area: &Area, problem: &Problem, result: &PlanResult, view: &View) -> DrawResult {
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(view.x0..view.x1, view.y0..view.y1)
        .map_err(errs)?;
    draw_mesh(&mut chart, "q₀", "q₁")?;
    draw_regions(&mut chart, problem, result, view)?;
    draw_obstacles(&mut chart, problem, view)?;
    draw_terminals(&mut chart, problem, view)?;
    let mut busy = terminal_points(problem);
    if let Some(traj) = &result.trajectory {
        draw_trajectory(&mut chart, traj)?;
        busy.extend(curve_runs(traj).into_iter().chain(control_polygons(traj)).flatten());
    }
    draw_legend(&mut chart, &busy)
}

/// The point regions of order-0 subgraphs.
fn terminal_points(problem: &Problem) -> Vec<P2> {
    let far = View { x0: -FAR, x1: FAR, y0: -FAR, y1: FAR };
    regions(problem)
        .filter(|(g, _, _)| problem.subgraphs[*g].order == 0)
        .filter_map(|(_, _, set)| match shape(set, &far) {
            Some(Shape::Dot(p)) => Some(p),
            _ => None,
        })
        .collect()
}

/// Regions of subgraphs of order ≥ 1 as translucent polygons, the path's ones stronger.
fn draw_regions(chart: &mut Chart, problem: &Problem, result: &PlanResult, view: &View) -> DrawResult {
    let mut labeled = vec![false; problem.subgraphs.len()];
    for (g, r, set) in regions(problem) {
        if problem.subgraphs[g].order == 0 {
            continue;
        }
        let Some(s) = shape(set, view) else { continue };
        let on_path = result.path.contains(&(g, r));
        let color = hue(g);
        let (fill, line) = if on_path { (0.38, 2) } else { (0.14, 1) };
        let pts = s.points().to_vec();
        if pts.len() >= 3 {
            let anno = chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), color.mix(fill).filled())))
                .map_err(errs)?;
            if !labeled[g] {
                labeled[g] = true;
                let name = problem.subgraphs[g].name.clone();
                anno.label(name).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.mix(0.5).filled())
                });
            }
        }
        draw_outline(chart, &pts, color.mix(0.8).stroke_width(line))?;
    }
    Ok(())
}

/// A closed outline through `pts` (a dot for one point).
fn draw_outline(chart: &mut Chart, pts: &[P2], style: ShapeStyle) -> DrawResult {
    match pts {
        [] => Ok(()),
        [p] => {
            chart.draw_series(std::iter::once(Circle::new(*p, 3, style.filled()))).map(|_| ()).map_err(errs)
        }
        _ => {
            let mut closed = pts.to_vec();
            if pts.len() >= 3 {
                closed.push(pts[0]);
            }
            chart.draw_series(std::iter::once(PathElement::new(closed, style))).map(|_| ()).map_err(errs)
        }
    }
}

/// Obstacles in dark gray.
fn draw_obstacles(chart: &mut Chart, problem: &Problem, view: &View) -> DrawResult {
    let gray = RGBColor(60, 60, 60);
    let mut labeled = false;
    for o in &problem.obstacles {
        let Some(s) = obstacle_shape(o, view) else {
            continue;
        };
        let pts = s.points().to_vec();
        if pts.len() >= 3 {
            let anno = chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), gray.mix(0.85).filled())))
                .map_err(errs)?;
            if !labeled {
                labeled = true;
                anno.label("obstacles")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], gray.filled()));
            }
        }
        draw_outline(chart, &pts, gray.stroke_width(1))?;
    }
    Ok(())
}

/// Regions of order-0 subgraphs: points as dots, other sets as outlines.
fn draw_terminals(chart: &mut Chart, problem: &Problem, view: &View) -> DrawResult {
    for (g, _, set) in regions(problem) {
        if problem.subgraphs[g].order != 0 {
            continue;
        }
        let color = terminal_color(problem, g);
        match shape(set, view) {
            Some(Shape::Dot(p)) => {
                chart.draw_series(std::iter::once(Circle::new(p, 6, color.filled()))).map_err(errs)?;
                chart.draw_series(std::iter::once(Circle::new(p, 6, BLACK.stroke_width(1)))).map_err(errs)?;
            }
            Some(Shape::Polygon(pts)) => draw_outline(chart, &pts, color.stroke_width(2))?,
            None => {}
        }
    }
    Ok(())
}

/// Control polygons (light, dashed, with small markers) and the curve `q(t)` on top.
fn draw_trajectory(chart: &mut Chart, traj: &Trajectory) -> DrawResult {
    let ctrl = RGBColor(150, 70, 190);
    for (i, pts) in control_polygons(traj).into_iter().enumerate() {
        let line = DashedLineSeries::new(pts.clone(), 5, 4, ctrl.mix(0.6).stroke_width(1));
        chart.draw_series(line).map_err(errs)?;
        let marks = pts.into_iter().map(|p| Circle::new(p, 3, ctrl.stroke_width(1)));
        let anno = chart.draw_series(marks).map_err(errs)?;
        if i == 0 {
            anno.label("control points")
                .legend(move |(x, y)| Circle::new((x + 7, y), 3, ctrl.stroke_width(1)));
        }
    }
    let curve = RGBColor(20, 40, 140);
    for (i, run) in curve_runs(traj).into_iter().enumerate() {
        let anno = chart.draw_series(LineSeries::new(run, curve.stroke_width(2))).map_err(errs)?;
        if i == 0 {
            anno.label("q(t)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], curve.stroke_width(2)));
        }
    }
    Ok(())
}
