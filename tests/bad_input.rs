//! One test per row of `docs/BAD_INPUT.md`: the real binary on a bad input must exit with
//! code 1 and print one error line that names the field and the offending value.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");

const VEHICLE: &str = r#"preset = "scania-24m""#;
const ROAD: &str = r#"left_width = 4.0
right_width = 4.0
segments = [ { kind = "line", length = 30.0 } ]"#;
const PLANNER: &str = "ds = 0.5";

/// A scenario from its three tables (plus anything appended).
fn scenario(vehicle: &str, road: &str, planner: &str, extra: &str) -> String {
    format!("[vehicle]\n{vehicle}\n\n[road]\n{road}\n\n[planner]\n{planner}\n\n{extra}\n")
}

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join(name);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn run(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN).args(args).output().expect("run tractrix");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts exit code 1 and a single error line containing every `needle`.
fn assert_error(code: i32, err: &str, needles: &[&str]) {
    assert_eq!(code, 1, "exit code; stderr: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one error line expected: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
}

/// Plans a scenario text; asserts the error.
fn plan_text(name: &str, text: &str, needles: &[&str]) {
    let d = dir(name);
    let f = d.join("scenario.toml");
    std::fs::write(&f, text).expect("write scenario");
    let out = d.join("out");
    let (code, err) = run(&[
        "plan",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_error(code, &err, needles);
    assert!(!out.join("path.csv").exists(), "no plan may be written");
}

fn bad_vehicle(name: &str, vehicle: &str, needles: &[&str]) {
    plan_text(name, &scenario(vehicle, ROAD, PLANNER, ""), needles);
}

fn bad_road(name: &str, road: &str, needles: &[&str]) {
    plan_text(name, &scenario(VEHICLE, road, PLANNER, ""), needles);
}

fn bad_planner(name: &str, planner: &str, needles: &[&str]) {
    plan_text(name, &scenario(VEHICLE, ROAD, planner, ""), needles);
}

fn bad_obstacle(name: &str, obstacle: &str, needles: &[&str]) {
    plan_text(
        name,
        &scenario(
            VEHICLE,
            ROAD,
            PLANNER,
            &format!("[[obstacles]]\n{obstacle}"),
        ),
        needles,
    );
}

fn road_with(width: &str, segments: &str) -> String {
    format!("{width}\nsegments = {segments}")
}

// ---- the file itself ----

#[test]
fn empty_file() {
    plan_text("empty_file", "", &["missing field `vehicle`"]);
}

#[test]
fn not_toml() {
    plan_text("not_toml", "this is { not toml", &["line 1, column"]);
}

#[test]
fn missing_table() {
    plan_text(
        "missing_table",
        &format!("[vehicle]\n{VEHICLE}\n[planner]\n{PLANNER}\n"),
        &["missing field `road`"],
    );
}

#[test]
fn missing_field() {
    bad_road(
        "missing_field",
        "left_width = 4.0\nsegments = [ { kind = \"line\", length = 30.0 } ]",
        &["road.right_width", "missing"],
    );
}

#[test]
fn unknown_top_level_field() {
    plan_text(
        "unknown_top_level_field",
        &format!("speed = 3.0\n{}", scenario(VEHICLE, ROAD, PLANNER, "")),
        &["unknown field `speed`", "line 1"],
    );
}

#[test]
fn unknown_planner_field() {
    bad_planner(
        "unknown_planner_field",
        "ds = 0.5\nsolver = \"fast\"",
        &["unknown field `solver`", "line 11"],
    );
}

#[test]
fn unknown_vehicle_field() {
    bad_vehicle(
        "unknown_vehicle_field",
        "preset = \"scania-24m\"\nwheelbas = 3.0",
        &["unknown field `wheelbas`", "line 3"],
    );
}

#[test]
fn unknown_segment_kind() {
    bad_road(
        "unknown_segment_kind",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"spiral\", length = 30.0 } ]",
        ),
        &["spiral"],
    );
}

#[test]
fn unknown_segment_field() {
    bad_road(
        "unknown_segment_field",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"arc\", length = 30.0, radius = 50.0 } ]",
        ),
        &["radius"],
    );
}

#[test]
fn wrong_type_string_for_number() {
    bad_road(
        "wrong_type_string_for_number",
        "left_width = \"wide\"\nright_width = 4.0\nsegments = [ { kind = \"line\", length = 30.0 } ]",
        &["invalid type", "wide", "line 5"],
    );
}

#[test]
fn wrong_type_number_for_list() {
    bad_road(
        "wrong_type_number_for_list",
        "left_width = 4.0\nright_width = 4.0\nsegments = 5",
        &["invalid type", "segments"],
    );
}

#[test]
fn wrong_type_planner() {
    bad_planner(
        "wrong_type_planner",
        "ds = \"fine\"",
        &["invalid type", "fine"],
    );
}

// ---- vehicle ----

#[test]
fn unknown_preset() {
    bad_vehicle(
        "unknown_preset",
        "preset = \"tesla-semi\"",
        &["vehicle.preset", "tesla-semi"],
    );
}

#[test]
fn no_preset_incomplete() {
    bad_vehicle(
        "no_preset_incomplete",
        "wheelbase = 3.78\nwidth = 2.54",
        &["vehicle", "missing: front_overhang"],
    );
}

#[test]
fn width_nan() {
    bad_vehicle(
        "width_nan",
        "preset = \"scania-24m\"\nwidth = nan",
        &["vehicle.width", "NaN"],
    );
}

#[test]
fn width_zero() {
    bad_vehicle(
        "width_zero",
        "preset = \"scania-24m\"\nwidth = 0.0",
        &["vehicle.width", "got 0"],
    );
}

#[test]
fn wheelbase_negative() {
    bad_vehicle(
        "wheelbase_negative",
        "preset = \"scania-24m\"\nwheelbase = -3.78",
        &["vehicle.wheelbase", "-3.78"],
    );
}

#[test]
fn trailer_length_infinite() {
    bad_vehicle(
        "trailer_length_infinite",
        "preset = \"scania-24m\"\ntrailer_length = inf",
        &["vehicle.trailer_length", "inf"],
    );
}

#[test]
fn overhang_negative() {
    bad_vehicle(
        "overhang_negative",
        "preset = \"scania-24m\"\nfront_overhang = -1.0",
        &["vehicle.front_overhang", "-1"],
    );
}

#[test]
fn hitch_beyond_trailer() {
    bad_vehicle(
        "hitch_beyond_trailer",
        "preset = \"scania-24m\"\nhitch_offset = -20.0",
        &["vehicle.hitch_offset", "-20"],
    );
}

#[test]
fn max_curvature_zero() {
    bad_vehicle(
        "max_curvature_zero",
        "preset = \"scania-24m\"\nmax_curvature = 0.0",
        &["vehicle.max_curvature", "got 0"],
    );
}

#[test]
fn max_curvature_rate_negative() {
    bad_vehicle(
        "max_curvature_rate_negative",
        "preset = \"scania-24m\"\nmax_curvature_rate = -0.1",
        &["vehicle.max_curvature_rate", "-0.1"],
    );
}

#[test]
fn max_curvature_impossible_steering() {
    bad_vehicle(
        "max_curvature_impossible_steering",
        "preset = \"scania-24m\"\nmax_curvature = 5.0",
        &["vehicle.max_curvature", "5"],
    );
}

// ---- road ----

#[test]
fn road_width_zero() {
    bad_road(
        "road_width_zero",
        &road_with(
            "left_width = 0.0\nright_width = 4.0",
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        &["road.left_width", "got 0"],
    );
}

#[test]
fn road_width_negative() {
    bad_road(
        "road_width_negative",
        &road_with(
            "left_width = 4.0\nright_width = -1.0",
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        &["road.right_width", "-1"],
    );
}

#[test]
fn road_width_nan() {
    bad_road(
        "road_width_nan",
        &road_with(
            "left_width = nan\nright_width = 4.0",
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        &["road.left_width", "NaN"],
    );
}

#[test]
fn road_narrower_than_vehicle() {
    bad_road(
        "road_narrower_than_vehicle",
        &road_with(
            "left_width = 1.0\nright_width = 1.0",
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        &[
            "road.left_width + road.right_width",
            "= 2 m",
            "vehicle.width 2.54",
        ],
    );
}

#[test]
fn no_segments() {
    bad_road(
        "no_segments",
        &road_with("left_width = 4.0\nright_width = 4.0", "[]"),
        &["road.segments", "at least one"],
    );
}

#[test]
fn segment_length_zero() {
    bad_road(
        "segment_length_zero",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"line\", length = 30.0 }, { kind = \"line\", length = 0.0 } ]",
        ),
        &["road.segments[1].length", "got 0"],
    );
}

#[test]
fn segment_length_negative() {
    bad_road(
        "segment_length_negative",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"line\", length = -5.0 } ]",
        ),
        &["road.segments[0].length", "-5"],
    );
}

#[test]
fn segment_length_infinite() {
    bad_road(
        "segment_length_infinite",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"line\", length = inf } ]",
        ),
        &["road.segments[0].length", "inf"],
    );
}

#[test]
fn road_length_overflow() {
    bad_road(
        "road_length_overflow",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"line\", length = 1e308 }, { kind = \"line\", length = 1e308 } ]",
        ),
        &["road.segments", "not finite"],
    );
}

#[test]
fn curvature_nan() {
    bad_road(
        "curvature_nan",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"arc\", length = 10.0, curvature = nan } ]",
        ),
        &["road.segments[0].curvature", "NaN"],
    );
}

