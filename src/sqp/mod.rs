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
use assemble::{Correction, QpWorkspace};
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

/// Watches the SQP's progress: called once per iteration with its log line (progress bars,
/// traces).
pub type Observer<'o> = &'o mut dyn FnMut(&IterationLog);

/// Solves `problem` with the given backend.
pub fn solve(problem: &Problem, settings: &Settings, backend: &mut dyn QpBackend) -> Solution {
    solve_observed(problem, settings, backend, &mut |_| {})
}

/// [`solve`], reporting every iteration to `observer`.
pub fn solve_observed(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    observer: Observer<'_>,
) -> Solution {
    let mut work = Workspace::default();
    solve_in(
        problem,
        settings,
        backend,
        &mut work,
        Start::Cold,
        Instant::now(),
        observer,
    )
}

/// Solves `problem` from the curvature sequence `kappas` (which must satisfy the curvature
/// and rate limits, e.g. [`initial_guess`] or a previous plan). `t0` starts the clock (and the
/// deadline of `settings.max_time`).
pub fn solve_from(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    kappas: Vec<f64>,
    t0: Instant,
) -> Solution {
    let mut work = Workspace::default();
    solve_in(
        problem,
        settings,
        backend,
        &mut work,
        Start::From(kappas),
        t0,
        &mut |_| {},
    )
}

/// Where a solve starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// From [`initial_guess`]; the L-infinity objectives first solve the balanced
    /// least-squares problem (j3, K = 1/2) when `Settings::warm_start_epigraph` is set.
    Cold,
    /// From this curvature sequence (`kappa_0 .. kappa_{N-1}`, within the curvature and rate
    /// limits, `kappa_0` the problem's fixed first input): a previous plan, shifted.
    From(Vec<f64>),
}

/// The SQP's buffers between solves: a planner that solves again and again (receding
/// horizon) keeps one, so a solve of a problem no larger than the last allocates only its
/// result.
#[derive(Default)]
pub struct Workspace {
    trial: Evaluation,
    soc: Evaluation,
    qp: QpWorkspace,
}

impl Workspace {
    /// Empty buffers (sized on first use).
    pub fn new() -> Workspace {
        Workspace::default()
    }
}

/// Solves `problem` from `start` in the buffers of `work`, the clock started at `t0`,
/// reporting every iteration to `observer`.
pub fn solve_in(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    start: Start,
    t0: Instant,
    observer: Observer<'_>,
) -> Solution {
    let kappas = match start {
        Start::From(kappas) => kappas,
        Start::Cold if problem.objective.is_epigraph() && settings.warm_start_epigraph => {
            return solve_epigraph(problem, settings, backend, work, t0, observer)
        }
        Start::Cold => initial_guess(problem),
    };
    run(problem, settings, backend, work, kappas, t0, observer)
}

/// The L-infinity SQP converges only linearly; starting it from the balanced least-squares
/// optimum (j3, K = 1/2), which the quadratic SQP reaches in a few iterations, saves most of
/// its iterations.
fn solve_epigraph(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    t0: Instant,
    observer: Observer<'_>,
) -> Solution {
    let mut ls = problem.clone();
    ls.objective = crate::ocp::Objective::WeightedCentering;
    ls.k = 0.5;
    let first = run(
        &ls,
        settings,
        backend,
        work,
        initial_guess(&ls),
        t0,
        observer,
    );
    let kappas = match first.status {
        Status::Optimal => first.kappas.clone(),
        Status::TimeLimit => return first,
        _ => initial_guess(problem),
    };
    let mut sol = run(problem, settings, backend, work, kappas, t0, observer);
    if first.status == Status::Optimal {
        sol.absorb(&first);
    }
    sol
}

fn run(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    kappas: Vec<f64>,
    t0: Instant,
    observer: Observer<'_>,
) -> Solution {
    let mut sqp = Sqp::new(problem, settings, work, kappas, t0);
    let status = match sqp.start() {
        Err(status) => status,
        Ok(()) => sqp.iterate_all(backend, observer),
    };
    sqp.finish(status, work)
}

