//! Planning end to end: solve the OCP, build the plan from the exact rollout, check it
//! independently, measure it, and diagnose it when it is not a verified optimum.

use crate::ocp::{Corridor, Evaluation, Evaluator, ObstacleInfo, Problem};
use crate::plan::Plan;
use crate::qp::{QpBackend, QpChoice};
use crate::sqp::{self, Observer, Settings, Solution, Start, Status, Workspace};
use crate::verify::{self, CheckReport, CheckScope};
use crate::{metrics, metrics::Metrics};
use serde::Serialize;
use std::time::Instant;

/// One stretch of a violated constraint (DESIGN `diagnosis`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosis {
    /// `road_left`, `road_right`, `obstacle:<index>`, `curvature`, `curvature_rate`,
    /// `kinematics`.
    pub constraint: String,
    /// `tractor`, `trailer` or `vehicle`.
    pub body: String,
    /// Start of the stretch.
    pub s_start: f64,
    /// End of the stretch.
    pub s_end: f64,
    /// By how much the constraint must be relaxed, m (1/m for curvature limits); the
    /// planner's safety margin included.
    pub violation: f64,
    /// False when the check found the constraint violated but could not say by how much (a
    /// body point so far off the road that it has no foot point): `violation` is then 0, a
    /// lower bound. Written to `report.json` only when false.
    #[serde(skip_serializing_if = "is_true")]
    pub measured: bool,
}

fn is_true(b: &bool) -> bool {
    *b
}

/// How a plan run ended (`report.json` `status`): the SQP's verdict, checked independently.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanStatus {
    /// A converged plan that satisfies every constraint; with [`Checked::verified`] the
    /// independent check agrees.
    Optimal,
    /// The SQP converged, or stalled, on a plan that still violates a constraint: no plan was
    /// found; the outcome's diagnosis says where.
    Infeasible,
    /// The iteration limit came first.
    MaxIterations,
    /// The QP backend failed repeatedly.
    QpFailure,
    /// No first iterate could be evaluated (the vehicle leaves the road's frame).
    InvalidStart,
    /// The deadline (`max_time`) came first; the plan is the best verified iterate when
    /// [`Checked::verified`], else the last one.
    TimeLimit,
    /// The SQP reported an optimum that the independent check rejects.
    VerificationFailed,
}

impl PlanStatus {
    /// Every status, in the order above.
    pub const ALL: [PlanStatus; 7] = [
        PlanStatus::Optimal,
        PlanStatus::Infeasible,
        PlanStatus::MaxIterations,
        PlanStatus::QpFailure,
        PlanStatus::InvalidStart,
        PlanStatus::TimeLimit,
        PlanStatus::VerificationFailed,
    ];

    /// The name in `report.json`.
    pub fn name(self) -> &'static str {
        match self {
            PlanStatus::Optimal => "optimal",
            PlanStatus::Infeasible => "infeasible",
            PlanStatus::MaxIterations => "max_iterations",
            PlanStatus::QpFailure => "qp_failure",
            PlanStatus::InvalidStart => "invalid_start",
            PlanStatus::TimeLimit => "time_limit",
            PlanStatus::VerificationFailed => "verification_failed",
        }
    }

    /// The status of that name.
    pub fn parse(name: &str) -> Option<PlanStatus> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Names, comma-separated (`optimal, infeasible`).
    pub fn list(statuses: &[PlanStatus]) -> String {
        let names: Vec<&str> = statuses.iter().map(|s| s.name()).collect();
        names.join(", ")
    }
}

