//! What the SQP returns.

use super::settings::IterationLog;
use crate::model::State;
use crate::ocp::Evaluation;
use std::time::Instant;

/// How the SQP ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Converged, with every corridor constraint satisfied.
    Optimal,
    /// Converged to a point that still violates the corridor: no feasible plan was found.
    Infeasible,
    /// Iteration limit reached.
    MaxIterations,
    /// The QP backend failed repeatedly.
    QpFailure,
    /// The first iterate could not be evaluated (the vehicle leaves the road's frame).
    InvalidStart,
    /// The deadline (`Settings::max_time`) passed first.
    TimeLimit,
}

/// Where the solve time went.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Rollouts, Jacobians, body-point projections and the objective, s.
    pub evaluate_s: f64,
    /// Building the sparse QP, s.
    pub assemble_s: f64,
    /// Inside the QP backend, s.
    pub qp_s: f64,
}

impl Timing {
    /// Adds another solve's times.
    pub fn add(&mut self, other: &Timing) {
        self.evaluate_s += other.evaluate_s;
        self.assemble_s += other.assemble_s;
        self.qp_s += other.qp_s;
    }
}

/// A plan and how it was found.
#[derive(Debug, Clone)]
pub struct Solution {
    /// SQP outcome.
    pub status: Status,
    /// Inputs `kappa_0 .. kappa_{N-1}`.
    pub kappas: Vec<f64>,
    /// Exact rollout `z_0 .. z_N`.
    pub states: Vec<State>,
    /// Trailer-axle lateral offsets `0..=N`.
    pub trailer_e: Vec<f64>,
    /// `J_e + J_kappa`.
    pub cost: f64,
    /// `J_e`.
    pub j_e: f64,
    /// `J_kappa`.
    pub j_kappa: f64,
    /// Largest corridor violation of any body point (margin included), m.
    pub violation_max: f64,
    /// SQP iterations.
    pub iterations: usize,
    /// Interior-point iterations over all QPs.
    pub qp_iterations: u64,
    /// Wall time of the solve, s.
    pub solve_time_s: f64,
    /// Per-iteration log.
    pub history: Vec<IterationLog>,
    /// Penalty weight used.
    pub penalty: f64,
    /// Time split.
    pub timing: Timing,
}

impl Solution {
    /// Adds the iterations and times of an earlier solve this one continued from.
    pub(crate) fn absorb(&mut self, earlier: &Solution) {
        self.iterations += earlier.iterations;
        self.qp_iterations += earlier.qp_iterations;
        self.timing.evaluate_s += earlier.timing.evaluate_s;
        self.timing.qp_s += earlier.timing.qp_s;
        self.timing.assemble_s += earlier.timing.assemble_s;
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish(
        ev: Evaluation,
        status: Status,
        iterations: usize,
        qp_iterations: u64,
        history: Vec<IterationLog>,
        t0: Instant,
    ) -> Solution {
        Solution {
            status,
            cost: ev.cost(),
            j_e: ev.j_e,
            j_kappa: ev.j_kappa,
            violation_max: ev.violation_max,
            kappas: ev.kappas,
            states: ev.states,
            trailer_e: ev.trailer_e,
            iterations,
            qp_iterations,
            solve_time_s: t0.elapsed().as_secs_f64(),
            history,
            penalty: 0.0,
            timing: Timing::default(),
        }
    }
}
