//! Sequential quadratic programming for the path-planning OCP.
//!
//! Each iteration linearises the exact rollout of the current curvature sequence (dynamics,
//! trailer-axle and body-point offsets) and solves one sparse convex QP in the step
//! `(dz_1..dz_N, dkappa_1..dkappa_{N-1})`: the objective is Gauss-Newton for the
//! least-squares objectives and an epigraph for the L-infinity ones; body-point corridor
//! constraints are elastic (an L1 penalty on slacks, so every QP is feasible); curvature
//! limits, rate limits and a trust-region box on the curvature step are hard. The step is
//! accepted on the ratio of actual to predicted reduction of the exact-penalty merit
//! `J + mu * violation`, evaluated on the exact rollout of the new curvature sequence, and the
//! trust region adapts. The iterate is therefore always a rollout: the returned plan is exact.

mod assemble;
mod settings;
mod solution;
mod start;

pub use settings::{IterationLog, Settings};
pub use solution::{Solution, Status, Timing};
pub use start::{initial_guess, tracking_guess};

use crate::ocp::{Evaluation, Evaluator, Problem};
use crate::qp::{QpBackend, QpStatus};
use assemble::QpWorkspace;
use std::time::Instant;

/// The QP subproblem of one SQP iteration, assembled around an evaluated iterate exactly as
/// [`solve`] assembles it: for benchmarks of the assembly alone, and for tools that inspect
/// the subproblems or hand them to a backend of their own. Its buffers are reused, so
/// assembling again around an iterate of the same problem does not allocate.
pub struct Subproblem {
    ws: QpWorkspace,
}

impl Subproblem {
    /// Empty buffers for subproblems (sized on first use).
    pub fn new() -> Subproblem {
        Subproblem {
            ws: QpWorkspace::new(),
        }
    }

    /// Assembles the QP in the step around `ev` (an evaluation with Jacobians by
    /// `evaluator`, of the same `problem`) with trust radius `delta` on the curvature step
    /// and exact-penalty weight `mu`. Returns the constant the model merit adds to the QP's
    /// objective.
    pub fn assemble(
        &mut self,
        problem: &Problem,
        evaluator: &Evaluator<'_>,
        ev: &Evaluation,
        delta: f64,
        mu: f64,
        settings: &Settings,
    ) -> f64 {
        self.ws
            .assemble(problem, evaluator, ev, None, delta, mu, settings)
    }

    /// The last assembled QP.
    pub fn qp(&self) -> &crate::qp::StageQp {
        self.ws.qp()
    }
}

impl Default for Subproblem {
    fn default() -> Self {
        Self::new()
    }
}

/// Solves `problem` with the given backend.
pub fn solve(problem: &Problem, settings: &Settings, backend: &mut dyn QpBackend) -> Solution {
    let t0 = Instant::now();
    if problem.objective.is_epigraph() && settings.warm_start_epigraph {
        // The L-infinity SQP converges only linearly; starting it from the balanced
        // least-squares optimum (j3, K = 1/2), which the quadratic SQP reaches in a few
        // iterations, saves most of its iterations.
        let mut ls = problem.clone();
        ls.objective = crate::ocp::Objective::WeightedCentering;
        ls.k = 0.5;
        let first = solve_from(&ls, settings, backend, initial_guess(&ls), t0);
        if first.status == Status::Optimal {
            let mut sol = solve_from(problem, settings, backend, first.kappas.clone(), t0);
            sol.iterations += first.iterations;
            sol.qp_iterations += first.qp_iterations;
            sol.timing.evaluate_s += first.timing.evaluate_s;
            sol.timing.qp_s += first.timing.qp_s;
            sol.timing.assemble_s += first.timing.assemble_s;
            return sol;
        }
    }
    solve_from(problem, settings, backend, initial_guess(problem), t0)
}

