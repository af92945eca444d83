//! SVG drawings of problems and trajectories.
//!
//! [`render_svg`] draws, for a 2-D problem, the scene (regions, obstacles, the chosen path's
//! regions, `q(t)` and its Bézier control points, with equal axis scales) and, for any
//! dimension, the velocity `q̇(t)` and acceleration `q̈(t)` over time. Text is written as
//! SVG `<text>` elements, so no font files are needed.

mod polygon;
mod scene;
mod timeplot;

use crate::trajopt::{PlanResult, PlanStatus, Problem, Trajectory};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Width of the drawing, pixels.
const WIDTH: u32 = 900;
/// Height of one time panel, pixels.
const PANEL_H: u32 = 300;
/// Height of the overall title line, pixels.
const TITLE_H: u32 = 34;
/// Height of the scene's plotting area relative to its width: limits of the equal-scale fit.
const SCENE_ASPECT: (f64, f64) = (0.35, 1.0);

/// A drawing area of the SVG backend.
type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
/// A chart with `f64` axes.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// Drawing outcome; the error is plotters' message.
type DrawResult = Result<(), String>;

/// Why a drawing could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The drawing library failed.
    #[error("cannot draw {target}: {detail}")]
    Draw {
        /// The file (or `"SVG string"`) being drawn.
        target: String,
        /// The library's message.
        detail: String,
    },
    /// The SVG file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// Draws `result` for `problem` into the SVG file `path`.
pub fn render_svg(problem: &Problem, result: &PlanResult, path: &Path) -> Result<(), PlotError> {
    let svg = render(problem, result, &path.display().to_string())?;
    std::fs::write(path, svg).map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
}

/// Draws `result` for `problem` and returns the SVG document.
pub fn render_svg_string(problem: &Problem, result: &PlanResult) -> Result<String, PlotError> {
    render(problem, result, "SVG string")
}

/// Plotters' error as text.
fn errs(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The whole drawing; `target` names the output in errors.
fn render(problem: &Problem, result: &PlanResult, target: &str) -> Result<String, PlotError> {
    let traj = result.trajectory.as_ref();
    let scene_view = (problem.dimension == 2).then(|| scene::extent(problem, traj).padded(0.05));
    let scene_h = scene_view.map(|v| scene_height(&v)).unwrap_or(0);
    let panels = if traj.is_some() {
        2
    } else if scene_view.is_some() {
        0
    } else {
        1
    };
    let height = TITLE_H + scene_h + panels * PANEL_H;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        draw_all(&root, problem, result, scene_view, scene_h)
            .and_then(|()| root.present().map_err(errs))
            .map_err(|detail| PlotError::Draw { target: target.to_string(), detail })?;
    }
    Ok(svg)
}

/// Title, scene (when `scene_view` is given) and time panels (or a message).
fn draw_all(
    root: &Area,
    problem: &Problem,
    result: &PlanResult,
    scene_view: Option<polygon::View>,
    scene_h: u32,
) -> DrawResult {
    root.fill(&WHITE).map_err(errs)?;
    let body = root.titled(&title(result), ("sans-serif", 20)).map_err(errs)?;
    let (scene_area, rest) = body.split_vertically(scene_h);
    if let Some(view) = scene_view {
        let (w, h) = scene_area.dim_in_pixel();
        let plot_w = w.saturating_sub(2 * scene::MARGIN + scene::Y_LABELS).max(1);
        let plot_h = h.saturating_sub(2 * scene::MARGIN + scene::X_LABELS).max(1);
        scene::draw(&scene_area, problem, result, &view.fit_aspect(plot_w as f64 / plot_h as f64))?;
    }
    match &result.trajectory {
        Some(traj) => draw_time_panels(&rest, problem, traj),
        None if scene_view.is_none() => draw_message(&rest, "no trajectory", &failure_text(result)),
        None => Ok(()),
    }
}

