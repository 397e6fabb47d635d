//! The road sources as one design: `[road]` is validated into one `RoadSource` per kind
//! (pieces, OpenDRIVE, CommonRoad), a field of another source is an error naming it, every
//! scenario file of the repository loads through it unchanged, and only widths a user wrote
//! are checked against the vehicle before planning.

use std::path::PathBuf;

use tractrix::road::{ReferenceLine, SegmentSpec, Widths};
use tractrix::scenario::{builtin, builtin_names, RoadSource, Scenario};

fn road_error(road: &str) -> String {
    let sc = Scenario::from_toml(
        &format!("[vehicle]\npreset = \"scania-24m\"\n[road]\n{road}\n"),
        "t",
    )
    .unwrap();
    match sc.road.source() {
        Ok(_) => panic!("expected an error for {road}"),
        Err(e) => e.to_string(),
    }
}

const PIECES: &str =
    "left_width = 5.0\nright_width = 5.0\nsegments = [{ kind = \"line\", length = 50.0 }]";

#[test]
fn the_selecting_field_picks_the_source() {
    let sc = Scenario::from_toml(
        &format!("[vehicle]\npreset = \"scania-24m\"\n[road]\n{PIECES}\n"),
        "t",
    )
    .unwrap();
    assert!(matches!(sc.road.source().unwrap(), RoadSource::Segments(_)));
    let sc = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\nxodr = \"a.xodr\"\nroute = [\"1:-1\"]\nedges = \"road\"\n",
        "t",
    )
    .unwrap();
    let RoadSource::OpenDrive(x) = sc.road.source().unwrap() else {
        panic!("OpenDRIVE")
    };
    assert_eq!(x.file, "a.xodr");
    let sc = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\ncommonroad = \"a.xml\"\nlanelets = [3, 4]\nedges = \"road\"\nobstacles = \"none\"\n",
        "t",
    )
    .unwrap();
    let RoadSource::CommonRoad(c) = sc.road.source().unwrap() else {
        panic!("CommonRoad")
    };
    assert_eq!(
        (c.lanelets.clone(), c.use_static, c.edges.name()),
        (vec![3, 4], false, "road")
    );
}

#[test]
fn a_field_of_another_source_is_named() {
    for (road, start) in [
        (
            format!("{PIECES}\nlanelets = [1]"),
            "road.lanelets: is only used with road.commonroad",
        ),
        (
            format!("{PIECES}\nroute = [\"1:-1\"]"),
            "road.route: is only used with road.xodr",
        ),
        (
            format!("{PIECES}\nedges = \"lane\""),
            "road.edges: is only used with road.xodr",
        ),
        (
            format!("{PIECES}\nobstacles = \"none\""),
            "road.obstacles: is only used with road.commonroad",
        ),
        (
            "xodr = \"a.xodr\"\nroute = [\"1:-1\"]\nlanelets = [1]".to_string(),
            "road.lanelets: is only used with road.commonroad",
        ),
        (
            format!("xodr = \"a.xodr\"\nroute = [\"1:-1\"]\n{PIECES}"),
            "road.xodr: cannot be combined with road.left_width, road.right_width, road.segments",
        ),
        (
            "commonroad = \"a.xml\"\nlanelets = [1]\nroute = [\"1:-1\"]\nxodr = \"b.xodr\""
                .to_string(),
            "road.commonroad: cannot be combined with road.xodr, road.route",
        ),
        (
            "commonroad = \"a.xml\"\nlanelets = [1]\nheading = 0.5".to_string(),
            "road.commonroad: cannot be combined with road.heading",
        ),
        (
            "commonroad = \"a.xml\"".to_string(),
            "road.lanelets: missing",
        ),
        ("xodr = \"a.xodr\"".to_string(), "road.route: missing"),
        (
            "left_width = 5.0\nright_width = 5.0".to_string(),
            "road.segments: needs at least one segment",
        ),
    ] {
        let m = road_error(&road);
        assert!(m.starts_with(start), "{road}\n=> {m}");
    }
}

#[test]
fn a_road_of_pieces_is_the_chained_line() {
    let sc = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\nstart = [1.0, 2.0]\nheading = 0.3\nleft_width = 5.0\nright_width = 4.0\nsegments = [{ kind = \"arc\", length = 20.0, curvature = 0.05 }, { kind = \"line\", length = 10.0 }]\n",
        "t",
    )
    .unwrap();
    let road = sc.road().unwrap();
    let line = ReferenceLine::new(
        (1.0, 2.0),
        0.3,
        &[
            SegmentSpec::Arc {
                length: 20.0,
                curvature: 0.05,
            },
            SegmentSpec::Line { length: 10.0 },
        ],
    );
    for s in [0.0, 7.5, 20.0, 29.0] {
        assert_eq!(road.frame(s), line.frame(s));
    }
    assert_eq!(
        road.widths,
        Widths::Constant {
            left: 5.0,
            right: 4.0
        }
    );
    assert!(sc.road_notes().unwrap().is_empty());
}

#[test]
fn every_scenario_file_of_the_repository_loads() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/examples"));
    let data = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/roads"));
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let sc = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let source = sc
            .road
            .source()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !matches!(source, RoadSource::Segments(_)) && !data.is_dir() {
            eprintln!(
                "note: {} needs {}, skipping its road",
                path.display(),
                data.display()
            );
            continue;
        }
        sc.problem()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        loaded += 1;
    }
    assert!(loaded > 0);
    for name in builtin_names() {
        let sc = builtin(name).unwrap();
        let again = Scenario::from_toml(&sc.to_toml(), name).unwrap();
        assert_eq!(again, sc, "{name}");
        assert!(matches!(sc.road.source().unwrap(), RoadSource::Segments(_)));
    }
}

#[test]
fn only_written_widths_are_checked_against_the_vehicle() {
    let m = Scenario::from_toml(
        "[vehicle]\npreset = \"scania-24m\"\n[road]\nleft_width = 1.0\nright_width = 1.0\nsegments = [{ kind = \"line\", length = 50.0 }]\n",
        "t",
    )
    .unwrap()
    .problem()
    .unwrap_err()
    .to_string();
    assert!(m.starts_with("road.left_width + road.right_width:"), "{m}");
    // a CommonRoad lanelet that tapers to nothing (the loading bay's 1002): the file's
    // widths, no error before planning
    let f = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/roads/cr_truck_loading_bay_static_obstacles.xml"
    ));
    if !f.is_file() {
        eprintln!("note: {} not found, skipping", f.display());
        return;
    }
    let sc = Scenario::from_toml(
        &format!(
            "[vehicle]\npreset = \"scania-24m\"\n[road]\ncommonroad = \"{}\"\nlanelets = [1002]\n",
            f.display()
        ),
        "t",
    )
    .unwrap();
    let p = sc.problem().unwrap();
    let narrowest = (0..=100)
        .map(|j| {
            let s = p.road.length() * j as f64 / 100.0;
            p.road.left_width(s) + p.road.right_width(s)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(narrowest < 2.54, "{narrowest}");
}
