//! The SVG of `regions show`: a 2-D slice of regions (and of the collision set).

use super::regions::{RegionsFile, ShowArgs};
use gcs_planner::regions::{CollisionChecker, RegionError};
use plotters::prelude::*;

type P2 = (f64, f64);

/// Clips the convex polygon `poly` by `a·p ≤ b` (Sutherland-Hodgman).
fn clip(poly: &[P2], a: (f64, f64), b: f64) -> Vec<P2> {
    let f = |p: &P2| a.0 * p.0 + a.1 * p.1 - b;
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (fp, fq) = (f(&p), f(&q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    out
}

/// Writes the slice of `file` through `args.at` on `args.dims` to `args.svg`.
pub fn write(
    file: &RegionsFile,
    checker: Option<&dyn CollisionChecker>,
    args: &ShowArgs,
) -> Result<(), RegionError> {
    let n = file.joint_order.len();
    let (i, j) = match args.dims[..] {
        [i, j] if i < n && j < n && i != j => (i, j),
        _ => {
            return Err(RegionError::invalid(
                "--dims",
                format!("{:?}: two different coordinates below {n}", args.dims),
            ))
        }
    };
    let at: Vec<f64> = if !args.at.is_empty() {
        if args.at.len() != n {
            return Err(RegionError::invalid(
                "--at",
                format!("{} values for {n} coordinates", args.at.len()),
            ));
        }
        args.at.clone()
    } else if let Some(Some(s)) = file.seeds.first() {
        s.clone()
    } else {
        let c = file.polytopes.first().and_then(|p| p.chebyshev_center().ok().flatten());
        c.map(|(c, _)| c.iter().copied().collect()).unwrap_or_else(|| vec![0.0; n])
    };
    let (lo, hi) = match checker {
        Some(c) => {
            let (lb, ub) = c.limits();
            ((lb[i], lb[j]), (ub[i], ub[j]))
        }
        None => {
            let mut lo = (f64::INFINITY, f64::INFINITY);
            let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in &file.polytopes {
                let (lb, ub) = p.bounding_box()?;
                lo = (lo.0.min(lb[i]), lo.1.min(lb[j]));
                hi = (hi.0.max(ub[i]), hi.1.max(ub[j]));
            }
            (lo, hi)
        }
    };
    let rect = vec![lo, (hi.0, lo.1), hi, (lo.0, hi.1)];
    let polygons: Vec<Vec<P2>> = file
        .polytopes
        .iter()
        .map(|p| {
            (0..p.num_faces()).fold(rect.clone(), |poly, r| {
                let rest: f64 = (0..n).filter(|&k| k != i && k != j).map(|k| p.a[(r, k)] * at[k]).sum();
                if poly.is_empty() {
                    poly
                } else {
                    clip(&poly, (p.a[(r, i)], p.a[(r, j)]), p.b[r] - rest)
                }
            })
        })
        .collect();
    let err = |e: &dyn std::fmt::Display| RegionError::io(&args.svg, e);
    let root = SVGBackend::new(&args.svg, (800, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let title =
        format!("{} regions: slice {} × {}", file.polytopes.len(), file.joint_order[i], file.joint_order[j]);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo.0..hi.0, lo.1..hi.1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(file.joint_order[i].as_str())
        .y_desc(file.joint_order[j].as_str())
        .draw()
        .map_err(|e| err(&e))?;
    if let Some(c) = checker {
        let cells = 160;
        let (dx, dy) = ((hi.0 - lo.0) / cells as f64, (hi.1 - lo.1) / cells as f64);
        let mut q = at.clone();
        let mut hits = Vec::new();
        for a in 0..cells {
            for b in 0..cells {
                q[i] = lo.0 + (a as f64 + 0.5) * dx;
                q[j] = lo.1 + (b as f64 + 0.5) * dy;
                if !c.is_free(&q) {
                    hits.push(((q[i] - 0.5 * dx, q[j] - 0.5 * dy), (q[i] + 0.5 * dx, q[j] + 0.5 * dy)));
                }
            }
        }
        let gray = RGBColor(120, 120, 120);
        chart
            .draw_series(hits.into_iter().map(|(p, q)| Rectangle::new([p, q], gray.filled())))
            .map_err(|e| err(&e))?;
    }
    for (k, poly) in polygons.iter().enumerate() {
        if poly.len() < 3 {
            continue;
        }
        let color = HSLColor((k as f64 * 0.618_034) % 1.0, 0.7, 0.45);
        chart
            .draw_series(std::iter::once(Polygon::new(poly.clone(), color.mix(0.25).filled())))
            .map_err(|e| err(&e))?;
        let mut closed = poly.clone();
        closed.push(poly[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(closed, color.stroke_width(2))))
            .map_err(|e| err(&e))?
            .label(file.names[k].clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.mix(0.5).filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