#[test]
fn curvature_beyond_inner_edge() {
    // left_width * kappa = 4 * 0.3 >= 1: the inner edge passes the centre of curvature.
    bad_road(
        "curvature_beyond_inner_edge",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"arc\", length = 10.0, curvature = 0.3 } ]",
        ),
        &["road.segments[0]", "0.3", "left_width 4"],
    );
}

#[test]
fn clothoid_end_beyond_inner_edge() {
    bad_road(
        "clothoid_end_beyond_inner_edge",
        &road_with(
            "left_width = 4.0\nright_width = 4.0",
            "[ { kind = \"clothoid\", length = 10.0, curvature_start = 0.0, curvature_end = -0.5 } ]",
        ),
        &["road.segments[0]", "-0.5", "right_width 4"],
    );
}

#[test]
fn start_not_finite() {
    bad_road(
        "start_not_finite",
        &format!("start = [nan, 0.0]\n{ROAD}"),
        &["road.start[0]", "NaN"],
    );
}

#[test]
fn heading_not_finite() {
    bad_road(
        "heading_not_finite",
        &format!("heading = inf\n{ROAD}"),
        &["road.heading", "inf"],
    );
}

// ---- planner ----

#[test]
fn ds_zero() {
    bad_planner("ds_zero", "ds = 0.0", &["planner.ds", "got 0"]);
}

