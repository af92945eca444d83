//! Time panels: one line per coordinate of `dᵏq/dtᵏ` and its norm, segment boundaries, and
//! the subgraphs' bounds when they are uniform.

use super::scene::{MARGIN, X_LABELS, Y_LABELS};
use super::{draw_legend, draw_mesh, errs, Area, Chart, DrawResult};
use crate::trajopt::{Bounds, Problem, Trajectory};
use plotters::prelude::*;

/// Points sampled per segment.
const SAMPLES: usize = 80;
/// Bounds farther than this multiple of the largest sampled magnitude are not drawn.
const BOUND_REACH: f64 = 4.0;

/// `(t, dᵏq/dtᵏ(t))` samples of one segment, in runs of finite values.
type Runs = Vec<Vec<(f64, Vec<f64>)>>;

/// Samples of every usable segment (finite control points, positive finite duration,
/// dimension `n`), split into runs wherever a value is still not finite.
fn sample(traj: &Trajectory, k: usize, n: usize) -> Runs {
    let mut runs = Vec::new();
    for seg in &traj.segments {
        let finite = seg.curve.control_points.iter().all(|x| x.is_finite());
        if !(finite && seg.duration.is_finite() && seg.duration > 0.0 && seg.t_start.is_finite())
            || seg.curve.dim() != n
        {
            continue;
        }
        let deriv = seg.curve.derivative(k);
        let scale = seg.duration.powi(k as i32);
        let mut run = Vec::new();
        for i in 0..SAMPLES {
            let s = i as f64 / (SAMPLES - 1) as f64;
            let v: Vec<f64> = deriv.eval(s).iter().map(|x| x / scale).collect();
            if v.iter().all(|x| x.is_finite()) {
                run.push((seg.t_start + s * seg.duration, v));
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        if !run.is_empty() {
            runs.push(run);
        }
    }
    runs
}

/// The bounds of order `k` shared by every subgraph the trajectory passes through, if they
/// are the same everywhere (velocity bounds for k = 1, derivative bounds otherwise).
fn uniform_bounds<'p>(problem: &'p Problem, traj: &Trajectory, k: usize, n: usize) -> Option<&'p Bounds> {
    let mut found: Option<&Bounds> = None;
    for seg in &traj.segments {
        let sub = problem.subgraphs.get(seg.subgraph)?;
        let b = if k == 1 {
            sub.velocity_bounds.as_ref()
        } else {
            sub.derivative_bounds.iter().find(|d| d.order == k).map(|d| &d.bounds)
        }?;
        match found {
            Some(f) if f != b => return None,
            _ => found = Some(b),
        }
    }
    found.filter(|b| b.lb.len() == n && b.ub.len() == n)
}

/// Color of coordinate `i`.
fn coord_color(i: usize) -> RGBColor {
    const COLORS: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(188, 189, 34),
    ];
    COLORS[i % COLORS.len()]
}

/// Subscript digits of `i`.
fn subscript(i: usize) -> String {
    i.to_string().chars().map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c)).collect()
}

/// Horizontal bound lines `(value, coordinate or None for all)`: those within `reach` of
/// zero, and the largest magnitude of those beyond it.
fn bound_lines(bounds: Option<&Bounds>, reach: f64) -> (Vec<(f64, Option<usize>)>, Option<f64>) {
    let Some(b) = bounds else {
        return (Vec::new(), None);
    };
    let same = |v: &[f64]| v.windows(2).all(|w| w[0] == w[1]);
    let mut lines = Vec::new();
    for v in [b.lb.as_slice(), b.ub.as_slice()] {
        if same(v) {
            lines.extend(v.first().map(|&x| (x, None)));
        } else {
            lines.extend(v.iter().enumerate().map(|(i, &x)| (x, Some(i))));
        }
    }
    lines.retain(|(x, _)| x.is_finite());
    let beyond = lines
        .iter()
        .map(|(x, _)| x.abs())
        .filter(|x| *x > reach)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    lines.retain(|(x, _)| x.abs() <= reach);
    (lines, beyond)
}

