//! Convex quadratic programs and the backends that solve them.
//!
//! The SQP states each subproblem as
//! `minimise 1/2 x'Px + q'x  subject to  A_eq x = b_eq,  A_in x <= b_in`
//! with `P` symmetric positive semidefinite, stored as its upper triangle. Backends implement
//! [`QpBackend`]; [`ClarabelBackend`] is the reference one.

mod clarabel_backend;
mod sparse;

pub use clarabel_backend::ClarabelBackend;
pub use sparse::{CscMatrix, TripletBuilder};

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

/// A QP solver.
pub trait QpBackend {
    /// Solves `qp`, writing the solution into `out` (reusing its buffers).
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus;

    /// A short name for reports.
    fn name(&self) -> &'static str;
}
