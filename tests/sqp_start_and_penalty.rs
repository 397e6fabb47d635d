//! The SQP's start, penalty and evaluation levers: a closed-loop start where the vehicle
//! cannot follow the reference line, a penalty weight that stops growing on infeasible
//! problems, and the far-point skipping of the evaluation, which must not change any plan.

use tractrix::ocp::Problem;
use tractrix::pipeline::{self, PlanStatus};
use tractrix::scenario::{builtin, random, Scenario};
use tractrix::sqp::{initial_guess, tracking_guess, Settings};

/// The paper's U-turn with the arc replaced by a half circle of curvature `kappa`.
fn uturn(kappa: f64) -> Scenario {
    let mut text = builtin("paper-uturn").unwrap().to_toml();
    let arc = std::f64::consts::PI / 0.065;
    text = text
        .replace(
            &format!("length = {arc}"),
            &format!("length = {}", std::f64::consts::PI / kappa),
        )
        .replace("curvature = 0.065", &format!("curvature = {kappa}"));
    assert!(text.contains(&format!("curvature = {kappa}")), "{text}");
    assert!(!text.contains(&format!("length = {arc}")), "{text}");
    Scenario::from_toml(&text, "uturn").unwrap()
}

fn limits_hold(p: &Problem, k: &[f64]) {
    let v = &p.vehicle;
    assert_eq!(k.len(), p.n);
    assert_eq!(k[0], p.kappa0);
    for w in k.windows(2) {
        assert!(w[1].abs() <= v.max_curvature + 1e-15, "{}", w[1]);
        assert!(
            (w[1] - w[0]).abs() <= v.max_curvature_rate * p.ds * (1.0 + 1e-12),
            "{} -> {}",
            w[0],
            w[1]
        );
    }
}

#[test]
fn tracking_start_plans_a_u_turn_shorter_in_radius_than_the_trailer() {
    // R = 12.5 m against a 13.97 m trailer: following the reference line folds the trailer
    // towards the centre of the turn, where the road-aligned frame ends.
    let pb = uturn(0.08).problem().unwrap();
    assert!(pb.vehicle.trailers[0].length > 12.5);
    let open_loop = initial_guess(&pb);
    limits_hold(&pb, &open_loop);
    let ev = {
        let e = tractrix::ocp::Evaluator::new(&pb);
        let mut ev = tractrix::ocp::Evaluation::default();
        e.evaluate(&open_loop, false, &mut ev);
        ev
    };
    // The exact foot points of lines and arcs place the trailer in the frame, but off the
    // corridor: not a start the SQP could use as a plan.
    assert!(
        !ev.valid || ev.violation_max > 0.0,
        "the open-loop start was expected to leave the frame or the corridor"
    );
    for (f, on_road) in [(0.0, true), (0.5, true), (1.0, false)] {
        limits_hold(&pb, &tracking_guess(&pb, f, on_road));
    }
    let o = pipeline::run(&pb, &Settings::default());
    assert_eq!(
        o.checked.status,
        PlanStatus::Optimal,
        "{:?}",
        o.checked.diagnosis
    );
    assert!(o.checked.verified);
    // A balanced plan: the 24 m vehicle sweeps about as far to either side.
    assert!((o.metrics.max_left - o.metrics.max_right).abs() < 0.5);
}

#[test]
fn penalty_weight_stops_growing_on_infeasible_problems() {
    for name in ["narrow-curve", "blocked-road", "tight-curve"] {
        let pb = builtin(name).unwrap().problem().unwrap();
        let o = pipeline::run(&pb, &Settings::default());
        assert_eq!(o.checked.status, PlanStatus::Infeasible, "{name}");
        assert!(
            !o.checked.elastic_resolve,
            "{name}: needed the capped re-solve"
        );
        // Multipliers of violated rows equal the weight; without the steering rule it was
        // quadrupled every iteration up to 1e9.
        assert!(
            o.checked.solution.penalty <= 1e5,
            "{name}: penalty {}",
            o.checked.solution.penalty
        );
        assert!(
            o.checked.solution.iterations < 60,
            "{name}: {}",
            o.checked.solution.iterations
        );
    }
}

fn same_plan(pb: &Problem, what: &str) {
    let on = pipeline::run(pb, &Settings::default());
    let off = pipeline::run(
        pb,
        &Settings {
            skip_far_points: false,
            ..Settings::default()
        },
    );
    assert_eq!(on.checked.status, off.checked.status, "{what}");
    assert_eq!(
        on.checked.solution.iterations, off.checked.solution.iterations,
        "{what}"
    );
    // The skipped points would have had no QP row and no violation: every QP is the same.
    assert_eq!(
        on.checked.solution.kappas, off.checked.solution.kappas,
        "{what}: plans differ"
    );
}

#[test]
fn skipping_far_points_changes_no_plan() {
    let mut pb = builtin("paper-obstacles").unwrap().problem().unwrap();
    pb.ds = 0.4;
    pb.n = ((pb.n as f64) * 0.2 / 0.4).floor() as usize;
    same_plan(&pb, "paper-obstacles at ds 0.4");
    same_plan(
        &builtin("paper-roundabout").unwrap().problem().unwrap(),
        "paper-roundabout",
    );
    let opts = random::Options {
        objectives: vec!["j1".into(), "j2".into(), "j3".into(), "j4".into()],
        ..random::Options::default()
    };
    let mut with_obstacles = 0;
    for seed in 0..6 {
        let sc = random::feasible(seed, &opts).expect("a scenario");
        with_obstacles += usize::from(!sc.obstacles.is_empty());
        same_plan(&sc.problem().unwrap(), &format!("random seed {seed}"));
    }
    assert!(with_obstacles > 0);
}