/// The outcome's status for an SQP status, before the independent check.
impl From<Status> for PlanStatus {
    fn from(status: Status) -> PlanStatus {
        match status {
            Status::Optimal => PlanStatus::Optimal,
            Status::Infeasible => PlanStatus::Infeasible,
            Status::MaxIterations => PlanStatus::MaxIterations,
            Status::QpFailure => PlanStatus::QpFailure,
            Status::InvalidStart => PlanStatus::InvalidStart,
            Status::TimeLimit => PlanStatus::TimeLimit,
        }
    }
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for PlanStatus {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Everything a plan run produces: the checked plan and its measurements.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The plan, its status and its independent check.
    pub checked: Checked,
    /// Metrics of the plan.
    pub metrics: Metrics,
    /// How each obstacle was treated.
    pub obstacles: Vec<ObstacleInfo>,
    /// Spacing of constraint points along the body sides, m.
    pub point_spacing: f64,
}

impl Outcome {
    /// True for a plan to use: optimal, and the independent check agrees.
    pub fn is_verified_optimum(&self) -> bool {
        self.checked.is_verified_optimum()
    }

    /// Indices of the obstacles of `problem` (the one planned) that set no bound because no
    /// part of them lies within the vehicle's reach over the plan.
    pub fn obstacles_beyond_reach(&self, problem: &Problem) -> Vec<usize> {
        (0..problem.obstacles.len())
            .filter(|&j| !self.obstacles.iter().any(|o| o.index == j))
            .collect()
    }
}

/// Plans with the default QP backend ([`QpChoice::default`]).
pub fn run(problem: &Problem, settings: &Settings) -> Outcome {
    run_observed(problem, settings, &mut |_| {})
}

/// [`run`], reporting every SQP iteration to `observer` (progress inside long plans).
pub fn run_observed(problem: &Problem, settings: &Settings, observer: Observer<'_>) -> Outcome {
    run_with(
        problem,
        settings,
        QpChoice::default().backend().as_mut(),
        observer,
    )
}

/// Plans with a fresh backend of the chosen kind.
pub fn run_qp(problem: &Problem, settings: &Settings, qp: QpChoice) -> Outcome {
    run_with(problem, settings, qp.backend().as_mut(), &mut |_| {})
}

/// What the independent check costs, in evaluations of an SQP iterate (see [`run_with`]).
const CHECK_EVALUATIONS: f64 = 8.0;

/// Largest penalty weight of the elastic re-solve, see [`run_with`].
pub const ELASTIC_PENALTY: f64 = 1e6;

/// Plans with the given backend.
///
/// When the SQP stops without a verdict (QP failure or iteration limit) while the corridor is
/// still violated, the problem is solved once more as an elastic problem whose penalty weight
/// is capped at [`ELASTIC_PENALTY`]: on infeasible problems the multipliers of the violated
/// rows equal the penalty, so an uncapped weight grows until the QPs become too badly scaled
/// to solve. The cap is far above any multiplier of a feasible problem, so the re-solve ends
/// `optimal` when a plan exists and `infeasible` (a stationary point of the violation) when
/// not. Its result replaces the first only when it reaches one of those verdicts; iterations
/// and solve times of both solves are added.
pub fn run_with(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    observer: Observer<'_>,
) -> Outcome {
    run_in(
        problem,
        settings,
        backend,
        &mut Workspace::default(),
        Start::Cold,
        observer,
    )
}

/// [`run_with`] from `start`, in the SQP buffers of `work` (kept by a planner that plans
/// again and again).
pub fn run_in(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    start: Start,
    observer: Observer<'_>,
) -> Outcome {
    check_in(problem, settings, backend, work, start, None, observer).measured(problem)
}

/// `settings` whose SQP leaves time for the independent check of the plan up to the station
/// `check_until_s` (the whole plan when `None`) before the deadline (DESIGN "Bounded time":
/// the planner returns by then, check included). The whole check costs about
/// CHECK_EVALUATIONS of the SQP's own evaluations (5-10 on a junction and on a 1154 m map
/// route); a check of the first metres costs that share of it, and at least two evaluations
/// (the plan's rows are built for every sample, and one evaluation left too little margin
/// for its variation: 5 ms drive cycles overran their deadline).
pub fn reserving_the_check(
    problem: &Problem,
    settings: &Settings,
    check_until_s: Option<f64>,
) -> Settings {
    let length = problem.s(problem.n) - problem.s0;
    let share = check_until_s.map_or(1.0, |u| ((u - problem.s0) / length).clamp(0.0, 1.0));
    Settings {
        reserve_evaluations: settings
            .reserve_evaluations
            .max((CHECK_EVALUATIONS * share).max(2.0)),
        ..settings.clone()
    }
}

/// [`run_in`] without the metrics: the plan, checked independently (up to the station
/// `check_until_s` when given, see [`CheckScope::until`]) and diagnosed, as an on-board
/// replan needs it (the swept areas cost as much as the check).
pub fn check_in(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    start: Start,
    check_until_s: Option<f64>,
    observer: Observer<'_>,
) -> Checked {
    let started = Instant::now();
    // A check that still runs at the run's deadline is cut short: the plan is not verified.
    let deadline = settings.deadline(started);
    let sqp_settings = reserving_the_check(problem, settings, check_until_s);
    let settings = &sqp_settings;
    let solution = sqp::solve_in(problem, settings, backend, work, start, started, observer);
    let (solution, resolved) = resolve_undecided(
        problem, settings, backend, work, solution, started, observer,
    );
    let scope = CheckScope {
        until: check_until_s,
        deadline,
    };
    let mut checked = check_scoped(problem, solution, scope);
    checked.elastic_resolve = resolved;
    checked
}

/// The elastic re-solve of [`run_with`] when the SQP stopped without a verdict; returns the
/// solution to keep and whether it is the re-solve's.
fn resolve_undecided(
    problem: &Problem,
    settings: &Settings,
    backend: &mut dyn QpBackend,
    work: &mut Workspace,
    solution: Solution,
    started: Instant,
    observer: Observer<'_>,
) -> (Solution, bool) {
    let undecided = matches!(solution.status, Status::QpFailure | Status::MaxIterations)
        && (solution.violation_max > settings.tol_violation || solution.violation_max.is_nan());
    // The re-solve shares the SQP's deadline.
    let remaining = settings
        .max_time
        .map(|t| (t - started.elapsed().as_secs_f64()).max(0.0));
    if !(undecided && settings.max_penalty > ELASTIC_PENALTY && remaining != Some(0.0)) {
        return (solution, false);
    }
    let elastic = Settings {
        penalty: settings.penalty.min(ELASTIC_PENALTY),
        max_penalty: ELASTIC_PENALTY,
        max_time: remaining,
        ..settings.clone()
    };
    let mut second = sqp::solve_in(
        problem,
        &elastic,
        backend,
        work,
        Start::Cold,
        Instant::now(),
        observer,
    );
    if !matches!(second.status, Status::Optimal | Status::Infeasible) {
        return (solution, false);
    }
    second.iterations += solution.iterations;
    second.qp_iterations += solution.qp_iterations;
    second.solve_time_s += solution.solve_time_s;
    second.timing.add(&solution.timing);
    (second, true)
}

/// A solution, its plan and the independent check of it: an [`Outcome`] without the metrics.
#[derive(Debug, Clone)]
pub struct Checked {
    /// Final status: the SQP's, except that an SQP optimum failing the independent check is
    /// [`PlanStatus::VerificationFailed`] (or [`PlanStatus::TimeLimit`] when the check was cut
    /// short by the deadline).
    pub status: PlanStatus,
    /// True when the independent check passed on the returned plan.
    pub verified: bool,
    /// SQP result.
    pub solution: Solution,
    /// The plan (exact rollout of the final inputs).
    pub plan: Plan,
    /// Independent check.
    pub check: CheckReport,
    /// The violated stretches of a plan that is not verified (empty for a verified one,
    /// whatever its status).
    pub diagnosis: Vec<Diagnosis>,
    /// True when the result comes from the capped-penalty elastic re-solve of [`run_with`].
    pub elastic_resolve: bool,
    /// Wall time of the independent check, s.
    pub verify_time_s: f64,
}

impl Checked {
    /// True for a plan to use: optimal, and the independent check agrees.
    pub fn is_verified_optimum(&self) -> bool {
        self.status == PlanStatus::Optimal && self.verified
    }

