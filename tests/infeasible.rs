//! The three built-in infeasible scenarios end `infeasible`, and the diagnosis names the
//! constraint and where it fails; `--allow-violation` writes the least-violation plan under a
//! name of its own and the exit code stays non-zero.

use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;
use tractrix::pipeline::{self, Diagnosis, Outcome, PlanStatus};
use tractrix::scenario::builtin;
use tractrix::sqp::Settings;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");

fn plan(name: &str) -> Outcome {
    let sc = builtin(name).expect("built in");
    let pb = sc.problem().expect("valid");
    pipeline::run(&pb, &Settings::default())
}

fn overlaps(d: &Diagnosis, a: f64, b: f64) -> bool {
    d.s_end >= a && d.s_start <= b
}

fn show(o: &Outcome) -> String {
    o.checked
        .diagnosis
        .iter()
        .map(|d| {
            format!(
                "{} ({}) {:.2}..{:.2} by {:.4}",
                d.constraint, d.body, d.s_start, d.s_end, d.violation
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

#[test]
fn blocked_road_names_the_obstacle() {
    let o = plan("blocked-road");
    assert_eq!(o.checked.status, PlanStatus::Infeasible, "{}", show(&o));
    assert!(!o.checked.verified);
    // The box covers s = 15 .. 17 and the whole 7 m road; the vehicle is 2.54 m wide.
    let hit: Vec<_> = o
        .checked
        .diagnosis
        .iter()
        .filter(|d| d.constraint == "obstacle:0" && overlaps(d, 15.0, 17.0))
        .collect();
    assert!(!hit.is_empty(), "{}", show(&o));
    assert!(
        hit.iter()
            .all(|d| d.s_start >= 15.0 - 14.0 && d.s_end <= 17.0 + 20.0),
        "{}",
        show(&o)
    );
    assert!(hit.iter().any(|d| d.violation > 1.0), "{}", show(&o));
    assert!(!o
        .checked
        .diagnosis
        .iter()
        .any(|d| d.constraint == "curvature"));
}

#[test]
fn narrow_curve_names_the_road_edges_on_the_curve() {
    let o = plan("narrow-curve");
    assert_eq!(o.checked.status, PlanStatus::Infeasible, "{}", show(&o));
    assert!(!o.checked.verified);
    // The arc runs from s = 5 for 60 degrees at radius 20 m.
    let (a, b) = (5.0, 5.0 + PI / 3.0 * 20.0);
    let edges: Vec<_> = o
        .checked
        .diagnosis
        .iter()
        .filter(|d| {
            (d.constraint == "road_left" || d.constraint == "road_right") && overlaps(d, a, b)
        })
        .collect();
    assert!(!edges.is_empty(), "{}", show(&o));
    // On a left curve the trailer cuts in over the left (inner) edge.
    assert!(
        edges
            .iter()
            .any(|d| d.constraint == "road_left" && d.body == "trailer"),
        "{}",
        show(&o)
    );
    // The curve is within max_curvature: the limit is not to blame.
    assert!(
        !o.checked
            .diagnosis
            .iter()
            .any(|d| d.constraint.starts_with("curvature")),
        "{}",
        show(&o)
    );
}

#[test]
fn tight_curve_names_the_curvature_limit() {
    let o = plan("tight-curve");
    assert_eq!(o.checked.status, PlanStatus::Infeasible, "{}", show(&o));
    assert!(!o.checked.verified);
    // Arc: s = 5 .. 5 + (pi/2) / 0.2, curvature 0.2 against max_curvature 0.1.
    let (a, b) = (5.0, 5.0 + 0.5 * PI / 0.2);
    let curv: Vec<_> = o
        .checked
        .diagnosis
        .iter()
        .filter(|d| d.constraint == "curvature")
        .collect();
    assert_eq!(curv.len(), 1, "{}", show(&o));
    let c = curv[0];
    assert!(
        (c.s_start - a).abs() < 0.2 && (c.s_end - b).abs() < 0.2,
        "{}",
        show(&o)
    );
    // Some relaxation is needed, and never more than following the road's own 0.2.
    assert!(
        c.violation > 0.0 && c.violation <= 0.2 - 0.1 + 1e-9,
        "{}",
        show(&o)
    );
    // The symptom: the tractor leaves the outer (right) edge on the curve.
    assert!(
        o.checked
            .diagnosis
            .iter()
            .any(|d| d.constraint == "road_right" && d.body == "tractor" && overlaps(d, a, b)),
        "{}",
        show(&o)
    );
}

/// A curve tighter than the vehicle can turn: the check cannot place the trailer's far side in
/// the road's frame, and such unmeasured stretches never appear as infinite (`null` in
/// `report.json`) violations; `tractrix plan` names the curvature stretch, the road's
/// curvature and the vehicle's limit.
#[test]
fn a_curve_beyond_the_curvature_limit_is_diagnosed_with_finite_amounts() {
    for name in ["blocked-road", "narrow-curve", "tight-curve"] {
        let o = plan(name);
        assert!(
            o.checked.diagnosis.iter().all(|d| d.violation.is_finite()),
            "{name}: {}",
            show(&o)
        );
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("infeasible")
        .join("tight");
    let (code, out) = cli(&[
        "plan",
        "--builtin",
        "tight-curve",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{out}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("report"))
            .expect("json");
    let diagnosis = report["diagnosis"].as_array().expect("diagnosis");
    assert!(!diagnosis.is_empty());
    for d in diagnosis {
        let v = d["violation"].as_f64();
        assert!(v.is_some_and(f64::is_finite), "{d}");
    }
    let curvature: Vec<_> = diagnosis
        .iter()
        .filter(|d| d["constraint"] == "curvature")
        .collect();
    assert_eq!(curvature.len(), 1, "{out}");
    // The arc: s = 5 .. 5 + (pi/2) / 0.2.
    let end = curvature[0]["s_end"].as_f64().expect("s_end");
    assert!((end - (5.0 + 0.5 * PI / 0.2)).abs() < 0.2, "{out}");
    assert!(
        out.contains(
            "the road curves tighter than the vehicle can turn over s = 5.0 .. 12.8 m: road curvature up to 0.200 1/m (radius 5.00 m) against vehicle.max_curvature 0.100 1/m"
        ),
        "{out}"
    );
    assert!(
        !out.contains("could not be measured") && !out.contains("inf "),
        "{out}"
    );
}

fn cli(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN).args(args).output().expect("run tractrix");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn allow_violation_writes_a_marked_plan_and_fails() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("infeasible");
    let strict = base.join("strict");
    let loose = base.join("loose");
    for d in [&strict, &loose] {
        let _ = std::fs::remove_dir_all(d);
    }
    // Without the flag: a report and no plan.
    let (code, out) = cli(&[
        "plan",
        "--builtin",
        "narrow-curve",
        "--out",
        strict.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{out}");
    assert!(!strict.join("path.csv").exists() && !strict.join("violating_path.csv").exists());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(strict.join("report.json")).expect("report"))
            .expect("json");
    assert_eq!(report["status"], "infeasible");
    assert_eq!(report["verified"], false);
    assert_eq!(report["violating"], true);
    assert!(report["plan_file"].is_null());
    assert!(!report["diagnosis"]
        .as_array()
        .expect("diagnosis")
        .is_empty());

    // With it: the least-violation plan, under its own name, still a failure.
    let (code, out) = cli(&[
        "plan",
        "--builtin",
        "narrow-curve",
        "--out",
        loose.to_str().unwrap(),
        "--allow-violation",
    ]);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("VIOLATES"), "{out}");
    assert!(!loose.join("path.csv").exists());
    let plan = loose.join("violating_path.csv");
    assert!(plan.exists());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(loose.join("report.json")).expect("report"))
            .expect("json");
    assert_eq!(report["status"], "infeasible");
    assert_eq!(report["plan_file"], "violating_path.csv");
    // The independent check rejects it too.
    let (code, out) = cli(&["check", "--builtin", "narrow-curve", plan.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL: road_"), "{out}");
}

/// The infeasible verdict may come early (a QP step inside the trust region that predicts
/// almost no reduction of the merit): where it stops must already be the least violation,
/// so SQP iterations continued from the verdict's plan lower its largest violation by less
/// than 2 %.
#[test]
fn continuing_after_the_infeasible_verdict_lowers_no_violation() {
    use tractrix::qp::RiccatiBackend;
    use tractrix::sqp::{self, Status};
    for name in ["narrow-curve", "blocked-road", "tight-curve"] {
        let pb = builtin(name).unwrap().problem().unwrap();
        let st = Settings::default();
        let first = sqp::solve(&pb, &st, &mut RiccatiBackend::default());
        assert_eq!(first.status, Status::Infeasible, "{name}");
        let t0 = std::time::Instant::now();
        let more = sqp::solve_from(&pb, &st, &mut RiccatiBackend::default(), first.kappas, t0);
        assert!(
            more.violation_max >= 0.98 * first.violation_max,
            "{name}: {} after the verdict, {} when continued",
            first.violation_max,
            more.violation_max
        );
    }
}
