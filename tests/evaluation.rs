//! The evaluation layer: K grids, the U-turn family, the choice of the best K, the tables,
//! the parallel runner, and the `compare` / `tune-k` commands end to end on coarse problems
//! (a handful of cheap j1-j3 solves), and the full paper-uturn comparison of all five
//! objectives against the paper's ordering.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use tractrix::evaluation::compare::TABLE_CSV_HEADER;
use tractrix::evaluation::tune_k::UTURN_FAMILY_STRAIGHT;
use tractrix::evaluation::{
    compare, objective_problems, par_map, parse_grid, table_csv, table_markdown, uturn_family,
    AfterCurve, KPoint, KSearch, TableRow,
};
use tractrix::ocp::Objective;
use tractrix::pipeline::PlanStatus;
use tractrix::scenario::{builtin, SegmentFile, VehicleSpec};
use tractrix::sqp::Settings;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractrix"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tractrix-eval-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

// ---------------------------------------------------------------------------------------
// K grid, family, best-K logic (no solving)
// ---------------------------------------------------------------------------------------

#[test]
fn grid_parses_ranges_and_lists() {
    let g = parse_grid("0:1:0.05").unwrap();
    assert_eq!(g.len(), 21);
    assert_eq!(g[0], 0.0);
    assert_eq!(g[20], 1.0);
    // Exact decimal values, not accumulated round-off: the paper's K is on the grid.
    assert!(g.contains(&0.45) && g.contains(&0.4) && g.contains(&0.35));
    assert_eq!(parse_grid("0.45, 0.4,0.45").unwrap(), vec![0.4, 0.45]);
    assert_eq!(parse_grid("0.2:0.3:0.1").unwrap(), vec![0.2, 0.3]);
    for bad in [
        "0:1",
        "1:0:0.1",
        "0:1:0",
        "0:1:-0.1",
        "0:1.5:0.5",
        "a:1:0.1",
        "",
        "0.5,x",
        "-0.1",
    ] {
        let e = parse_grid(bad).expect_err(bad).to_string();
        assert!(e.starts_with("grid:"), "{bad}: {e}");
    }
}

#[test]
fn uturn_family_holds_both_directions_of_every_curvature() {
    for preset in ["scania-24m", "cebon-17m"] {
        let spec = VehicleSpec {
            preset: Some(preset.into()),
            ..VehicleSpec::default()
        };
        let fam = uturn_family(&spec, &[0.04, 0.05, 0.065, 0.08], 0.1);
        assert_eq!(fam.len(), 8);
        for (i, (name, sc)) in fam.iter().enumerate() {
            let k = [0.04, 0.05, 0.065, 0.08][i / 2];
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            assert!(name.contains(&format!("{k:.3}")));
            assert!(name.ends_with(if sign > 0.0 { "-left" } else { "-right" }));
            assert_eq!(sc.vehicle, spec);
            let p = sc.problem().expect("valid scenario");
            assert_eq!(p.objective, Objective::WeightedCentering);
            // A half turn: the heading reverses and the far straight is 2R to the side.
            let end = p.road.frame(p.road.length());
            assert!(
                (end.theta - sign * PI).abs() < 1e-9,
                "{name}: heading {}",
                end.theta
            );
            assert!((end.y - sign * 2.0 / k).abs() < 1e-6, "{name}: y {}", end.y);
            assert!(end.x.abs() < 1e-6);
            let len = 2.0 * UTURN_FAMILY_STRAIGHT + PI / k;
            assert!((p.road.length() - len).abs() < 1e-9);
            match sc.road.segments[1] {
                SegmentFile::Arc { curvature, .. } => assert_eq!(curvature, sign * k),
                _ => panic!("second piece must be the arc"),
            }
        }
    }
}

fn point(road: usize, k: f64, a: f64, status: &str) -> KPoint {
    KPoint {
        road,
        k,
        status: PlanStatus::parse(status).expect("a status name"),
        verified: status == "optimal",
        area_left_minus_right: a,
        ground_left_minus_right: a - 40.0,
        max_left: 5.0 + a / 100.0,
        max_right: 5.0 - a / 100.0,
        solve_time_s: 0.0,
        sqp_iterations: 1,
    }
}

fn synthetic(status_at: impl Fn(usize, usize) -> &'static str) -> KSearch {
    // Road 0 balances at K = 0.45, road 1 at K = 0.53: a_L - a_R = 100 (K* - K).
    let ks = vec![0.3, 0.4, 0.5, 0.6];
    let stars = [0.45, 0.53];
    let mut points = Vec::new();
    for (r, ks_star) in stars.iter().enumerate() {
        for (j, &k) in ks.iter().enumerate() {
            points.push(point(r, k, 100.0 * (ks_star - k), status_at(r, j)));
        }
    }
    KSearch {
        roads: vec!["a-left".into(), "b-right".into()],
        ks,
        points,
    }
}