/// Iterations without a [`STALL_PROGRESS`] reduction of the violation (the exact one of the
/// iterate and the linearised one of the QP) after which an iterate that still violates the
/// corridor by more than [`STALL_VIOLATION`] is declared infeasible: the least-violation
/// point is then known well enough for a diagnosis, and its last few percent would cost far
/// more QPs (nearly linear ones, the hardest kind) than the whole feasible plan.
const STALL_ITERATIONS: usize = 4;

/// See [`STALL_ITERATIONS`].
const STALL_PROGRESS: f64 = 0.95;

/// See [`STALL_ITERATIONS`], m.
const STALL_VIOLATION: f64 = 1e-2;

/// An infeasible iterate whose QP step lies inside the trust region (below
/// [`INTERIOR_STEP`] of its radius) and predicts a reduction of the exact-penalty merit below
/// this fraction of the merit is declared infeasible at once: the linearisation, free to move
/// further, finds no way to reduce the violation, which is the stall [`STALL_ITERATIONS`]
/// would only confirm after several more of the hardest QPs.
const STATIONARY_REDUCTION: f64 = 1e-3;

/// See [`STATIONARY_REDUCTION`].
const INTERIOR_STEP: f64 = 0.9;

/// A step that fails at a nearly feasible iterate (less than [`STALL_VIOLATION`] violated)
/// whose QP predicts a reduction below this fraction of the merit (the tail of the solve)
/// switches the QPs to full accuracy (see [`Sqp::exact_in_tail`]).
const TAIL_REDUCTION: f64 = 1e-3;

/// A step of an L-infinity objective (j4, j5) from a feasible iterate whose reduction ratio is
/// below this (one that would shrink the trust region) is tried again with a second-order
/// correction of its epigraph rows. The maximum is taken over many nearly equal deviations,
/// and after a step the largest is one whose curvature the linear model missed: corrected,
/// paper-uturn j4 / j5 take half the SQP iterations (docs/PERFORMANCE.md).
const EPIGRAPH_SOC_RATIO: f64 = 0.25;

/// A feasible iterate's penalty weight is lowered to this many times the largest multiplier
/// when it is more than this many times its target (see [`Sqp::settle_penalty`]).
const PENALTY_OVER_MULTIPLIER: f64 = 4.0;

/// The SQP's state between iterations.
struct Sqp<'a> {
    problem: &'a Problem,
    settings: &'a Settings,
    evaluator: Evaluator<'a>,
    /// The current iterate, the trial step and a second-order correction.
    ev: Evaluation,
    trial: Evaluation,
    soc: Evaluation,
    kappas: Vec<f64>,
    ws: QpWorkspace,
    /// Exact-penalty weight and trust radius.
    mu: f64,
    delta: f64,
    /// The linearised violation of the QP at the last raise of the penalty.
    raised_at_slack: Option<f64>,
    /// The next QP gets the rows the last trial step asked for.
    use_trial_rows: bool,
    missing_retries: usize,
    iterations: usize,
    qp_iterations: u64,
    history: Vec<IterationLog>,
    eval_time: f64,
    /// Duration of the last evaluation, s.
    last_eval_s: f64,
    t0: Instant,
    deadline: Option<Instant>,
    /// The best iterate without corridor violation: its cost and inputs.
    best_feasible: Option<(f64, Vec<f64>)>,
    /// The smallest exact and linearised violations seen, and the iterations since either
    /// fell by the factor [`STALL_PROGRESS`].
    least_violation: f64,
    least_slack: f64,
    /// The iterate changed since the violations were last recorded.
    moved: bool,
    stalled: usize,
}

/// What one iteration decided.
enum Next {
    Continue,
    Stop(Status),
}

