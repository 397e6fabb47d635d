//! The embedder's API: `Problem::builder` (the one validation path, shared with the TOML
//! loader), `Planner::plan` / `replan` (a window from a measured state, warm-started from the
//! last plan shifted) and `RoadFrame::state_from_pose` (measured poses in road coordinates).

use tractrix::body::VehicleFrame;
use tractrix::model::{self, MAX_NZ};
use tractrix::ocp::{Objective, Obstacle, Problem};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::planner::{check_stretch, Planner, PlannerSettings};
use tractrix::qp::IpmSettings;
use tractrix::road::RoadFrame;
use tractrix::scenario::{builtin, Scenario};
use tractrix::sqp::Settings;
use tractrix::vehicle::Preset;
use tractrix::verify::{self, CheckScope};

fn uturn(ds: f64) -> Problem {
    let mut sc = builtin("paper-uturn").unwrap();
    sc.planner.ds = ds;
    sc.problem().unwrap()
}

fn field_of(e: tractrix::Error) -> String {
    match e {
        tractrix::Error::Invalid { field, .. } => field,
        other => panic!("expected an invalid-value error, got {other}"),
    }
}

#[test]
fn builder_builds_what_the_scenario_builds() {
    let p = uturn(0.1);
    let built = Problem::builder(p.road.clone(), p.vehicle.clone())
        .objective(p.objective)
        .k(p.k)
        .ds(p.ds)
        .build()
        .unwrap();
    assert_eq!(built.n, p.n);
    assert_eq!(built.s0, 0.0);
    assert_eq!(built.z0, p.z0);
    assert_eq!(built.margin, p.margin);
    let a = pipeline::run(&p, &Settings::default());
    let b = pipeline::run(&built, &Settings::default());
    assert!(a.is_verified_optimum() && b.is_verified_optimum());
    assert_eq!(a.checked.solution.kappas, b.checked.solution.kappas);
}

#[test]
fn builder_names_every_bad_value() {
    let p = uturn(0.1);
    let b = || Problem::builder(p.road.clone(), p.vehicle.clone());
    let length = p.road.length();
    let cases: Vec<(&str, tractrix::ocp::ProblemBuilder)> = vec![
        ("planner.k", b().k(1.5)),
        ("planner.k", b().k(f64::NAN)),
        ("planner.ds", b().ds(0.0)),
        ("planner.ds", b().ds(f64::INFINITY)),
        ("planner.ds", b().ds(3.0)),
        ("planner.start", b().start(-1.0)),
        ("planner.start", b().start(length + 1.0)),
        ("planner.horizon", b().horizon(-2.0)),
        ("planner.horizon", b().horizon(length + 5.0)),
        ("planner.horizon", b().start(length - 0.15)),
        ("planner.initial.e_y", b().initial_state(&[20.0, 0.0, 0.0])),
        ("planner.initial.e_psi", b().initial_state(&[0.0, 1.3, 0.0])),
        ("planner.initial.e_psi", b().initial_state(&[0.0, f64::NAN])),
        ("planner.initial.beta", b().initial_state(&[0.0, 0.0, 1.5])),
        (
            "planner.initial.beta",
            b().initial_state(&[0.0, 0.0, 0.1, 0.1]),
        ),
        ("planner.initial.kappa", b().initial_kappa(1.0)),
        ("planner.initial.kappa", b().initial_kappa(f64::NAN)),
        ("planner.margin", b().margin(2.0)),
        (
            "obstacles[0].polygon",
            b().obstacle(Obstacle {
                polygon: vec![[0.0, 0.0], [1.0, 1.0]],
                pass: None,
            }),
        ),
        (
            "obstacles[0].polygon",
            b().obstacle(Obstacle {
                polygon: vec![[500.0, 500.0], [501.0, 500.0], [501.0, 501.0]],
                pass: None,
            }),
        ),
    ];
    for (field, builder) in cases {
        let e = builder.build().expect_err(field);
        assert_eq!(field_of(e), field);
    }
    let mut v = p.vehicle.clone();
    v.trailers[0].length = -1.0;
    let e = Problem::builder(p.road.clone(), v).build().unwrap_err();
    assert!(field_of(e).starts_with("vehicle."));
}