/// Velocity and acceleration panels, one above the other.
fn draw_time_panels(area: &Area, problem: &Problem, traj: &Trajectory) -> DrawResult {
    let (vel, acc) = area.split_vertically(PANEL_H);
    if traj.segments.is_empty() {
        return draw_message(area, "q̇(t), q̈(t)", "the trajectory has no segments");
    }
    timeplot::draw(&vel, problem, traj, 1, "q̇")?;
    timeplot::draw(&acc, problem, traj, 2, "q̈")
}

/// Height of the scene panel for `view`: equal axis scales within [`SCENE_ASPECT`].
fn scene_height(view: &polygon::View) -> u32 {
    let (w, h) = view.size();
    let plot_w = (WIDTH - 2 * scene::MARGIN - scene::Y_LABELS) as f64;
    let ratio = (h / w).clamp(SCENE_ASPECT.0, SCENE_ASPECT.1);
    let ratio = if ratio.is_finite() { ratio } else { SCENE_ASPECT.1 };
    (plot_w * ratio).round() as u32 + 2 * scene::MARGIN + scene::X_LABELS
}

/// The overall title: status, cost, duration.
fn title(result: &PlanResult) -> String {
    let method = if result.stats.scp_iterations > 0 { "NGCS" } else { "GCS" };
    let mut t = format!("{method} plan: {}", result.status.as_str());
    if let Some(c) = result.cost {
        t += &format!(", cost {c:.4}");
    }
    if let Some(traj) = &result.trajectory {
        let n = traj.segments.len();
        t += &format!(", T = {:.3} s, {n} segment{}", traj.duration(), if n == 1 { "" } else { "s" });
    } else if result.status != PlanStatus::Solved {
        t += &format!(" ({})", failure_text(result));
    }
    shorten(&t, 110)
}

/// `text` cut to at most `max` characters, with an ellipsis when cut.
fn shorten(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_string();
    }
    text.chars().take(max.saturating_sub(1)).chain(std::iter::once('…')).collect()
}

/// Why there is no trajectory.
fn failure_text(result: &PlanResult) -> String {
    result.error.clone().unwrap_or_else(|| format!("status {}", result.status.as_str()))
}

/// Grid, tick labels and axis descriptions of a chart.
fn draw_mesh(chart: &mut Chart, x_desc: &str, y_desc: &str) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .max_light_lines(4)
        .light_line_style(RGBColor(242, 242, 242))
        .bold_line_style(RGBColor(218, 218, 218))
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(errs)
}

/// Draws the series labels in the chart corner that holds the fewest of `pts` (data
/// coordinates), preferring the upper right.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, pts: &[(f64, f64)]) -> DrawResult {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let unit =
        |p: &(f64, f64)| ((p.0 - xr.start) / (xr.end - xr.start), (p.1 - yr.start) / (yr.end - yr.start));
    let crowd = |cx: f64, cy: f64| {
        let near = |(u, v): (f64, f64)| (u - cx).abs() < 0.3 && (v - cy).abs() < 0.3;
        pts.iter().map(unit).filter(|&q| near(q)).count()
    };
    let corners = [(1.0, 1.0), (0.0, 1.0), (1.0, 0.0), (0.0, 0.0)];
    let best = (0..4).min_by_key(|&i| crowd(corners[i].0, corners[i].1)).unwrap_or(0);
    let position = match best {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    };
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(errs)
}

/// A framed panel holding only a title and a message.
fn draw_message(area: &Area, title: &str, message: &str) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let inner = area.titled(title, ("sans-serif", 18)).map_err(errs)?;
    let frame = Rectangle::new([(10, 0), (w as i32 - 10, (h as i32 - 40).max(10))], RGBColor(180, 180, 180));
    inner.draw(&frame).map_err(errs)?;
    let style = TextStyle::from(("sans-serif", 16).into_font()).color(&RGBColor(150, 0, 0));
    let chars: Vec<char> = message.chars().collect();
    for (i, line) in chars.chunks(95).take(8).enumerate() {
        let text = Text::new(line.iter().collect::<String>(), (24, 24 + 22 * i as i32), style.clone());
        inner.draw(&text).map_err(errs)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
