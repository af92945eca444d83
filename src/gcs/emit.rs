//! Writing local constraints and costs into a global conic program, optionally in
//! perspective (constants multiplied by a flow variable).

use super::graph::{AffineExpr, ConeType, Constraint, Cost};
use crate::conic::{ConicProgram, Term, Var};

/// Maps local variable indices to program variables; `phi` is the perspective variable
/// (`None` for the plain, non-perspective form).
pub(crate) struct Emitter<'a> {
    pub prog: &'a mut ConicProgram,
    buf: Vec<Term>,
}

impl<'a> Emitter<'a> {
    pub fn new(prog: &'a mut ConicProgram) -> Self {
        Self { prog, buf: Vec::new() }
    }

    /// Fills `buf` with the mapped terms of `e`; returns the constant left over.
    fn fill(buf: &mut Vec<Term>, e: &AffineExpr, map: &impl Fn(usize) -> Var, phi: Option<Var>) -> f64 {
        buf.clear();
        buf.extend(e.terms.iter().map(|&(i, c)| (map(i), c)));
        match phi {
            Some(p) if e.constant != 0.0 => {
                buf.push((p, e.constant));
                0.0
            }
            Some(_) => 0.0,
            None => e.constant,
        }
    }

    /// Adds constraint `c` over mapped variables.
    pub fn constraint(&mut self, c: &Constraint, map: &impl Fn(usize) -> Var, phi: Option<Var>) {
        match c.cone {
            ConeType::Zero => {
                for r in &c.rows {
                    let k = Self::fill(&mut self.buf, r, map, phi);
                    self.prog.add_eq(&self.buf, k);
                }
            }
            ConeType::Nonneg => {
                for r in &c.rows {
                    let k = Self::fill(&mut self.buf, r, map, phi);
                    self.prog.add_ge0(&self.buf, k);
                }
            }
            ConeType::Soc => {
                let rows = &c.rows;
                self.prog.add_soc_with(rows.len(), |i, buf| Self::fill(buf, &rows[i], map, phi));
            }
        }
    }

    /// Adds cost `c` (times `weight`) to the objective, with epigraph variables where needed.
    pub fn cost(&mut self, c: &Cost, map: &impl Fn(usize) -> Var, phi: Option<Var>) {
        match c {
            Cost::Linear(e) => {
                for &(i, a) in &e.terms {
                    self.prog.add_linear_cost(map(i), a);
                }
                match phi {
                    Some(p) => self.prog.add_linear_cost(p, e.constant),
                    None => self.prog.add_objective_offset(e.constant),
                }
            }
            Cost::Norm(rows) => {
                let t = self.prog.add_vars(1);
                self.prog.add_linear_cost(t, 1.0);
                self.prog.add_soc_with(rows.len() + 1, |i, buf| {
                    if i == 0 {
                        buf.push((t, 1.0));
                        0.0
                    } else {
                        Self::fill(buf, &rows[i - 1], map, phi)
                    }
                });
            }
            Cost::QuadOverLin { num, den } => {
                // t·den ≥ ‖num‖²  ⇔  (t + den, t − den, 2·num) ∈ SOC.
                let t = self.prog.add_vars(1);
                self.prog.add_linear_cost(t, 1.0);
                self.prog.add_soc_with(num.len() + 2, |i, buf| match i {
                    0 | 1 => {
                        let sign = if i == 0 { 1.0 } else { -1.0 };
                        let k = Self::fill(buf, den, map, phi);
                        for term in buf.iter_mut() {
                            term.1 *= sign;
                        }
                        buf.push((t, 1.0));
                        sign * k
                    }
                    _ => {
                        let k = Self::fill(buf, &num[i - 2], map, phi);
                        for term in buf.iter_mut() {
                            term.1 *= 2.0;
                        }
                        2.0 * k
                    }
                });
            }
        }
    }
}