impl<'a> Sqp<'a> {
    fn new(
        problem: &'a Problem,
        settings: &'a Settings,
        work: &mut Workspace,
        kappas: Vec<f64>,
        t0: Instant,
    ) -> Self {
        let mut evaluator = Evaluator::new(problem);
        if settings.skip_far_points {
            evaluator = evaluator.skipping_far_points(settings.activation_distance);
        }
        let deadline = settings.deadline(t0);
        let mut ws = std::mem::take(&mut work.qp);
        ws.restart();
        Sqp {
            problem,
            settings,
            evaluator,
            ev: Evaluation::default(),
            trial: std::mem::take(&mut work.trial),
            soc: std::mem::take(&mut work.soc),
            kappas,
            ws,
            // The exact-penalty weight must exceed the multipliers of the corridor rows, but
            // no more than needed: a huge weight lets round-off-sized violations of a trial
            // step swamp its gain in the objective (the Maratos effect) and the trust region
            // collapses. Start moderate and raise it from the QP's multiplier estimates.
            mu: settings.penalty,
            delta: settings.initial_trust,
            raised_at_slack: None,
            use_trial_rows: false,
            missing_retries: 0,
            iterations: 0,
            qp_iterations: 0,
            history: Vec::new(),
            eval_time: 0.0,
            last_eval_s: 0.0,
            t0,
            deadline,
            best_feasible: None,
            least_violation: f64::INFINITY,
            least_slack: f64::INFINITY,
            moved: true,
            stalled: 0,
        }
    }

    fn evaluate(&mut self, which: Which, kappas: &[f64]) {
        let te = Instant::now();
        // A step tried in the last iteration allowed is never linearised around: its
        // evaluation leaves out the step Jacobians (the values are the same bit for bit, see
        // `Model::step`). One iteration per replan (real-time iteration) saves them in every
        // cycle.
        let linearise = which == Which::Current || self.iterations < self.settings.max_iterations;
        let ev = match which {
            Which::Current => &mut self.ev,
            Which::Trial => &mut self.trial,
            Which::Correction => &mut self.soc,
        };
        self.evaluator.evaluate(kappas, linearise, ev);
        self.last_eval_s = te.elapsed().as_secs_f64();
        self.eval_time += self.last_eval_s;
    }

    /// The deadline of a QP: the SQP's, less the reserve after the solve.
    fn qp_deadline(&self) -> Option<Instant> {
        let reserve = self.settings.reserve_evaluations.max(0.0) * self.last_eval_s;
        self.deadline.map(|d| {
            d.checked_sub(std::time::Duration::from_secs_f64(reserve))
                .unwrap_or(d)
        })
    }

    /// True when the deadline has passed, or would pass during one more evaluation of an
    /// iterate (an evaluation is not interrupted; on a long road it takes a large share of
    /// an iteration) and the reserve after it ([`Settings::reserve_evaluations`]).
    fn past_deadline(&self) -> bool {
        let ahead = (1.0 + self.settings.reserve_evaluations.max(0.0)) * self.last_eval_s;
        self.deadline
            .is_some_and(|d| Instant::now() + std::time::Duration::from_secs_f64(ahead) >= d)
    }

    /// Evaluates the start; when it leaves the road's frame (on a curve tighter than the
    /// vehicle can follow, the trailer folds in beyond the centre of curvature), starts
    /// instead from a closed-loop rollout that steers the tractor towards the outside of
    /// curves.
    fn start(&mut self) -> Result<(), Status> {
        let kappas = std::mem::take(&mut self.kappas);
        self.evaluate(Which::Current, &kappas);
        self.kappas = kappas;
        if !self.ev.valid {
            for (outside, on_road) in start::OUTSIDE_FRACTIONS {
                let guess = tracking_guess(self.problem, outside, on_road);
                self.evaluate(Which::Current, &guess);
                if self.ev.valid {
                    self.kappas = guess;
                    break;
                }
            }
        }
        if !self.ev.valid {
            return Err(Status::InvalidStart);
        }
        self.note_feasible();
        Ok(())
    }

