//! Hostile but valid input gets bounded resources: obstacles with coordinates of 1e7, 1e150
//! and 1e300 and a road of 10 km each end, under a 2 GB address-space limit, with a plan or
//! with exit code 1 and an error naming the field. An obstacle beyond the vehicle's reach is
//! ignored and reported.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");

/// The address space each run may take, KiB (`ulimit -v`).
const MEMORY_LIMIT_KB: u64 = 2 * 1024 * 1024;

/// A scania-24m scenario on a straight road of `length` m, widths 4 / 4, with `ds` and any
/// `[[obstacles]]` tables.
fn scenario(length: f64, ds: f64, obstacles: &str) -> String {
    format!(
        "[vehicle]\npreset = \"scania-24m\"\n\n[road]\nleft_width = 4.0\nright_width = 4.0\n\
         segments = [ {{ kind = \"line\", length = {length:?} }} ]\n\n[planner]\nds = {ds:?}\n\n{obstacles}\n"
    )
}

/// A triangle obstacle from (10, `y`) reaching `far` m along x and y: it covers the road left
/// of `y` from x = 10 m on.
fn triangle(y: f64, far: &str) -> String {
    format!("[[obstacles]]\npolygon = [[10.0, {y:?}], [{far}, {y:?}], [10.0, {far}]]\n")
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
    out: PathBuf,
}

impl Run {
    fn report(&self) -> serde_json::Value {
        let text = std::fs::read_to_string(self.out.join("report.json")).expect("report.json");
        serde_json::from_str(&text).expect("json")
    }
}

/// `tractrix plan` on a scenario text under the memory limit, with `--max-time`.
fn plan(name: &str, text: &str, max_time: f64) -> Run {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("hostile_input")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text).expect("write scenario");
    let out = dir.join("out");
    let result = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KB} && exec \"$0\" \"$@\""))
        .arg(BIN)
        .args(["plan", file.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--max-time", &max_time.to_string()])
        .output()
        .expect("run tractrix");
    Run {
        code: result.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&result.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&result.stderr).into_owned(),
        out,
    }
}

/// Exit code 1 and one error line that names `field` and contains every `needle`.
fn assert_error(run: &Run, field: &str, needles: &[&str]) {
    assert_eq!(run.code, 1, "exit code; stderr: {}", run.stderr);
    let line = run.stderr.trim();
    assert!(
        line.starts_with("error: ") && !line.contains('\n'),
        "one error line expected: {line}"
    );
    assert!(
        line.contains(&format!("{field}:")),
        "{field} missing: {line}"
    );
    for n in needles {
        assert!(line.contains(n), "`{n}` missing: {line}");
    }
}

/// A run that ended with a plan: exit 0 (optimal and verified) and a report.
fn assert_planned(run: &Run) -> serde_json::Value {
    assert_eq!(
        run.code, 0,
        "stdout: {}\nstderr: {}",
        run.stdout, run.stderr
    );
    let report = run.report();
    assert_eq!(report["status"], "optimal", "{}", run.stdout);
    assert_eq!(report["verified"], true, "{}", run.stdout);
    report
}

/// Before the cut to the vehicle's reach the outline was densified every 0.1 m: 1e8
/// points, an allocation failure.
#[test]
fn an_obstacle_reaching_1e7_m_is_cut_to_the_road_and_planned_around() {
    let run = plan("far_1e7", &scenario(30.0, 0.5, &triangle(0.5, "1e7")), 20.0);
    let report = assert_planned(&run);
    let ob = &report["obstacles"][0];
    assert_eq!(ob["index"], 0);
    assert_eq!(ob["pass"], "right");
    // Its lateral extent is the cut one: the road plus a few metres, not 1e7 m.
    let e_max = ob["e_max"].as_f64().expect("e_max");
    assert!(e_max > 4.0 && e_max < 20.0, "{ob}");
    // The check measured the bodies against the obstacle and found them clear.
    let clearance = report["min_clearance_obstacle"]
        .as_f64()
        .expect("clearance");
    assert!((0.0..1.0).contains(&clearance), "{clearance}");
}

/// Before: it grew to 24 GB.
#[test]
fn an_obstacle_reaching_1e150_m_is_an_error_naming_the_vertex() {
    let run = plan(
        "far_1e150",
        &scenario(30.0, 0.5, &triangle(0.5, "1e150")),
        20.0,
    );
    assert_error(
        &run,
        "obstacles[0].polygon[1]",
        &["1.000e150 m from the road"],
    );
}

/// Before: its area overflowed and it was called degenerate.
#[test]
fn an_obstacle_reaching_1e300_m_is_an_error_naming_the_vertex() {
    let run = plan(
        "far_1e300",
        &scenario(30.0, 0.5, &triangle(0.5, "1e300")),
        20.0,
    );
    assert_error(
        &run,
        "obstacles[0].polygon[1]",
        &["[1.000e300, 0.5]", "at most 1.000e8 m"],
    );
    assert!(!run.stderr.contains("degenerate"), "{}", run.stderr);
}

#[test]
fn a_road_of_10_km_with_an_obstacle_reaching_1e7_m_is_planned() {
    let obstacles = format!(
        "{}[[obstacles]]\npolygon = [[5000.0, -2.5], [5004.0, -2.5], [5004.0, -5.0], [5000.0, -5.0]]\n",
        triangle(2.0, "1e7")
    );
    let run = plan("road_10km", &scenario(10_000.0, 1.0, &obstacles), 10.0);
    let report = assert_planned(&run);
    assert_eq!(report["n_samples"], 10_001);
    assert_eq!(report["obstacles"].as_array().expect("obstacles").len(), 2);
}

#[test]
fn a_road_of_10_km_at_a_centimetre_is_an_error_naming_ds() {
    let run = plan("road_10km_fine", &scenario(10_000.0, 0.01, ""), 10.0);
    assert_error(&run, "planner.ds", &["1.000e6 samples", "at most 200000"]);
}

/// At 0.1 m the 20 km road has fewer samples than the cap, but more body-point samples
/// (200 000 samples of 60 points) than fit the memory bound.
#[test]
fn a_plan_beyond_the_memory_bound_is_an_error_naming_ds() {
    let run = plan("road_20km", &scenario(20_000.0, 0.1, ""), 10.0);
    assert_error(
        &run,
        "planner.ds",
        &["200000 samples of 60 body points", "ds >= 0.8 m"],
    );
}

#[test]
fn an_obstacle_beyond_the_vehicles_reach_is_ignored_and_reported() {
    let text = scenario(
        150.0,
        0.5,
        "[[obstacles]]\npolygon = [[120.0, 1.0], [124.0, 1.0], [124.0, 3.0], [120.0, 3.0]]\n\n\
         [[obstacles]]\npolygon = [[20.0, 1.0], [24.0, 1.0], [24.0, 3.0], [20.0, 3.0]]\n",
    )
    .replace("ds = 0.5", "ds = 0.5\nhorizon = 40.0");
    let run = plan("beyond_reach", &text, 20.0);
    let report = assert_planned(&run);
    assert_eq!(report["obstacles_beyond_reach"], serde_json::json!([0]));
    let seen = report["obstacles"].as_array().expect("obstacles");
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0]["index"], 1, "indices are the scenario's");
    assert!(
        run.stderr
            .contains("warning: obstacle 0 is beyond the vehicle's reach"),
        "{}",
        run.stderr
    );
}
