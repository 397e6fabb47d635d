//! SQP settings and the per-iteration log.

use crate::ocp::Evaluation;
use serde::Serialize;

/// Tunable parameters of the SQP.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Iteration limit.
    pub max_iterations: usize,
    /// Start the L-infinity objectives from the j3 (K = 1/2) optimum.
    pub warm_start_epigraph: bool,
    /// Stop when the largest curvature step is below this (1/m) ...
    pub tol_step: f64,
    /// ... or the predicted merit reduction is below this times (1 + |merit|) ...
    pub tol_reduction: f64,
    /// The same for the L-infinity objectives, whose SQP converges only linearly (their
    /// optima are degenerate plateaus): a looser relative tolerance, within about
    /// 1e-5 relative (0.03 mm on a 3 m maximum) of the optimum.
    pub tol_reduction_epigraph: f64,
    /// ... and no body point is outside its corridor by more than this, m.
    pub tol_violation: f64,
    /// First trust-region radius on the curvature step, 1/m.
    pub initial_trust: f64,
    /// Largest trust-region radius.
    pub max_trust: f64,
    /// Smallest trust-region radius before the SQP gives up.
    pub min_trust: f64,
    /// Ratio of actual to predicted reduction needed to accept a step.
    pub eta_accept: f64,
    /// First weight of the L1 penalty on corridor violations (raised from the QP's multiplier
    /// estimates as needed).
    pub penalty: f64,
    /// Largest penalty weight.
    pub max_penalty: f64,
    /// A corridor row enters the QP when the point is closer than this to its bound, m.
    pub activation_distance: f64,
    /// Leave out the projection of body points provably farther than the activation distance
    /// from both corridor bounds (same iterates, fewer projections; off only to compare).
    pub skip_far_points: bool,
    /// For L-infinity objectives, a point enters the epigraph when its |offset| is within
    /// this of the current maximum, m.
    pub epigraph_window: f64,
    /// Wall-clock budget of a solve, s (DESIGN "Bounded time"): the SQP stops with
    /// [`Status::TimeLimit`](super::Status::TimeLimit) once it has passed.
    pub max_time: Option<f64>,
    /// With `max_time`: stop early enough to leave this many times the duration of one
    /// evaluation of an iterate before the deadline (time for the work after the solve, such
    /// as the pipeline's independent check).
    pub reserve_evaluations: f64,
}

impl Settings {
    /// When a solve started at `start` must end: `max_time` later (none without a finite,
    /// non-negative `max_time`).
    pub fn deadline(&self, start: std::time::Instant) -> Option<std::time::Instant> {
        self.max_time
            .filter(|t| t.is_finite() && *t >= 0.0)
            .map(|t| start + std::time::Duration::from_secs_f64(t))
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: 100,
            warm_start_epigraph: true,
            tol_step: 1e-9,
            tol_reduction: 1e-10,
            tol_reduction_epigraph: 1e-5,
            tol_violation: 1e-9,
            initial_trust: 0.02,
            max_trust: 0.2,
            min_trust: 1e-12,
            eta_accept: 1e-4,
            penalty: 100.0,
            max_penalty: 1e9,
            activation_distance: 2.0,
            skip_far_points: true,
            epigraph_window: 1.0,
            max_time: None,
            reserve_evaluations: 0.0,
        }
    }
}

/// One line of the SQP log.
#[derive(Debug, Clone, Serialize)]
pub struct IterationLog {
    /// Iteration number.
    pub iteration: usize,
    /// Objective of the trial point.
    pub cost: f64,
    /// Corridor violation (sum) of the trial point, m.
    pub violation: f64,
    /// Largest curvature step.
    pub step: f64,
    /// Predicted merit reduction.
    pub predicted: f64,
    /// Actual / predicted.
    pub ratio: f64,
    /// Trust radius used.
    pub trust: f64,
    /// Whether the step was taken.
    pub accepted: bool,
}

impl IterationLog {
    pub(crate) fn new(
        iteration: usize,
        ev: &Evaluation,
        step: f64,
        predicted: f64,
        ratio: f64,
        trust: f64,
        accepted: bool,
    ) -> Self {
        IterationLog {
            iteration,
            cost: ev.cost(),
            violation: ev.violation_sum,
            step,
            predicted,
            ratio,
            trust,
            accepted,
        }
    }

    pub(crate) fn failed(iteration: usize, trust: f64) -> Self {
        IterationLog {
            iteration,
            cost: f64::NAN,
            violation: f64::NAN,
            step: 0.0,
            predicted: 0.0,
            ratio: f64::NAN,
            trust,
            accepted: false,
        }
    }
}