#[test]
fn toml_errors_come_from_the_builder() {
    // The loader validates through the builder: the same value, the same message.
    let p = uturn(0.1);
    type Set = fn(&mut Scenario);
    let cases: [(&str, Set, tractrix::ocp::ProblemBuilder); 3] = [
        (
            "k",
            |sc| sc.planner.k = 1.5,
            Problem::builder(p.road.clone(), p.vehicle.clone()).k(1.5),
        ),
        (
            "margin",
            |sc| sc.planner.margin = Some(2.0),
            Problem::builder(p.road.clone(), p.vehicle.clone()).margin(2.0),
        ),
        (
            "ds",
            |sc| sc.planner.ds = 3.0,
            Problem::builder(p.road.clone(), p.vehicle.clone()).ds(3.0),
        ),
    ];
    for (key, set, builder) in cases {
        let mut sc = builtin("paper-uturn").unwrap();
        set(&mut sc);
        // Through the file format too.
        let sc = Scenario::from_toml(&sc.to_toml(), "test").unwrap();
        let from_toml = sc.problem().unwrap_err().to_string();
        let from_builder = builder.build().unwrap_err().to_string();
        assert_eq!(from_toml, from_builder, "{key}");
    }
}

#[test]
fn plan_equals_the_pipeline() {
    let p = uturn(0.2);
    let settings = PlannerSettings::default();
    let mut planner = Planner::new(p.clone(), settings.clone()).unwrap();
    let a = planner.plan();
    // The pipeline with the planner's interior-point settings (a plan's differ: see
    // `replan_equals_a_fresh_plan_of_the_same_window` for the optimum under both).
    let mut backend = settings.qp.backend_with(&settings.ipm);
    let b = pipeline::run_with(&p, &Settings::default(), backend.as_mut(), &mut |_| {});
    assert_eq!(a.checked.status, PlanStatus::Optimal);
    assert!(a.checked.verified);
    assert_eq!(a.checked.solution.kappas, b.checked.solution.kappas);
    // The workspace kept: planning again gives the same plan.
    let c = planner.plan();
    assert_eq!(a.checked.solution.kappas, c.checked.solution.kappas);
}

/// Relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / (1.0 + a.abs().max(b.abs()))
}

#[test]
fn replan_equals_a_fresh_plan_of_the_same_window() {
    let p = uturn(0.2);
    for objective in [Objective::WeightedCentering, Objective::TractorCentering] {
        let mut p = p.clone();
        p.objective = objective;
        let mut planner = Planner::new(p.clone(), PlannerSettings::default()).unwrap();
        // A first window from the start, then windows further on from states of its plan:
        // each one warm-started from the last, shifted.
        let first = planner.replan(0.0, &[0.0, 0.0, 0.0], 0.0).unwrap();
        assert!(first.is_verified_optimum());
        let mut prev = first;
        for k in [10usize, 50, 100] {
            let sample = prev.plan.samples[k];
            let kappa = prev.solution.kappas[k];
            let nz = p.vehicle.state_dim();
            let warm = planner.replan(sample.s, &sample.z[..nz], kappa).unwrap();
            let window = planner.window(sample.s, &sample.z[..nz], kappa).unwrap();
            assert!((window.s0 - sample.s).abs() < 1e-12);
            let fresh = pipeline::run(&window, &Settings::default());
            assert!(warm.is_verified_optimum(), "{:?}", warm.status);
            assert!(fresh.is_verified_optimum());
            assert!(
                rel(warm.solution.cost, fresh.checked.solution.cost) <= 1e-6,
                "{} at s {}: warm {} fresh {}",
                objective.alias(),
                sample.s,
                warm.solution.cost,
                fresh.checked.solution.cost
            );
            assert_eq!(warm.solution.kappas[0], kappa, "the first input is fixed");
            let worst = warm
                .solution
                .kappas
                .iter()
                .zip(&fresh.checked.solution.kappas)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-4, "kappa differs by {worst}");
            prev = warm;
        }
    }
}

