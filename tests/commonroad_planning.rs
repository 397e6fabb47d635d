//! CommonRoad roads for the planner: the three project files load and plan (or are
//! diagnosed infeasible), the reference line follows the lanelets' centre vertices, the
//! widths meet the lanelet bounds, static obstacles enter the problem and the figures,
//! `[road] commonroad` scenarios and their errors, and `tractrix commonroad`. Tests that read
//! `../shared/data/roads` skip (with a note) when it is absent.

use std::path::PathBuf;

use tractrix::pipeline::{self, PlanStatus};
use tractrix::road::fit::FitOptions;
use tractrix::road::source::commonroad::{road_from_lanelets, LaneletEdges};
use tractrix::road::Road;
use tractrix::scenario::Scenario;
use tractrix::sqp::Settings;
use tractrix_commonroad::{build_route, parse_file, CommonRoad, Point};

fn real_file(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/roads")).join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} not found, skipping", p.display());
        None
    }
}

const SMOKE: &str = "cr_smoke_straight_static_obstacle.xml";
const BAY: &str = "cr_truck_loading_bay_static_obstacles.xml";
const STARNBERG: &str = "cr_urban_sharp_corners_starnberg.xml";

/// A scenario on `file` with the `[road]` lines `road` (`[planner]` lines may follow).
fn scenario(file: &std::path::Path, road: &str, preset: &str) -> Scenario {
    let (road, planner) = road.split_once("[planner]").unwrap_or((road, ""));
    let toml = format!(
        "[vehicle]\npreset = \"{preset}\"\n[road]\ncommonroad = \"{}\"\n{road}\n[planner]\nds = 0.25\nk = 0.4\n{planner}\n",
        file.display()
    );
    Scenario::from_toml(&toml, "test").unwrap()
}

