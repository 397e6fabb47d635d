//! Every preset on the paper's U-turn: planned optimal and passed by the independent check
//! from its own `path.csv` (or diagnosed infeasible, the diagnosis naming a unit), and the
//! check rejects a plan whose unit has been moved.

use tractrix::output::{path_csv, path_header, read_path_csv};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::scenario::{builtin, VehicleSpec};
use tractrix::sqp::Settings;
use tractrix::vehicle::{Vehicle, PRESETS};
use tractrix::verify;

fn uturn_with(preset: &str, objective: &str) -> tractrix::ocp::Problem {
    let mut sc = builtin("paper-uturn").unwrap();
    sc.planner.objective = objective.into();
    sc.vehicle = VehicleSpec {
        preset: Some(preset.into()),
        ..VehicleSpec::default()
    };
    // A coarser grid keeps the test short; the check is exact at any spacing.
    sc.planner.ds = 0.2;
    sc.problem().unwrap()
}

/// j3 weights unit 1 and the last unit; j2 the last unit alone, which on a 4-unit chain
/// gives the QPs whose stationarity stalls at the factorisation's accuracy.
#[test]
fn every_preset_plans_the_uturn_and_passes_the_check() {
    for (preset, objective) in PRESETS.iter().flat_map(|p| [(p, "j3"), (p, "j2")]) {
        let problem = uturn_with(preset.name, objective);
        let v = &problem.vehicle;
        let o = pipeline::run(&problem, &Settings::default());
        println!(
            "{} {objective}: {} units, {} ({} SQP iterations), verified {}",
            preset.name,
            v.units(),
            o.checked.status,
            o.checked.solution.iterations,
            o.checked.verified
        );
        if o.checked.status == PlanStatus::Optimal {
            assert!(
                o.checked.verified,
                "{}: optimal but not verified",
                preset.name
            );
            let text = path_csv(&o.checked.plan);
            assert!(text.starts_with(&path_header(v.units())));
            let plan = read_path_csv(&text, "path.csv", v.units()).unwrap();
            let rep = verify::check_problem(&problem, &plan);
            assert!(rep.ok, "{}: {:?}", preset.name, rep.summary());
            assert_eq!(o.metrics.units.len(), v.units());
        } else {
            assert_eq!(o.checked.status, PlanStatus::Infeasible, "{}", preset.name);
            let names: Vec<&str> = v.bodies().map(|b| v.unit_name(b)).collect();
            assert!(
                o.checked
                    .diagnosis
                    .iter()
                    .any(|d| names.contains(&d.body.as_str())),
                "{}: the diagnosis names no unit: {:?}",
                preset.name,
                o.checked.diagnosis
            );
        }
    }
}

#[test]
fn the_check_rejects_a_shifted_unit() {
    let problem = uturn_with("a-double-25m", "j3");
    let v: &Vehicle = &problem.vehicle;
    assert_eq!(v.units(), 4);
    let o = pipeline::run(&problem, &Settings::default());
    assert_eq!(o.checked.status, PlanStatus::Optimal);
    for unit in 1..v.units() {
        let mut plan = o.checked.plan.clone();
        let row = plan.samples.len() / 2;
        plan.samples[row].poses[unit].x += 0.01;
        let rep = verify::check_problem(&problem, &plan);
        assert!(!rep.ok, "a unit {} moved by 1 cm passes", unit + 1);
        let name = v.unit_name(tractrix::vehicle::Body(unit));
        assert!(
            rep.failures
                .iter()
                .any(|f| f.constraint == "kinematics" && f.body == name),
            "unit {}: {:?}",
            unit + 1,
            rep.summary()
        );
    }
}

#[test]
fn an_infeasible_road_names_the_unit_of_a_chain() {
    let mut sc = builtin("narrow-curve").unwrap();
    sc.vehicle = VehicleSpec {
        preset: Some("a-double-25m".into()),
        ..VehicleSpec::default()
    };
    // The dolly is 1.6 m long: ds may be a quarter of it at most.
    sc.planner.ds = 0.25;
    let problem = sc.problem().unwrap();
    let o = pipeline::run(&problem, &Settings::default());
    assert_eq!(o.checked.status, PlanStatus::Infeasible);
    assert!(!o.checked.verified);
    let v = &problem.vehicle;
    let names: Vec<&str> = v.bodies().map(|b| v.unit_name(b)).collect();
    assert!(!o.checked.diagnosis.is_empty());
    for d in &o.checked.diagnosis {
        assert!(
            names.contains(&d.body.as_str()),
            "diagnosis body {:?} is not a unit of the A-double ({names:?})",
            d.body
        );
    }
}
