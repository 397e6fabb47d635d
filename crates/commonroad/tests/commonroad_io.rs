//! Cross-check against commonroad-io, the CommonRoad project's own reader: the lanelets'
//! centre, left and right vertices and the static obstacles' shapes at their initial pose
//! read by this crate equal commonroad-io's, for the project's three files.
//!
//! commonroad-io is a Python package, used here only as an independent reader. The
//! interpreter is `$TRACTRIX_PYTHON`, else `.ci/venv/bin/python` (where `.ci/run` installs
//! commonroad-io), else `python3`; when none of them can import commonroad-io the test
//! says so and skips.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::{real_file, FILES};

use serde_json::Value;
use tractrix_commonroad::{parse_file, Point, Shape};

fn python() -> Option<String> {
    let ci = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../.ci/venv/bin/python"
    ));
    let candidates: Vec<String> = std::env::var("TRACTRIX_PYTHON")
        .ok()
        .into_iter()
        .chain(ci.is_file().then(|| ci.display().to_string()))
        .chain(Some("python3".to_string()))
        .collect();
    let mut tried = Vec::new();
    for py in candidates {
        match Command::new(&py)
            .args(["-c", "import commonroad.common.file_reader"])
            .output()
        {
            Ok(o) if o.status.success() => return Some(py),
            Ok(o) => tried.push(format!(
                "{py}: {}",
                String::from_utf8_lossy(&o.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )),
            Err(e) => tried.push(format!("{py}: {e}")),
        }
    }
    eprintln!(
        "SKIP commonroad-io cross-check: no Python with commonroad-io ({}); `bash .ci/run` installs it into .ci/venv",
        tried.join("; ")
    );
    None
}

/// The number at `v` (panics with the value when it is none: a dump in a form not expected).
fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn array(v: &Value) -> &[Value] {
    v.as_array()
        .map(Vec::as_slice)
        .unwrap_or_else(|| panic!("not an array: {v}"))
}

fn close(a: Point, b: &Value) -> bool {
    let (x, y) = (num(&b[0]), num(&b[1]));
    (a[0] - x).abs() <= 1e-9 && (a[1] - y).abs() <= 1e-9
}

/// The same polygon up to where the ring starts, a closing vertex and orientation.
fn same_ring(ours: &[Point], theirs: &[Value]) -> bool {
    let mut t: Vec<Point> = theirs.iter().map(|v| [num(&v[0]), num(&v[1])]).collect();
    if t.len() > 1 && t.first() == t.last() {
        t.pop();
    }
    if t.len() != ours.len() {
        return false;
    }
    let eq = |a: Point, b: Point| (a[0] - b[0]).abs() <= 1e-9 && (a[1] - b[1]).abs() <= 1e-9;
    let n = t.len();
    (0..n).any(|shift| {
        (0..n).all(|i| eq(ours[i], t[(i + shift) % n]))
            || (0..n).all(|i| eq(ours[i], t[(shift + n - i) % n]))
    })
}

/// A file with a circle and a rotated rectangle, the shapes the project's files lack.
/// (commonroad-io 2026 reads neither a rectangle's nor a circle's own `<center>` /
/// `<orientation>`, which the 2020a format has and this crate applies; the shapes here
/// leave them out, so both readers must agree.)
const SHAPES: &str = r#"<?xml version='1.0' encoding='UTF-8'?>
<commonRoad commonRoadVersion="2020a" benchmarkID="ZAM_Shapes-1_1_T-1" author="t" affiliation="t" source="t" date="2020-01-01" timeStepSize="0.1">
  <location><geoNameId>-999</geoNameId><gpsLatitude>999.0</gpsLatitude><gpsLongitude>999.0</gpsLongitude></location>
  <scenarioTags><urban/></scenarioTags>
  <lanelet id="1">
    <leftBound><point><x>0</x><y>2</y></point><point><x>20</x><y>2.5</y></point><point><x>50</x><y>3</y></point></leftBound>
    <rightBound><point><x>0</x><y>-2</y></point><point><x>20</x><y>-1.5</y></point><point><x>50</x><y>-1</y></point></rightBound>
    <laneletType>urban</laneletType>
  </lanelet>
  <staticObstacle id="2">
    <type>parkedVehicle</type>
    <shape><rectangle><length>4</length><width>2</width></rectangle></shape>
    <initialState><position><point><x>10</x><y>1</y></point></position><orientation><exact>0.7</exact></orientation><time><exact>0</exact></time></initialState>
  </staticObstacle>
  <staticObstacle id="3">
    <type>unknown</type>
    <shape><circle><radius>1.5</radius></circle></shape>
    <initialState><position><point><x>20</x><y>0.5</y></point></position><orientation><exact>1.0</exact></orientation><time><exact>0</exact></time></initialState>
  </staticObstacle>