/// Distance from `p` to the polyline through `line`.
fn distance(p: Point, line: &[Point]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let e = [b[0] - a[0], b[1] - a[1]];
            let l2 = e[0] * e[0] + e[1] * e[1];
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - t * e[0]).hypot(p[1] - a[1] - t * e[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// The reference line sampled every centimetre: distances to it are measured on this
/// polyline, not with the planner's projection.
fn dense(road: &Road) -> Vec<Point> {
    let n = (road.length() / 0.01).ceil() as usize;
    (0..=n)
        .map(|j| {
            let f = road.frame(road.length() * j as f64 / n as f64);
            [f.x, f.y]
        })
        .collect()
}

/// Routes to test on a map: every lanelet followed from itself.
fn routes(map: &CommonRoad) -> Vec<Vec<i64>> {
    map.lanelets.iter().map(|l| vec![l.id]).collect()
}

#[test]
fn reference_line_stays_within_5_cm_of_the_centre_vertices() {
    for f in [SMOKE, BAY, STARNBERG] {
        let Some(path) = real_file(f) else {
            return;
        };
        let map = parse_file(&path).unwrap();
        let mut worst: f64 = 0.0;
        let mut tested = 0;
        for ids in routes(&map) {
            let route = build_route(&map, &ids).unwrap();
            let lr = match road_from_lanelets(&route, LaneletEdges::Lane, &FitOptions::default()) {
                Ok(r) => r,
                // lanelets shorter than the fit's smallest piece
                Err(e) if route.length() < 0.6 => {
                    eprintln!("{f} {ids:?}: {e}");
                    continue;
                }
                Err(e) => panic!("{f} {ids:?}: {e}"),
            };
            let line = dense(&lr.fit.road);
            // the midpoints of the bounds' vertices, straight from the lanelets
            for leg in &route.legs {
                let l = map.lanelet(leg.lanelet).unwrap();
                for (a, b) in l.left.iter().zip(&l.right) {
                    let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                    let d = distance(c, &line);
                    assert!(d <= 0.05, "{f} route {ids:?}: vertex {c:?} is {d} m off");
                    worst = worst.max(d);
                    tested += 1;
                }
            }
            // the planner's own measure agrees
            assert!(lr.max_vertex_offset <= 0.05 + 1e-9, "{f} {ids:?}");
        }
        eprintln!("{f}: {tested} centre vertices, at most {worst:.4} m from the reference line");
        assert!(tested > 0);
    }
}

#[test]
fn lane_widths_meet_the_lanelet_bounds() {
    let Some(path) = real_file(STARNBERG) else {
        return;
    };
    let map = parse_file(&path).unwrap();
    for ids in [vec![1], vec![38, 105, 27, 95, 7, 76, 10, 79, 42]] {
        let route = build_route(&map, &ids).unwrap();
        let lr = road_from_lanelets(&route, LaneletEdges::Lane, &FitOptions::default()).unwrap();
        let road = &lr.fit.road;
        let left: Vec<Point> = route.legs.iter().flat_map(|l| l.left.clone()).collect();
        let right: Vec<Point> = route.legs.iter().flat_map(|l| l.right.clone()).collect();
        let narrowed = |s: f64| {
            lr.fit
                .clipped
                .iter()
                .chain(&lr.fit.ramped)
                .any(|c| s >= c.s_start - 1.0 && s <= c.s_end + 1.0)
        };
        let mut worst: f64 = 0.0;
        let n = road.length().floor() as usize;
        for j in 1..n {
            let s = j as f64;
            if narrowed(s) {
                continue;
            }
            let f = road.frame(s);
            for (w, bound) in [(road.left_width(s), &left), (-road.right_width(s), &right)] {
                let d = distance(f.offset(w), bound);
                worst = worst.max(d);
            }
        }
        // linear interpolation of the width stations within 1 mm, and the bounds' kinks
        assert!(worst < 0.02, "{ids:?}: an edge is {worst} m off its bound");
    }
}

#[test]
fn road_edges_reach_over_the_neighbours() {
    let Some(path) = real_file(SMOKE) else {
        return;
    };
    let map = parse_file(&path).unwrap();
    let route = build_route(&map, &[2]).unwrap();
    for (edges, l, r) in [
        (LaneletEdges::Lane, 1.75, 1.75),
        (LaneletEdges::Road, 5.25, 5.25),
    ] {
        let lr = road_from_lanelets(&route, edges, &FitOptions::default()).unwrap();
        for s in [0.0, 50.0, 150.0, lr.fit.road.length()] {
            assert!(
                (lr.fit.road.left_width(s) - l).abs() < 1e-6,
                "{edges:?} {s}"
            );
            assert!(
                (lr.fit.road.right_width(s) - r).abs() < 1e-6,
                "{edges:?} {s}"
            );
        }
    }
}

/// Plans `road` (TOML lines of `[road]` after `commonroad`) and returns the outcome.
fn plan(file: &str, road: &str, preset: &str) -> Option<(Scenario, pipeline::Outcome)> {
    let path = real_file(file)?;
    let sc = scenario(&path, road, preset);
    let problem = sc.problem().unwrap();
    let o = pipeline::run(&problem, &Settings::default());
    Some((sc, o))
}

#[test]
fn smoke_file_passes_the_parked_car_on_the_three_lane_road() {
    let Some((sc, o)) = plan(SMOKE, "lanelets = [1]\nedges = \"road\"", "scania-24m") else {
        return;
    };
    assert_eq!(o.checked.status, PlanStatus::Optimal);
    assert!(o.checked.verified);
    let problem = sc.problem().unwrap();
    // the parked car (staticObstacle 43, lanelet 2) is an obstacle of the problem, wholly
    // left of lanelet 1's centre, passed on the right
    assert_eq!(problem.obstacles.len(), 1);
    assert_eq!(o.obstacles[0].side.name(), "right");
    let c = sc.commonroad_road().unwrap();
    assert_eq!(c.obstacles[0].id, 43);
    let xs: Vec<f64> = problem.obstacles[0].polygon.iter().map(|p| p[0]).collect();
    let x_min = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    // 30 - 2.25 cos 0.02 - 1 sin 0.02
    assert!((x_min - (30.0 - 2.25 * 0.02f64.cos() - 0.02f64.sin())).abs() < 1e-9);
    assert!(o.metrics.min_clearance_obstacle.is_finite());
    // in lanelet 2 with only its own bounds, the car blocks the lane: diagnosed (over the
    // first 60 m, which hold the car)
    let (_, o) = plan(
        SMOKE,
        "lanelets = [2]\nedges = \"lane\"\n[planner]\nhorizon = 60.0",
        "scania-24m",
    )
    .unwrap();
    assert_ne!(o.checked.status, PlanStatus::Optimal);
    assert!(!o.checked.verified);
    assert!(
        o.checked
            .diagnosis
            .iter()
            .any(|d| d.constraint == "obstacle:0"),
        "{:?}",
        o.checked.diagnosis
    );
}

#[test]
fn loading_bay_aisle_plans_beside_the_dock_polygons() {
    let Some((sc, o)) = plan(BAY, "lanelets = [2]\nedges = \"road\"", "scania-24m") else {
        return;
    };
    assert_eq!(o.checked.status, PlanStatus::Optimal);
    assert!(o.checked.verified);
    let c = sc.commonroad_road().unwrap();
    // some dock polygons reach into the three-lane aisle, most lie beside it
    assert!(
        !c.obstacles.is_empty() && c.off_road.len() > 30,
        "{}",
        c.obstacles.len()
    );
    assert_eq!(c.obstacles.len() + c.off_road.len(), 67);
    assert!(o.metrics.min_clearance > 0.0);
}

#[test]
fn starnberg_corner_is_diagnosed_in_the_lane_and_planned_over_the_opposite_lane() {
    let route = "lanelets = [38, 105, 27]";
    let Some((_, o)) = plan(
        STARNBERG,
        &format!("{route}\nedges = \"lane\""),
        "cebon-17m",
    ) else {
        return;
    };
    assert_eq!(o.checked.status, PlanStatus::Infeasible);
    assert!(!o.checked.verified);
    assert!(o
        .checked
        .diagnosis
        .iter()
        .any(|d| d.constraint == "road_left"));
    let (_, o) = plan(
        STARNBERG,
        &format!("{route}\nedges = \"road\""),
        "cebon-17m",
    )
    .unwrap();
    assert_eq!(o.checked.status, PlanStatus::Optimal);
    assert!(o.checked.verified);
    // the corner is cut over the opposite lane: the body reaches more than a lane's half
    // width to the left
    assert!(o.metrics.max_left > 3.5, "{}", o.metrics.max_left);
}

#[test]
fn scenario_errors_name_the_field() {
    let Some(path) = real_file(SMOKE) else {
        return;
    };
    let err = |road: &str| -> String {
        match scenario(&path, road, "scania-24m").problem() {
            Ok(_) => panic!("expected an error for {road}"),
            Err(e) => e.to_string(),
        }
    };
    let m = err("");
    assert!(m.starts_with("road.lanelets: missing"), "{m}");
    let m = err("lanelets = [9]");
    assert!(
        m.starts_with("road.lanelets:") && m.contains("lanelet 9 does not exist"),
        "{m}"
    );
    let m = err("lanelets = [1, 2]");
    assert!(
        m.contains("lanelet 2 is not a successor of lanelet 1"),
        "{m}"
    );
    let m = err("lanelets = [1]\nedges = \"carriageway\"");
    assert!(
        m.starts_with("road.edges:") && m.contains("lane, road"),
        "{m}"
    );
    let m = err("lanelets = [1]\nobstacles = \"dynamic\"");
    assert!(
        m.starts_with("road.obstacles:") && m.contains("static, none"),
        "{m}"
    );
    let m = err("lanelets = [1]\nleft_width = 3.0");
    assert!(
        m.starts_with("road.commonroad:") && m.contains("road.left_width"),
        "{m}"
    );
    let m = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\ncommonroad = \"/nonexistent.xml\"\nlanelets = [1]\n",
        "t",
    )
    .unwrap()
    .problem()
    .unwrap_err()
    .to_string();
    assert!(
        m.starts_with("road.commonroad:") && m.contains("/nonexistent.xml"),
        "{m}"
    );
    let m = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\nleft_width = 5.0\nright_width = 5.0\nsegments = [{ kind = \"line\", length = 50.0 }]\nlanelets = [1]\n",
        "t",
    )
    .unwrap()
    .problem()
    .unwrap_err()
    .to_string();
    assert!(
        m.starts_with("road.lanelets: is only used with road.commonroad"),
        "{m}"
    );
    // a bad file names the element, the lanelet and the value
    let dir = std::env::temp_dir().join(format!("tractrix-cr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.xml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replacen("<x>5.0</x>", "<x>5,0</x>", 1);
    std::fs::write(&bad, text).unwrap();
    let m = scenario(&bad, "lanelets = [1]", "scania-24m")
        .problem()
        .unwrap_err()
        .to_string();
    assert!(
        m.starts_with("road.commonroad:")
            && m.contains("<x>")
            && m.contains("lanelet 1")
            && m.contains("'5,0'"),
        "{m}"
    );
}

fn tractrix(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tractrix"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_commonroad_info_svg_route_and_plan() {
    let Some(path) = real_file(SMOKE) else {
        return;
    };
    let f = path.display().to_string();
    let (code, out, err) = tractrix(&["commonroad", "info", &f]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("lanelets: 3") && out.contains("43 parkedVehicle rectangle"),
        "{out}"
    );
    assert!(
        out.contains("dynamic obstacles: 2") && out.contains("ignores"),
        "{out}"
    );
    let dir = std::env::temp_dir().join(format!("tractrix-cr-cli-{}", std::process::id()));
    let svg = dir.join("smoke.svg");
    let (code, _, err) = tractrix(&["commonroad", "svg", &f, "--out", &svg.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains(">2<") && text.trim_end().ends_with("</svg>"),
        "lanelet ids drawn"
    );
    let (code, out, err) = tractrix(&[
        "commonroad",
        "route",
        &f,
        "--lanelets",
        "2",
        "--edges",
        "road",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("neighbours left [3] right [1]") && out.contains("43 parkedVehicle"),
        "{out}"
    );
    let o = dir.join("plan");
    let (code, out, err) = tractrix(&[
        "plan",
        "--commonroad",
        &f,
        "--lanelets",
        "1",
        "--edges",
        "road",
        "--ds",
        "0.25",
        "--out",
        &o.display().to_string(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("status optimal, verified"), "{out}");
    // the obstacle is drawn in plan.svg and listed in report.json
    let plan = std::fs::read_to_string(o.join("plan.svg")).unwrap();
    assert!(
        plan.contains("obstacle 0") && plan.contains("Obstacle"),
        "obstacle in plan.svg"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["obstacles"][0]["pass"], "right");
    let (code, _, err) = tractrix(&["commonroad", "route", &f, "--lanelets", "1,x"]);
    assert_eq!(code, 1);
    assert!(err.contains("--lanelets") && err.contains("\"x\""), "{err}");
    let (code, _, err) = tractrix(&["plan", "--builtin", "paper-uturn", "--lanelets", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("CommonRoad roads only"), "{err}");
    let (code, _, err) = tractrix(&["commonroad", "info", "/nonexistent.xml"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent.xml"), "{err}");
}