#[test]
fn ds_negative() {
    bad_planner("ds_negative", "ds = -0.1", &["planner.ds", "-0.1"]);
}

#[test]
fn ds_nan() {
    bad_planner("ds_nan", "ds = nan", &["planner.ds", "NaN"]);
}

#[test]
fn ds_longer_than_road() {
    bad_planner(
        "ds_longer_than_road",
        "ds = 50.0",
        &["planner.ds", "50", "longer than the road"],
    );
}

#[test]
fn k_above_one() {
    bad_planner("k_above_one", "ds = 0.5\nk = 1.5", &["planner.k", "1.5"]);
}

#[test]
fn k_negative() {
    bad_planner("k_negative", "ds = 0.5\nk = -0.1", &["planner.k", "-0.1"]);
}

#[test]
fn unknown_objective() {
    bad_planner(
        "unknown_objective",
        "ds = 0.5\nobjective = \"j9\"",
        &["planner.objective", "j9"],
    );
}

#[test]
fn horizon_longer_than_road() {
    bad_planner(
        "horizon_longer_than_road",
        "ds = 0.5\nhorizon = 100.0",
        &["planner.horizon", "100", "longer than the road"],
    );
}

#[test]
fn horizon_zero() {
    bad_planner(
        "horizon_zero",
        "ds = 0.5\nhorizon = 0.0",
        &["planner.horizon", "got 0"],
    );
}

#[test]
fn horizon_below_two_samples() {
    bad_planner(
        "horizon_below_two_samples",
        "ds = 0.5\nhorizon = 0.6",
        &["planner.horizon", "0.6"],
    );
}

#[test]
fn max_time_zero() {
    bad_planner(
        "max_time_zero",
        "ds = 0.5\nmax_time = 0.0",
        &["planner.max_time", "positive finite time", "got 0"],
    );
}

#[test]
fn max_time_nan() {
    bad_planner(
        "max_time_nan",
        "ds = 0.5\nmax_time = nan",
        &["planner.max_time", "got NaN"],
    );
}

#[test]
fn millions_of_samples() {
    bad_planner(
        "millions_of_samples",
        "ds = 1e-5",
        &["planner.ds", "1.000e-5", "3.000e6 samples"],
    );
}

