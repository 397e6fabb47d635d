//! `tractrix widen` (DESIGN "Least widening"): on roads the vehicle cannot use, the widened
//! road it writes (`widened.toml`) plans optimal and verified when planned again by
//! `tractrix plan`, every widening is outward (>= 0), the areas in report.json are the
//! integral of widening.csv, and they are smaller than the widening the diagnosis implies.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("widen")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn run(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN).args(args).output().expect("run tractrix");
    (
        out.status.code().unwrap_or(-1),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

/// Runs widen on a scenario source, then plans widened.toml; checks everything it writes.
fn widen_and_replan(name: &str, source: &[&str]) -> Value {
    let out = dir(name);
    let o = out.to_str().unwrap();
    let mut args = vec!["widen"];
    args.extend_from_slice(source);
    args.extend_from_slice(&["--out", o, "-q"]);
    let (code, log) = run(&args);
    assert_eq!(code, 0, "{name}: widen failed: {log}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["original_status"], "infeasible", "{name}");
    assert_eq!(r["status"], "optimal", "{name}");
    assert_eq!(r["verified"], true, "{name}");

    // widened.toml plans optimal and verified on its own.
    let replan = out.join("replan");
    let (code, log) = run(&[
        "plan",
        out.join("widened.toml").to_str().unwrap(),
        "--out",
        replan.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{name}: widened.toml does not plan: {log}");
    let (code, log) = run(&["check", replan.to_str().unwrap()]);
    assert_eq!(code, 0, "{name}: {log}");

    // widening.csv: outward only, every ds; its integral is the reported area.
    let csv = std::fs::read_to_string(out.join("widening.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("s,left,right"));
    let rows: Vec<[f64; 3]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let ds = r["ds"].as_f64().unwrap();
    for w in rows.windows(2) {
        assert!(w[1][0] - w[0][0] <= ds + 1e-9, "{name}: rows every ds");
    }
    assert!(
        rows.iter().all(|x| x[1] >= 0.0 && x[2] >= 0.0),
        "{name}: outward only"
    );
    let area = |c: usize| -> f64 {
        rows.windows(2)
            .map(|w| 0.5 * (w[1][0] - w[0][0]) * (w[0][c] + w[1][c]))
            .sum()
    };
    for (c, key) in [(1, "widening_area_left"), (2, "widening_area_right")] {
        let reported = r[key].as_f64().unwrap();
        let integral = area(c);
        // Sampled every ds, the trapezoid rule misses at most the kinks between rows.
        assert!(
            (reported - integral).abs() <= 0.02 * reported.max(1.0),
            "{name}: {key} {reported} vs integral of widening.csv {integral}"
        );
    }
    let total =
        r["widening_area_left"].as_f64().unwrap() + r["widening_area_right"].as_f64().unwrap();
    let diagnosis = r["diagnosis_widening_area_left"].as_f64().unwrap()
        + r["diagnosis_widening_area_right"].as_f64().unwrap();
    assert!(
        total > 0.0 && total < diagnosis,
        "{name}: {total} vs diagnosis {diagnosis}"
    );
    let svg = std::fs::read_to_string(out.join("widening.svg")).unwrap();
    assert!(svg.contains("Old kerb line") && svg.contains("Widened area"));
    eprintln!("{name}: widened {total:.1} m², diagnosis {diagnosis:.1} m²");
    r
}

#[test]
fn narrow_curve_is_widened_until_it_plans() {
    widen_and_replan("narrow-curve", &["--builtin", "narrow-curve"]);
}

#[test]
fn tight_curve_is_widened_until_it_plans() {
    widen_and_replan("tight-curve", &["--builtin", "tight-curve"]);
}

#[test]
fn a_feasible_road_needs_no_widening() {
    let out = dir("uturn");
    let (code, log) = run(&[
        "widen",
        "--builtin",
        "paper-uturn",
        "--ds",
        "0.5",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{log}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["widening_area_left"], 0.0);
    assert_eq!(r["widening_area_right"], 0.0);
}

#[test]
fn town07_outside_corner_is_widened_until_it_plans() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/odr_town07_outer_cebon.toml"
    );
    let roads = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/roads");
    if !Path::new(roads).is_dir() {
        eprintln!("note: {roads} not found, skipping the Town07 widening");
        return;
    }
    widen_and_replan("town07", &[file, "--ds", "0.5"]);
}