#[test]
fn the_shift_warm_start_changes_no_optimum() {
    // Replanning from a state of the last plan starts from that plan itself: the optimum of
    // the rest of the window is the last plan's, and the SQP confirms it in few iterations.
    let p = uturn(0.2);
    let mut planner = Planner::new(p.clone(), PlannerSettings::default()).unwrap();
    let first = planner.replan(20.0, &[0.0, 0.0, 0.0], 0.0).unwrap();
    let again = planner.replan(20.0, &[0.0, 0.0, 0.0], 0.0).unwrap();
    assert!(first.is_verified_optimum() && again.is_verified_optimum());
    assert!(rel(first.solution.cost, again.solution.cost) <= 1e-6);
    assert!(again.solution.iterations <= first.solution.iterations);
}

#[test]
fn rti_takes_one_iteration_and_is_verified() {
    let p = uturn(0.2);
    let settings = PlannerSettings {
        rti: true,
        ..PlannerSettings::default()
    };
    let mut planner = Planner::new(p.clone(), settings).unwrap();
    let nz = p.vehicle.state_dim();
    let mut out = planner.replan(0.0, &[0.0, 0.0, 0.0], 0.0).unwrap();
    assert!(out.is_verified_optimum(), "the first plan is a full one");
    for _ in 0..5 {
        let sample = out.plan.samples[10];
        let kappa = out.solution.kappas[10];
        out = planner.replan(sample.s, &sample.z[..nz], kappa).unwrap();
        assert_eq!(out.solution.iterations, 1);
        assert!(matches!(
            out.status,
            PlanStatus::Optimal | PlanStatus::MaxIterations
        ));
        // Verified means every constraint holds on the plan, whatever the status.
        assert_eq!(out.verified, out.check.ok);
    }
}

#[test]
fn replan_errors_are_named() {
    let p = uturn(0.2);
    let mut planner = Planner::new(p.clone(), PlannerSettings::default()).unwrap();
    let length = p.road.length();
    let e = planner
        .replan(length - 0.3, &[0.0, 0.0, 0.0], 0.0)
        .unwrap_err();
    assert_eq!(field_of(e), "planner.start");
    let e = planner.replan(10.0, &[0.0, 1.4, 0.0], 0.0).unwrap_err();
    assert_eq!(field_of(e), "planner.initial.e_psi");
    let e = planner.replan(10.0, &[0.0, 0.0, 0.0], 5.0).unwrap_err();
    assert_eq!(field_of(e), "planner.initial.kappa");
    let bad = PlannerSettings {
        window: -1.0,
        ..PlannerSettings::default()
    };
    assert_eq!(
        field_of(Planner::new(p.clone(), bad).err().unwrap()),
        "settings.window"
    );
    for (ipm, field) in [
        (
            IpmSettings {
                tolerance: -1.0,
                ..IpmSettings::replanning()
            },
            "settings.ipm.tolerance",
        ),
        (
            IpmSettings {
                reduced_tolerance: f64::NAN,
                ..IpmSettings::replanning()
            },
            "settings.ipm.reduced_tolerance",
        ),
        (
            IpmSettings {
                reduction_gap: -0.1,
                ..IpmSettings::replanning()
            },
            "settings.ipm.reduction_gap",
        ),
        (
            IpmSettings {
                max_iter: 0,
                ..IpmSettings::replanning()
            },
            "settings.ipm.max_iter",
        ),
    ] {
        let bad = PlannerSettings {
            ipm,
            ..PlannerSettings::default()
        };
        assert_eq!(
            field_of(Planner::new(p.clone(), bad.clone()).err().unwrap()),
            field
        );
        assert_eq!(field_of(planner.set_settings(bad).unwrap_err()), field);
    }
    let e = planner
        .set_obstacles(vec![Obstacle {
            polygon: vec![[0.0, 0.0]],
            pass: None,
        }])
        .unwrap_err();
    assert_eq!(field_of(e), "obstacles[0].polygon");
}