    /// The outcome with the plan's metrics and the treatment of the obstacles.
    pub fn measured(self, problem: &Problem) -> Outcome {
        let metrics = metrics::compute(
            &problem.road,
            &problem.vehicle,
            &problem.obstacles,
            &self.plan,
        );
        Outcome {
            obstacles: Corridor::new(problem).obstacles.clone(),
            point_spacing: problem.point_spacing(),
            metrics,
            checked: self,
        }
    }
}

/// Turns an SQP solution into a checked, measured outcome.
pub fn finish(problem: &Problem, solution: Solution) -> Outcome {
    finish_until(problem, solution, None)
}

/// [`finish`] whose independent check stops at `deadline`: an SQP optimum whose check did
/// not finish is `time_limit`, not verified.
pub fn finish_until(problem: &Problem, solution: Solution, deadline: Option<Instant>) -> Outcome {
    check_scoped(problem, solution, CheckScope::until_deadline(deadline)).measured(problem)
}

/// The plan of an SQP solution, checked independently over `scope` (up to a station, until
/// a deadline) and diagnosed when it is not a verified optimum.
pub fn check_scoped(problem: &Problem, solution: Solution, scope: CheckScope) -> Checked {
    let deadline = scope.deadline;
    let started = Instant::now();
    let plan = Plan::new(
        &problem.road.line,
        &problem.vehicle,
        problem.s0,
        problem.ds,
        &solution.kappas,
        &solution.states,
    );
    let check = verify::check_problem_in(problem, &plan, scope);
    let verify_time_s = started.elapsed().as_secs_f64();
    let verified = check.ok;
    let status = match solution.status {
        Status::Optimal if verified => PlanStatus::Optimal,
        Status::Optimal if check.unfinished => PlanStatus::TimeLimit,
        Status::Optimal => PlanStatus::VerificationFailed,
        other => PlanStatus::from(other),
    };
    // A verified plan holds every constraint: there is nothing to diagnose, and an on-board
    // replan stopped by its deadline or after one real-time iteration must not spend an
    // evaluation on it.
    // Past the deadline the planner's own evaluation is not affordable: the check's failures
    // (which name the unchecked rest when the check was cut short) are the diagnosis.
    let diagnosis = if verified {
        Vec::new()
    } else if deadline.is_some_and(|d| Instant::now() >= d) {
        diagnose_from_check(problem, &solution, &check)
    } else {
        diagnose(problem, &solution, &check)
    };
    Checked {
        status,
        verified,
        solution,
        plan,
        check,
        diagnosis,
        elastic_resolve: false,
        verify_time_s,
    }
}

/// Gap in `s` that separates two stretches of the same constraint and body, m.
const STRETCH_GAP: f64 = 2.0;

/// Stretches where the returned plan violates a constraint, from two independent sources:
/// the planner's own evaluation of its final iterate (the elastic solve: body points outside
/// their corridor, margin included, named after the edge or obstacle that sets the bound) and
/// the independent check (exact rectangles, no margin). Each (constraint, body) gets one entry
/// per stretch of `s` with the largest violation over it.
///
/// The curvature and rate limits are hard in the QP, so a curve tighter than the vehicle can
/// turn shows up as road-edge violations only. Where the road's own curvature exceeds
/// `max_curvature`, the plan holds the curvature limit nearby and road edges are violated
/// there, a `curvature` entry names the limit as the cause; its violation estimates how far
/// `max_curvature` must be raised: the curvature of the widest steady turn whose outer front
/// corner stays inside the outer road edge (margin included), minus `max_curvature` — a lower
/// bound for a curve long enough to reach the steady turn; 0 when such a turn at the limit
/// would fit, i.e. the way into the curve (the rate limit) is what binds.
pub fn diagnose(problem: &Problem, solution: &Solution, check: &CheckReport) -> Vec<Diagnosis> {
    let mut items = planner_violations(problem, solution);
    items.extend(check_violations(check));
    finish_diagnosis(problem, solution, items)
}

/// [`diagnose`] from the independent check alone, without the planner's evaluation: what a
/// run whose deadline has passed can still afford.
pub fn diagnose_from_check(
    problem: &Problem,
    solution: &Solution,
    check: &CheckReport,
) -> Vec<Diagnosis> {
    finish_diagnosis(problem, solution, check_violations(check))
}

/// (constraint, body, s, amount) of every failure of the check.
fn check_violations(check: &CheckReport) -> Vec<(String, String, f64, f64)> {
    check
        .failures
        .iter()
        .map(|f| (f.constraint.clone(), f.body.clone(), f.s, f.amount))
        .collect()
}

/// Stretches of the violations, with the curvature limit named where it is the cause.
fn finish_diagnosis(
    problem: &Problem,
    solution: &Solution,
    items: Vec<(String, String, f64, f64)>,
) -> Vec<Diagnosis> {
    let mut out = group(items);
    out.extend(curvature_diagnosis(problem, solution, &out));
    let mut out = measured_only(out);
    out.sort_by(|a, b| {
        a.s_start
            .total_cmp(&b.s_start)
            .then_with(|| a.constraint.cmp(&b.constraint))
            .then_with(|| a.body.cmp(&b.body))
    });
    out
}

/// (constraint, body, s, amount) of every body point outside its corridor in the planner's
/// own evaluation of the plan (margin included), named after the edge or obstacle that sets
/// the bound.
fn planner_violations(problem: &Problem, solution: &Solution) -> Vec<(String, String, f64, f64)> {
    let evaluator = Evaluator::new(problem);
    let mut ev = Evaluation::default();
    evaluator.evaluate(&solution.kappas, false, &mut ev);
    let mut items: Vec<(String, String, f64, f64)> = Vec::new();
    let np = evaluator.n_points();
    if ev.points.len() == problem.n * np {
        for (idx, rec) in ev.points.iter().enumerate() {
            let v = rec.violation();
            if v <= 0.0 || !v.is_finite() {
                continue;
            }
            let body = problem.vehicle.unit_name(evaluator.points[idx % np].body);
            let (lo_src, up_src) = evaluator.corridor.sources(rec.s);
            let name = if rec.e > rec.upper {
                up_src.map_or("road_left".to_string(), |j| format!("obstacle:{j}"))
            } else {
                lo_src.map_or("road_right".to_string(), |j| format!("obstacle:{j}"))
            };
            items.push((name, body.to_string(), rec.s, v));
        }
    }
    items
}

/// Groups violations into stretches per (constraint, body).
fn group(mut items: Vec<(String, String, f64, f64)>) -> Vec<Diagnosis> {
    items.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then_with(|| a.1.cmp(&b.1))
            .then_with(|| a.2.total_cmp(&b.2))
    });
    let mut out: Vec<Diagnosis> = Vec::new();
    for (constraint, body, s, amount) in items {
        match out.last_mut() {
            Some(d)
                if d.constraint == constraint && d.body == body && s - d.s_end <= STRETCH_GAP =>
            {
                d.s_end = d.s_end.max(s);
                // A measured amount replaces an unmeasured (non-finite) one, see
                // `measured_only`.
                d.violation = match (d.violation.is_finite(), amount.is_finite()) {
                    (true, true) => d.violation.max(amount),
                    (false, true) => amount,
                    _ => d.violation,
                };
            }
            _ => out.push(Diagnosis {
                constraint,
                body,
                s_start: s,
                s_end: s,
                violation: amount,
                measured: true,
            }),
        }
    }
    out
}

