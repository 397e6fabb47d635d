//! The command line as a user meets it: the no-argument plan, the written files, scenario
//! export and re-import, and clear errors with a non-zero exit for bad files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractrix"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tractrix-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn plan_without_arguments_writes_the_uturn_into_out() {
    let dir = tmp("noargs");
    let out = bin().current_dir(&dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("paper-uturn") && stdout.contains("status optimal, verified"));
    for f in ["path.csv", "report.json", "plan.svg", "profiles.svg"] {
        assert!(dir.join("out").join(f).is_file(), "missing out/{f}");
    }
    let csv = std::fs::read_to_string(dir.join("out/path.csv")).unwrap();
    assert!(csv.starts_with(
        "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y\n"
    ));
    assert_eq!(csv.lines().count(), 1 + 1343);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap())
            .unwrap();
    for key in [
        "objective",
        "k",
        "status",
        "verified",
        "sqp_iterations",
        "solve_time_s",
        "cost",
        "max_left",
        "max_right",
        "area_left",
        "area_right",
        "area_left_minus_right",
        "area_left_ground",
        "area_right_ground",
        "min_clearance",
        "n_samples",
    ] {
        assert!(report.get(key).is_some(), "report.json lacks {key}");
    }
    assert_eq!(report["status"], "optimal");
    assert_eq!(report["verified"], true);
    assert_eq!(report["n_samples"], 1343);
    // The written plan passes the independent check.
    let chk = bin()
        .args(["check", "--builtin", "paper-uturn"])
        .arg(dir.join("out/path.csv"))
        .output()
        .unwrap();
    assert!(
        chk.status.success(),
        "{}",
        String::from_utf8_lossy(&chk.stdout)
    );
}

#[test]
fn exported_scenarios_parse_back_and_plan() {
    let dir = tmp("export");
    let out = bin()
        .args(["scenarios", "export"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    for name in ["paper-uturn", "paper-roundabout", "paper-obstacles"] {
        let path = dir.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let sc = tractrix::scenario::Scenario::from_toml(&text, "x").unwrap();
        assert_eq!(
            Some(sc),
            tractrix::scenario::builtin(name),
            "{name} round trip"
        );
    }
    // A file scenario plans like the built-in (coarser ds keeps the test short).
    let out = bin()
        .arg("plan")
        .arg(dir.join("paper-uturn.toml"))
        .args(["--ds", "0.5", "--objective", "j1", "--out"])
        .arg(dir.join("plan"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

fn plan_file(dir: &Path, name: &str, text: &str) -> (i32, String) {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = bin()
        .arg("plan")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("o"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const GOOD: &str = r#"
[vehicle]
preset = "scania-24m"

[road]
left_width = 5.0
right_width = 5.0
segments = [{ kind = "line", length = 60.0 }]

[planner]
objective = "j1"
ds = 0.5
"#;

#[test]
fn bad_files_get_one_clear_error_and_exit_1() {
    let dir = tmp("bad");
    let (code, _) = plan_file(&dir, "good.toml", GOOD);
    assert_eq!(code, 0);
    let cases = [
        (
            "unknown.toml",
            GOOD.replace("preset", "presett"),
            "unknown field `presett`",
        ),
        (
            "width.toml",
            GOOD.replace("left_width = 5.0", "left_width = -1.0"),
            "road.left_width",
        ),
        (
            "type.toml",
            GOOD.replace("ds = 0.5", "ds = \"fast\""),
            "line 12",
        ),
        (
            "preset.toml",
            GOOD.replace("scania-24m", "volvo"),
            "vehicle.preset: unknown preset \"volvo\"",
        ),
        (
            "objective.toml",
            GOOD.replace("\"j1\"", "\"j9\""),
            "planner.objective",
        ),
    ];
    for (file, text, needle) in cases {
        let (code, err) = plan_file(&dir, file, &text);
        assert_eq!(code, 1, "{file}: {err}");
        assert!(err.contains(needle), "{file}: `{err}` lacks `{needle}`");
        assert!(err.contains(file), "{file}: `{err}` does not name the file");
        assert!(!err.contains("panicked"), "{file}: {err}");
    }
    let out = bin()
        .args(["plan", "/nonexistent/x.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.toml"));
}
