//! Convex sets of a problem file (regions, subspaces, obstacles) → [`ConvexSet`].

use super::error::ProblemError;
use super::problem_file::{nums, Num, ObstacleFile, RegionFile};
use crate::geometry::{AxisBox, ConvexSet, HPolytope, VPolytope};
use crate::trajopt::{Bounds, Obstacle};
use nalgebra::{DMatrix, DVector};

/// Where a set is used, which decides the emptiness and boundedness checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SetUse {
    /// A region (graph vertex): must be nonempty and bounded.
    Region,
    /// A connection subspace or an obstacle: must be nonempty, may be unbounded.
    Constraint,
}

/// `v` as a vector of length `n`, or an error naming `path`, `n` and the length found.
pub(crate) fn vector(path: &str, v: &[Num], n: usize) -> Result<DVector<f64>, ProblemError> {
    if v.len() != n {
        return Err(ProblemError::Dimension {
            path: path.to_string(),
            expected: n,
            found: v.len(),
            what: "dimension",
        });
    }
    Ok(DVector::from_vec(nums(v)))
}

/// `lb ≤ ub`, both of length `n`, else `path: lb[i]=… > ub[i]=…`.
pub(crate) fn bounds(path: &str, lb: &[Num], ub: &[Num], n: usize) -> Result<Bounds, ProblemError> {
    let lb = vector(&format!("{path}.lb"), lb, n)?;
    let ub = vector(&format!("{path}.ub"), ub, n)?;
    if let Some(i) = (0..n).find(|&i| lb[i] > ub[i]) {
        return Err(ProblemError::invalid(path, format!("lb[{i}]={} > ub[{i}]={}", lb[i], ub[i])));
    }
    Ok(Bounds { lb, ub })
}