    fn iterate_all(&mut self, backend: &mut dyn QpBackend, observer: Observer<'_>) -> Status {
        for it in 1..=self.settings.max_iterations {
            self.iterations = it;
            if self.past_deadline() {
                return Status::TimeLimit;
            }
            let logged = self.history.len();
            let next = self.iteration(it, backend);
            for h in &self.history[logged..] {
                observer(h);
            }
            if let Next::Stop(status) = next {
                return status;
            }
        }
        Status::MaxIterations
    }

    /// One SQP iteration: a QP around the current iterate, its step tried on the exact
    /// rollout (with a second-order correction when the corridor's curvature spoils it),
    /// accepted or rejected on the merit's reduction ratio.
    fn iteration(&mut self, it: usize, backend: &mut dyn QpBackend) -> Next {
        let settings = self.settings;
        if self.use_trial_rows {
            // Points the trial step pushed across a bound get rows; their records at the
            // current iterate must be exact.
            for idx in 0..self.trial.points.len() {
                let t = &self.trial.points[idx];
                if t.e > t.upper || t.e < t.lower {
                    self.evaluator.refine(&mut self.ev, idx);
                }
            }
        }
        let trial_rows = self.use_trial_rows.then_some(&self.trial);
        let (qp_status, model_value) = self.ws.solve(
            self.problem,
            &self.evaluator,
            &self.ev,
            trial_rows,
            self.delta,
            self.mu,
            settings,
            backend,
            self.qp_deadline(),
        );
        self.qp_iterations += u64::from(self.ws.last_qp_iterations());
        match qp_status {
            QpStatus::TimeLimit => return Next::Stop(Status::TimeLimit),
            QpStatus::Infeasible | QpStatus::Failed => {
                self.delta *= 0.25;
                self.history.push(IterationLog::failed(it, self.delta));
                self.stalled += 1;
                return if self.delta < settings.min_trust {
                    Next::Stop(Status::QpFailure)
                } else if self.stalled >= STALL_ITERATIONS
                    && self.ev.violation_max > STALL_VIOLATION
                {
                    Next::Stop(Status::Infeasible)
                } else {
                    Next::Continue
                };
            }
            QpStatus::Solved | QpStatus::AlmostSolved => {}
        }
        let slack = self.ws.slack_sum();
        let mu_next = self.next_penalty(slack);
        let merit0 = self.ev.cost() + self.mu * self.ev.violation_sum;
        let pred = merit0 - model_value;
        if let Some(status) = self.converged(it, pred, merit0, mu_next, slack) {
            return Next::Stop(status);
        }
        if self.past_deadline() {
            return Next::Stop(Status::TimeLimit);
        }
        let step = self.ws.step_kappa_max();
        let rho = self.try_step(backend, merit0, pred);
        let accept = self.trial.valid && rho >= settings.eta_accept;
        self.mu = mu_next;
        self.history.push(IterationLog::new(
            it,
            &self.trial,
            step,
            pred,
            rho,
            self.delta,
            accept,
        ));
        if accept {
            self.accept(rho, step)
        } else {
            self.exact_in_tail(pred, merit0);
            self.reject(step)
        }
    }

    /// After a failed step whose QP predicted `pred` of the merit `merit0`: at a nearly
    /// feasible iterate near its optimum, the QPs from now on are solved exactly, so that the
    /// steps are the model's. Inexact ones kept failing in the tail of paper-obstacles j1
    /// while the trust region shrank (98 SQP iterations, now 45, to the same optimum). Not
    /// for the L-infinity objectives: their nearly linear QPs, solved exactly, pick other
    /// points of a plateau, and five of 200 generated j4 / j5 plans ended up to 8e-4 worse.
    fn exact_in_tail(&mut self, pred: f64, merit0: f64) {
        if !self.problem.objective.is_epigraph()
            && self.ev.violation_max <= STALL_VIOLATION
            && pred < TAIL_REDUCTION * merit0.abs()
        {
            self.ws.full_accuracy = true;
        }
    }

