//! Program data: variables, rows grouped into cones, objective.

/// Index of a scalar decision variable.
pub type Var = usize;

/// One linear term `coef · x[var]`.
pub type Term = (Var, f64);

/// Kind of a block of consecutive rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ConeKind {
    /// Every row equals zero.
    Zero,
    /// Every row is nonnegative.
    Nonneg,
    /// The first row bounds the Euclidean norm of the others.
    Soc,
}

/// A contiguous run of rows of one cone kind.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Block {
    pub kind: ConeKind,
    pub rows: usize,
}

/// A sparse conic program under construction.
///
/// Each row is an affine expression `e(x) = Σ cᵢ xᵢ + k`; Clarabel's slack is `s = e(x)`,
/// i.e. `A = −c`, `b = k` in its form `Ax + s = b, s ∈ K`.
#[derive(Debug, Clone, Default)]
pub struct ConicProgram {
    pub(crate) n_vars: usize,
    pub(crate) q: Vec<f64>,
    /// Upper-triangular entries of P (row ≤ col), duplicates summed.
    pub(crate) p: Vec<(usize, usize, f64)>,
    /// Row, column, coefficient of the affine rows (coefficients of e(x), not of A).
    pub(crate) a: Vec<(usize, usize, f64)>,
    pub(crate) k: Vec<f64>,
    pub(crate) blocks: Vec<Block>,
    /// Constant added to the reported objective.
    pub(crate) objective_offset: f64,
}

impl ConicProgram {
    /// An empty program.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `n` variables and returns the index of the first.
    pub fn add_vars(&mut self, n: usize) -> Var {
        let first = self.n_vars;
        self.n_vars += n;
        self.q.resize(self.n_vars, 0.0);
        first
    }

    /// Number of variables.
    pub fn num_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of constraint rows.
    pub fn num_rows(&self) -> usize {
        self.k.len()
    }

    /// Number of second-order cones.
    pub fn num_socs(&self) -> usize {
        self.blocks.iter().filter(|b| b.kind == ConeKind::Soc).count()
    }

    /// Number of stored nonzeros in the constraint matrix.
    pub fn num_nonzeros(&self) -> usize {
        self.a.len()
    }

    fn push_row(&mut self, terms: &[Term], constant: f64) {
        let r = self.k.len();
        for &(v, c) in terms {
            debug_assert!(v < self.n_vars, "variable {v} out of range");
            if c != 0.0 {
                self.a.push((r, v, c));
            }
        }
        self.k.push(constant);
    }

    fn open_block(&mut self, kind: ConeKind, rows: usize) {
        match self.blocks.last_mut() {
            Some(b) if b.kind == kind && kind != ConeKind::Soc => b.rows += rows,
            _ => self.blocks.push(Block { kind, rows }),
        }
    }

    /// Adds `Σ terms + constant = 0`.
    pub fn add_eq(&mut self, terms: &[Term], constant: f64) {
        self.open_block(ConeKind::Zero, 1);
        self.push_row(terms, constant);
    }

    /// Adds `Σ terms + constant ≥ 0`.
    pub fn add_ge0(&mut self, terms: &[Term], constant: f64) {
        self.open_block(ConeKind::Nonneg, 1);
        self.push_row(terms, constant);
    }

    /// Adds `Σ terms ≤ rhs`.
    pub fn add_le(&mut self, terms: &[Term], rhs: f64) {
        self.open_block(ConeKind::Nonneg, 1);
        let r = self.k.len();
        for &(v, c) in terms {
            if c != 0.0 {
                self.a.push((r, v, -c));
            }
        }
        self.k.push(rhs);
    }

    /// Adds `lo ≤ x[v] ≤ hi` (infinite sides are skipped).
    pub fn add_bounds(&mut self, v: Var, lo: f64, hi: f64) {
        if lo.is_finite() {
            self.add_ge0(&[(v, 1.0)], -lo);
        }
        if hi.is_finite() {
            self.add_le(&[(v, 1.0)], hi);
        }
    }

    /// Adds the second-order cone `e₀ ≥ ‖(e₁, …, e_m)‖₂` over affine expressions
    /// `eᵢ = Σ terms + constant`.
    pub fn add_soc(&mut self, rows: &[(&[Term], f64)]) {
        assert!(!rows.is_empty(), "a second-order cone needs at least one row");
        self.open_block(ConeKind::Soc, rows.len());
        for (terms, c) in rows {
            self.push_row(terms, *c);
        }
    }

    /// Adds a second-order cone whose rows are given row by row through a callback, so
    /// callers need not allocate: `row(i, &mut terms) -> constant` fills the terms of row `i`.
    pub fn add_soc_with(&mut self, n_rows: usize, mut row: impl FnMut(usize, &mut Vec<Term>) -> f64) {
        assert!(n_rows > 0, "a second-order cone needs at least one row");
        self.open_block(ConeKind::Soc, n_rows);
        let mut buf = Vec::new();
        for i in 0..n_rows {
            buf.clear();
            let c = row(i, &mut buf);
            self.push_row(&buf, c);
        }
    }

    /// Adds the rotated cone `2·u·v ≥ ‖w‖², u ≥ 0, v ≥ 0` as the second-order cone
    /// `(u + v, u − v, √2·w)`.
    pub fn add_rotated_soc(&mut self, u: (&[Term], f64), v: (&[Term], f64), w: &[(&[Term], f64)]) {
        let n_rows = 2 + w.len();
        self.open_block(ConeKind::Soc, n_rows);
        let mut sum: Vec<Term> = u.0.to_vec();
        sum.extend_from_slice(v.0);
        self.push_row(&sum, u.1 + v.1);
        let mut diff: Vec<Term> = u.0.to_vec();
        diff.extend(v.0.iter().map(|&(i, c)| (i, -c)));
        self.push_row(&diff, u.1 - v.1);
        let s2 = std::f64::consts::SQRT_2;
        let mut scaled = Vec::new();
        for (terms, c) in w {
            scaled.clear();
            scaled.extend(terms.iter().map(|&(i, a)| (i, s2 * a)));
            self.push_row(&scaled, s2 * c);
        }
    }

    /// Adds `c · x[v]` to the objective.
    pub fn add_linear_cost(&mut self, v: Var, c: f64) {
        self.q[v] += c;
    }

    /// Adds `½ · c · x[i] · x[j]` (for i = j) or `c · x[i] · x[j]` (for i ≠ j) to the objective.
    pub fn add_quadratic_cost(&mut self, i: Var, j: Var, c: f64) {
        let (r, s) = if i <= j { (i, j) } else { (j, i) };
        self.p.push((r, s, c));
    }

    /// Adds a constant to the reported objective.
    pub fn add_objective_offset(&mut self, c: f64) {
        self.objective_offset += c;
    }
}