#[test]
fn initial_heading_error_too_large() {
    bad_planner(
        "initial_heading_error_too_large",
        "ds = 0.5\ninitial = { e_psi = 2.0 }",
        &["planner.initial.e_psi", "2"],
    );
}

#[test]
fn initial_kappa_over_limit() {
    bad_planner(
        "initial_kappa_over_limit",
        "ds = 0.5\ninitial = { kappa = 0.5 }",
        &["planner.initial.kappa", "0.5"],
    );
}

#[test]
fn initial_position_off_road() {
    bad_planner(
        "initial_position_off_road",
        "ds = 0.5\ninitial = { e_y = 10.0 }",
        &["planner.initial.e_y", "10"],
    );
}

#[test]
fn margin_out_of_range() {
    bad_planner(
        "margin_out_of_range",
        "ds = 0.5\nmargin = 2.0",
        &["planner.margin", "2"],
    );
}

// ---- obstacles ----

#[test]
fn obstacle_two_vertices() {
    bad_obstacle(
        "obstacle_two_vertices",
        "polygon = [[10.0, 0.0], [12.0, 0.0]]",
        &["obstacles[0].polygon", "got 2"],
    );
}

#[test]
fn obstacle_degenerate() {
    bad_obstacle(
        "obstacle_degenerate",
        "polygon = [[10.0, 0.0], [11.0, 0.0], [12.0, 0.0]]",
        &["obstacles[0].polygon", "degenerate"],
    );
}

#[test]
fn obstacle_self_intersecting() {
    bad_obstacle(
        "obstacle_self_intersecting",
        "polygon = [[10.0, 0.0], [12.0, 2.0], [12.0, 0.0], [10.0, 2.0]]",
        &["obstacles[0].polygon", "self-intersecting"],
    );
}

#[test]
fn obstacle_outside_road() {
    bad_obstacle(
        "obstacle_outside_road",
        "polygon = [[10.0, 6.0], [12.0, 6.0], [12.0, 8.0], [10.0, 8.0]]",
        &["obstacles[0].polygon", "outside the road"],
    );
}

#[test]
fn obstacle_vertex_nan() {
    bad_obstacle(
        "obstacle_vertex_nan",
        "polygon = [[10.0, 0.0], [12.0, nan], [12.0, 2.0]]",
        &["obstacles[0].polygon[1]", "NaN"],
    );
}

#[test]
fn obstacle_unknown_side() {
    bad_obstacle(
        "obstacle_unknown_side",
        "polygon = [[10.0, 0.0], [12.0, 0.0], [12.0, 2.0]]\npass = \"over\"",
        &["obstacles[0].pass", "over"],
    );
}

// ---- command line ----

fn good_file(name: &str) -> PathBuf {
    let d = dir(name);
    let f = d.join("scenario.toml");
    std::fs::write(&f, scenario(VEHICLE, ROAD, PLANNER, "")).expect("write");
    f
}

#[test]
fn cli_k_out_of_range() {
    let f = good_file("cli_k_out_of_range");
    let (code, err) = run(&[
        "plan",
        f.to_str().unwrap(),
        "--k",
        "2",
        "-q",
        "--out",
        dir("cli_k_out_of_range").join("o").to_str().unwrap(),
    ]);
    assert_error(code, &err, &["planner.k", "2"]);
}

#[test]
fn cli_ds_zero() {
    let f = good_file("cli_ds_zero");
    let (code, err) = run(&[
        "plan",
        f.to_str().unwrap(),
        "--ds",
        "0",
        "-q",
        "--out",
        dir("cli_ds_zero").join("o").to_str().unwrap(),
    ]);
    assert_error(code, &err, &["planner.ds", "got 0"]);
}

#[test]
fn cli_unknown_objective() {
    let f = good_file("cli_unknown_objective");
    let (code, err) = run(&["plan", f.to_str().unwrap(), "--objective", "j9", "-q"]);
    assert_error(code, &err, &["--objective", "j9"]);
}

#[test]
fn cli_unknown_builtin() {
    let (code, err) = run(&["plan", "--builtin", "nowhere", "-q"]);
    assert_error(code, &err, &["--builtin", "nowhere"]);
}

#[test]
fn cli_missing_file() {
    let (code, err) = run(&["plan", "/nonexistent/scenario.toml", "-q"]);
    assert_error(code, &err, &["/nonexistent/scenario.toml"]);
}

