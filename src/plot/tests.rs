use super::*;
use crate::bezier::BezierCurve;
use crate::geometry::{AxisBox, ConvexSet, HPolytope};
use crate::trajopt::{
    Bounds, CostWeights, DerivativeBound, EdgeRule, Obstacle, Segment, SolverOptions, Subgraph,
};
use nalgebra::{DMatrix, DVector};

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

fn bx(lb: &[f64], ub: &[f64]) -> ConvexSet {
    ConvexSet::Box(AxisBox { lb: v(lb), ub: v(ub) })
}

fn sub(name: &str, order: usize, regions: Vec<ConvexSet>, vmax: Option<f64>) -> Subgraph {
    let n = regions.first().map(|r| r.dim()).unwrap_or(2);
    Subgraph {
        name: name.into(),
        order,
        h_min: 0.0,
        h_max: 10.0,
        regions,
        edges: EdgeRule::Intersecting,
        costs: CostWeights::default(),
        velocity_bounds: vmax.map(|m| Bounds::symmetric(DVector::from_element(n, m))),
        derivative_bounds: vmax
            .map(|m| DerivativeBound {
                order: 2,
                bounds: Bounds::symmetric(DVector::from_element(n, 2.0 * m)),
                h0: 1.0,
            })
            .into_iter()
            .collect(),
        continuity_order: 1,
    }
}

fn problem(dimension: usize, subgraphs: Vec<Subgraph>, obstacles: Vec<Obstacle>) -> Problem {
    Problem {
        dimension,
        subgraphs,
        connections: Vec::new(),
        source: 0,
        target: 2,
        obstacles,
        min_distance: 0.0,
        sample_step: None,
        robot: None,
        solver: SolverOptions::default(),
    }
}

fn segment(region: usize, t_start: f64, duration: f64, cols: &[&[f64]]) -> Segment {
    let n = cols[0].len();
    let data: Vec<f64> = cols.iter().flat_map(|c| c.iter().copied()).collect();
    Segment {
        subgraph: 1,
        region,
        t_start,
        duration,
        curve: BezierCurve::new(DMatrix::from_column_slice(n, cols.len(), &data)),
    }
}

fn solved(segments: Vec<Segment>, path: Vec<(usize, usize)>) -> PlanResult {
    let mut r = PlanResult::failure(PlanStatus::Solved, "");
    r.error = None;
    r.cost = Some(2.7);
    r.trajectory = Some(Trajectory { segments });
    r.path = path;
    r
}

/// Two boxes forming an L, a triangle region off the path, a polytope and a ball obstacle,
/// and a hand-made 2-segment cubic trajectory through the boxes.
fn two_d_case() -> (Problem, PlanResult) {
    let tri = HPolytope {
        a: DMatrix::from_row_slice(3, 2, &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0]),
        b: v(&[-2.2, 0.0, 3.4]),
    };
    let regions = vec![bx(&[0.0, 0.0], &[2.0, 1.0]), bx(&[1.2, 0.0], &[2.0, 3.0]), ConvexSet::HPolytope(tri)];
    let subs = vec![
        sub("source", 0, vec![ConvexSet::Point(v(&[0.4, 0.5]))], None),
        sub("free space", 3, regions, Some(1.5)),
        sub("target", 0, vec![ConvexSet::Point(v(&[1.6, 2.7])), bx(&[1.35, 2.5], &[1.85, 2.9])], None),
    ];
    let obstacle = ConvexSet::Box(AxisBox { lb: v(&[0.0, 1.3]), ub: v(&[0.9, 2.5]) });
    let ball = Obstacle::Ball { center: v(&[2.8, 2.3]), radius: 0.3 };
    let p = problem(2, subs, vec![Obstacle::Polytope(obstacle), ball]);
    let s0 = segment(0, 0.0, 1.2, &[&[0.4, 0.5], &[0.9, 0.5], &[1.4, 0.5], &[1.6, 0.8]]);
    let s1 = segment(1, 1.2, 1.5, &[&[1.6, 0.8], &[1.8, 1.1], &[1.6, 2.0], &[1.6, 2.7]]);
    (p, solved(vec![s0, s1], vec![(1, 0), (1, 1)]))
}

fn svg_height(svg: &str) -> u32 {
    let at = svg.find("height=\"").expect("height attribute") + 8;
    svg[at..].split('"').next().unwrap().parse().unwrap()
}

