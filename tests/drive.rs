//! `tractrix drive`: the truth model against the planner's model and against the steady
//! turn, the closed loop on the paper's scenarios (exact rollout, noise and mismatch,
//! obstacles revealed late), and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tractrix::drive::{Mismatch, Truth};
use tractrix::model::{state, Model};
use tractrix::output::read_path_csv;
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
            // A NaN counts as the worst difference.
            if d.is_nan() || d > worst.0 {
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
        rows.push(truth.sample(line, i as f64 * ds, k));
        truth
            .drive_to(line, k, (i + 1) as f64 * ds)
            .expect("driven");
    }
    let last = *kappas.last().expect("inputs");
    rows.push(truth.sample(line, kappas.len() as f64 * ds, last));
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

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tractrix-drive-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn tractrix(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tractrix"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn text(out: &Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// `tractrix drive` into a fresh directory; asserts it succeeded.
fn drive_into(name: &str, args: &[&str]) -> PathBuf {
    let dir = tmp(name);
    let out_dir = dir.display().to_string();
    let mut all = vec!["drive"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", &out_dir, "--quiet"]);
    let out = tractrix(&all);
    assert!(
        out.status.success(),
        "drive {args:?} failed:\n{}",
        text(&out)
    );
    dir
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

/// `tractrix check SCENARIO driven.csv`: its exit status and output.
fn check(dir: &Path, scenario: &str) -> Output {
    tractrix(&[
        "check",
        &dir.join(scenario).display().to_string(),
        &dir.join("driven.csv").display().to_string(),
    ])
}

#[test]
fn drive_without_perturbation_is_the_exact_rollout_of_its_inputs() {
    let dir = drive_into("exact", &["--builtin", "paper-uturn", "--ds", "0.2"]);
    let mut sc = builtin("paper-uturn").unwrap();
    sc.planner.ds = 0.2;
    let problem = sc.problem().unwrap();
    let text_csv = std::fs::read_to_string(dir.join("driven.csv")).unwrap();
    let driven = read_path_csv(&text_csv, "driven.csv", problem.vehicle.units()).unwrap();
    assert_eq!(
        driven.samples.len(),
        problem.n + 1,
        "driven.csv covers the road"
    );
    let kappas = driven.inputs();
    let states = problem
        .model()
        .rollout(&problem.road.line, 0.0, problem.ds, &problem.z0, &kappas);
    let rollout = Plan::new(
        &problem.road.line,
        &problem.vehicle,
        0.0,
        problem.ds,
        &kappas,
        &states,
    );
    let (d, i, c) = max_row_difference(&driven.samples, &rollout.samples);
    assert!(
        d <= 1e-9,
        "driven.csv and the rollout of its kappa column differ by {d:e} at row {i}, column {c}"
    );
    let out = check(&dir, "scenario.toml");
    assert!(
        out.status.success(),
        "tractrix check on driven.csv:\n{}",
        text(&out)
    );
    let r = report(&dir);
    assert_eq!(r["status"], "completed");
    assert_eq!(r["verified"], true);
    for key in [
        "cycles",
        "cycle_time_median_s",
        "cycle_time_p99_s",
        "cycle_time_max_s",
        "deadline_misses",
        "truth",
        "window",
        "step",
        "ds",
        "noise",
        "seed",
        "reveal",
        "cost",
        "max_left",
        "min_clearance",
    ] {
        assert!(r.get(key).is_some(), "report.json lacks {key}");
    }
    let cycles = std::fs::read_to_string(dir.join("cycles.csv")).unwrap();
    let mut lines = cycles.lines();
    assert_eq!(
        lines.next(),
        Some("cycle,s,solve_time_s,sqp_iterations,status,verified,e_y,e_psi,beta")
    );
    assert_eq!(lines.count() as u64, r["cycles"].as_u64().unwrap());
    // Every cycle on the move solves at least one QP of at least one interior-point iteration.
    assert!(
        r["qp_iterations"].as_u64().unwrap() >= r["sqp_iterations"].as_u64().unwrap(),
        "report.json counts {} interior-point iterations for {} SQP iterations",
        r["qp_iterations"],
        r["sqp_iterations"]
    );
    for f in ["plan.svg", "cycles.svg", "truth.toml", "scenario.toml"] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
}

#[test]
fn noisy_mismatched_drive_stays_on_the_road() {
    let dir = drive_into(
        "noisy",
        &[
            "--builtin",
            "paper-uturn",
            "--ds",
            "0.2",
            "--noise",
            "0.05",
            "--mismatch",
            "trailer_length=+0.5,hitch_offset=-0.1",
            "--seed",
            "7",
        ],
    );
    // Checked against the truth vehicle: the driven motion is an exact rollout of its
    // inputs on it, inside the road and clear of its edges.
    let out = check(&dir, "truth.toml");
    assert!(
        out.status.success(),
        "tractrix check with the truth vehicle:\n{}",
        text(&out)
    );
    let r = report(&dir);
    assert_eq!(r["verified"], true);
    let truth = &r["truth"]["vehicle"];
    assert!((truth["trailer_length"].as_f64().unwrap() - (13.97 + 0.5)).abs() < 1e-12);
    assert!((truth["hitch_offset"].as_f64().unwrap() - (-0.30 - 0.1)).abs() < 1e-12);
    // The nominal vehicle's check rejects it: the trailer is not where the planner's model
    // puts it (the test can fail: the mismatch is real).
    assert!(!check(&dir, "scenario.toml").status.success());
}

#[test]
fn obstacles_revealed_late_are_avoided() {
    let dir = drive_into(
        "reveal",
        &[
            "--builtin",
            "paper-obstacles",
            "--ds",
            "0.2",
            "--reveal",
            "60",
        ],
    );
    let out = check(&dir, "scenario.toml");
    assert!(
        out.status.success(),
        "tractrix check with every obstacle:\n{}",
        text(&out)
    );
    let r = report(&dir);
    assert!(r["min_clearance_obstacle"].as_f64().unwrap() > 0.0);
    // The first cycle knows only the obstacles within 60 m.
    let cycles = std::fs::read_to_string(dir.join("cycles.csv")).unwrap();
    assert!(cycles.lines().count() > 2);
}

/// The `verified` column of `cycles.csv`.
fn verified_column(dir: &Path) -> Vec<String> {
    let cycles = std::fs::read_to_string(dir.join("cycles.csv")).unwrap();
    cycles
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().to_string())
        .collect()
}

#[test]
fn proving_the_driven_stretch_drives_what_the_whole_window_check_drives() {
    let args = ["--builtin", "paper-uturn", "--ds", "0.2"];
    let stretch = drive_into("stretch", &args);
    let mut whole_args = args.to_vec();
    whole_args.extend_from_slice(&["--verify-ahead", "60"]);
    let whole = drive_into("whole", &whole_args);
    let read = |dir: &Path| {
        let t = std::fs::read_to_string(dir.join("driven.csv")).unwrap();
        read_path_csv(&t, "driven.csv", 2).unwrap()
    };
    let (d, i, c) = max_row_difference(&read(&stretch).samples, &read(&whole).samples);
    assert!(
        d == 0.0,
        "the two drives differ by {d:e} at row {i}, column {c}"
    );
    // Every window of this wide U-turn is feasible: the whole windows are verified, so are
    // their first stretches.
    let (a, b) = (verified_column(&stretch), verified_column(&whole));
    assert!(b.iter().all(|v| v == "true"), "{b:?}");
    assert_eq!(a, b);
    // The default proves the step (2 m) and one interval.
    let ahead = |dir: &Path| report(dir)["verify_ahead"].as_f64().unwrap();
    assert!((ahead(&stretch) - 2.2).abs() < 1e-9, "{}", ahead(&stretch));
    assert_eq!(ahead(&whole), 60.0);
}

#[test]
fn bad_drive_input_names_the_flag() {
    let cases: &[(&[&str], &str)] = &[
        (&["--step", "0"], "--step"),
        (&["--step", "-2"], "--step"),
        (&["--step", "0.25"], "--step"),
        (&["--step", "nan"], "--step"),
        (&["--window", "2"], "--window"),
        (&["--window", "10"], "--window"),
        (&["--window", "-60"], "--window"),
        (&["--noise", "-0.1"], "--noise"),
        (&["--noise", "inf"], "--noise"),
        (&["--reveal", "0"], "--reveal"),
        (&["--verify-ahead", "1"], "--verify-ahead"),
        (&["--verify-ahead", "nan"], "--verify-ahead"),
        (&["--verify-ahead", "-5"], "--verify-ahead"),
        (&["--max-time", "0"], "max_time"),
        (
            &["--mismatch", "trailer_lenght=+0.5"],
            "--mismatch trailer_lenght",
        ),
        (
            &["--mismatch", "trailer_length=0.5"],
            "--mismatch trailer_length",
        ),
        (
            &["--mismatch", "trailer_length=+abc"],
            "--mismatch trailer_length",
        ),
        (&["--mismatch", "trailer_length=-14"], "--mismatch"),
        (&["--mismatch", "hitch_offset"], "--mismatch"),
        (&["--mismatch", ""], "--mismatch"),
        (&["--ds", "0"], "ds"),
        (&["--seed", "-1"], "--seed"),
        (&["--seed", "x"], "--seed"),
        (&["--step", "1e300", "--window", "1e301"], "--step"),
        (&["--window", "1e400"], "--window"),
    ];
    let dir = tmp("bad");
    let out_dir = dir.display().to_string();
    for (args, needle) in cases {
        let mut all = vec!["drive", "--builtin", "paper-uturn", "--out", &out_dir];
        all.extend_from_slice(args);
        let out = tractrix(&all);
        let t = text(&out);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: exit {:?}\n{t}",
            out.status
        );
        assert!(
            t.contains(needle),
            "{args:?}: the error does not name {needle}:\n{t}"
        );
        assert!(!t.contains("panicked"), "{args:?} panicked:\n{t}");
        assert!(!dir.join("driven.csv").exists(), "{args:?} drove anyway");
    }
}