/// Solves `problem` from the curvature sequence `kappas` (which must satisfy the curvature
/// and rate limits, e.g. [`initial_guess`] or a previous plan). `t0` starts the clock.
pub fn solve_from(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    kappas: Vec<f64>,
    t0: Instant,
) -> Solution {
    let mut evaluator = Evaluator::new(problem);
    if settings.skip_far_points {
        evaluator = evaluator.skipping_far_points(settings.activation_distance);
    }
    let mut kappas = kappas;
    let mut ev = Evaluation::default();
    let mut trial = Evaluation::default();
    let mut soc = Evaluation::default();
    let mut eval_time = 0.0;
    let te = Instant::now();
    evaluator.evaluate(&kappas, true, &mut ev);
    eval_time += te.elapsed().as_secs_f64();
    let mut ws = QpWorkspace::new();
    let mut history = Vec::new();
    if !ev.valid {
        // The given start leaves the road's frame (on a curve tighter than the vehicle can
        // follow, the trailer folds in beyond the centre of curvature): start instead from a
        // closed-loop rollout that steers the tractor towards the outside of curves.
        let te = Instant::now();
        for (outside, on_road) in start::OUTSIDE_FRACTIONS {
            let guess = tracking_guess(problem, outside, on_road);
            evaluator.evaluate(&guess, true, &mut ev);
            if ev.valid {
                kappas = guess;
                break;
            }
        }
        eval_time += te.elapsed().as_secs_f64();
    }
    if !ev.valid {
        return Solution::finish(ev, Status::InvalidStart, 0, 0, history, t0);
    }
    // The exact-penalty weight must exceed the multipliers of the corridor rows, but no more
    // than needed: a huge weight lets round-off-sized violations of a trial step swamp its
    // gain in the objective (the Maratos effect) and the trust region collapses. Start
    // moderate and raise it from the QP's multiplier estimates.
    let mut mu = settings.penalty;
    let mut delta = settings.initial_trust;
    let mut status = Status::MaxIterations;
    let mut iterations = 0;
    let mut qp_iterations = 0u64;
    let mut use_trial_rows = false;
    let mut missing_retries = 0;
    let mut raised_at_slack: Option<f64> = None;
    for it in 1..=settings.max_iterations {
        iterations = it;
        if use_trial_rows {
            // Points the trial step pushed across a bound get rows; their records at the
            // current iterate must be exact.
            for idx in 0..trial.points.len() {
                let t = &trial.points[idx];
                if t.e > t.upper || t.e < t.lower {
                    evaluator.refine(&mut ev, idx);
                }
            }
        }
        let trial_rows = if use_trial_rows { Some(&trial) } else { None };
        let (qp_status, model_value) = ws.solve(
            problem, &evaluator, &ev, trial_rows, delta, mu, settings, backend, None,
        );
        qp_iterations += ws.last_qp_iterations() as u64;
        if matches!(qp_status, QpStatus::Infeasible | QpStatus::Failed) {
            delta *= 0.25;
            history.push(settings::IterationLog::failed(it, delta));
            if delta < settings.min_trust {
                status = Status::QpFailure;
                break;
            }
            continue;
        }
        // Raise the penalty for the next iteration when a multiplier comes close to it (the
        // slack of that row would otherwise be cheaper than satisfying it) — but only while
        // raising pays: when the slacks of the linearisation did not shrink after the last
        // raise, the violation is not a matter of price (the corridor is infeasible, locally
        // at least) and a larger weight would only make the QPs ill-conditioned.
        let lambda = ws.max_corridor_dual();
        let slack = ws.slack_sum();
        let raise_pays = slack <= settings.tol_violation
            || raised_at_slack.is_none_or(|s0: f64| slack < 0.9 * s0);
        let mu_next = if lambda > 0.5 * mu && raise_pays && mu < settings.max_penalty {
            raised_at_slack = Some(slack);
            (2.0 * lambda).max(4.0 * mu).min(settings.max_penalty)
        } else {
            mu
        };
        let merit0 = ev.cost() + mu * ev.violation_sum;
        let pred = merit0 - model_value;
        let step = ws.step_kappa_max();
        let tol = if problem.objective.is_epigraph() {
            settings.tol_reduction_epigraph
        } else {
            settings.tol_reduction
        };
        if pred <= tol * (1.0 + merit0.abs()) {
            if ev.violation_max <= settings.tol_violation {
                status = Status::Optimal;
                history.push(settings::IterationLog::new(
                    it, &ev, 0.0, pred, 1.0, delta, true,
                ));
                break;
            }
            if mu_next == mu && slack > settings.tol_violation {
                // A stationary point of the exact-penalty merit that violates the corridor,
                // and a larger weight does not reduce the linearised violation: the least
                // violation this start reaches. Waiting for the trust region to collapse
                // would only cost more QPs.
                status = Status::Infeasible;
                history.push(settings::IterationLog::new(
                    it, &ev, 0.0, pred, 1.0, delta, true,
                ));
                break;
            }
        }
        let mut trial_kappas = std::mem::take(&mut trial.kappas);
        ws.trial_kappas(problem, &kappas, &mut trial_kappas);
        let te = Instant::now();
        evaluator.evaluate(&trial_kappas, true, &mut trial);
        eval_time += te.elapsed().as_secs_f64();
        let mut merit1 = trial.cost() + mu * trial.violation_sum;
        let mut rho = if pred > 0.0 {
            (merit0 - merit1) / pred
        } else {
            -1.0
        };
        if trial.valid && rho < settings.eta_accept && trial.violation_sum > ev.violation_sum {
            // The step was spoiled by the curvature of the corridor constraints: try a
            // second-order correction before shrinking the trust region.
            for idx in ws.corridor_points() {
                evaluator.refine(&mut trial, idx);
            }
            let st = ws.solve_soc(&ev, &trial, backend, None);
            if matches!(st, QpStatus::Solved | QpStatus::AlmostSolved) {
                let mut soc_kappas = std::mem::take(&mut soc.kappas);
                ws.trial_kappas(problem, &kappas, &mut soc_kappas);
                let te = Instant::now();
                evaluator.evaluate(&soc_kappas, true, &mut soc);
                eval_time += te.elapsed().as_secs_f64();
                let m = soc.cost() + mu * soc.violation_sum;
                let r = (merit0 - m) / pred;
                if soc.valid && r >= settings.eta_accept {
                    std::mem::swap(&mut trial, &mut soc);
                    merit1 = m;
                    rho = r;
                }
            }
        }
        let _ = merit1;
        let accept = trial.valid && rho >= settings.eta_accept;
        mu = mu_next;
        history.push(settings::IterationLog::new(
            it, &trial, step, pred, rho, delta, accept,
        ));
        if accept {
            std::mem::swap(&mut ev, &mut trial);
            kappas.copy_from_slice(&ev.kappas);
            missing_retries = 0;
            use_trial_rows = false;
            if rho > 0.5 && step > 0.8 * delta {
                delta = (2.0 * delta).min(settings.max_trust);
            } else if rho < 0.25 {
                delta = (0.5 * delta).max(settings.min_trust);
            }
            if step <= settings.tol_step && ev.violation_max <= settings.tol_violation {
                status = Status::Optimal;
                break;
            }
        } else {
            use_trial_rows = trial.valid;
            // A step spoiled only by points that had no row in the QP is retried with those
            // rows and the same trust region (at most a few times in a row).
            if trial.valid && missing_retries < 3 && ws.trial_hits_missing_rows(&trial) {
                missing_retries += 1;
                continue;
            }
            delta = 0.25 * step.min(delta);
            if delta < settings.min_trust {
                status = if ev.violation_max <= settings.tol_violation {
                    Status::Optimal
                } else {
                    Status::Infeasible
                };
                break;
            }
        }
    }
    if status == Status::MaxIterations && ev.violation_max > settings.tol_violation {
        status = Status::MaxIterations;
    }
    let mut sol = Solution::finish(ev, status, iterations, qp_iterations, history, t0);
    sol.penalty = mu;
    sol.timing = Timing {
        evaluate_s: eval_time,
        qp_s: ws.qp_time,
        assemble_s: ws.assemble_time,
    };
    sol
}

/// `target` clamped into `[prev - rate, prev + rate] ∩ [-max, max]` (non-empty whenever
/// `|prev| <= max`).
#[inline]
pub(crate) fn clamp_step(target: f64, prev: f64, rate: f64, max: f64) -> f64 {
    let lo = (prev - rate).max(-max);
    let hi = (prev + rate).min(max);
    target.clamp(lo.min(hi), hi.max(lo))
}