    /// The penalty weight for the next iteration: raised when a multiplier comes close to it
    /// (the slack of that row would otherwise be cheaper than satisfying it) — but only while
    /// raising pays: when the slacks of the linearisation did not shrink after the last
    /// raise, the violation is not a matter of price (the corridor is infeasible, locally at
    /// least) and a larger weight would only make the QPs ill-conditioned.
    fn next_penalty(&mut self, slack: f64) -> f64 {
        let settings = self.settings;
        let lambda = self.ws.max_corridor_dual();
        let raise_pays = slack <= settings.tol_violation
            || self.raised_at_slack.is_none_or(|s0: f64| slack < 0.9 * s0);
        if lambda > 0.5 * self.mu && raise_pays && self.mu < settings.max_penalty {
            self.raised_at_slack = Some(slack);
            (2.0 * lambda)
                .max(self.grown_penalty())
                .min(settings.max_penalty)
        } else {
            self.mu
        }
    }

    /// The penalty weight one growth step above the current one (before the cap).
    fn grown_penalty(&self) -> f64 {
        self.problem.obstacle_model.penalty_growth() * self.mu
    }

    /// Whether the QP's step says the iteration is over: a negligible predicted reduction at
    /// a feasible iterate (optimal), or at an infeasible one whose violation a larger weight
    /// would not reduce (infeasible: a stationary point of the exact-penalty merit, the least
    /// violation this start reaches); or a violation that has stopped decreasing, or whose
    /// linearisation, inside the trust region, predicts almost no decrease.
    fn converged(
        &mut self,
        it: usize,
        pred: f64,
        merit0: f64,
        mu_next: f64,
        slack: f64,
    ) -> Option<Status> {
        let settings = self.settings;
        let tol = if self.problem.objective.is_epigraph() {
            settings.tol_reduction_epigraph
        } else {
            settings.tol_reduction
        };
        let feasible = self.ev.violation_max <= settings.tol_violation;
        let stalled = self.note_violation(slack);
        let status = if pred <= tol * (1.0 + merit0.abs()) {
            if feasible {
                Some(Status::Optimal)
            } else if mu_next == self.mu && slack > settings.tol_violation {
                Some(Status::Infeasible)
            } else {
                None
            }
        } else if self.ev.violation_max > STALL_VIOLATION
            && mu_next == self.mu
            && (stalled || self.linearly_stationary(pred, merit0))
        {
            // Waiting for the trust region to collapse would only cost more QPs.
            Some(Status::Infeasible)
        } else {
            None
        };
        if status == Some(Status::Infeasible) && self.best_feasible.is_some() {
            // An iterate without violation was seen, so the problem is not infeasible: the
            // weight is too low for this iterate's multipliers (it was lowered at a feasible
            // iterate, see `settle_penalty`).
            self.mu = self.grown_penalty().min(settings.max_penalty);
            self.stalled = 0;
            return None;
        }
        if status.is_some() {
            self.history.push(IterationLog::new(
                it, &self.ev, 0.0, pred, 1.0, self.delta, true,
            ));
        }
        status
    }

    /// Whether the QP's step, inside the trust region, predicts a reduction below
    /// [`STATIONARY_REDUCTION`] of the merit `merit0`.
    fn linearly_stationary(&self, pred: f64, merit0: f64) -> bool {
        self.ws.step_kappa_max() < INTERIOR_STEP * self.delta
            && pred < STATIONARY_REDUCTION * merit0.abs()
    }