/// The field groups of the set forms that are present, in a fixed order.
fn present(fields: &[(&'static str, bool)]) -> Vec<&'static str> {
    fields.iter().filter(|(_, p)| *p).map(|(name, _)| *name).collect()
}

/// The form-choice error: `path: give exactly one of …; found …`.
fn form_error(path: &str, forms: &str, found: &[&str]) -> ProblemError {
    let found = if found.is_empty() {
        "none".to_string()
    } else {
        found.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", ")
    };
    ProblemError::invalid(path, format!("give exactly one of {forms}; found {found}"))
}

/// The polytope data of a region or obstacle, borrowed.
struct Forms<'a> {
    point: Option<&'a [Num]>,
    vertices: Option<&'a [Vec<Num>]>,
    a: Option<&'a [Vec<Num>]>,
    b: Option<&'a [Num]>,
    lb: Option<&'a [Num]>,
    ub: Option<&'a [Num]>,
}

/// A region or subspace (`point`, `vertices`, `A`+`b` or `lb`+`ub`).
pub(crate) fn region(path: &str, r: &RegionFile, n: usize, usage: SetUse) -> Result<ConvexSet, ProblemError> {
    let forms = Forms {
        point: r.point.as_deref(),
        vertices: r.vertices.as_deref(),
        a: r.a.as_deref(),
        b: r.b.as_deref(),
        lb: r.lb.as_deref(),
        ub: r.ub.as_deref(),
    };
    let found = present(&[
        ("point", forms.point.is_some()),
        ("vertices", forms.vertices.is_some()),
        ("A", forms.a.is_some()),
        ("b", forms.b.is_some()),
        ("lb", forms.lb.is_some()),
        ("ub", forms.ub.is_some()),
    ]);
    build(path, &forms, &found, "`point`, `vertices`, `A`+`b`, `lb`+`ub`", n, usage)
}

/// An obstacle: a polytope form or `center`+`radius`.
pub(crate) fn obstacle(path: &str, o: &ObstacleFile, n: usize) -> Result<Obstacle, ProblemError> {
    let forms = Forms {
        point: None,
        vertices: o.vertices.as_deref(),
        a: o.a.as_deref(),
        b: o.b.as_deref(),
        lb: o.lb.as_deref(),
        ub: o.ub.as_deref(),
    };
    let found = present(&[
        ("vertices", forms.vertices.is_some()),
        ("A", forms.a.is_some()),
        ("b", forms.b.is_some()),
        ("lb", forms.lb.is_some()),
        ("ub", forms.ub.is_some()),
        ("center", o.center.is_some()),
        ("radius", o.radius.is_some()),
    ]);
    let choices = "`vertices`, `A`+`b`, `lb`+`ub`, `center`+`radius`";
    match (&o.center, o.radius) {
        (None, None) => Ok(Obstacle::Polytope(build(path, &forms, &found, choices, n, SetUse::Constraint)?)),
        (Some(c), Some(r)) if found.len() == 2 => {
            let center = vector(&format!("{path}.center"), c, n)?;
            if r.0 <= 0.0 {
                return Err(ProblemError::invalid(format!("{path}.radius"), format!("{} must be > 0", r.0)));
            }
            Ok(Obstacle::Ball { center, radius: r.0 })
        }
        _ => Err(form_error(path, choices, &found)),
    }
}

/// Builds the one form present in `f` (`found` lists the keys given).
fn build(
    path: &str,
    f: &Forms<'_>,
    found: &[&str],
    choices: &str,
    n: usize,
    usage: SetUse,
) -> Result<ConvexSet, ProblemError> {
    let set = match (f.point, f.vertices, f.a, f.b, f.lb, f.ub) {
        (Some(p), None, None, None, None, None) => ConvexSet::Point(vector(&format!("{path}.point"), p, n)?),
        (None, Some(v), None, None, None, None) => vpolytope(path, v, n)?,
        (None, None, Some(a), Some(b), None, None) => hpolytope(path, a, b, n, usage)?,
        (None, None, None, None, Some(lb), Some(ub)) => {
            let Bounds { lb, ub } = bounds(path, lb, ub, n)?;
            ConvexSet::Box(AxisBox::new(lb, ub).map_err(|source| geometry(path, source))?)
        }
        (None, None, Some(_), None, None, None) => {
            return Err(ProblemError::invalid(path, "`A` given without `b`"))
        }
        (None, None, None, Some(_), None, None) => {
            return Err(ProblemError::invalid(path, "`b` given without `A`"))
        }
        (None, None, None, None, Some(_), None) => {
            return Err(ProblemError::invalid(path, "`lb` given without `ub`"))
        }
        (None, None, None, None, None, Some(_)) => {
            return Err(ProblemError::invalid(path, "`ub` given without `lb`"))
        }
        _ => return Err(form_error(path, choices, found)),
    };
    Ok(set)
}

/// A geometry-layer error at `path`.
fn geometry(path: &str, source: crate::geometry::GeometryError) -> ProblemError {
    ProblemError::Geometry { path: path.to_string(), source }
}

/// The convex hull of `vertices`, converted to half-spaces.
fn vpolytope(path: &str, vertices: &[Vec<Num>], n: usize) -> Result<ConvexSet, ProblemError> {
    if vertices.is_empty() {
        return Err(ProblemError::invalid(
            format!("{path}.vertices"),
            "is empty; a V-polytope needs at least one vertex",
        ));
    }
    let pts = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| vector(&format!("{path}.vertices[{i}]"), v, n))
        .collect::<Result<Vec<_>, _>>()?;
    let v = VPolytope::new(pts).map_err(|e| geometry(path, e))?;
    Ok(ConvexSet::HPolytope(v.to_hpolytope().map_err(|e| geometry(path, e))?))
}

/// `{x : A x ≤ b}` with `A` of `m × n`, `b` of length `m`; nonempty, and bounded for regions.
fn hpolytope(
    path: &str,
    a: &[Vec<Num>],
    b: &[Num],
    n: usize,
    usage: SetUse,
) -> Result<ConvexSet, ProblemError> {
    if a.is_empty() {
        return Err(ProblemError::invalid(format!("{path}.A"), "has no rows"));
    }
    for (i, row) in a.iter().enumerate() {
        if row.len() != n {
            return Err(ProblemError::Dimension {
                path: format!("{path}.A[{i}]"),
                expected: n,
                found: row.len(),
                what: "dimension",
            });
        }
    }
    let m = a.len();
    if b.len() != m {
        return Err(ProblemError::Dimension {
            path: format!("{path}.b"),
            expected: m,
            found: b.len(),
            what: "rows of A",
        });
    }
    let mat = DMatrix::from_fn(m, n, |i, j| a[i][j].0);
    let h = HPolytope::new(mat, DVector::from_vec(nums(b))).map_err(|e| geometry(path, e))?;
    if h.is_empty().map_err(|e| geometry(path, e))? {
        return Err(ProblemError::invalid(path, "the H-polytope A x <= b is empty"));
    }
    if usage == SetUse::Region && !h.is_bounded().map_err(|e| geometry(path, e))? {
        return Err(ProblemError::invalid(
            path,
            "the H-polytope A x <= b is unbounded; regions must be bounded",
        ));
    }
    Ok(ConvexSet::HPolytope(h))
}