#[test]
fn best_k_minimises_the_summed_imbalance_over_complete_grid_values() {
    let s = synthetic(|_, _| "optimal");
    let per = s.best_per_road();
    // Road 0: |+5| at 0.4 and |-5| at 0.5 tie; the first (smaller) K wins, deterministically.
    assert_eq!(per[0].k_area, Some(0.4));
    assert!((per[0].area_imbalance - 5.0).abs() < 1e-9);
    assert_eq!(per[1].k_area, Some(0.5)); // |+3| at 0.5
    assert!((per[0].k_area_zero.unwrap() - 0.45).abs() < 1e-9);
    assert!((per[1].k_area_zero.unwrap() - 0.53).abs() < 1e-9);
    let b = s.best_overall().unwrap();
    // Sums: K=0.4: 5 + 13 = 18; K=0.5: 5 + 3 = 8.
    assert_eq!(b.k, 0.5);
    assert!((b.area_sum - 8.0).abs() < 1e-9);
    assert!((b.area_worst - 5.0).abs() < 1e-9);
    assert!(b.complete);
    // The ground imbalance (a - 40) grows with K on both roads: smallest at K = 0.3, where
    // it sums to |15 - 40| + |23 - 40| = 42.
    assert_eq!(b.k_ground, 0.3);
    assert!((b.ground_sum - 42.0).abs() < 1e-9);
    // A plan that failed at K = 0.5 rules that K out for the set and for that road.
    let s = synthetic(|r, j| {
        if r == 1 && j == 2 {
            "max_iterations"
        } else {
            "optimal"
        }
    });
    let b = s.best_overall().unwrap();
    assert_eq!(b.k, 0.4);
    assert!(b.complete);
    assert_eq!(s.best_per_road()[1].k_area, Some(0.6));
    // The zero crossing needs two usable neighbours: 0.5 failed, so 0.4 -> 0.6 is not used.
    assert_eq!(s.best_per_road()[1].k_area_zero, None);
    // A road on which every plan failed says nothing about K: it is left out, and the
    // others decide (K = 0.4 for road 0 alone, the first of the tie).
    let s = synthetic(|r, _| if r == 1 { "invalid_start" } else { "optimal" });
    assert_eq!(s.usable_roads(), vec![0]);
    assert_eq!(
        s.failed_roads(),
        vec![("b-right".to_string(), vec![PlanStatus::InvalidStart])]
    );
    let b = s.best_overall().unwrap();
    assert!(b.complete && b.roads == 1);
    assert_eq!(b.k, 0.4);
    assert!(s.to_markdown(None).contains("Left out: **b-right**"));
    let md = s.to_markdown(None);
    assert!(!md.contains("NaN"), "{md}");
    // Nothing complete: every K is considered and the result says so.
    let s = synthetic(|r, j| {
        if (r + j) % 2 == 0 {
            "infeasible"
        } else {
            "optimal"
        }
    });
    assert!(!s.best_overall().unwrap().complete);
    // Tables name every road and K.
    let md = synthetic(|_, _| "optimal").to_markdown(Some(0.45));
    assert!(md.contains("**Best K across the 2 roads: 0.5**"));
    assert!(md.contains("the paper: 0.45"));
    assert!(md.contains("| a-left | 0.4 |") && md.contains("| b-right | 0.5 |"));
    let csv = synthetic(|_, _| "optimal").to_csv();
    assert_eq!(csv.lines().count(), 1 + 8);
    assert!(csv.lines().nth(1).unwrap().starts_with("a-left,0.3,15"));
}

#[test]
fn par_map_keeps_input_order_whatever_the_thread_count() {
    let items: Vec<u64> = (0..64).collect();
    // Uneven work so that items finish out of order.
    let work = |x: &u64| -> u64 {
        let mut h = *x;
        for _ in 0..((64 - x) * 2000) {
            h = h
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
        }
        h
    };
    let one = par_map(&items, Some(1), work).unwrap();
    let three = par_map(&items, Some(3), work).unwrap();
    let default = par_map(&items, None, work).unwrap();
    assert_eq!(one, three);
    assert_eq!(one, default);
    let e = par_map(&items, Some(0), work).unwrap_err().to_string();
    assert!(e.starts_with("jobs:"), "{e}");
}

// ---------------------------------------------------------------------------------------
// Real (coarse) solves
// ---------------------------------------------------------------------------------------