/// A deterministic sequence in [-1, 1].
fn wobble(i: usize, k: usize) -> f64 {
    ((i * 7919 + k * 104_729) as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0
}

#[test]
fn pose_state_pose_round_trip() {
    // On the U-turn and on the 450-degree roundabout (the line overlaps itself), for the
    // two-unit and the four-unit vehicle: poses from states by the body geometry, states back
    // from the poses with the hint of the last pose, to round-off.
    for (name, preset) in [
        ("paper-uturn", "scania-24m"),
        ("paper-roundabout", "cebon-17m"),
        ("paper-uturn", "a-double-32m"),
    ] {
        let mut sc = builtin(name).unwrap();
        sc.vehicle = tractrix::scenario::VehicleSpec {
            preset: Some(preset.into()),
            ..Default::default()
        };
        let p = sc.problem().unwrap();
        let v = Preset::find(preset).unwrap().vehicle();
        let nz = v.state_dim();
        let line = &p.road.line;
        let mut frame = RoadFrame::new(line);
        let mut worst: f64 = 0.0;
        let n = 200;
        for i in 0..n {
            let s = p.road.length() * i as f64 / n as f64;
            let mut z = [0.0; MAX_NZ];
            z[0] = 1.5 * wobble(i, 0);
            z[1] = 0.3 * wobble(i, 1);
            for (j, beta) in z.iter_mut().enumerate().take(nz).skip(2) {
                *beta = 0.5 * wobble(i, j);
            }
            let fr = VehicleFrame::new(line, &v, s, &model::state(&z[..nz]));
            let headings: Vec<f64> = fr.poses[..v.units()].iter().map(|q| q.theta).collect();
            let back = frame
                .state_from_pose(fr.poses[0].x, fr.poses[0].y, &headings)
                .unwrap_or_else(|e| panic!("{name} s {s}: {e}"));
            worst = worst.max((back.s - s).abs());
            for (a, b) in back.state.iter().zip(&z).take(nz) {
                worst = worst.max((a - b).abs());
            }
        }
        assert!(worst < 1e-9, "{name} {preset}: round trip off by {worst}");
    }
}

#[test]
fn pose_errors_are_named() {
    let p = uturn(0.2);
    let mut frame = RoadFrame::new(&p.road.line);
    let field = |r: tractrix::Result<tractrix::road::RoadState>| field_of(r.unwrap_err());
    assert_eq!(
        field(frame.state_from_pose(f64::NAN, 0.0, &[0.0, 0.0])),
        "pose.position"
    );
    assert_eq!(field(frame.state_from_pose(0.0, 0.0, &[])), "pose.headings");
    assert_eq!(
        field(frame.state_from_pose(0.0, 0.0, &[0.0, f64::INFINITY])),
        "pose.headings[1]"
    );
    // With a hint, a pose 500 m along the line from it is lost, not found on another pass.
    let mut hinted = RoadFrame::with_hint(&p.road.line, 0.0);
    assert_eq!(
        field(hinted.state_from_pose(1e4, 1e4, &[0.0, 0.0])),
        "pose.position"
    );
}

/// A plan that drives straight on: it leaves the U-turn's road where the curve begins.
fn straight_on(p: &Problem) -> tractrix::plan::Plan {
    let kappas = vec![0.0; p.n];
    let states = p.model().rollout(&p.road.line, p.s0, p.ds, &p.z0, &kappas);
    tractrix::plan::Plan::new(&p.road.line, &p.vehicle, p.s0, p.ds, &kappas, &states)
}

/// True when `f` is among `of` (same constraint and body; station and amount within 1e-6,
/// or both amounts infinite or NaN: the plan leaves the road's frame).
fn listed(f: &verify::Failure, of: &[verify::Failure]) -> bool {
    of.iter().any(|g| {
        g.constraint == f.constraint
            && g.body == f.body
            && (g.s - f.s).abs() <= 1e-6
            && (g.amount == f.amount
                || (g.amount.is_nan() && f.amount.is_nan())
                || (g.amount - f.amount).abs() <= 1e-6)
    })
}

#[test]
fn a_check_up_to_a_station_finds_what_the_whole_check_finds_before_it() {
    let p = uturn(0.2);
    let plan = straight_on(&p);
    let whole = verify::check_problem(&p, &plan);
    let first = whole
        .failures
        .first()
        .expect("driving straight leaves the road");
    for until in [10.0, first.s - 1.0, first.s + 0.5, first.s + 4.0, 1e3] {
        let scope = CheckScope {
            until: Some(until),
            deadline: None,
        };
        let part = verify::check_problem_in(&p, &plan, scope);
        let end = match part.checked_until {
            Some(end) => {
                assert!(
                    end >= until - 1e-9 && end <= until + p.ds + 1e-9,
                    "until {until}: checked to {end}"
                );
                end
            }
            None => {
                assert!(until >= p.s(p.n), "until {until}: checked the whole plan");
                f64::INFINITY
            }
        };
        for f in &part.failures {
            assert!(f.s <= end + 1e-9, "until {until}: a failure at s = {}", f.s);
            assert!(listed(f, &whole.failures), "until {until}: {f:?}");
        }
        for f in whole.failures.iter().filter(|f| f.s < end - 1e-6) {
            assert!(listed(f, &part.failures), "until {until}: missed {f:?}");
        }
        assert_eq!(part.ok, first.s > end, "until {until}");
    }
}

#[test]
fn a_stretch_check_finds_what_the_whole_check_finds_on_the_stretch() {
    let p = uturn(0.2);
    let plan = straight_on(&p);
    let whole = verify::check(&p.road, &p.vehicle, &[], &plan);
    let first = whole.failures.first().unwrap().s;
    for (from, to) in [
        (20.0, 22.2),
        (first - 3.0, first - 0.5),
        (first - 1.0, first + 1.2),
        (first + 2.0, first + 4.2),
    ] {
        let rep = check_stretch(&p, &plan, from, to).unwrap();
        let inside = |s: f64| s > from + 1e-6 && s < to - 1e-6;
        for f in whole.failures.iter().filter(|f| inside(f.s)) {
            assert!(listed(f, &rep.failures), "[{from}, {to}]: missed {f:?}");
        }
        for f in rep.failures.iter().filter(|f| inside(f.s)) {
            assert!(listed(f, &whole.failures), "[{from}, {to}]: {f:?}");
        }
        assert_eq!(rep.ok, !whole.failures.iter().any(|f| inside(f.s)));
    }
    assert!(check_stretch(&p, &plan, p.s(p.n) + 1.0, p.s(p.n) + 3.0).is_none());
}

#[test]
fn a_replan_proves_its_first_metres_only_when_asked() {
    let p = uturn(0.2);
    for (ahead, want) in [(None, None), (Some(3.0), Some(23.0))] {
        let settings = PlannerSettings {
            verify_ahead: ahead,
            ..PlannerSettings::default()
        };
        let mut planner = Planner::new(p.clone(), settings).unwrap();
        let out = planner.replan(20.0, &[0.0, 0.0, 0.0], 0.0).unwrap();
        assert!(out.is_verified_optimum());
        match want {
            None => assert_eq!(out.check.checked_until, None),
            Some(w) => {
                let end = out.check.checked_until.unwrap();
                assert!(end >= w - 1e-9 && end <= w + p.ds + 1e-9, "{end}");
            }
        }
    }
    let bad = PlannerSettings {
        verify_ahead: Some(0.0),
        ..PlannerSettings::default()
    };
    assert_eq!(
        field_of(Planner::new(p, bad).err().unwrap()),
        "settings.verify_ahead"
    );
}
