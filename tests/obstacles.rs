//! The obstacle scenario: the plan keeps both bodies clear of both obstacles and inside the
//! road edges at every sample, checked with exact polygon geometry (`geo`) built here, not with
//! the planner's constraint rows or its checker.

use geo::{Contains, Intersects, LineString, Polygon};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::scenario::builtin;
use tractrix::sqp::Settings;
use tractrix::vehicle::{body_corners, Body};

#[test]
fn obstacle_plan_clears_both_obstacles_and_stays_on_the_road() {
    let problem = builtin("paper-obstacles").unwrap().problem().unwrap();
    let o = pipeline::run(&problem, &Settings::default());
    println!(
        "paper-obstacles: {} in {} iterations, {:.3} s; min clearance {:.3} m",
        o.checked.status,
        o.checked.solution.iterations,
        o.checked.solution.solve_time_s,
        o.metrics.min_clearance
    );
    assert_eq!(
        o.checked.status,
        PlanStatus::Optimal,
        "{:?}",
        o.checked.diagnosis
    );
    assert!(o.checked.verified);

    // The road of this U-turn does not overlap itself, so it is one simple polygon:
    // the left edge forward and the right edge back, sampled densely (the polygon's chords
    // cut the curved inner edge by < 1e-4 m at this spacing).
    let road = &problem.road;
    let (left, right) = road.edges(-30.0, road.length() + 10.0, 0.02);
    let mut ring: Vec<(f64, f64)> = left.iter().map(|p| (p[0], p[1])).collect();
    ring.extend(right.iter().rev().map(|p| (p[0], p[1])));
    let road_poly = Polygon::new(LineString::from(ring), vec![]);
    let obstacles: Vec<Polygon<f64>> = problem
        .obstacles
        .iter()
        .map(|ob| {
            Polygon::new(
                LineString::from(ob.polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            )
        })
        .collect();
    let mut passed = [[false; 2]; 2];
    for smp in &o.checked.plan.samples {
        for (b, body, pose) in [(0, Body::LEAD, smp.tractor()), (1, Body(1), smp.trailer())] {
            let c = body_corners(&problem.vehicle, body, pose);
            let rect = Polygon::new(
                LineString::from(c.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            );
            assert!(
                road_poly.contains(&rect),
                "{:?} leaves the road at s = {}",
                body,
                smp.s
            );
            for (j, ob) in obstacles.iter().enumerate() {
                assert!(
                    !rect.intersects(ob),
                    "{:?} hits obstacle {j} at s = {}",
                    body,
                    smp.s
                );
                // Note which body comes within 1 m of each obstacle.
                use geo::{Distance, Euclidean};
                if Euclidean.distance(&rect, ob) < 1.0 {
                    passed[j][b] = true;
                }
            }
        }
    }
    // As in the paper: the trailer passes close to the first obstacle (inside, early), the
    // tractor close to the second (outside, late).
    assert!(passed[0][1], "the trailer should pass close to obstacle 0");
    assert!(passed[1][0], "the tractor should pass close to obstacle 1");
}

/// Generated scenarios with boxes in the way of the unobstructed optimum
/// (`random::obstructed`), planned with both obstacle models; clearances are the independent
/// check's, attained over the motion on the exact rectangles and polygons.
/// - Dilated (the default): a verified optimum that passes its nearest box close by (the box
///   binds, which is what those scenarios exist for).
/// - Exact: a verified optimum that passes its nearest box at the margin (within 0.01 m: it
///   neither cuts into the margin between poses nor keeps room it need not), with an objective
///   no worse than the dilated model's (which keeps more room than the margin).
#[test]
fn generated_obstructions_under_both_obstacle_models() {
    use tractrix::ocp::{ObstacleModel, Problem};
    use tractrix::scenario::random::{obstructed, Options};
    let opts = Options {
        objectives: vec!["j3".into()],
        max_length: 80.0,
        ..Options::default()
    };
    for seed in 0..6 {
        let sc = obstructed(seed, &opts).expect("an obstructed scenario");
        let dilated = sc.problem().unwrap();
        let exact = Problem {
            obstacle_model: ObstacleModel::Exact,
            ..dilated.clone()
        };
        let od = pipeline::run(&dilated, &Settings::default());
        let oe = pipeline::run(&exact, &Settings::default());
        let (cd, ce) = (
            od.checked.check.min_clearance_obstacle,
            oe.checked.check.min_clearance_obstacle,
        );
        println!(
            "seed {seed}: clearance {cd:.4} -> {ce:.4} m, objective {:.6} -> {:.6}",
            od.checked.solution.cost, oe.checked.solution.cost
        );
        for (model, o) in [("dilated", &od), ("exact", &oe)] {
            assert!(
                o.checked.is_verified_optimum(),
                "seed {seed}, {model}: {}",
                o.checked.status
            );
        }
        assert!(
            cd >= 0.0 && cd < dilated.margin + 0.15,
            "seed {seed}: the nearest box is {cd} m away"
        );
        assert!(
            (ce - exact.margin).abs() <= 0.01,
            "seed {seed}: clearance {ce} m at a margin of {} m",
            exact.margin
        );
        let (jd, je) = (od.checked.solution.cost, oe.checked.solution.cost);
        assert!(je <= jd * (1.0 + 1e-9), "seed {seed}: {je} > {jd}");
    }
}

/// The exact obstacle model on the obstacle scenario (j2, which converges in a few dozen
/// iterations; j3 needs about 80, docs/PERFORMANCE.md):
/// a verified optimum that passes the binding obstacle at the margin (within 0.01 m, the
/// independent check's attained clearance) with a lower objective than the dilated model's,
/// whose corridor keeps more room than the margin where a body side passes an obstacle corner
/// at an angle.
#[test]
fn exact_obstacle_rows_plan_the_obstacle_scenario_at_the_margin() {
    use tractrix::ocp::{ObstacleModel, Problem};
    let mut sc = builtin("paper-obstacles").unwrap();
    sc.planner.objective = "j2".into();
    let dilated = sc.problem().unwrap();
    let exact = Problem {
        obstacle_model: ObstacleModel::Exact,
        ..dilated.clone()
    };
    let od = pipeline::run(&dilated, &Settings::default());
    let oe = pipeline::run(&exact, &Settings::default());
    assert!(oe.checked.is_verified_optimum(), "{}", oe.checked.status);
    let clearance = oe.checked.check.min_clearance_obstacle;
    let (jd, je) = (od.checked.solution.cost, oe.checked.solution.cost);
    println!("clearance {clearance:.4} m, objective {jd:.4} -> {je:.4}");
    assert!(
        (clearance - exact.margin).abs() <= 0.01,
        "clearance {clearance} m"
    );
    assert!(je < jd, "{je} >= {jd}");
}