/// The stretches with a measured violation. A non-finite amount is one the check could not
/// measure: a body point so far off the road that it has no foot point leaves the edges near
/// it unproved, not violated by any amount known. Where the diagnosis names measured
/// violations (on a curve tighter than the vehicle can turn, the `curvature` entry and the
/// edges the plan leaves), those say what is wrong and the unmeasured stretches are left to
/// the check's own failure list; a diagnosis of nothing but such stretches keeps them, marked
/// not measured, with the one amount known for sure, 0.
fn measured_only(out: Vec<Diagnosis>) -> Vec<Diagnosis> {
    if out.iter().any(|d| d.violation.is_finite()) {
        return out
            .into_iter()
            .filter(|d| d.violation.is_finite())
            .collect();
    }
    out.into_iter()
        .map(|d| Diagnosis {
            violation: 0.0,
            measured: false,
            ..d
        })
        .collect()
}

/// `curvature` entries: stretches where the road curves tighter than `max_curvature`, the plan
/// holds the limit and a road edge is violated nearby.
fn curvature_diagnosis(
    problem: &Problem,
    solution: &Solution,
    found: &[Diagnosis],
) -> Vec<Diagnosis> {
    let v = &problem.vehicle;
    let kmax = v.max_curvature;
    let line = &problem.road.line;
    let (s_a, s_b) = (problem.s(0), problem.s(problem.n));
    // Stretches of s where the reference line is tighter than the limit.
    let step = (0.25 * problem.ds).min(0.1);
    let mut tight: Vec<(f64, f64, f64)> = Vec::new();
    let m = ((s_b - s_a) / step).ceil() as usize;
    for j in 0..=m {
        let s = (s_a + j as f64 * step).min(s_b);
        let k = line.kappa(s).abs();
        if k > kmax {
            match tight.last_mut() {
                Some(t) if s - t.1 <= 1.5 * step => {
                    t.1 = s;
                    t.2 = t.2.max(k);
                }
                _ => tight.push((s, s, k)),
            }
        }
    }
    let reach = v.overall_length();
    let mut out = Vec::new();
    for (s0, s1, k_road) in tight {
        let saturated = solution.kappas.iter().enumerate().any(|(i, k)| {
            let s = problem.s(i);
            s >= s0 - reach && s <= s1 && k.abs() >= kmax * (1.0 - 1e-9)
        });
        let edge_violated = found.iter().any(|d| {
            (d.constraint == "road_left" || d.constraint == "road_right")
                && d.s_end >= s0 - reach
                && d.s_start <= s1 + reach
        });
        if !(saturated && edge_violated) {
            continue;
        }
        // The outer edge is on the right of a left turn.
        let k_signed = line.kappa(0.5 * (s0 + s1));
        let w_out = if k_signed > 0.0 {
            problem.road.right_width(0.5 * (s0 + s1))
        } else {
            problem.road.left_width(0.5 * (s0 + s1))
        };
        let front = v.wheelbase + v.front_overhang;
        let outer = 1.0 / k_road + w_out - problem.margin;
        let r1 = (outer * outer - front * front).max(0.0).sqrt() - 0.5 * v.width;
        let needed = if r1 > 0.0 { 1.0 / r1 } else { k_road };
        out.push(Diagnosis {
            constraint: "curvature".into(),
            body: "vehicle".into(),
            s_start: s0,
            s_end: s1,
            violation: (needed - kmax).max(0.0),
            measured: true,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(constraint: &str, violation: f64) -> Diagnosis {
        Diagnosis {
            constraint: constraint.into(),
            body: "trailer".into(),
            s_start: 1.0,
            s_end: 2.0,
            violation,
            measured: true,
        }
    }

    /// Unmeasured (non-finite) stretches give way to measured ones; alone, they stay, marked
    /// not measured with the lower bound 0, and report.json says so.
    #[test]
    fn a_diagnosis_holds_only_finite_amounts() {
        let mixed = measured_only(vec![
            entry("road_left", f64::INFINITY),
            entry("curvature", 0.02),
        ]);
        assert_eq!(mixed, vec![entry("curvature", 0.02)]);
        let alone = measured_only(vec![entry("road_left", f64::NAN)]);
        assert_eq!(alone.len(), 1);
        assert_eq!((alone[0].violation, alone[0].measured), (0.0, false));
        let json = serde_json::to_string(&alone[0]).unwrap();
        assert!(json.contains("\"violation\":0.0") && json.contains("\"measured\":false"));
        let json = serde_json::to_string(&mixed[0]).unwrap();
        assert!(!json.contains("measured"), "{json}");
    }
}
