//! Every real file loads, and routes on it build with sane samples.

mod common;

use common::{check_route, xodr_files};
use tractrix_opendrive::{
    build_route, parse_file, Edges, LaneRef, LaneType, RouteOptions, RouteSpec,
};

/// One documented route per file (see ROUTES.md).
fn route_for(file: &str) -> Option<RouteSpec> {
    let f = |r: &str, l: i32| Some(RouteSpec::Follow(LaneRef::new(r, l)));
    let roads = |r: &str, l: i32, rest: &[&str]| {
        Some(RouteSpec::Roads {
            start: LaneRef::new(r, l),
            roads: rest.iter().map(|s| s.to_string()).collect(),
        })
    };
    match file {
        "odr_carla_town07_rural_narrow.xodr" => f("60", -1),
        "odr_clothoid_curves_r100_r200.xodr" => f("1", -1),
        "odr_corner90_r5.xodr" => f("0", -1),
        "odr_hairpins_r10_loop.xodr" => f("1", -1),
        "odr_poly3_border_kopplerstrasse.xodr" => f("24000000009", -1),
        "odr_roundabout_compact_roadrunner.xodr" => roads("0", -1, &["17", "9", "10"]),
        "odr_roundabout_two_lane_r20.xodr" => {
            roads("114", 1, &["100", "119", "103", "101", "105", "117"])
        }
        "odr_smoke_curve_r100.xodr" => f("0", -1),
        "odr_smoke_straight_500m.xodr" => f("1", -1),
        "odr_urban_junction_fabriksgatan.xodr" => roads("0", 1, &["8", "1"]),
        "odr_uturn_culdesac.xodr" => f("1", -1),
        _ => None,
    }
}

#[test]
fn all_eleven_files_load_and_route() {
    let files = xodr_files();
    if files.is_empty() {
        return;
    }
    assert_eq!(files.len(), 11, "expected the 11 road files");
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let net = parse_file(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!net.roads.is_empty(), "{name}");
        let spec = route_for(&name).unwrap_or_else(|| panic!("no route listed for {name}"));
        for edges in [Edges::Lane, Edges::Carriageway, Edges::Road] {
            let opts = RouteOptions {
                edges,
                ..Default::default()
            };
            let line = build_route(&net, &spec, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
            let rc = check_route(&net, &line, opts.step, &name);
            if edges == Edges::Carriageway {
                println!(
                    "{name:40} roads {:?}: {:.1} m, min radius {:.2} m, {} samples, end {:?}, joint gap {:.1e} m, heading residual {:.1e}, joints {} (max heading jump {:.1e}), kinks {} (max {:.1e} rad)",
                    line.road_ids(),
                    line.length(),
                    line.min_radius(),
                    line.samples.len(),
                    line.end,
                    line.max_joint_gap,
                    rc.worst_heading_residual,
                    rc.joints,
                    rc.worst_joint_heading,
                    rc.kinks,
                    rc.worst_kink
                );
            }
        }
    }
}

/// Every driving lane of every road of every file, followed for up to 60 m.
#[test]
fn every_driving_lane_of_every_file_routes() {
    let files = xodr_files();
    let mut count = 0;
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let net = parse_file(path).unwrap();
        let mut file_count = 0;
        for road in &net.roads {
            let Some(sec) = road.sections.first() else {
                continue;
            };
            for lane in sec.left.iter().chain(sec.right.iter()) {
                if lane.lane_type != LaneType::Driving {
                    continue;
                }
                // Start where a vehicle in this lane enters the road.
                let forward = road.drives_forward(lane.id).unwrap();
                let entry = if forward { 0.0 } else { road.length };
                if road.lane_type_at(entry, lane.id).is_none() && !forward {
                    // lane exists only at the start of the road: start there
                    continue;
                }
                let opts = RouteOptions {
                    max_length: Some(60.0),
                    start_s: Some(entry),
                    step: 0.5,
                    ..Default::default()
                };
                let what = format!("{name} road {} lane {}", road.id, lane.id);
                let line = match build_route(
                    &net,
                    &RouteSpec::Follow(LaneRef::new(&road.id, lane.id)),
                    &opts,
                ) {
                    Ok(l) => l,
                    Err(e) => panic!("{what}: {e}"),
                };
                if line.samples.len() >= 2 {
                    check_route(&net, &line, opts.step, &what);
                    assert!(line.length() <= 60.0 + 1e-9);
                }
                file_count += 1;
            }
        }
        println!("{name:40} {file_count} driving-lane routes");
        count += file_count;
    }
    if !files.is_empty() {
        assert!(count > 400, "{count}");
    }
}
