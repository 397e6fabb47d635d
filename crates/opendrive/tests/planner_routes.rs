//! The routes the planner uses (documented in ROUTES.md), built from the
//! real files: lengths and minimum lane-centre radii are pinned here.

mod common;

use common::{check_route, real_file};
use tractrix_opendrive::{build_route, parse_file, LaneRef, RouteLine, RouteOptions, RouteSpec};

fn build(file: &str, spec: RouteSpec, opts: RouteOptions) -> Option<RouteLine> {
    let path = real_file(file)?;
    let net = parse_file(path).unwrap();
    let line = build_route(&net, &spec, &opts).unwrap_or_else(|e| panic!("{file}: {e}"));
    let rc = check_route(&net, &line, opts.step, file);
    println!(
        "{file}: roads {:?}, lanes {:?}, length {:.2} m, min radius {:.2} m, end {:?}, joint gap {:.3} m, kinks {}",
        line.road_ids(),
        line.legs.iter().map(|l| l.lanes.clone()).collect::<Vec<_>>(),
        line.length(),
        line.min_radius(),
        line.end,
        line.max_joint_gap,
        rc.kinks
    );
    Some(line)
}

fn roads(start: (&str, i32), rest: &[&str]) -> RouteSpec {
    RouteSpec::Roads {
        start: LaneRef::new(start.0, start.1),
        roads: rest.iter().map(|s| s.to_string()).collect(),
    }
}

fn lanes(v: &[(&str, i32)]) -> RouteSpec {
    RouteSpec::Lanes(v.iter().map(|(r, l)| LaneRef::new(*r, *l)).collect())
}

fn close(v: f64, want: f64, tol: f64, what: &str) {
    assert!((v - want).abs() <= tol, "{what}: {v} vs {want}");
}

/// Two-lane roundabout: entry from loop road 114 (outer lane, 40 m before the
/// junction), entry turn 100, ring 119 / 103 / 101 in the outer ring lane,
/// exit turn 105, then 40 m of road 117.
#[test]
fn roundabout_entry_ring_exit() {
    let opts = RouteOptions {
        start_s: Some(40.0),
        ..Default::default()
    };
    let spec = roads(("114", 1), &["100", "119", "103", "101", "105", "117"]);
    let Some(full) = build("odr_roundabout_two_lane_r20.xodr", spec.clone(), opts) else {
        return;
    };
    let exit_end = full
        .legs
        .iter()
        .find(|l| l.road_id == "117")
        .unwrap()
        .route_s_start;
    let opts = RouteOptions {
        max_length: Some(exit_end + 40.0),
        ..opts
    };
    let line = build("odr_roundabout_two_lane_r20.xodr", spec, opts).unwrap();
    assert_eq!(
        line.road_ids(),
        vec!["114", "100", "119", "103", "101", "105", "117"]
    );
    let lanes: Vec<i32> = line.legs.iter().map(|l| l.lanes[0]).collect();
    assert_eq!(lanes, vec![1, -2, -2, -2, -2, -1, -2]);
    close(line.length(), 170.72, 0.05, "length");
    close(
        line.min_radius(),
        10.53,
        0.01,
        "min radius (entry turn, outer lane)",
    );
    // ring part: outer ring lane centre radius 25.5 m
    let ring: Vec<_> = line.samples.iter().filter(|p| p.road_id == "103").collect();
    close(
        1.0 / ring[ring.len() / 2].curvature,
        25.4,
        0.01,
        "ring radius (road 103 lane -2 is 3.5 m wide)",
    );
    // The exit turn is a right turn of lane-centre radius 13.2 m.
    let exit: Vec<_> = line.samples.iter().filter(|p| p.road_id == "105").collect();
    let kmin = exit
        .iter()
        .map(|p| p.curvature)
        .fold(f64::INFINITY, f64::min);
    close(-1.0 / kmin, 13.175, 0.01, "exit radius");
}

/// Cul-de-sac: road 1 lane -1 into the one-way loop road 3 and back out on
/// road 1 lane 1.
#[test]
fn culdesac_u_turn() {
    let spec = lanes(&[("1", -1), ("3", -1), ("1", 1)]);
    let Some(line) = build("odr_uturn_culdesac.xodr", spec, RouteOptions::default()) else {
        return;
    };
    close(line.length(), 318.75, 0.05, "length");
    close(line.min_radius(), 13.97, 0.01, "min radius");
    let first = &line.samples[0];
    let last = line.samples.last().unwrap();
    // a full U-turn: back where we started, heading reversed
    close(
        (last.heading - first.heading).abs(),
        std::f64::consts::PI,
        0.02,
        "U-turn",
    );
    // Follow finds the same route.
    let follow = build(
        "odr_uturn_culdesac.xodr",
        RouteSpec::Follow(LaneRef::new("1", -1)),
        RouteOptions::default(),
    )
    .unwrap();
    assert_eq!(follow.road_ids(), vec!["1", "3", "1"]);
    close(follow.length(), line.length(), 1e-9, "follow");
}

/// Clothoid S-curves: the whole road in each direction.
#[test]
fn clothoid_curves() {
    for (lane, len, r) in [(-1, 1150.18, 98.47), (1, 1158.62, 101.54)] {
        let Some(line) = build(
            "odr_clothoid_curves_r100_r200.xodr",
            RouteSpec::Follow(LaneRef::new("1", lane)),
            RouteOptions::default(),
        ) else {
            return;
        };
        close(line.length(), len, 0.05, "length");
        close(line.min_radius(), r, 0.01, "min radius");
    }
}

/// Town07 road 60, a sharp rural corner: lane 1 is the inside (R 4.5 m),
/// lane -1 the outside (R 7.7 m) continuing over connector 445 to road 61.
#[test]
fn town07_sharp_corner() {
    let Some(inner) = build(
        "odr_carla_town07_rural_narrow.xodr",
        RouteSpec::Follow(LaneRef::new("60", 1)),
        RouteOptions::default(),
    ) else {
        return;
    };
    assert_eq!(inner.road_ids(), vec!["60"]);
    close(inner.length(), 60.96, 0.05, "inner length");
    close(inner.min_radius(), 4.51, 0.01, "inner min radius");
    let outer = build(
        "odr_carla_town07_rural_narrow.xodr",
        roads(("60", -1), &["445", "61"]),
        RouteOptions::default(),
    )
    .unwrap();
    close(outer.length(), 133.07, 0.05, "outer length");
    close(outer.min_radius(), 7.71, 0.01, "outer min radius");
}

/// Compact RoadRunner roundabout: entry from road 0, three quarters of the
/// ring in lane -1 (the outer, counter-clockwise lane), exit over connector
/// 32 onto road 7 (entered at its end, driven backwards in lane 1).
#[test]
fn compact_roundabout_three_quarters() {
    let spec = roads(
        ("0", -1),
        &["17", "9", "10", "52", "11", "3", "85", "4", "5", "32", "7"],
    );
    let Some(line) = build(
        "odr_roundabout_compact_roadrunner.xodr",
        spec,
        RouteOptions::default(),
    ) else {
        return;
    };
    close(line.length(), 114.96, 0.05, "length");
    close(line.min_radius(), 4.78, 0.01, "min radius");
    assert!(!line.legs.last().unwrap().forward);
    let ring: Vec<_> = line.samples.iter().filter(|p| p.road_id == "52").collect();
    close(
        1.0 / ring[ring.len() / 2].curvature,
        8.9,
        0.01,
        "ring lane radius",
    );
}