#[test]
fn cli_unknown_option() {
    let out = Command::new(BIN)
        .args(["plan", "--frobnicate"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--frobnicate"));
}

fn check_csv(name: &str, csv: &str, needles: &[&str]) {
    let f = good_file(name);
    let p = dir(name).join("path.csv");
    std::fs::write(&p, csv).expect("write");
    let (code, err) = run(&["check", f.to_str().unwrap(), p.to_str().unwrap()]);
    assert_error(code, &err, needles);
}

const HEADER: &str =
    "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y";

#[test]
fn check_bad_header() {
    check_csv(
        "check_bad_header",
        "s,x,y\n0,0,0\n",
        &["path.csv", "line 1", "header"],
    );
}

#[test]
fn check_not_a_number() {
    check_csv(
        "check_not_a_number",
        &format!("{HEADER}\n0,0,0,0,0,0,0,0,-14.27,0,0,0\n0.5,0.5,zero,0,0,0,0,0,-13.77,0,0,0\n"),
        &["path.csv", "line 3", "column y", "zero"],
    );
}

#[test]
fn check_too_few_rows() {
    check_csv(
        "check_too_few_rows",
        &format!("{HEADER}\n"),
        &["path.csv", "at least two rows"],
    );
}

#[test]
fn check_non_finite_value() {
    check_csv(
        "check_non_finite_value",
        &format!("{HEADER}\n0,0,0,0,0,0,0,0,-14.27,0,0,0\n0.5,0.5,0,0,inf,0,0,0,-13.77,0,0,0\n"),
        &["path.csv", "line 3", "column kappa", "inf"],
    );
}

#[test]
fn check_missing_plan_file() {
    let f = good_file("check_missing_plan_file");
    let (code, err) = run(&["check", f.to_str().unwrap(), "/nonexistent/path.csv"]);
    assert_error(code, &err, &["/nonexistent/path.csv"]);
}

// ---- s-dependent widths: `left_width = [[s, w], ...]` ----

/// The base road with `left_width` replaced.
fn bad_left_width(name: &str, left: &str, needles: &[&str]) {
    bad_road(
        name,
        &road_with(
            &format!("left_width = {left}\nright_width = 4.0"),
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        needles,
    );
}

#[test]
fn width_stations_repeated_s() {
    bad_left_width(
        "width_stations_repeated_s",
        "[[0.0, 4.0], [10.0, 4.0], [10.0, 5.0]]",
        &["road.left_width[2]", "s = 10", "increasing"],
    );
}

#[test]
fn width_stations_decreasing_s() {
    bad_left_width(
        "width_stations_decreasing_s",
        "[[0.0, 4.0], [10.0, 4.0], [5.0, 5.0]]",
        &["road.left_width[2]", "s = 5", "previous", "s = 10"],
    );
}

#[test]
fn width_station_zero() {
    bad_left_width(
        "width_station_zero",
        "[[0.0, 4.0], [10.0, 0.0]]",
        &["road.left_width[1]", "positive", "got 0"],
    );
}

#[test]
fn width_station_negative() {
    bad_left_width(
        "width_station_negative",
        "[[0.0, 4.0], [10.0, -1.0]]",
        &["road.left_width[1]", "positive", "got -1"],
    );
}

#[test]
fn width_station_nan() {
    bad_left_width(
        "width_station_nan",
        "[[0.0, 4.0], [10.0, nan]]",
        &["road.left_width[1]", "NaN"],
    );
}

#[test]
fn width_station_s_infinite() {
    bad_left_width(
        "width_station_s_infinite",
        "[[inf, 4.0]]",
        &["road.left_width[0]", "s must be finite", "inf"],
    );
}

#[test]
fn width_stations_empty() {
    bad_left_width("width_stations_empty", "[]", &["road.left_width", "empty"]);
}

#[test]
fn width_station_three_numbers() {
    bad_left_width(
        "width_station_three_numbers",
        "[[0.0, 4.0, 5.0]]",
        &["road.left_width[0]", "[s, width]", "3 number"],
    );
}

#[test]
fn width_stations_flat_list() {
    bad_left_width(
        "width_stations_flat_list",
        "[0.0, 4.0]",
        &[
            "road.left_width[0]",
            "[s, width]",
            "1 number",
            "[[s, width], ...]",
        ],
    );
}

#[test]
fn width_station_not_a_number() {
    bad_left_width(
        "width_station_not_a_number",
        "[[0.0, \"wide\"]]",
        &["line 5", "invalid type", "wide", "expected a number"],
    );
}

#[test]
fn width_stations_narrower_than_vehicle() {
    bad_road(
        "width_stations_narrower_than_vehicle",
        &road_with(
            "left_width = [[0.0, 4.0], [10.0, 0.5], [20.0, 4.0]]\nright_width = 1.0",
            "[ { kind = \"line\", length = 30.0 } ]",
        ),
        &["road.left_width + road.right_width", "at s = 10", "0.5 + 1"],
    );
}

#[test]
fn width_stations_beyond_inner_edge() {
    // The left width reaches 4 m on the arc (from s = 8 m): 4 * 0.3 >= 1.
    bad_road(
        "width_stations_beyond_inner_edge",
        &road_with(
            "left_width = [[0.0, 2.0], [8.0, 4.0]]\nright_width = 4.0",
            "[ { kind = \"line\", length = 10.0 }, { kind = \"arc\", length = 10.0, curvature = 0.3 } ]",
        ),
        &["road.segments[1]", "0.3", "left_width 4"],
    );
}

// ---- likely unit mistakes ----

#[test]
fn heading_in_degrees() {
    bad_road(
        "heading_in_degrees",
        &format!("heading = 90.0\n{ROAD}"),
        &["road.heading", "90 rad", "degrees", "1.571 rad"],
    );
}

#[test]
fn ds_in_centimetres() {
    // 10 (meant as 10 cm) is coarser than a quarter of the 6.88 m tractor.
    plan_text(
        "ds_in_centimetres",
        &scenario(
            VEHICLE,
            "left_width = 4.0\nright_width = 4.0\nsegments = [ { kind = \"line\", length = 300.0 } ]",
            "ds = 10.0",
            "",
        ),
        &["planner.ds", "10 m", "quarter of the shortest body", "centimetres"],
    );
}

#[test]
fn both_trailer_forms() {
    bad_vehicle(
        "both_trailer_forms",
        "preset = \"scania-24m\"\ntrailer_length = 12.0\n[[vehicle.trailers]]\nlength = 12.0",
        &["vehicle.trailers", "not both"],
    );
}

#[test]
fn single_trailer_fields_on_a_chain() {
    bad_vehicle(
        "single_trailer_fields_on_a_chain",
        "preset = \"a-double-25m\"\ntrailer_length = 8.0",
        &["vehicle.trailer_length", "a-double-25m", "has 3"],
    );
}

#[test]
fn new_towed_unit_incomplete() {
    bad_vehicle(
        "new_towed_unit_incomplete",
        "preset = \"rigid-truck-12m\"\n[[vehicle.trailers]]\nlength = 5.0",
        &[
            "vehicle.trailers[0]",
            "missing: hitch_offset, rear_overhang",
        ],
    );
}

#[test]
fn towed_unit_length_negative() {
    bad_vehicle(
        "towed_unit_length_negative",
        "preset = \"a-double-25m\"\n[[vehicle.trailers]]\n[[vehicle.trailers]]\nlength = -2.0",
        &["vehicle.trailers[1].length", "got -2"],
    );
}

#[test]
fn too_many_units() {
    let unit = "[[vehicle.trailers]]\nhitch_offset = -1.0\nlength = 4.0\nrear_overhang = 1.0\n";
    bad_vehicle(
        "too_many_units",
        &format!("preset = \"rigid-truck-12m\"\n{}", unit.repeat(4)),
        &["vehicle.trailers", "at most 3 towed units", "got 4"],
    );
}

#[test]
fn joint_angle_on_a_rigid_vehicle() {
    bad_planner_with_vehicle(
        "joint_angle_on_a_rigid_vehicle",
        "preset = \"city-bus-12m\"",
        "ds = 0.5\n[planner.initial]\nbeta = 0.1",
        &["planner.initial.beta", "rigid vehicle"],
    );
}

fn bad_planner_with_vehicle(name: &str, vehicle: &str, planner: &str, needles: &[&str]) {
    plan_text(name, &scenario(vehicle, ROAD, planner, ""), needles);
}

#[test]
fn towed_unit_absurdly_long() {
    bad_vehicle(
        "towed_unit_absurdly_long",
        "preset = \"cebon-17m\"\n[[vehicle.trailers]]\nlength = 1e308",
        &["vehicle.trailers[0].length", "1.000e308 m", "at most 50 m"],
    );
}
