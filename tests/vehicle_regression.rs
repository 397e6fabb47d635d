//! The vehicle-chain generalisation changes no two-unit result: every built-in scenario
//! (the U-turn and the roundabout with each objective, the others with their own) planned
//! again gives the plan recorded before the change (`tests/data/two_unit_baseline.json`,
//! written at commit 9558d0a by planning each case with the default settings; narrow-curve
//! re-recorded when its infeasible verdict came one SQP iteration earlier, the L-infinity
//! cases when QPs without a binding row or bound came to be solved exactly and again when
//! their short steps came to be retried with a second-order correction, see the file's note): the same status, the curvature sequence, the joint angles and the trailer-axle
//! offsets to 1e-9, and the objective and metrics to 1e-9 relative.

use serde_json::Value;
use tractrix::ocp::Objective;
use tractrix::pipeline;
use tractrix::scenario::builtin;
use tractrix::sqp::Settings;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn max_diff(a: &[f64], b: &[Value]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y.as_f64().expect("number")).abs())
        .fold(0.0, f64::max)
}

#[test]
fn every_built_in_two_unit_result_is_unchanged() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/two_unit_baseline.json"
    ))
    .expect("baseline file");
    let doc: Value = serde_json::from_str(&text).expect("baseline JSON");
    let cases = doc["cases"].as_array().expect("cases");
    assert!(cases.len() >= 15);
    for c in cases {
        let name = c["scenario"].as_str().unwrap();
        let objective = Objective::parse(c["objective"].as_str().unwrap()).unwrap();
        let mut p = builtin(name).unwrap().problem().unwrap();
        p.objective = objective;
        let o = pipeline::run(&p, &Settings::default());
        let what = format!("{name} {}", objective.alias());
        assert_eq!(
            o.checked.status.name(),
            c["status"].as_str().unwrap(),
            "{what}: status"
        );
        assert_eq!(
            o.checked.verified,
            c["verified"].as_bool().unwrap(),
            "{what}: verified"
        );
        let dk = max_diff(&o.checked.solution.kappas, c["kappa"].as_array().unwrap());
        assert!(dk <= 1e-9, "{what}: kappa differs by {dk:e}");
        if let Some(beta) = c.get("beta").and_then(Value::as_array) {
            let ours: Vec<f64> = o.checked.plan.samples.iter().map(|s| s.z[2]).collect();
            let d = max_diff(&ours, beta);
            assert!(d <= 1e-9, "{what}: beta differs by {d:e}");
            let ours: Vec<f64> = o
                .checked
                .plan
                .samples
                .iter()
                .map(|s| s.trailer_e_y())
                .collect();
            let d = max_diff(&ours, c["trailer_e_y"].as_array().unwrap());
            assert!(d <= 1e-9, "{what}: trailer_e_y differs by {d:e}");
        }
        let m = &o.metrics;
        for (key, ours) in [
            ("cost", o.checked.solution.cost),
            ("max_left", m.max_left),
            ("max_right", m.max_right),
            ("area_left", m.area_left),
            ("area_right", m.area_right),
            ("min_clearance", m.min_clearance),
            ("max_swept_width", m.max_swept_width),
        ] {
            let want = c[key].as_f64().unwrap();
            assert!(close(ours, want, 1e-9), "{what}: {key} {ours} vs {want}");
        }
    }
}
