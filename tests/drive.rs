//! `tractrix drive`: the truth model against the planner's model and against the steady
//! turn, the closed loop on the paper's scenarios (exact rollout, noise and mismatch,
//! obstacles revealed late), and bad input.

use tractrix::drive::{Mismatch, Truth};
use tractrix::model::{state, Model};
use tractrix::plan::{Plan, PlanSample};
use tractrix::road::{ReferenceLine, SegmentSpec};
use tractrix::scenario::builtin;
use tractrix::vehicle::{Trailer, Vehicle};

/// Largest difference between two plans' rows over every `path.csv` column.
fn max_row_difference(a: &[PlanSample], b: &[PlanSample]) -> (f64, usize, usize) {
    assert_eq!(a.len(), b.len(), "row counts");
    let mut worst = (0.0, 0, 0);
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        for (c, (x, y)) in p.csv_values().iter().zip(q.csv_values()).enumerate() {
            let d = (x - y).abs();
            if !(d <= worst.0) {
                worst = (d, i, c);
            }
        }
    }
    worst
}

/// A curvature sequence that follows the road's with a wiggle of `amplitude` 1/m.
fn wavy_kappas(line: &ReferenceLine, n: usize, ds: f64, amplitude: f64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let s = i as f64 * ds;
            line.kappa(s) + amplitude * ((0.3 * s).sin() + 0.5 * (0.71 * s).cos())
        })
        .collect()
}

/// Drives the truth through `kappas` from `z0` at `s = 0`, one row per station.
fn truth_rows(
    line: &ReferenceLine,
    v: &Vehicle,
    ds: f64,
    z0: &[f64],
    kappas: &[f64],
) -> Vec<PlanSample> {
    let mut truth = Truth::at_station(line, v, 0.0, &state(z0)).expect("placed");
    let mut rows = Vec::new();
    for (i, &k) in kappas.iter().enumerate() {
        rows.push(truth.sample(line, i as f64 * ds, k).expect("row"));
        truth
            .drive_to(line, k, (i + 1) as f64 * ds)
            .expect("driven");
    }
    let last = *kappas.last().expect("inputs");
    rows.push(
        truth
            .sample(line, kappas.len() as f64 * ds, last)
            .expect("row"),
    );
    rows
}

#[test]
fn truth_equals_the_planner_model_rollout() {
    for (name, amplitude) in [
        ("paper-uturn", 0.01),
        ("paper-roundabout", 0.02),
        ("uturn-a-double", 0.005),
    ] {
        let problem = builtin(name).unwrap().problem().unwrap();
        let line = &problem.road.line;
        let v = &problem.vehicle;
        let ds = 0.2;
        let n = (problem.road.length() / ds) as usize;
        let mut kappas = wavy_kappas(line, n, ds, amplitude);
        kappas[0] = 0.0;
        let z0 = state(&[0.3, -0.02, 0.01, 0.0, 0.0][..v.state_dim()]);
        let rows = truth_rows(line, v, ds, &z0[..v.state_dim()], &kappas);
        let states = Model::new(v).rollout(line, 0.0, ds, &z0, &kappas);
        let plan = Plan::new(line, v, 0.0, ds, &kappas, &states);
        let (d, i, c) = max_row_difference(&rows, &plan.samples);
        assert!(
            d <= 1e-9,
            "{name}: truth and model rollout differ by {d:e} at row {i}, column {c}"
        );
    }
}

/// Axle radius of every unit about the centre of unit 1's circle after driving long enough
/// on constant curvature for the towed units to settle.
fn steady_radii(v: &Vehicle, kappa: f64) -> Vec<f64> {
    // The reference line is the circle unit 1's axle follows, several laps long.
    let length = 400.0;
    let line = ReferenceLine::new(
        (0.0, 0.0),
        0.0,
        &[SegmentSpec::Arc {
            length,
            curvature: kappa,
        }],
    );
    let mut truth = Truth::at_station(&line, v, 0.0, &state(&vec![0.0; v.state_dim()])).unwrap();
    let steps = 2000;
    for i in 1..=steps {
        truth
            .drive_to(&line, kappa, length * i as f64 / steps as f64)
            .unwrap();
    }
    let centre = (0.0, 1.0 / kappa);
    truth.poses()[..v.units()]
        .iter()
        .map(|p| (p.x - centre.0).hypot(p.y - centre.1))
        .collect()
}

#[test]
fn truth_steady_turn_off_tracking() {
    let two = Vehicle::scania_24m();
    let mut three = Vehicle::cebon_17m();
    three.trailers.push(Trailer {
        name: "second".into(),
        hitch_offset: -1.0,
        length: 7.0,
        rear_overhang: 1.0,
        front: 7.0,
        width: 2.54,
    });
    for v in [two, three] {
        for kappa in [0.05, -0.04] {
            let radii = steady_radii(&v, kappa);
            let mut expected = 1.0 / kappa.abs();
            assert!(
                (radii[0] - expected).abs() < 1e-9,
                "unit 1 leaves its circle"
            );
            for (j, t) in v.trailers.iter().enumerate() {
                expected = (expected * expected + t.hitch_offset * t.hitch_offset
                    - t.length * t.length)
                    .sqrt();
                assert!(
                    (radii[j + 1] - expected).abs() < 1e-6,
                    "{} units, kappa {kappa}: unit {} radius {} m, steady formula {expected} m",
                    v.units(),
                    j + 2,
                    radii[j + 1]
                );
            }
        }
    }
}

#[test]
fn mismatch_parsing_names_the_field() {
    let v = Vehicle::scania_24m();
    let m = Mismatch::parse("trailer_length=+0.5,hitch_offset=-0.1", "--mismatch").unwrap();
    let t = m.apply(&v, "--mismatch").unwrap();
    assert_eq!(t.trailers[0].length, v.trailers[0].length + 0.5);
    assert_eq!(t.trailers[0].hitch_offset, v.trailers[0].hitch_offset - 0.1);
    for (bad, needle) in [
        ("trailer_lenght=+0.5", "--mismatch trailer_lenght"),
        ("trailer_length=0.5", "--mismatch trailer_length"),
        ("trailer_length=+x", "--mismatch trailer_length"),
        ("trailer_length", "--mismatch"),
        ("trailer_length=+0.1,trailer_length=+0.2", "given twice"),
        ("wheelbase=+nan", "--mismatch wheelbase"),
    ] {
        let e = Mismatch::parse(bad, "--mismatch").unwrap_err().to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
    let e = Mismatch::parse("trailer_length=-20", "--mismatch")
        .unwrap()
        .apply(&v, "--mismatch")
        .unwrap_err()
        .to_string();
    assert!(e.contains("trailer_length"), "{e}");
}
