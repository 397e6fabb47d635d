//! The speed work changes no plan: every built-in scenario planned with the configuration
//! tractrix had before it (the Clarabel QP backend, every body point projected at every
//! iterate) and with the default (the stage-wise Riccati backend, far point groups not
//! projected) gives the same plan.
//!
//! For the least-squares objectives the objective may not get worse by more than 1e-6
//! relative; where the optimum is the same the curvature sequences agree to 1e-5 (observed:
//! 1e-8 and below), and a better local optimum around an obstacle is accepted as such. The
//! obstacle scenario's j1 optimum is flat beside the obstacle: plans whose objectives agree to
//! 1.4e-10 relative (within the SQP's stopping tolerance) differ by 6e-4 1/m in curvature
//! over a few samples there, so that plan is held to 1e-3. The L-infinity objectives (j4, j5) have
//! plateaus of optimal plans — the maximum is attained over a stretch, and only the tiny
//! curvature penalty chooses among the plans that attain it — so two backends whose QP
//! solutions differ inside their tolerances reach different points of the plateau: there the
//! optimal value is compared, to the SQP's own stopping tolerance for these objectives.

use tractrix::ocp::Objective;
use tractrix::pipeline::{self, Outcome, PlanStatus};
use tractrix::qp::QpChoice;
use tractrix::scenario::builtin;
use tractrix::sqp::Settings;

/// Both configurations of `name` with `objective` (`None`: the scenario's own).
fn both(name: &str, objective: Option<Objective>) -> (Outcome, Outcome) {
    let mut p = builtin(name).unwrap().problem().unwrap();
    if let Some(o) = objective {
        p.objective = o;
    }
    let before = Settings {
        skip_far_points: false,
        ..Settings::default()
    };
    let reference = pipeline::run_qp(&p, &before, QpChoice::Clarabel);
    let fast = pipeline::run_qp(&p, &Settings::default(), QpChoice::Riccati);
    (reference, fast)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Same status, both verified, and the same plan: curvatures within `1e-5`.
fn same_plan(name: &str, objective: Objective) {
    same_plan_to(name, objective, 1e-5);
}

/// [`same_plan`] with curvatures within `kappa_tol`, 1/m.
fn same_plan_to(name: &str, objective: Objective, kappa_tol: f64) {
    let (a, b) = both(name, Some(objective));
    let dk = max_diff(&a.checked.solution.kappas, &b.checked.solution.kappas);
    println!(
        "{name} {}: before {} ({} SQP it, {:.3} s), now {} ({} SQP it, {:.3} s), max |dkappa| {dk:e}",
        objective.alias(),
        a.checked.status,
        a.checked.solution.iterations,
        a.checked.solution.solve_time_s,
        b.checked.status,
        b.checked.solution.iterations,
        b.checked.solution.solve_time_s,
    );
    for o in [&a, &b] {
        assert_eq!(
            o.checked.status,
            PlanStatus::Optimal,
            "{:?}",
            o.checked.diagnosis
        );
        assert!(o.checked.verified);
    }
    // Issue 14's criterion: the objective changes by at most 1e-6 relative, or improves.
    let (ca, cb) = (a.checked.solution.cost, b.checked.solution.cost);
    assert!(
        cb <= ca + 1e-6 * ca.abs().max(1.0),
        "objective {ca} before, {cb} now"
    );
    // Around an obstacle the problem is not convex: the reference may stop in a worse local
    // optimum (paper-obstacles j3 with Clarabel: 1102.84 against 1102.31, the value of the
    // plan before the bounded-time work). A better optimum is a different plan.
    if cb < ca - 1e-6 * ca.abs().max(1.0) {
        return;
    }
    // The same optimum, so the same plan: to 1e-8 where the SQP converges fast; where the
    // optimum is flat both stop within the reduction tolerance, further apart.
    assert!(
        dk <= kappa_tol,
        "plans differ: max |kappa difference| {dk:e}"
    );
    for (x, y, what) in [
        (a.metrics.max_left, b.metrics.max_left, "max left"),
        (a.metrics.max_right, b.metrics.max_right, "max right"),
        (
            a.metrics.area_left - a.metrics.area_right,
            b.metrics.area_left - b.metrics.area_right,
            "a_L - a_R",
        ),
    ] {
        // The j1 plans a few 1e-6 apart differ by 1.3e-5 relative in a_L - a_R.
        assert!(
            (x - y).abs() <= 1e-4 * (1.0 + x.abs()),
            "{what}: {x} before, {y} now"
        );
    }
}

/// Same status, both verified, and the same optimal value of an L-infinity objective.
fn same_value(name: &str, objective: Objective) {
    let (a, b) = both(name, Some(objective));
    let (ja, jb) = (a.checked.solution.j_e, b.checked.solution.j_e);
    println!(
        "{name} {}: before {} J_e {ja} ({} SQP it), now {} J_e {jb} ({} SQP it)",
        objective.alias(),
        a.checked.status,
        a.checked.solution.iterations,
        b.checked.status,
        b.checked.solution.iterations,
    );
    for o in [&a, &b] {
        assert_eq!(
            o.checked.status,
            PlanStatus::Optimal,
            "{:?}",
            o.checked.diagnosis
        );
        assert!(o.checked.verified);
    }
    // The SQP stops these objectives at a relative predicted reduction of
    // `tol_reduction_epigraph`; the maximum it reaches is that close to the optimum.
    let tol = 10.0 * Settings::default().tol_reduction_epigraph;
    assert!(
        (ja - jb).abs() <= tol * ja.abs().max(1.0),
        "optimal values differ: {ja} before, {jb} now"
    );
}

const LEAST_SQUARES: [Objective; 3] = [
    Objective::TractorCentering,
    Objective::TrailerCentering,
    Objective::WeightedCentering,
];

#[test]
fn uturn_least_squares_plans_unchanged() {
    for o in LEAST_SQUARES {
        same_plan("paper-uturn", o);
    }
}

#[test]
fn roundabout_least_squares_plans_unchanged() {
    for o in LEAST_SQUARES {
        same_plan("paper-roundabout", o);
    }
}

#[test]
fn obstacles_j1_j3_plans_unchanged() {
    // Flat beside the obstacle (see the module documentation).
    same_plan_to("paper-obstacles", Objective::TractorCentering, 1e-3);
    same_plan("paper-obstacles", Objective::WeightedCentering);
}

#[test]
fn obstacles_j2_plan_unchanged() {
    same_plan("paper-obstacles", Objective::TrailerCentering);
}

#[test]
fn uturn_l_infinity_values_unchanged() {
    same_value("paper-uturn", Objective::MaxAxleDeviation);
    same_value("paper-uturn", Objective::MaxSideDeviation);
}

#[test]
fn roundabout_l_infinity_values_unchanged() {
    same_value("paper-roundabout", Objective::MaxAxleDeviation);
    same_value("paper-roundabout", Objective::MaxSideDeviation);
}

#[test]
fn infeasible_verdicts_unchanged() {
    for name in ["blocked-road", "narrow-curve", "tight-curve"] {
        let (a, b) = both(name, None);
        println!(
            "{name}: before {}, now {}",
            a.checked.status, b.checked.status
        );
        assert_eq!(a.checked.status, PlanStatus::Infeasible, "{name} before");
        assert_eq!(b.checked.status, PlanStatus::Infeasible, "{name} now");
        assert!(!a.checked.verified && !b.checked.verified);
        let (ca, cb) = (
            &a.checked.diagnosis[0].constraint,
            &b.checked.diagnosis[0].constraint,
        );
        assert_eq!(ca, cb, "{name}: the binding constraint changed");
    }
}
