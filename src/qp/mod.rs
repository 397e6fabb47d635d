//! Convex quadratic programs and the backends that solve them.
//!
//! The SQP states each subproblem as
//! `minimise 1/2 x'Px + q'x  subject to  A_eq x = b_eq,  A_in x <= b_in`
//! with `P` symmetric positive semidefinite, stored as its upper triangle. Backends implement
//! [`QpBackend`]; [`ClarabelBackend`] is the general reference, [`RiccatiBackend`] the
//! stage-wise one that exploits the SQP's structure ([`StageLayout`]); [`QpChoice`] selects
//! one.

mod clarabel_backend;
mod riccati;
mod sparse;

pub use clarabel_backend::ClarabelBackend;
pub use riccati::RiccatiBackend;
pub use sparse::{CscMatrix, TripletBuilder};

/// Where the stage-wise blocks of an SQP subproblem sit among the QP's columns, for backends
/// that exploit the structure (see [`RiccatiBackend`]). Columns are
/// `[dz_1 .. dz_N (3 each) | dkappa_1 .. dkappa_{N-1} | t (optional) | slacks]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageLayout {
    /// Number of stages `N`; `dz_1 .. dz_N` occupy columns `0 .. 3N`.
    pub stages: usize,
    /// Column of `dkappa_1` (the curvature steps are contiguous).
    pub kappa_offset: usize,
    /// Column of the epigraph variable of the L-infinity objectives.
    pub epigraph: Option<usize>,
    /// Column of the first elastic slack (the slacks are the last columns).
    pub slack_offset: usize,
    /// Number of slack columns.
    pub slacks: usize,
}

/// One QP, borrowed from the caller's workspace.
#[derive(Debug, Clone, Copy)]
pub struct QpProblem<'a> {
    /// Upper triangle of the Hessian, `n x n`.
    pub p: &'a CscMatrix,
    /// Linear cost, length `n`.
    pub q: &'a [f64],
    /// Constraint matrix, equality rows first then inequality rows.
    pub a: &'a CscMatrix,
    /// Right-hand side.
    pub b: &'a [f64],
    /// Number of equality rows at the top of `a`.
    pub n_eq: usize,
    /// The stage structure, when the QP comes from the SQP's assembly.
    pub layout: Option<StageLayout>,
}

impl QpProblem<'_> {
    /// Whether the dimensions agree (`P` is `n x n`, `A` is `m x n`, `q` and `b` match, the
    /// column pointers are complete and monotone, every row index is in range).
    pub fn is_well_formed(&self) -> bool {
        let csc_ok = |c: &CscMatrix| {
            c.colptr.len() == c.n + 1
                && c.colptr[0] == 0
                && c.colptr.windows(2).all(|w| w[0] <= w[1])
                && c.colptr[c.n] == c.rowval.len()
                && c.rowval.len() == c.nzval.len()
                && c.rowval.iter().all(|&r| r < c.m)
        };
        let n = self.p.n;
        csc_ok(self.p)
            && csc_ok(self.a)
            && self.p.m == n
            && self.a.n == n
            && self.q.len() == n
            && self.b.len() == self.a.m
            && self.n_eq <= self.a.m
    }
}

/// Outcome of a QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    /// Solved to the backend's tolerances.
    Solved,
    /// Solved to reduced tolerances.
    AlmostSolved,
    /// The QP has no feasible point.
    Infeasible,
    /// Iteration limit or numerical trouble.
    Failed,
}

/// Statistics and the primal / dual solution of one solve.
#[derive(Debug, Clone, Default)]
pub struct QpSolution {
    /// Primal solution.
    pub x: Vec<f64>,
    /// Multipliers of the constraint rows.
    pub y: Vec<f64>,
    /// Interior-point (or other) iterations.
    pub iterations: u32,
}

/// The QP backends a plan can be run with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QpChoice {
    /// [`ClarabelBackend`], the general sparse reference.
    Clarabel,
    /// [`RiccatiBackend`], the stage-wise interior-point method (with Clarabel as the
    /// fallback on the QPs it does not solve), the default: the same plans, several times
    /// faster.
    #[default]
    Riccati,
}

impl QpChoice {
    /// Every choice, in the order of [`QpChoice::name`]'s documentation.
    pub const ALL: [QpChoice; 2] = [QpChoice::Clarabel, QpChoice::Riccati];

    /// `clarabel` or `riccati`.
    pub fn name(self) -> &'static str {
        match self {
            QpChoice::Clarabel => "clarabel",
            QpChoice::Riccati => "riccati",
        }
    }

    /// The choice named `name` (see [`QpChoice::name`]).
    pub fn parse(name: &str) -> Option<QpChoice> {
        QpChoice::ALL.into_iter().find(|c| c.name() == name)
    }

    /// A fresh backend of this kind.
    pub fn backend(self) -> Box<dyn QpBackend> {
        match self {
            QpChoice::Clarabel => Box::new(ClarabelBackend::default()),
            QpChoice::Riccati => Box::new(RiccatiBackend::default()),
        }
    }
}

/// A QP solver.
pub trait QpBackend {
    /// Solves `qp`, writing the solution into `out` (reusing its buffers).
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus;

    /// A short name for reports.
    fn name(&self) -> &'static str;
}
