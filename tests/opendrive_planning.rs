//! OpenDRIVE roads for the planner: the clothoid fit of lane-centre routes against closed
//! forms, smoothing of steps and kinks, inner-width clipping, `[road] xodr` scenarios and
//! their errors, and the project's real road files (skipped when `../shared/data/roads` is
//! absent).

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use tractrix::pipeline::{self, PlanStatus};
use tractrix::road::fit::{EdgeSide, FitOptions, FittedRoad};
use tractrix::road::source::opendrive::road_from_route;
use tractrix::scenario::{PlannerSpec, RoadSpec, Scenario, VehicleSpec};
use tractrix::sqp::Settings;
use tractrix_opendrive::{build_route, parse_str, Edges, LaneRef, RouteOptions, RouteSpec};

fn doc(body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n<header revMajor=\"1\" revMinor=\"6\" name=\"t\"/>\n{body}\n</OpenDRIVE>\n"
    )
}

fn width(a: f64) -> String {
    format!(r#"<width sOffset="0" a="{a}" b="0" c="0" d="0"/>"#)
}

fn lane(id: i32, ty: &str, w: &str, link: &str) -> String {
    format!(r#"<lane id="{id}" type="{ty}"><link>{link}</link>{w}</lane>"#)
}

/// A road with one lane section: `left` and `right` lanes as (type, width) from the centre out.
fn road(
    id: &str,
    len: f64,
    geo: &str,
    left: &[(&str, f64)],
    right: &[(&str, f64)],
    link: &str,
) -> String {
    let l: String = left
        .iter()
        .enumerate()
        .rev()
        .map(|(j, (t, w))| lane(j as i32 + 1, t, &width(*w), ""))
        .collect();
    let r: String = right
        .iter()
        .enumerate()
        .map(|(j, (t, w))| {
            let id = -(j as i32) - 1;
            lane(
                id,
                t,
                &width(*w),
                &format!(r#"<successor id="{id}"/><predecessor id="{id}"/>"#),
            )
        })
        .collect();
    format!(
        r#"<road id="{id}" length="{len}" junction="-1"><link>{link}</link><planView>{geo}</planView>
<lanes><laneSection s="0"><left>{l}</left><center><lane id="0" type="none"/></center><right>{r}</right></laneSection></lanes></road>"#
    )
}

fn fit(
    xml: &str,
    spec: RouteSpec,
    edges: Edges,
    opts: &FitOptions,
) -> (tractrix_opendrive::RouteLine, FittedRoad) {
    let net = parse_str(xml).unwrap();
    let line = build_route(
        &net,
        &spec,
        &RouteOptions {
            edges,
            ..RouteOptions::default()
        },
    )
    .unwrap();
    let rr = road_from_route(&line, opts).unwrap();
    (line, rr)
}

fn follow(road: &str, lane: i32) -> RouteSpec {
    RouteSpec::Follow(LaneRef::new(road, lane))
}

/// Consecutive pieces join exactly (position and heading), which the planner's model and its
/// independent Cartesian check rely on.
fn assert_continuous(rr: &FittedRoad) {
    let segs = rr.road.line.segments();
    for w in segs.windows(2) {
        let e = w[0].end();
        let b = w[1].frame_at(0.0);
        assert!(
            (e.x - b.x).hypot(e.y - b.y) < 1e-12,
            "position jump at s = {}",
            w[1].s0
        );
        assert!(
            (e.theta - b.theta).abs() < 1e-12,
            "heading jump at s = {}",
            w[1].s0
        );
        assert!((w[0].s0 + w[0].length - w[1].s0).abs() < 1e-9);
    }
}

#[test]
fn arc_lane_centre_is_an_exact_circle() {
    // Left turn of radius 50 about (0, 50); lane -1 (3.5 m) is outside: radius 51.75.
    let xml = doc(&road(
        "1",
        100.0,
        r#"<geometry s="0" x="0" y="0" hdg="0" length="100"><arc curvature="0.02"/></geometry>"#,
        &[("driving", 3.5)],
        &[("driving", 3.5)],
        "",
    ));
    let (line, rr) = fit(
        &xml,
        follow("1", -1),
        Edges::Carriageway,
        &FitOptions::default(),
    );
    assert_continuous(&rr);
    let r = 51.75;
    assert!(
        (rr.road.length() - 2.0 * r).abs() < 1e-6,
        "{}",
        rr.road.length()
    );
    assert!(rr.max_end_position_error < 1e-9 && rr.max_end_heading_error < 1e-9);
    let n = 200;
    for j in 0..=n {
        let s = rr.road.length() * j as f64 / n as f64;
        let f = rr.road.frame(s);
        let d = f.x.hypot(f.y - 50.0);
        assert!((d - r).abs() < 1e-6, "s {s}: radius {d}");
        // tangent of a counter-clockwise circle
        let want = (f.y - 50.0).atan2(f.x) + FRAC_PI_2;
        let dth = (f.theta - want).rem_euclid(2.0 * std::f64::consts::PI);
        assert!(dth.min(2.0 * std::f64::consts::PI - dth) < 1e-6, "s {s}");
        assert!((f.kappa - 1.0 / r).abs() < 1e-6, "s {s}: kappa {}", f.kappa);
        assert!((rr.road.left_width(s) - 1.75).abs() < 1e-9);
        assert!((rr.road.right_width(s) - 1.75).abs() < 1e-9);
    }
    // A few pieces cover the whole arc (merged while within 1 mm).
    assert!(rr.pieces < line.samples.len() / 20, "{} pieces", rr.pieces);
}

/// Line, clothoid, arc: the lane centre of a clothoid is not a clothoid, yet the chained
/// fit passes through every sample (within the merge tolerance) with the samples' curvature.
#[test]
fn clothoid_lane_centre_fit_follows_the_samples() {
    let geo = r#"<geometry s="0" x="0" y="0" hdg="0" length="20"><line/></geometry>
<geometry s="20" x="20" y="0" hdg="0" length="30"><spiral curvStart="0" curvEnd="0.04"/></geometry>
<geometry s="50" x="48.937851194311" y="5.847470493571" hdg="0.6" length="20"><arc curvature="0.04"/></geometry>"#;
    // (the arc starts where the spiral ends: its Fresnel integrals, evaluated numerically)
    let xml = doc(&road(
        "1",
        70.0,
        geo,
        &[("driving", 3.0)],
        &[("driving", 3.0)],
        "",
    ));
    for (opts, tol_pos, tol_k) in [
        (FitOptions::default(), 1.05e-3, 3e-4),
        (
            FitOptions {
                tolerance: 1e-7,
                ..FitOptions::default()
            },
            1e-6,
            2e-6,
        ),
    ] {
        let (line, rr) = fit(&xml, follow("1", -1), Edges::Lane, &opts);
        assert_continuous(&rr);
        assert!(
            rr.max_end_position_error < 1e-9,
            "{}",
            rr.max_end_position_error
        );
        assert!(
            rr.max_end_heading_error < 1e-9,
            "{}",
            rr.max_end_heading_error
        );
        assert!(line.max_joint_gap < 1e-6, "{}", line.max_joint_gap);
        // The merged pieces' arc length differs from the lane centre's by about the lateral
        // tolerance times the heading change.
        let len = rr.road.length();
        assert!(
            (len - line.length()).abs() < 1e-3,
            "{len} vs {}",
            line.length()
        );
        for p in &line.samples {
            let pr = rr
                .road
                .line
                .project_local([p.x, p.y], p.s, 1.0)
                .expect("projects");
            assert!(
                pr.e.abs() < tol_pos,
                "s {}: {} m from the sample",
                p.s,
                pr.e
            );
            assert!((pr.s - p.s).abs() < 1e-3, "s {} projects to {}", p.s, pr.s);
            // Curvature: the fitted piece's against the sample's. Pieces end at the record
            // boundaries (here the spiral's ends, where the curvature's slope jumps).
            let f = rr.road.frame(pr.s.clamp(1e-9, len - 1e-9));
            assert!(
                (f.kappa - p.curvature).abs() < tol_k,
                "s {}: kappa {} vs {}",
                p.s,
                f.kappa,
                p.curvature
            );
        }
    }
}

/// Two roads whose outer lanes differ in width: the lane centre steps 7.5 cm sideways where
/// they meet. The fit smooths the step over a few metres and keeps the road edges in place.
#[test]
fn sideways_step_is_smoothed_and_edges_stay() {
    let a = road(
        "A",
        100.0,
        r#"<geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry>"#,
        &[],
        &[("driving", 3.65), ("driving", 3.65)],
        r#"<successor elementType="road" elementId="B" contactPoint="start"/>"#,
    );
    let b = road(
        "B",
        100.0,
        r#"<geometry s="0" x="100" y="0" hdg="0" length="100"><line/></geometry>"#,
        &[],
        &[("driving", 3.6), ("driving", 3.6)],
        r#"<predecessor elementType="road" elementId="A" contactPoint="end"/>"#,
    );
    let xml = doc(&format!("{a}\n{b}"));
    let (line, rr) = fit(
        &xml,
        follow("A", -2),
        Edges::Carriageway,
        &FitOptions::default(),
    );
    assert_eq!(line.road_ids(), vec!["A", "B"]);
    assert!(
        (line.max_joint_gap - 0.075).abs() < 1e-9,
        "{}",
        line.max_joint_gap
    );
    assert_continuous(&rr);
    let big: Vec<_> = rr.smoothed.iter().filter(|j| j.step.abs() > 1e-3).collect();
    assert_eq!(big.len(), 1, "{:?}", rr.smoothed);
    assert!(
        (big[0].step - 0.075).abs() < 1e-9,
        "step to the left: {}",
        big[0].step
    );
    assert!((big[0].s - 100.0).abs() < 0.3);
    // The step's half goes to each side.
    assert!((rr.max_offset - 0.0375).abs() < 2e-3, "{}", rr.max_offset);
    assert!(
        rr.road.line.max_abs_kappa() < 0.01,
        "{}",
        rr.road.line.max_abs_kappa()
    );
    // The drivable area (both lanes) has its left edge on y = 0 and its right edge on
    // y = -7.3 (road A) / -7.2 (road B) all along, smoothing or not.
    let len = rr.road.length();
    let n = 400;
    for j in 0..=n {
        let s = len * j as f64 / n as f64;
        let f = rr.road.frame(s);
        let l = f.offset(rr.road.left_width(s));
        let r = f.offset(-rr.road.right_width(s));
        assert!(l[1].abs() < 2e-3, "s {s}: left edge at y = {}", l[1]);
        let want = if l[0] < 99.9 {
            -7.3
        } else if l[0] > 100.1 {
            -7.2
        } else {
            r[1]
        };
        assert!(
            (r[1] - want).abs() < 2e-3,
            "s {s}: right edge at y = {} vs {want}",
            r[1]
        );
    }
}

/// A lane border (not width) record starting inside a lane section: the lane centre kinks
/// there (the lane widens at 2 %). The section start and the record's offset are those of
/// Kopplerstrasse, whose sum minus the section start is below the offset in floating point:
/// the reader must still report the kink at the record start (not inside a sampling
/// interval), and the fit smooths it.
#[test]
fn border_kink_is_reported_and_smoothed() {
    let border = |a: f64, b: f64, off: f64| {
        format!(r#"<border sOffset="{off}" a="{a}" b="{b}" c="0" d="0"/>"#)
    };
    let sec = |s: f64, right: String| {
        format!(
            r#"<laneSection s="{s}"><center><lane id="0" type="none"/></center><right><lane id="-1" type="driving"><link><predecessor id="-1"/><successor id="-1"/></link>{right}</lane></right></laneSection>"#
        )
    };
    let xml = doc(&format!(
        r#"<road id="1" length="120" junction="-1"><planView><geometry s="0" x="0" y="0" hdg="0" length="120"><line/></geometry></planView>
<lanes>{}{}</lanes></road>"#,
        sec(0.0, border(3.0, 0.0, 0.0)),
        sec(
            76.48261110992838,
            format!(
                "{}{}",
                border(3.0, 0.0, 0.0),
                border(3.0, 0.02, 9.334464998902511)
            )
        )
    ));
    let s_kink = 76.48261110992838 + 9.334464998902511;
    let (line, rr) = fit(&xml, follow("1", -1), Edges::Lane, &FitOptions::default());
    // The lane centre t = -border / 2 turns right by atan(0.01) there.
    let want = -(0.01f64).atan();
    let j = line
        .joints
        .iter()
        .find(|j| j.heading_jump.abs() > 1e-4)
        .expect("a kink joint");
    assert!((j.s - s_kink).abs() < 1e-6, "kink at {}", j.s);
    assert!((j.heading_jump - want).abs() < 1e-9, "{}", j.heading_jump);
    // No kink hides inside a sampling interval: consecutive samples agree with a clothoid
    // between them except across the joint.
    for w in line.samples.windows(2) {
        if (w[0].s - s_kink).abs() < 1e-6 {
            continue;
        }
        let pred = w[0].heading + 0.5 * (w[0].curvature + w[1].curvature) * (w[1].s - w[0].s);
        assert!((w[1].heading - pred).abs() < 1e-7, "s {}", w[0].s);
    }
    assert_continuous(&rr);
    let k: Vec<_> = rr.smoothed.iter().filter(|j| j.kink.abs() > 1e-4).collect();
    assert_eq!(k.len(), 1);
    assert!((k[0].kink - want).abs() < 1e-9);
    // The smoothed line stays within a few mm of the lane centre, with mild curvature.
    assert!(rr.max_offset < 0.01, "{}", rr.max_offset);
    assert!(
        rr.road.line.max_abs_kappa() < 0.03,
        "{}",
        rr.road.line.max_abs_kappa()
    );
    // Far from the kink the line is the lane centre itself.
    for s in [10.0, 40.0, 70.0, 110.0] {
        let p = line.sample_at(s).unwrap();
        let f = rr.road.frame(s);
        assert!((f.x - p.x).hypot(f.y - p.y) < 1.1e-3, "s {s}");
    }
}

/// `edges = "road"` on a tight left turn: the shoulder on the inside makes the left width
/// reach past the centre of curvature of the lane centre; it is clipped to 0.9 / |kappa|.
#[test]
fn inner_width_is_clipped_on_tight_curves() {
    let xml = doc(&road(
        "1",
        20.0,
        r#"<geometry s="0" x="0" y="0" hdg="0" length="20"><arc curvature="0.16666666666666666"/></geometry>"#,
        &[("driving", 3.0), ("shoulder", 3.0)],
        &[("driving", 3.0)],
        "",
    ));
    let (_, rr) = fit(&xml, follow("1", -1), Edges::Road, &FitOptions::default());
    // lane centre radius 7.5, left edge 7.5 m away: clipped to 0.9 * 7.5 = 6.75
    assert_eq!(rr.clipped.len(), 1, "{:?}", rr.clipped);
    let c = rr.clipped[0];
    assert_eq!(c.side, EdgeSide::Left);
    assert!((c.max_cut - 0.75).abs() < 1e-6, "{}", c.max_cut);
    for j in 0..=100 {
        let s = rr.road.length() * j as f64 / 100.0;
        let k = rr.road.line.kappa(s);
        assert!(k * rr.road.left_width(s) <= 0.9 + 1e-9, "s {s}");
        assert!((rr.road.right_width(s) - 1.5).abs() < 1e-9);
    }
}

/// A scratch directory for scenario files.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tractrix-odr-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 120 m straight two-lane road, 3.5 m lanes, and a dead-end spur C that links nowhere.
fn straight_network() -> String {
    let a = road(
        "A",
        120.0,
        r#"<geometry s="0" x="0" y="0" hdg="0" length="120"><line/></geometry>"#,
        &[("driving", 3.5)],
        &[("driving", 3.5)],
        "",
    );
    let c = road(
        "C",
        20.0,
        r#"<geometry s="0" x="0" y="50" hdg="0" length="20"><line/></geometry>"#,
        &[],
        &[("driving", 3.5)],
        "",
    );
    doc(&format!("{a}\n{c}"))
}

#[test]
fn scenario_file_with_relative_xodr_plans() {
    let dir = scratch("plan");
    std::fs::write(dir.join("net.xodr"), straight_network()).unwrap();
    let toml = r#"
name = "straight"
[vehicle]
preset = "cebon-17m"
[road]
xodr = "net.xodr"
route = ["A:-1"]
start_s = 10.0
length = 60.0
[planner]
objective = "j3"
k = 0.40
ds = 0.25
"#;
    let path = dir.join("sc.toml");
    std::fs::write(&path, toml).unwrap();
    let sc = Scenario::from_file(&path).unwrap();
    let problem = sc.problem().unwrap();
    assert!((problem.road.length() - 60.0).abs() < 1e-9);
    assert!((problem.road.left_width(30.0) - 1.75).abs() < 1e-12);
    let out = pipeline::run(&problem, &Settings::default());
    assert_eq!(out.checked.status, PlanStatus::Optimal);
    assert!(out.checked.verified);
    // The lane is 3.5 m, the vehicle 2.54 m: it stays inside with 0.48 m to spare.
    assert!(out.metrics.max_left <= 1.75 + 1e-9 && out.metrics.max_right <= 1.75 + 1e-9);
    // The road starts at road A's s = 10 (local origin: the first geometry's start).
    let f = problem.road.frame(0.0);
    assert!((f.x - 10.0).abs() < 1e-9 && (f.y + 1.75).abs() < 1e-9);
    let _ = std::fs::remove_dir_all(&dir);
}

fn xodr_scenario(file: &str, route: &[&str]) -> Scenario {
    Scenario {
        name: None,
        vehicle: VehicleSpec {
            preset: Some("scania-24m".into()),
            ..Default::default()
        },
        road: RoadSpec {
            xodr: Some(file.into()),
            route: Some(route.iter().map(|s| s.to_string()).collect()),
            ..Default::default()
        },
        obstacles: vec![],
        planner: PlannerSpec {
            ds: 0.25,
            ..Default::default()
        },
        base_dir: None,
    }
}

fn road_error(sc: &Scenario) -> String {
    match sc.road() {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn scenario_errors_name_the_field() {
    let dir = scratch("errors");
    let good = dir.join("net.xodr");
    std::fs::write(&good, straight_network()).unwrap();
    let g = good.display().to_string();
    let cases: Vec<(Scenario, &[&str])> = vec![
        (
            {
                let mut s = xodr_scenario(&g, &["A:-1"]);
                s.road.left_width = Some(3.0.into());
                s.road.segments = vec![tractrix::scenario::SegmentFile::Line { length: 10.0 }];
                s
            },
            &["road.xodr", "road.left_width", "road.segments"],
        ),
        (
            {
                let mut s = xodr_scenario(&g, &[]);
                s.road.route = None;
                s
            },
            &["road.route", "missing"],
        ),
        (xodr_scenario(&g, &["A"]), &["road.route[0]", "ROAD:LANE"]),
        (xodr_scenario(&g, &["A:x"]), &["road.route[0]", "integer"]),
        (
            xodr_scenario(&g, &["A:-1", "C", "C:-1"]),
            &["road.route[2]"],
        ),
        (
            {
                let mut s = xodr_scenario(&g, &["A:-1"]);
                s.road.edges = Some("everything".into());
                s
            },
            &["road.edges", "everything"],
        ),
        (xodr_scenario(&g, &["Z:-1"]), &["road.route", "Z"]),
        // A route through a road that is not connected.
        (
            xodr_scenario(&g, &["A:-1", "C"]),
            &["road.route", "'A'", "C"],
        ),
        (
            xodr_scenario(&dir.join("missing.xodr").display().to_string(), &["A:-1"]),
            &["road.xodr", "missing.xodr"],
        ),
        (
            {
                let mut s = xodr_scenario(&g, &["A:-1"]);
                s.road.length = Some(-5.0);
                s
            },
            &["road.length"],
        ),
    ];
    for (sc, want) in &cases {
        let e = road_error(sc);
        for w in *want {
            assert!(e.contains(w), "error `{e}` should mention `{w}`");
        }
    }
    // Route fields without xodr.
    let mut s = tractrix::scenario::builtin("paper-uturn").unwrap();
    s.road.route = Some(vec!["A:-1".into()]);
    let e = road_error(&s);
    assert!(e.contains("road.route") && e.contains("road.xodr"), "{e}");
    // A segment road without widths.
    let mut s = tractrix::scenario::builtin("paper-uturn").unwrap();
    s.road.left_width = None;
    assert!(road_error(&s).contains("road.left_width"));

    // Bad files: the reader's errors name the element and attribute.
    let bad: [(&str, String, &[&str]); 3] = [
        (
            "truncated",
            straight_network()[..300].to_string(),
            &["road.xodr", "XML"],
        ),
        (
            "noattr",
            straight_network().replacen(r#" length="120">"#, ">", 1),
            &["road.xodr", "<geometry>", "'length'"],
        ),
        (
            "kind",
            straight_network().replacen("<line/>", "<clothoid/>", 1),
            &["road.xodr", "unknown geometry kind", "clothoid"],
        ),
    ];
    for (name, text, want) in bad {
        let p = dir.join(format!("{name}.xodr"));
        std::fs::write(&p, text).unwrap();
        let e = road_error(&xodr_scenario(&p.display().to_string(), &["A:-1"]));
        for w in want {
            assert!(e.contains(w), "{name}: error `{e}` should mention `{w}`");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- the project's real road files ----

fn data_dir() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/roads"));
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("note: {} not found, skipping real-file checks", p.display());
        None
    }
}

/// One route per file (those of `crates/opendrive/ROUTES.md`): file, route, start_s.
const ROUTES: [(&str, &[&str], Option<f64>); 11] = [
    ("odr_smoke_straight_500m.xodr", &["1:-1"], None),
    ("odr_smoke_curve_r100.xodr", &["0:-1"], None),
    ("odr_clothoid_curves_r100_r200.xodr", &["1:-1"], None),
    ("odr_corner90_r5.xodr", &["0:-1"], None),
    (
        "odr_urban_junction_fabriksgatan.xodr",
        &["0:1", "8", "1"],
        None,
    ),
    ("odr_uturn_culdesac.xodr", &["1:-1", "3:-1", "1:1"], None),
    ("odr_hairpins_r10_loop.xodr", &["1:-1"], None),
    (
        "odr_roundabout_two_lane_r20.xodr",
        &["114:1", "100", "119", "103", "101", "105", "117"],
        Some(40.0),
    ),
    (
        "odr_roundabout_compact_roadrunner.xodr",
        &[
            "0:-1", "17", "9", "10", "52", "11", "3", "85", "4", "5", "32", "7",
        ],
        None,
    ),
    (
        "odr_carla_town07_rural_narrow.xodr",
        &["60:-1", "445", "61"],
        None,
    ),
    (
        "odr_poly3_border_kopplerstrasse.xodr",
        &["24000000009:-1"],
        None,
    ),
];

fn real_scenario(
    dir: &std::path::Path,
    file: &str,
    route: &[&str],
    start_s: Option<f64>,
) -> Scenario {
    let mut sc = xodr_scenario(&dir.join(file).display().to_string(), route);
    sc.road.start_s = start_s;
    sc
}

/// Every file loads, every route builds, and its reference line is continuous, passes
/// through the route's samples and gives a valid problem (with clipped inner widths where
/// `edges = "road"` needs them).
#[test]
fn every_real_file_gives_a_road() {
    let Some(dir) = data_dir() else {
        return;
    };
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "xodr") {
            tractrix_opendrive::parse_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert_eq!(n, 11, "eleven .xodr files");
    for (file, route, start_s) in ROUTES {
        for edges in ["carriageway", "road"] {
            let mut sc = real_scenario(&dir, file, route, start_s);
            sc.road.edges = Some(edges.into());
            let x = sc.xodr_road().unwrap_or_else(|e| panic!("{file}: {e}"));
            let rr = &x.fit;
            assert_continuous(rr);
            assert!(
                rr.max_end_position_error < 1e-8,
                "{file}: {}",
                rr.max_end_position_error
            );
            assert!(
                rr.max_end_heading_error < 1e-8,
                "{file}: {}",
                rr.max_end_heading_error
            );
            assert!(rr.max_fit_error < 1.1e-3, "{file}: {}", rr.max_fit_error);
            // Smoothing moves the line by at most half the largest step (7.5 cm in the
            // two-lane roundabout) or a few cm at the tapering lane of the compact one.
            assert!(rr.max_offset < 0.06, "{file}: {}", rr.max_offset);
            // The steps removed from the arc length are short.
            assert!((rr.road.length() - x.route.length()).abs() < 0.2, "{file}");
            for j in 0..=500 {
                let s = rr.road.length() * j as f64 / 500.0;
                let k = rr.road.line.kappa(s);
                let inner = if k > 0.0 {
                    rr.road.left_width(s)
                } else {
                    rr.road.right_width(s)
                };
                assert!(k.abs() * inner < 1.0, "{file} {edges}: s {s}");
            }
            sc.problem()
                .unwrap_or_else(|e| panic!("{file} {edges}: {e}"));
        }
    }
}

/// A short stretch of every file is planned: verified optimal where the drivable area is
/// wide enough (straight starts with `edges = "road"`).
#[test]
fn every_real_file_plans_a_short_stretch() {
    let Some(dir) = data_dir() else {
        return;
    };
    for (file, route, start_s) in ROUTES {
        let mut sc = real_scenario(&dir, file, route, start_s);
        sc.road.edges = Some("road".into());
        sc.road.length = Some(25.0);
        sc.planner.ds = 0.5;
        let problem = sc.problem().unwrap_or_else(|e| panic!("{file}: {e}"));
        let out = pipeline::run(&problem, &Settings::default());
        println!(
            "{file}: {} verified {} max left {:.2} right {:.2}, {:.2} s",
            out.checked.status,
            out.checked.verified,
            out.metrics.max_left,
            out.metrics.max_right,
            out.checked.solution.solve_time_s
        );
        assert_eq!(
            out.checked.status,
            PlanStatus::Optimal,
            "{file}: {:?}",
            out.checked.diagnosis
        );
        assert!(out.checked.verified, "{file}");
    }
}

// ---- the command line ----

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
fn cli_xodr_info_svg_route_and_plan() {
    let dir = scratch("cli");
    let net = dir.join("net.xodr");
    std::fs::write(&net, straight_network()).unwrap();
    let n = net.display().to_string();
    let (code, out, err) = tractrix(&["xodr", "info", &n]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("roads: 2") && out.contains("road A") && out.contains("length 120"),
        "{out}"
    );
    let svg = dir.join("net.svg");
    let (code, _, err) = tractrix(&["xodr", "svg", &n, "--out", &svg.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") || text.starts_with("<?xml"));
    assert!(
        text.contains(">A<") && text.trim_end().ends_with("</svg>"),
        "road ids drawn"
    );
    let (code, out, err) = tractrix(&["xodr", "route", &n, "--route", "A:1", "--edges", "road"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("length 120.000 m") && out.contains("bwd"),
        "{out}"
    );
    let o = dir.join("plan");
    let (code, out, err) = tractrix(&[
        "plan",
        "--xodr",
        &n,
        "--route",
        "A:-1",
        "--length",
        "50",
        "--ds",
        "0.25",
        "--preset",
        "cebon-17m",
        "--out",
        &o.display().to_string(),
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("status optimal, verified"), "{out}");
    let report = std::fs::read_to_string(o.join("report.json")).unwrap();
    assert!(
        report.contains("\"k\": 0.4"),
        "cebon-17m plans with K = 0.40: {report}"
    );
    // Errors name the element and attribute, or the route element.
    let bad = dir.join("bad.xodr");
    std::fs::write(
        &bad,
        straight_network().replacen(r#" length="120">"#, ">", 1),
    )
    .unwrap();
    let (code, _, err) = tractrix(&["xodr", "info", &bad.display().to_string()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("<geometry>") && err.contains("'length'"),
        "{err}"
    );
    let (code, _, err) = tractrix(&[
        "plan",
        "--xodr",
        &n,
        "--route",
        "A:-1,C",
        "--out",
        &o.display().to_string(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("road.route") && err.contains("'A'"), "{err}");
    let (code, _, err) = tractrix(&["plan", "--builtin", "paper-uturn", "--edges", "road"]);
    assert_eq!(code, 1);
    assert!(err.contains("--edges"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 90-degree left turn of radius 25 m in a 3.5 m lane is too narrow for the 17 m
/// semitrailer: the plan is diagnosed, and a lane widened on each side by the diagnosed
/// amount (plus a little) is planned and verified.
#[test]
fn too_narrow_lane_is_diagnosed_and_the_widened_lane_fits() {
    let dir = scratch("narrow");
    let geo = format!(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="25"><line/></geometry>
<geometry s="25" x="25" y="0" hdg="0" length="{q}"><arc curvature="0.04"/></geometry>
<geometry s="{s2}" x="50" y="25" hdg="{h}" length="25"><line/></geometry>"#,
        q = 25.0 * FRAC_PI_2,
        s2 = 25.0 + 25.0 * FRAC_PI_2,
        h = FRAC_PI_2
    );
    let len = 50.0 + 25.0 * FRAC_PI_2;
    let plan = |w: f64| {
        let net = dir.join(format!("turn{w:.3}.xodr"));
        std::fs::write(
            &net,
            doc(&road(
                "1",
                len,
                &geo,
                &[("driving", w)],
                &[("driving", w)],
                "",
            )),
        )
        .unwrap();
        let mut sc = xodr_scenario(&net.display().to_string(), &["1:-1"]);
        sc.vehicle.preset = Some("cebon-17m".into());
        sc.planner.k = 0.40;
        sc.planner.ds = 0.5;
        sc.road.edges = Some("lane".into());
        let problem = sc.problem().unwrap();
        pipeline::run(&problem, &Settings::default())
    };
    let narrow = plan(3.5);
    assert_ne!(narrow.checked.status, PlanStatus::Optimal);
    assert!(!narrow.checked.verified);
    let need = narrow
        .checked
        .diagnosis
        .iter()
        .filter(|d| d.constraint.starts_with("road_"))
        .map(|d| d.violation)
        .fold(0.0, f64::max);
    println!(
        "narrow: {} {:?}",
        narrow.checked.status, narrow.checked.diagnosis
    );
    assert!(
        need > 0.1,
        "the swept path exceeds the lane: {:?}",
        narrow.checked.diagnosis
    );
    let wide = plan(3.5 + 2.0 * (need + 0.1));
    assert_eq!(
        wide.checked.status,
        PlanStatus::Optimal,
        "{:?}",
        wide.checked.diagnosis
    );
    assert!(wide.checked.verified);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A second lane starts at a lane section: the carriageway's right width steps from 1.75 to
/// 5.25 m. The width becomes a ramp of slope 1 inside the new area, every width stays
/// Lipschitz (which the independent check relies on), and the plan verifies.
#[test]
fn width_step_becomes_a_ramp_and_the_plan_verifies() {
    let dir = scratch("ramp");
    let sec = |s: f64, right: &str| {
        format!(
            r#"<laneSection s="{s}"><center><lane id="0" type="none"/></center><right>{right}</right></laneSection>"#
        )
    };
    let l1 = lane(
        -1,
        "driving",
        &width(3.5),
        r#"<predecessor id="-1"/><successor id="-1"/>"#,
    );
    let l2 = lane(-2, "driving", &width(3.5), "");
    let xml = doc(&format!(
        r#"<road id="A" length="120" junction="-1"><planView><geometry s="0" x="0" y="0" hdg="0" length="120"><line/></geometry></planView>
<lanes>{}{}</lanes></road>"#,
        sec(0.0, &l1),
        sec(60.0, &format!("{l1}{l2}"))
    ));
    let net = dir.join("ramp.xodr");
    std::fs::write(&net, xml).unwrap();
    let mut sc = xodr_scenario(&net.display().to_string(), &["A:-1"]);
    sc.vehicle.preset = Some("cebon-17m".into());
    sc.planner.k = 0.40;
    let x = sc.xodr_road().unwrap();
    let r = &x.fit.road;
    assert_eq!(x.fit.ramped.len(), 1, "{:?}", x.fit.ramped);
    assert_eq!(x.fit.ramped[0].side, EdgeSide::Right);
    assert!(
        (x.fit.ramped[0].max_cut - 3.5).abs() < 0.3,
        "{:?}",
        x.fit.ramped
    );
    for j in 0..1200 {
        let s = j as f64 * 0.1;
        let (a, b) = (r.right_width(s), r.right_width(s + 0.1));
        assert!(
            (b - a).abs() <= 0.1 * (1.0 + 1e-9),
            "slope at s {s}: {a} -> {b}"
        );
        // never wider than the file's drivable area
        let want = if s + 0.1 < 60.0 { 1.75 } else { 5.25 };
        assert!(
            b <= want + 1e-9 && (s + 0.1 < 63.6 || (b - want).abs() < 1e-9),
            "s {s}: {b}"
        );
        assert!((r.left_width(s) - 1.75).abs() < 1e-9);
    }
    let problem = sc.problem().unwrap();
    let out = pipeline::run(&problem, &Settings::default());
    assert_eq!(
        out.checked.status,
        PlanStatus::Optimal,
        "{:?}",
        out.checked.diagnosis
    );
    assert!(out.checked.verified, "{:?}", out.checked.check.summary());
    let _ = std::fs::remove_dir_all(&dir);
}