#[test]
fn two_d_scene_and_time_panels() {
    let (p, r) = two_d_case();
    let path = std::env::temp_dir().join("plot_test.svg");
    render_svg(&p, &r, &path).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("<svg"));
    assert!(svg.contains("<polyline") || svg.contains("<path"), "no line element");
    assert!(svg.contains("<polygon"), "regions are polygons");
    assert!(svg.contains("<circle"), "points and control points are circles");
    for text in ["q̇(t)", "q̈(t)", "t [s]", "free space", "GCS plan: solved"] {
        assert!(svg.contains(text), "missing text {text}");
    }
    assert!(svg_height(&svg) > TITLE_H + 2 * PANEL_H, "scene panel present");
}

#[test]
fn three_d_gives_only_time_panels() {
    let subs = vec![
        sub("source", 0, vec![ConvexSet::Point(v(&[0.0, 0.0, 0.0]))], None),
        sub("boxes", 2, vec![bx(&[-1.0, -1.0, -1.0], &[1.0, 1.0, 1.0])], Some(2.0)),
        sub("target", 0, vec![ConvexSet::Point(v(&[1.0, 1.0, 1.0]))], None),
    ];
    let p = problem(3, subs, Vec::new());
    let s0 = segment(0, 0.0, 2.0, &[&[0.0, 0.0, 0.0], &[0.5, 0.0, 0.5], &[1.0, 1.0, 1.0]]);
    let svg = render_svg_string(&p, &solved(vec![s0], vec![(1, 0)])).unwrap();
    assert_eq!(svg_height(&svg), TITLE_H + 2 * PANEL_H);
    assert!(svg.contains("q̇(t)") && svg.contains("q̈(t)"));
    assert!(svg.contains("<polyline") || svg.contains("<path"));
    assert!(!svg.contains("<polygon"), "no scene regions in 3-D");
}

#[test]
fn failure_draws_scene_or_message() {
    let (p, _) = two_d_case();
    let r = PlanResult::failure(PlanStatus::Infeasible, "no path from source to target");
    let svg = render_svg_string(&p, &r).unwrap();
    assert!(svg.contains("<polygon") && svg.contains("no path from source to target"));
    let mut p3 = p.clone();
    p3.dimension = 3;
    let svg = render_svg_string(&p3, &r).unwrap();
    assert!(svg.contains("no path from source to target"));
    assert_eq!(svg_height(&svg), TITLE_H + PANEL_H);
}

#[test]
fn degenerate_input_does_not_panic() {
    let (mut p, _) = two_d_case();
    // an unbounded region, a region of the wrong dimension, a bad ball, an out-of-range path
    let half = HPolytope { a: DMatrix::from_row_slice(1, 2, &[1.0, 1.0]), b: v(&[5.0]) };
    p.subgraphs[1].regions.push(ConvexSet::HPolytope(half));
    p.subgraphs[1].regions.push(bx(&[0.0], &[1.0]));
    p.obstacles.push(Obstacle::Ball { center: v(&[1.0, 1.0]), radius: f64::NAN });
    let nan = segment(0, 0.0, 1.0, &[&[f64::NAN, 0.0], &[1.0, 1.0]]);
    let zero = segment(1, 1.0, 0.0, &[&[1.0, 1.0], &[1.0, 2.0]]);
    let wrong_dim = segment(1, 1.0, 1.0, &[&[1.0, 1.0, 1.0], &[1.0, 2.0, 1.0]]);
    let cases = [
        solved(Vec::new(), Vec::new()),
        solved(vec![nan.clone()], vec![(7, 9)]),
        solved(vec![zero.clone()], vec![(1, 1)]),
        solved(vec![nan, zero, wrong_dim], vec![(1, 0)]),
    ];
    for (i, r) in cases.iter().enumerate() {
        let svg = render_svg_string(&p, r).unwrap_or_else(|e| panic!("case {i}: {e}"));
        assert!(svg.contains("<svg"), "case {i}");
    }
    let mut p0 = p.clone();
    p0.subgraphs.clear();
    p0.obstacles.clear();
    render_svg_string(&p0, &cases[0]).unwrap();
    p0.dimension = 0;
    render_svg_string(&p0, &cases[1]).unwrap();
}

#[test]
fn write_error_names_the_file() {
    let (p, r) = two_d_case();
    let path = std::path::Path::new("/nonexistent-dir/plot.svg");
    let e = render_svg(&p, &r, path).unwrap_err();
    assert!(matches!(e, PlotError::Write { .. }));
    assert!(e.to_string().contains("/nonexistent-dir/plot.svg"), "{e}");
}
