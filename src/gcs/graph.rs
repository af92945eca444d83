//! A graph of convex sets: vertices carry a variable in a convex set, edges carry convex
//! constraints and costs on the pair of endpoint variables.
//!
//! Sets and costs are written in conic form over *local* variable indices, which makes
//! their perspective mechanical: every constant `k` becomes `k·φ`.

/// Index of a vertex.
pub type VertexId = usize;
/// Index of an edge.
pub type EdgeId = usize;

/// An affine expression `Σ cᵢ·xᵢ + k` over local variable indices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AffineExpr {
    /// `(local variable, coefficient)` pairs.
    pub terms: Vec<(usize, f64)>,
    /// The constant `k`.
    pub constant: f64,
}

impl AffineExpr {
    /// `Σ terms + constant`.
    pub fn new(terms: Vec<(usize, f64)>, constant: f64) -> Self {
        Self { terms, constant }
    }

    /// Value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.terms.iter().map(|&(i, c)| c * x[i]).sum::<f64>() + self.constant
    }

    /// Largest local variable index used, if any.
    pub fn max_var(&self) -> Option<usize> {
        self.terms.iter().map(|t| t.0).max()
    }
}

/// Cone that the rows of a [`Constraint`] must lie in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConeType {
    /// Each row `= 0`.
    Zero,
    /// Each row `≥ 0`.
    Nonneg,
    /// First row `≥ ‖other rows‖₂`.
    Soc,
}

/// A conic constraint: affine rows in a cone.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The cone.
    pub cone: ConeType,
    /// The rows.
    pub rows: Vec<AffineExpr>,
}

impl Constraint {
    /// `e = 0`.
    pub fn eq(e: AffineExpr) -> Self {
        Self { cone: ConeType::Zero, rows: vec![e] }
    }
    /// `e ≥ 0`.
    pub fn ge0(e: AffineExpr) -> Self {
        Self { cone: ConeType::Nonneg, rows: vec![e] }
    }

    /// Largest violation at `x` (0 when satisfied).
    pub fn violation(&self, x: &[f64]) -> f64 {
        match self.cone {
            ConeType::Zero => self.rows.iter().map(|r| r.eval(x).abs()).fold(0.0, f64::max),
            ConeType::Nonneg => self.rows.iter().map(|r| (-r.eval(x)).max(0.0)).fold(0.0, f64::max),
            ConeType::Soc => {
                let t = self.rows[0].eval(x);
                let n = self.rows[1..].iter().map(|r| r.eval(x).powi(2)).sum::<f64>().sqrt();
                (n - t).max(0.0)
            }
        }
    }
}

/// A convex cost over local variables; every form is positively homogeneous in
/// `(x, 1)`, so its perspective is the same expression with constants times `φ`.
#[derive(Debug, Clone, PartialEq)]
pub enum Cost {
    /// `e(x)`.
    Linear(AffineExpr),
    /// `‖(e₁(x), …)‖₂`.
    Norm(Vec<AffineExpr>),
    /// `‖(e₁(x), …)‖₂² / d(x)` with `d(x) > 0` on the set.
    QuadOverLin {
        /// Numerator rows.
        num: Vec<AffineExpr>,
        /// Denominator.
        den: AffineExpr,
    },
}

impl Cost {
    /// Value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        match self {
            Cost::Linear(e) => e.eval(x),
            Cost::Norm(rows) => rows.iter().map(|r| r.eval(x).powi(2)).sum::<f64>().sqrt(),
            Cost::QuadOverLin { num, den } => {
                let n2: f64 = num.iter().map(|r| r.eval(x).powi(2)).sum();
                if n2 == 0.0 {
                    0.0
                } else {
                    n2 / den.eval(x)
                }
            }
        }
    }

    fn for_each_expr(&self, mut f: impl FnMut(&AffineExpr)) {
        match self {
            Cost::Linear(e) => f(e),
            Cost::Norm(rows) => rows.iter().for_each(f),
            Cost::QuadOverLin { num, den } => {
                num.iter().for_each(&mut f);
                f(den);
            }
        }
    }
}

/// A vertex: `dim` variables constrained to a convex set, with convex costs.
#[derive(Debug, Clone, Default)]
pub struct Vertex {
    /// Human-readable name (for reports).
    pub name: String,
    /// Number of scalar variables.
    pub dim: usize,
    /// The convex set, as conic constraints over `0..dim`.
    pub constraints: Vec<Constraint>,
    /// Costs over `0..dim`.
    pub costs: Vec<Cost>,
    /// Constraints of the set that the restriction enforces but the relaxation leaves out
    /// (a cheaper, looser relaxation that is still a valid lower bound; see
    /// `trajopt::TranscriptionSettings`).
    pub restriction_only: Vec<Constraint>,
    /// Constraints the relaxation enforces but the restriction leaves out (e.g. the duration
    /// ranges of piecewise-McCormick copies of a region, which shape the flows; a restricted
    /// path is then solved on the region itself).
    pub relaxation_only: Vec<Constraint>,
}