    /// Records the violations of this iteration; true when neither has fallen by the factor
    /// [`STALL_PROGRESS`] over [`STALL_ITERATIONS`] new iterates. A rejected step is not
    /// progress lost: it only shrinks the trust region (a start through an obstacle takes a
    /// few of those before it finds the way round), so only moves of the iterate count.
    fn note_violation(&mut self, slack: f64) -> bool {
        if !std::mem::replace(&mut self.moved, false) {
            return false;
        }
        let v = self.ev.violation_sum;
        let mut better = false;
        if v < STALL_PROGRESS * self.least_violation {
            self.least_violation = v;
            better = true;
        }
        if slack < STALL_PROGRESS * self.least_slack {
            self.least_slack = slack;
            better = true;
        }
        self.stalled = if better { 0 } else { self.stalled + 1 };
        self.stalled >= STALL_ITERATIONS
    }

    /// Evaluates the QP's step; when it fails on the curvature of the corridor constraints,
    /// tries a second-order correction. Returns the reduction ratio of the step kept in
    /// `self.trial`.
    fn try_step(&mut self, backend: &mut dyn QpBackend, merit0: f64, pred: f64) -> f64 {
        let settings = self.settings;
        let mut trial_kappas = std::mem::take(&mut self.trial.kappas);
        self.ws
            .trial_kappas(self.problem, &self.kappas, &mut trial_kappas);
        self.evaluate(Which::Trial, &trial_kappas);
        self.trial.kappas = trial_kappas;
        let ratio = |ev: &Evaluation, mu: f64| {
            if pred > 0.0 {
                (merit0 - (ev.cost() + mu * ev.violation_sum)) / pred
            } else {
                -1.0
            }
        };
        let rho = ratio(&self.trial, self.mu);
        let Some(correction) = self.correction_for(rho) else {
            return rho;
        };
        if self.past_deadline() {
            return rho;
        }
        for idx in self.ws.corridor_points() {
            self.evaluator.refine(&mut self.trial, idx);
        }
        let st = self.ws.solve_soc(
            &self.ev,
            &self.trial,
            correction,
            backend,
            self.qp_deadline(),
        );
        self.qp_iterations += u64::from(self.ws.last_qp_iterations());
        if !st.is_usable() {
            return rho;
        }
        let mut soc_kappas = std::mem::take(&mut self.soc.kappas);
        self.ws
            .trial_kappas(self.problem, &self.kappas, &mut soc_kappas);
        self.evaluate(Which::Correction, &soc_kappas);
        self.soc.kappas = soc_kappas;
        let r = ratio(&self.soc, self.mu);
        // An accepted step is replaced only by a better correction.
        if self.soc.valid && r >= settings.eta_accept && r > rho {
            std::mem::swap(&mut self.trial, &mut self.soc);
            return r;
        }
        rho
    }

    /// The second-order correction the trial step with ratio `rho` gets, if any. A step that
    /// adds violation is spoiled by the corridor's curvature, and only the constraint rows are
    /// corrected; one from a feasible iterate that stays as feasible but falls short of an
    /// L-infinity objective's prediction is corrected in its epigraph rows too.
    fn correction_for(&self, rho: f64) -> Option<Correction> {
        let settings = self.settings;
        if !self.trial.valid {
            return None;
        }
        let violating = self.trial.violation_sum > self.ev.violation_sum;
        let epigraph = self.problem.objective.is_epigraph()
            && self.ev.violation_max <= settings.tol_violation
            && !violating;
        if epigraph && rho < EPIGRAPH_SOC_RATIO {
            Some(Correction::WithEpigraph)
        } else if violating && rho < settings.eta_accept {
            Some(Correction::Constraints)
        } else {
            None
        }
    }

    fn accept(&mut self, rho: f64, step: f64) -> Next {
        let settings = self.settings;
        std::mem::swap(&mut self.ev, &mut self.trial);
        self.kappas.copy_from_slice(&self.ev.kappas);
        self.moved = true;
        self.missing_retries = 0;
        self.use_trial_rows = false;
        self.note_feasible();
        self.settle_penalty();
        if rho > 0.5 && step > 0.8 * self.delta {
            self.delta = (2.0 * self.delta).min(settings.max_trust);
        } else if rho < 0.25 {
            self.delta = (0.5 * self.delta).max(settings.min_trust);
        }
        if step <= settings.tol_step && self.ev.violation_max <= settings.tol_violation {
            Next::Stop(Status::Optimal)
        } else {
            Next::Continue
        }
    }