#[test]
fn compare_library_runs_in_order_and_tables_match_the_runs() {
    let mut sc = builtin("paper-uturn").unwrap();
    sc.planner.ds = 0.25;
    let problems = objective_problems(
        &sc,
        &[Objective::TrailerCentering, Objective::TractorCentering],
        Some(0.3),
    )
    .unwrap();
    // Always in the paper's order, whatever order they were asked for.
    assert_eq!(problems[0].objective, Objective::TractorCentering);
    assert_eq!(problems[1].objective, Objective::TrailerCentering);
    assert!(problems.iter().all(|p| p.k == 0.3 && p.ds == 0.25));
    let runs = compare(problems, &Settings::default(), Some(2), &|_| ()).unwrap();
    assert_eq!(runs.len(), 2);
    let rows: Vec<TableRow> = runs.iter().map(TableRow::from_run).collect();
    for (r, run) in rows.iter().zip(&runs) {
        assert_eq!(r.status, PlanStatus::Optimal);
        assert!(r.verified);
        assert_eq!(r.max_left, run.outcome.metrics.max_left);
        assert_eq!(
            r.area_left_minus_right,
            run.outcome.metrics.area_left_minus_right
        );
        assert_eq!(r.k, None); // only j3 carries K
    }
    // The paper's ordering for the two centering objectives.
    let (j1, j2) = (&rows[0], &rows[1]);
    assert!(j1.max_left > j2.max_left + 3.0);
    assert!(j2.max_right > j1.max_right + 3.0);
    assert!(j1.area_left_minus_right > 150.0 && j2.area_left_minus_right < -150.0);
    // j1 keeps the tractor on the centre after the turn, j2 the trailer.
    let a1 = AfterCurve::of(&runs[0]);
    let a2 = AfterCurve::of(&runs[1]);
    assert!(a1.rms_e_y < 0.05 && a2.rms_trailer_e_y < 0.05);
    assert!(a1.samples > 10);
    let csv = table_csv(&rows);
    assert!(csv.starts_with(TABLE_CSV_HEADER));
    assert_eq!(csv.lines().count(), 3);
    for line in csv.lines() {
        assert_eq!(line.split(',').count(), TABLE_CSV_HEADER.split(',').count());
    }
    let md = table_markdown(&rows);
    assert_eq!(md.lines().count(), 4);
    assert!(md.contains("| j1 tractor-centering |") && md.contains("optimal, verified"));
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json_number(json: &str, key: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing"))
}

#[test]
fn compare_command_writes_plans_tables_and_figure() {
    let out = scratch("compare");
    let st = bin()
        .args([
            "compare",
            "--builtin",
            "paper-uturn",
            "--only",
            "j1,j3",
            "--ds",
            "0.25",
            "--k",
            "0.45",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0));
    for j in ["j1", "j3"] {
        for f in ["path.csv", "report.json", "plan.svg", "profiles.svg"] {
            assert!(out.join(j).join(f).is_file(), "{j}/{f}");
        }
    }
    assert!(!out.join("j2").exists());
    let csv = read(&out.join("table.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], TABLE_CSV_HEADER);
    assert_eq!(lines.len(), 3);
    // The table repeats each plan's report exactly.
    let header: Vec<&str> = lines[0].split(',').collect();
    for (line, j) in lines[1..].iter().zip(["j1", "j3"]) {
        let cols: Vec<&str> = line.split(',').collect();
        let report = read(&out.join(j).join("report.json"));
        for key in [
            "max_left",
            "max_right",
            "area_left_minus_right",
            "area_left",
            "area_right",
            "cost",
        ] {
            let c = header.iter().position(|h| *h == key).unwrap();
            let v: f64 = cols[c].parse().unwrap();
            assert_eq!(v, json_number(&report, key), "{j} {key}");
        }
        assert_eq!(cols[1], j);
    }
    let k_col = header.iter().position(|h| *h == "k").unwrap();
    assert_eq!(lines[1].split(',').nth(k_col), Some(""));
    assert_eq!(lines[2].split(',').nth(k_col), Some("0.45"));
    let md = read(&out.join("table.md"));
    assert!(md.contains("j3 weighted-centering (K = 0.45)"));
    for f in ["comparison.svg", "comparison_se.svg"] {
        let svg = read(&out.join(f));
        assert!(
            svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"),
            "{f}"
        );
        assert!(
            svg.contains("j1 tractor-centering") && svg.contains("j3 weighted-centering"),
            "{f}: legend"
        );
        assert!(!svg.contains("j2 trailer-centering"));
        assert!(!svg.contains("NaN"), "{f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn tune_k_command_searches_a_small_family() {
    let out = scratch("tune-k");
    let o = bin()
        .args([
            "tune-k",
            "--curvatures",
            "0.065",
            "--grid",
            "0.3,0.6",
            "--ds",
            "0.5",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("best K across 2 roads for scania-24m"),
        "{stdout}"
    );
    assert!(stdout.contains("the paper: 0.45"), "{stdout}");
    let csv = read(&out.join("tune_k.csv"));
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let a = |road: &str, k: &str| -> f64 {
        rows.iter()
            .find(|r| r[0] == road && r[1] == k)
            .unwrap_or_else(|| panic!("{road} {k}"))[2]
            .parse()
            .unwrap()
    };
    // Centring mostly the tractor (K = 0.3) lets the trailer cut in: the left turn sweeps
    // more on its inside (left), the right turn on its inside (right); K = 0.6 the reverse.
    let (l3, l6, r3, r6) = (
        a("uturn-0.065-left", "0.3"),
        a("uturn-0.065-left", "0.6"),
        a("uturn-0.065-right", "0.3"),
        a("uturn-0.065-right", "0.6"),
    );
    assert!(l3 > 20.0 && l6 < -20.0, "{l3} {l6}");
    // The mirrored road gives the mirrored plan.
    assert!((l3 + r3).abs() < 1e-3 * l3.abs() && (l6 + r6).abs() < 1e-3 * l6.abs());
    let md = read(&out.join("tune_k.md"));
    let best = if l3.abs() < l6.abs() { "0.3" } else { "0.6" };
    assert!(
        md.contains(&format!("**Best K across the 2 roads: {best}**")),
        "{md}"
    );
    let svg = read(&out.join("tune_k.svg"));
    assert!(svg.contains("uturn-0.065-left") && svg.contains("paper K = 0.45"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_arguments_are_named_in_the_error() {
    let out = scratch("bad");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["compare", "--builtin", "nope", "--out"], "--builtin"),
        (
            vec!["compare", "--builtin", "paper-uturn", "--k", "1.5", "--out"],
            "--k",
        ),
        (
            vec!["compare", "--builtin", "paper-uturn", "--ds=-1", "--out"],
            "--ds",
        ),
        (
            vec![
                "compare",
                "--builtin",
                "paper-uturn",
                "--only",
                "j1,j9",
                "--out",
            ],
            "--only",
        ),
        (
            vec![
                "compare",
                "--builtin",
                "paper-uturn",
                "--jobs",
                "0",
                "--out",
            ],
            "--jobs",
        ),
        (
            vec!["compare", "/nonexistent/scenario.toml", "--out"],
            "/nonexistent/scenario.toml",
        ),
        (vec!["tune-k", "--grid", "0:1", "--out"], "--grid"),
        (vec!["tune-k", "--grid", "0.2:1.4:0.2", "--out"], "--grid"),
        (vec!["tune-k", "--vehicle", "truck", "--out"], "--vehicle"),
        (
            vec!["tune-k", "--curvatures", "0.2", "--out"],
            "--curvatures",
        ),
        (
            vec![
                "tune-k",
                "--builtin",
                "paper-uturn",
                "--curvatures",
                "0.05",
                "--out",
            ],
            "--curvatures",
        ),
        (vec!["report", "--grid", "x", "--out"], "--grid"),
    ];
    for (args, needle) in cases {
        let o = bin().args(&args).arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!out.exists(), "nothing is written on bad input");
}

// ---------------------------------------------------------------------------------------
// The full comparison (all five objectives on the paper's U-turn, about 15 s)
// ---------------------------------------------------------------------------------------

#[test]
fn paper_uturn_comparison_reproduces_the_papers_ordering() {
    let sc = builtin("paper-uturn").unwrap();
    let problems = objective_problems(&sc, &[], None).unwrap();
    let runs = compare(problems, &Settings::default(), None, &|_| ()).unwrap();
    let rows: Vec<TableRow> = runs.iter().map(TableRow::from_run).collect();
    print!("{}", table_markdown(&rows));
    assert!(rows
        .iter()
        .all(|r| r.status == PlanStatus::Optimal && r.verified));
    let by = |a: &str| rows.iter().find(|r| r.alias == a).unwrap();
    fn others<'a>(rows: &'a [TableRow], a: &'a str) -> impl Iterator<Item = &'a TableRow> {
        rows.iter().filter(move |r| r.alias != a)
    }
    let j1 = by("j1");
    let j2 = by("j2");
    let j3 = by("j3");
    assert!(others(&rows, "j1").all(|r| r.max_left < j1.max_left));
    assert!(others(&rows, "j1").all(|r| r.area_left_minus_right < j1.area_left_minus_right));
    assert!(others(&rows, "j2").all(|r| r.max_right < j2.max_right));
    // Most negative among the least-squares objectives (in the paper j4 is lower still).
    assert!(j2.area_left_minus_right < j1.area_left_minus_right.min(j3.area_left_minus_right));
    assert!((j3.max_left - j3.max_right).abs() < 0.25);
    assert!(j3.area_left_minus_right.abs() < 0.05 * (j3.area_left + j3.area_right));
    let after: Vec<AfterCurve> = runs.iter().map(AfterCurve::of).collect();
    assert!(after[2].final_offset() < 0.25);
    assert!(after[3].final_offset() > 0.5 && after[4].final_offset() > 0.5);
}
