//! The reference QP backend: Clarabel's sparse interior-point method.

use super::{QpBackend, QpProblem, QpSolution, QpStatus};
use clarabel::algebra::CscMatrix as ClCsc;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

/// Clarabel with settings suited to the SQP subproblems.
#[derive(Debug, Clone)]
pub struct ClarabelBackend {
    /// Interior-point iteration limit.
    pub max_iter: u32,
    /// Gap and feasibility tolerance.
    pub tolerance: f64,
}

impl Default for ClarabelBackend {
    fn default() -> Self {
        ClarabelBackend {
            max_iter: 200,
            tolerance: 1e-9,
        }
    }
}

fn to_clarabel(m: &super::CscMatrix) -> ClCsc<f64> {
    ClCsc::new(
        m.m,
        m.n,
        m.colptr.clone(),
        m.rowval.clone(),
        m.nzval.clone(),
    )
}

impl QpBackend for ClarabelBackend {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        // Clarabel asserts on malformed matrices; a QP that is not well formed is a failure
        // to report, not a reason to abort.
        if !qp.is_well_formed() {
            return QpStatus::Failed;
        }
        let p = to_clarabel(qp.p);
        let a = to_clarabel(qp.a);
        let n_in = qp.a.m - qp.n_eq;
        let mut cones: Vec<SupportedConeT<f64>> = Vec::with_capacity(2);
        if qp.n_eq > 0 {
            cones.push(ZeroConeT(qp.n_eq));
        }
        if n_in > 0 {
            cones.push(NonnegativeConeT(n_in));
        }
        let settings = DefaultSettings::<f64> {
            verbose: false,
            max_iter: self.max_iter,
            tol_gap_abs: self.tolerance,
            tol_gap_rel: self.tolerance,
            tol_feas: self.tolerance,
            ..DefaultSettings::default()
        };
        let mut solver = match DefaultSolver::new(&p, qp.q, &a, qp.b, &cones, settings) {
            Ok(s) => s,
            Err(_) => return QpStatus::Failed,
        };
        solver.solve();
        let sol = &solver.solution;
        out.x.clear();
        out.x.extend_from_slice(&sol.x);
        out.y.clear();
        out.y.extend_from_slice(&sol.z);
        out.iterations = sol.iterations;
        match sol.status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            _ => QpStatus::Failed,
        }
    }

    fn name(&self) -> &'static str {
        "clarabel"
    }
}