impl Vertex {
    /// Every constraint of the vertex in the relaxation.
    pub fn relaxation_constraints(&self) -> impl Iterator<Item = &Constraint> {
        self.constraints.iter().chain(&self.relaxation_only)
    }
}

/// A directed edge with constraints and costs over `[x_u (0..dim_u), x_v (dim_u..)]`.
#[derive(Debug, Clone)]
pub struct Edge {
    /// Tail.
    pub u: VertexId,
    /// Head.
    pub v: VertexId,
    /// Constraints over the stacked endpoint variables.
    pub constraints: Vec<Constraint>,
    /// Costs over the stacked endpoint variables.
    pub costs: Vec<Cost>,
}

/// A graph of convex sets.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Edges.
    pub edges: Vec<Edge>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a vertex and returns its id.
    pub fn add_vertex(&mut self, v: Vertex) -> VertexId {
        self.vertices.push(v);
        self.vertices.len() - 1
    }

    /// Adds an edge `u → v` and returns its id.
    pub fn add_edge(
        &mut self,
        u: VertexId,
        v: VertexId,
        constraints: Vec<Constraint>,
        costs: Vec<Cost>,
    ) -> EdgeId {
        self.edges.push(Edge { u, v, constraints, costs });
        self.edges.len() - 1
    }

    /// Out-edges and in-edges of every vertex, restricted to `active` edges.
    pub fn incidence(&self, active: &[bool]) -> (Vec<Vec<EdgeId>>, Vec<Vec<EdgeId>>) {
        let mut out = vec![Vec::new(); self.vertices.len()];
        let mut inc = vec![Vec::new(); self.vertices.len()];
        for (i, e) in self.edges.iter().enumerate() {
            if active[i] {
                out[e.u].push(i);
                inc[e.v].push(i);
            }
        }
        (out, inc)
    }

    /// Local variables of `u` referenced by the constraints or costs of its out-edges
    /// (sorted, unique). The relaxation needs only these in the tail copies.
    pub fn tail_support(&self, u: VertexId, out_edges: &[EdgeId]) -> Vec<usize> {
        self.support(u, out_edges, true)
    }

    /// Local variables of `v` referenced by the constraints or costs of its in-edges.
    pub fn head_support(&self, v: VertexId, in_edges: &[EdgeId]) -> Vec<usize> {
        self.support(v, in_edges, false)
    }

    fn support(&self, x: VertexId, edges: &[EdgeId], as_tail: bool) -> Vec<usize> {
        let dim = self.vertices[x].dim;
        let mut used = vec![false; dim];
        for &e in edges {
            let edge = &self.edges[e];
            let du = self.vertices[edge.u].dim;
            let mut mark = |ex: &AffineExpr| {
                for &(i, _) in &ex.terms {
                    let local = if as_tail { (i < du).then_some(i) } else { i.checked_sub(du) };
                    if let Some(l) = local.filter(|&l| l < dim) {
                        used[l] = true;
                    }
                }
            };
            for c in &edge.constraints {
                c.rows.iter().for_each(&mut mark);
            }
            for c in &edge.costs {
                c.for_each_expr(&mut mark);
            }
        }
        (0..dim).filter(|&i| used[i]).collect()
    }

    /// Marks the edges that lie on some `source → target` walk: the tail is reachable from
    /// the source, the head reaches the target, no edge enters the source or leaves the target.
    pub fn edges_on_source_target_walks(&self, source: VertexId, target: VertexId) -> Vec<bool> {
        let n = self.vertices.len();
        let all = vec![true; self.edges.len()];
        let (out, inc) = self.incidence(&all);
        let reach = |start: VertexId, adj: &Vec<Vec<EdgeId>>, forward: bool, blocked: VertexId| {
            let mut seen = vec![false; n];
            let mut stack = vec![start];
            seen[start] = true;
            while let Some(x) = stack.pop() {
                if x == blocked && x != start {
                    continue;
                }
                for &e in &adj[x] {
                    let y = if forward { self.edges[e].v } else { self.edges[e].u };
                    if !seen[y] {
                        seen[y] = true;
                        stack.push(y);
                    }
                }
            }
            seen
        };
        let from_s = reach(source, &out, true, target);
        let to_t = reach(target, &inc, false, source);
        self.edges
            .iter()
            .map(|e| e.v != source && e.u != target && from_s[e.u] && to_t[e.v] && e.u != e.v)
            .collect()
    }
}