/// Draws the panel of `dᵏq/dtᵏ` titled by `name` (e.g. `"q̇"`).
pub(super) fn draw(area: &Area, problem: &Problem, traj: &Trajectory, k: usize, name: &str) -> DrawResult {
    let n = traj.dim();
    let runs = sample(traj, k, n);
    let title = format!("{name}(t)");
    if runs.is_empty() {
        return super::draw_message(area, &title, "no segment with positive duration and finite values");
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let values = runs.iter().flatten().flat_map(|(_, v)| v.iter().copied().chain(std::iter::once(norm(v))));
    let (mut lo, mut hi) = values.fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let reach = BOUND_REACH * lo.abs().max(hi.abs()).max(1e-9);
    let (lines, beyond) = bound_lines(uniform_bounds(problem, traj, k, n), reach);
    for &(x, _) in &lines {
        (lo, hi) = (lo.min(x), hi.max(x));
    }
    let span = hi - lo;
    let pad =
        if span > 1e-9 * (1.0 + hi.abs().max(lo.abs())) { 0.06 * span } else { 0.5 * hi.abs().max(1.0) };
    let caption = match beyond {
        Some(m) => format!("{title}   (bounds up to ±{m:.3} off scale)"),
        None => title.clone(),
    };
    let (t0, t1) = runs
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (t, _)| (a.min(*t), b.max(*t)));
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };

    let mut chart = ChartBuilder::on(area)
        .caption(&caption, ("sans-serif", 18))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(t0..t1, lo - pad..hi + pad)
        .map_err(errs)?;
    draw_mesh(&mut chart, "t [s]", &title)?;

    let boundary = RGBColor(170, 170, 170).stroke_width(1);
    for seg in traj.segments.iter().take(traj.segments.len().saturating_sub(1)) {
        let t = seg.t_end();
        if t > t0 && t < t1 {
            let pts = vec![(t, lo - pad), (t, hi + pad)];
            chart.draw_series(std::iter::once(PathElement::new(pts, boundary))).map_err(errs)?;
        }
    }
    for (i, &(x, coord)) in lines.iter().enumerate() {
        let color = coord.map(coord_color).unwrap_or(RGBColor(80, 80, 80));
        let anno = chart
            .draw_series(DashedLineSeries::new(vec![(t0, x), (t1, x)], 6, 4, color.stroke_width(1)))
            .map_err(errs)?;
        if i == 0 {
            anno.label("bounds").legend(move |(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 5, y), (x + 9, y), (x + 14, y)],
                    RGBColor(80, 80, 80).stroke_width(1),
                )
            });
        }
    }
    for c in 0..n {
        let color = coord_color(c);
        let label = format!("{name}{}", subscript(c));
        draw_runs(&mut chart, &runs, |v| v[c], color.stroke_width(2), &label)?;
    }
    draw_runs(&mut chart, &runs, norm, BLACK.mix(0.55).stroke_width(1), &format!("‖{name}‖"))?;
    let busy: Vec<(f64, f64)> = runs
        .iter()
        .flatten()
        .flat_map(|(t, v)| v.iter().map(|&x| (*t, x)).chain(std::iter::once((*t, norm(v)))))
        .collect();
    draw_legend(&mut chart, &busy)
}

/// One line per run of `f(value)`, labeled once.
fn draw_runs(
    chart: &mut Chart,
    runs: &Runs,
    f: impl Fn(&[f64]) -> f64,
    style: ShapeStyle,
    label: &str,
) -> DrawResult {
    for (i, run) in runs.iter().enumerate() {
        let pts: Vec<(f64, f64)> = run.iter().map(|(t, v)| (*t, f(v))).collect();
        let anno = chart.draw_series(LineSeries::new(pts, style)).map_err(errs)?;
        if i == 0 {
            anno.label(label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], style));
        }
    }
    Ok(())
}
