//! Task-space constraints of a robot as rows of the nonlinear rounding: at `s` on one segment,
//! the rows of a [`TaskConstraint`](crate::trajopt::task::TaskConstraint) evaluated at q = r(s), q̇ = r'(s)/h, q̈ = r''(s)/h²,
//! linearized by central differences in the segment's variables (the rows are cheap: one
//! forward kinematics each).

use crate::bezier::BezierCurve;
use crate::nonlinear::{LinearizedRow, RowKind};
use crate::trajopt::layout::Layout;
use crate::trajopt::robot_setup::RobotSetup;
use nalgebra::{DMatrix, DVector};

/// Step of the central differences (in control-point units, rad or m; relative for h).
const FD_STEP: f64 = 1e-6;

/// One task constraint at one curve parameter of one segment.
#[derive(Debug, Clone)]
pub struct TaskTerm {
    /// The segment.
    pub seg: Layout,
    /// Curve parameter in [0, 1].
    pub s: f64,
    /// Index into [`RobotSetup::tasks`].
    pub task: usize,
}

impl TaskTerm {
    /// The segment's variables this term depends on.
    fn vars(&self, dynamic: bool) -> Vec<usize> {
        let l = &self.seg;
        let mut v: Vec<usize> = (0..=l.order).flat_map(|c| (0..l.n).map(move |j| l.r(c, j))).collect();
        if dynamic && l.has_h() {
            v.push(l.h());
        }
        v
    }

    /// The rows at `x` (≤ 0 when satisfied).
    pub fn values(&self, x: &[f64], robot: &RobotSetup, out: &mut Vec<f64>) {
        let l = &self.seg;
        let t = &robot.tasks[self.task];
        let cps = DMatrix::from_fn(l.n, l.order + 1, |j, c| x[l.r(c, j)]);
        let curve = BezierCurve::new(cps);
        let q = curve.eval(self.s);
        if t.is_dynamic() && l.has_h() {
            let h = x[l.h()].max(1e-9);
            let qd = curve.derivative(1).eval(self.s) / h;
            let qdd =
                if l.order >= 2 { curve.derivative(2).eval(self.s) / (h * h) } else { DVector::zeros(l.n) };
            t.rows(&*robot.body, q.as_slice(), Some(&qd), Some(&qdd), out);
        } else {
            t.rows(&*robot.body, q.as_slice(), None, None, out);
        }
    }

    /// Appends the linearized rows at `x`.
    pub fn linearize(&self, x: &[f64], robot: &RobotSetup, rows: &mut Vec<LinearizedRow>) {
        let t = &robot.tasks[self.task];
        let mut base = Vec::new();
        self.values(x, robot, &mut base);
        let mut grads: Vec<Vec<(usize, f64)>> = vec![Vec::new(); base.len()];
        let mut xp = x.to_vec();
        let (mut up, mut down) = (Vec::new(), Vec::new());
        for i in self.vars(t.is_dynamic()) {
            let step = FD_STEP * x[i].abs().max(1.0);
            xp[i] = x[i] + step;
            up.clear();
            self.values(&xp, robot, &mut up);
            xp[i] = x[i] - step;
            down.clear();
            self.values(&xp, robot, &mut down);
            xp[i] = x[i];
            for (r, g) in grads.iter_mut().enumerate() {
                let d = (up[r] - down[r]) / (2.0 * step);
                if d != 0.0 {
                    g.push((i, d));
                }
            }
        }
        for (value, grad) in base.into_iter().zip(grads) {
            rows.push(LinearizedRow { kind: RowKind::Le, value, grad, conservative: false });
        }
    }
}
