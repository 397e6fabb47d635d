//! Planning end to end: solve the OCP, build the plan from the exact rollout, check it
//! independently, measure it, and diagnose it when it is not a verified optimum.

use crate::ocp::{Corridor, Evaluation, Evaluator, ObstacleInfo, Problem};
use crate::plan::Plan;
use crate::qp::{ClarabelBackend, QpBackend};
use crate::sqp::{self, Settings, Solution, Status};
use crate::verify::{self, CheckReport};
use crate::{metrics, metrics::Metrics};
use serde::Serialize;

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
}

/// Everything a plan run produces.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Final status name: the SQP status, except that an SQP optimum failing the
    /// independent check becomes `verification_failed`.
    pub status: &'static str,
    /// True when the independent check passed on the returned plan.
    pub verified: bool,
    /// SQP result.
    pub solution: Solution,
    /// The plan (exact rollout of the final inputs).
    pub plan: Plan,
    /// Metrics of the plan.
    pub metrics: Metrics,
    /// Independent check.
    pub check: CheckReport,
    /// Non-empty when the status is not `optimal`.
    pub diagnosis: Vec<Diagnosis>,
    /// How each obstacle was treated.
    pub obstacles: Vec<ObstacleInfo>,
    /// Spacing of constraint points along the body sides, m.
    pub point_spacing: f64,
}

/// Plans with the reference backend.
pub fn run(problem: &Problem, settings: &Settings) -> Outcome {
    run_with(problem, settings, &mut ClarabelBackend::default())
}

/// Plans with the given backend.
pub fn run_with(problem: &Problem, settings: &Settings, backend: &mut dyn QpBackend) -> Outcome {
    let solution = sqp::solve(problem, settings, backend);
    finish(problem, solution)
}

/// Turns an SQP solution into a checked, measured outcome.
pub fn finish(problem: &Problem, solution: Solution) -> Outcome {
    let plan = Plan::new(
        &problem.road.line,
        &problem.vehicle,
        problem.s0,
        problem.ds,
        &solution.kappas,
        &solution.states,
    );
    let check = verify::check(&problem.road, &problem.vehicle, &problem.obstacles, &plan);
    let metrics = metrics::compute(&problem.road, &problem.vehicle, &problem.obstacles, &plan);
    let verified = check.ok;
    let status = match solution.status {
        Status::Optimal if verified => "optimal",
        Status::Optimal => "verification_failed",
        other => other.name(),
    };
    let corridor = Corridor::new(problem);
    let mut diagnosis = Vec::new();
    if status != "optimal" {
        diagnosis = diagnose(problem, &solution, &check);
    }
    Outcome {
        status,
        verified,
        obstacles: corridor.obstacles.clone(),
        point_spacing: problem.point_spacing(),
        solution,
        plan,
        metrics,
        check,
        diagnosis,
    }
}

/// Stretches where the final iterate violates the corridor (from the planner's own
/// evaluation, margin included) and where the independent check failed.
fn diagnose(problem: &Problem, solution: &Solution, check: &CheckReport) -> Vec<Diagnosis> {
    let evaluator = Evaluator::new(problem);
    let mut ev = Evaluation::default();
    evaluator.evaluate(&solution.kappas, false, &mut ev);
    let mut out: Vec<Diagnosis> = Vec::new();
    let np = evaluator.n_points();
    let mut push = |constraint: String, body: &str, s: f64, amount: f64| {
        if let Some(d) = out.iter_mut().find(|d| {
            d.constraint == constraint
                && d.body == body
                && s - d.s_end <= 1.0
                && s >= d.s_start - 1.0
        }) {
            d.s_start = d.s_start.min(s);
            d.s_end = d.s_end.max(s);
            d.violation = d.violation.max(amount);
        } else {
            out.push(Diagnosis {
                constraint,
                body: body.to_string(),
                s_start: s,
                s_end: s,
                violation: amount,
            });
        }
    };
    if ev.points.len() == problem.n * np {
        for (idx, rec) in ev.points.iter().enumerate() {
            let v = rec.violation();
            if v <= 0.0 || !v.is_finite() {
                continue;
            }
            let body = evaluator.points[idx % np].body.name();
            let (lo_src, up_src) = evaluator.corridor.sources(rec.s);
            let name = if rec.e > rec.upper {
                up_src.map_or("road_left".to_string(), |j| format!("obstacle:{j}"))
            } else {
                lo_src.map_or("road_right".to_string(), |j| format!("obstacle:{j}"))
            };
            push(name, body, rec.s, v);
        }
    }
    for f in &check.failures {
        push(f.constraint.clone(), &f.body, f.s, f.amount);
    }
    out.sort_by(|a, b| a.s_start.total_cmp(&b.s_start));
    out
}