    /// Lowers a penalty weight far above the multipliers once the iterate is feasible. A
    /// weight raised on the way through obstacles can end tens of times the largest
    /// multiplier; it then prices the second-order violation of every curved row that a step
    /// grazes above what the step gains, and the trust region shrinks to nothing before the
    /// optimum. The exact penalty only needs a weight above the multipliers.
    fn settle_penalty(&mut self) {
        if self.ev.violation_max > self.settings.tol_violation {
            return;
        }
        let target =
            (PENALTY_OVER_MULTIPLIER * self.ws.max_corridor_dual()).max(self.settings.penalty);
        if target * PENALTY_OVER_MULTIPLIER < self.mu {
            self.mu = target;
            self.raised_at_slack = None;
        }
    }

    fn reject(&mut self, step: f64) -> Next {
        let settings = self.settings;
        self.use_trial_rows = self.trial.valid;
        // A step spoiled only by points that had no row in the QP is retried with those rows
        // and the same trust region (at most a few times in a row).
        if self.trial.valid
            && self.missing_retries < 3
            && self.ws.trial_hits_missing_rows(&self.trial)
        {
            self.missing_retries += 1;
            return Next::Continue;
        }
        self.delta = 0.25 * step.min(self.delta);
        if self.delta < settings.min_trust {
            Next::Stop(if self.ev.violation_max <= settings.tol_violation {
                Status::Optimal
            } else {
                Status::Infeasible
            })
        } else {
            Next::Continue
        }
    }

    /// Remembers the current iterate when it is the best one without corridor violation.
    fn note_feasible(&mut self) {
        let ev = &self.ev;
        if ev.valid
            && ev.violation_max <= self.settings.tol_violation
            && self
                .best_feasible
                .as_ref()
                .is_none_or(|(c, _)| ev.cost() < *c)
        {
            match &mut self.best_feasible {
                Some((c, k)) => {
                    *c = ev.cost();
                    k.clone_from(&ev.kappas);
                }
                None => self.best_feasible = Some((ev.cost(), ev.kappas.clone())),
            }
        }
    }

    /// The solution for `status`. A run stopped by its deadline or its iteration limit
    /// returns the best iterate without corridor violation when the last one violates the
    /// corridor (re-evaluated: it is not kept in full).
    fn finish(mut self, status: Status, work: &mut Workspace) -> Solution {
        let early = matches!(status, Status::TimeLimit | Status::MaxIterations);
        if early && self.ev.violation_max > self.settings.tol_violation {
            if let Some((_, kappas)) = self.best_feasible.take() {
                self.evaluator.evaluate(&kappas, false, &mut self.ev);
            }
        }
        let timing = Timing {
            evaluate_s: self.eval_time,
            qp_s: self.ws.qp_time,
            assemble_s: self.ws.assemble_time,
        };
        work.trial = self.trial;
        work.soc = self.soc;
        work.qp = self.ws;
        let mut sol = Solution::finish(
            self.ev,
            status,
            self.iterations,
            self.qp_iterations,
            self.history,
            self.t0,
        );
        sol.penalty = self.mu;
        sol.timing = timing;
        sol
    }
}

/// Which of the SQP's evaluations a rollout goes into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    Current,
    Trial,
    Correction,
}

/// `target` clamped into `[prev - rate, prev + rate] ∩ [-max, max]` (non-empty whenever
/// `|prev| <= max`).
#[inline]
pub(crate) fn clamp_step(target: f64, prev: f64, rate: f64, max: f64) -> f64 {
    let lo = (prev - rate).max(-max);
    let hi = (prev + rate).min(max);
    target.clamp(lo.min(hi), hi.max(lo))
}