</commonRoad>
"#;

#[test]
fn lanelets_and_obstacles_equal_commonroad_io() {
    let Some(py) = python() else {
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/commonroad_io_dump.py");
    let shapes =
        std::env::temp_dir().join(format!("tractrix-cr-shapes-{}.xml", std::process::id()));
    std::fs::write(&shapes, SHAPES).unwrap();
    let mut files: Vec<(String, PathBuf)> = vec![("shapes".into(), shapes)];
    for f in FILES {
        match real_file(f) {
            Some(p) => files.push((f.to_string(), p)),
            None => eprintln!("note: only the hand-made file is cross-checked"),
        }
    }
    for (f, path) in &files {
        let f = f.as_str();
        let out = Command::new(&py).arg(script).arg(path).output().unwrap();
        assert!(
            out.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
        let map = parse_file(path).unwrap();
        let lanelets = array(&theirs["lanelets"]);
        assert_eq!(lanelets.len(), map.lanelets.len(), "{f}");
        let mut vertices = 0;
        for l in lanelets {
            let id = num(&l["id"]) as i64;
            let ours = map
                .lanelet(id)
                .unwrap_or_else(|| panic!("{f}: lanelet {id}"));
            for (key, pts) in [
                ("centre", ours.centre()),
                ("left", ours.left.clone()),
                ("right", ours.right.clone()),
            ] {
                let t = array(&l[key]);
                assert_eq!(t.len(), pts.len(), "{f} lanelet {id} {key}");
                for (a, b) in pts.iter().zip(t) {
                    assert!(close(*a, b), "{f} lanelet {id} {key}: {a:?} vs {b:?}");
                    vertices += 1;
                }
            }
        }
        let obstacles = array(&theirs["static_obstacles"]);
        assert_eq!(obstacles.len(), map.static_obstacles.len(), "{f}");
        for o in obstacles {
            let id = num(&o["id"]) as i64;
            let ours = map.static_obstacles.iter().find(|x| x.id == id).unwrap();
            let occ = ours.occupancy();
            let outlines = occ.outlines();
            let shapes = array(&o["shapes"]);
            assert_eq!(shapes.len(), outlines.len(), "{f} obstacle {id}");
            if let Shape::Circle { radius, center } = occ {
                let s = &shapes[0];
                assert!(
                    (num(&s["radius"]) - radius).abs() < 1e-12,
                    "{f} obstacle {id}"
                );
                assert!(close(center, &s["center"]), "{f} obstacle {id} centre");
                continue;
            }
            for (outline, s) in outlines.iter().zip(shapes) {
                assert!(
                    same_ring(outline, array(&s["vertices"])),
                    "{f} obstacle {id}: {outline:?} vs {:?}",
                    &s["vertices"]
                );
            }
            if let Shape::Rectangle {
                length,
                width,
                center,
                orientation,
            } = occ
            {
                let s = &shapes[0];
                assert!((num(&s["length"]) - length).abs() < 1e-12);
                assert!((num(&s["width"]) - width).abs() < 1e-12);
                assert!(close(center, &s["center"]), "{f} obstacle {id} centre");
                assert!((num(&s["orientation"]) - orientation).abs() < 1e-12);
            }
        }
        let ids: Vec<i64> = array(&theirs["dynamic_obstacles"])
            .iter()
            .map(|v| num(v) as i64)
            .collect();
        assert_eq!(
            ids,
            map.dynamic_obstacles
                .iter()
                .map(|o| o.id)
                .collect::<Vec<_>>()
        );
        for p in array(&theirs["planning_problems"]) {
            let id = num(&p["id"]) as i64;
            let ours = map.planning_problems.iter().find(|x| x.id == id).unwrap();
            assert!(
                close(ours.initial.pose.position, &p["position"]),
                "{f} problem {id}"
            );
            assert!((ours.initial.pose.orientation - num(&p["orientation"])).abs() < 1e-12);
        }
        eprintln!(
            "{f}: {vertices} lanelet vertices and {} static obstacles equal commonroad-io's",
            obstacles.len()
        );
    }
}
