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

fn close(a: Point, b: &serde_like::Value) -> bool {
    let (x, y) = (b.index(0).num(), b.index(1).num());
    (a[0] - x).abs() <= 1e-9 && (a[1] - y).abs() <= 1e-9
}

/// The same polygon up to where the ring starts, a closing vertex and orientation.
fn same_ring(ours: &[Point], theirs: &[serde_like::Value]) -> bool {
    let mut t: Vec<Point> = theirs
        .iter()
        .map(|v| [v.index(0).num(), v.index(1).num()])
        .collect();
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
        let theirs = serde_like::parse(&String::from_utf8_lossy(&out.stdout));
        let map = parse_file(path).unwrap();
        let lanelets = theirs.get("lanelets").array();
        assert_eq!(lanelets.len(), map.lanelets.len(), "{f}");
        let mut vertices = 0;
        for l in lanelets {
            let id = l.get("id").num() as i64;
            let ours = map
                .lanelet(id)
                .unwrap_or_else(|| panic!("{f}: lanelet {id}"));
            for (key, pts) in [
                ("centre", ours.centre()),
                ("left", ours.left.clone()),
                ("right", ours.right.clone()),
            ] {
                let t = l.get(key).array();
                assert_eq!(t.len(), pts.len(), "{f} lanelet {id} {key}");
                for (a, b) in pts.iter().zip(t) {
                    assert!(close(*a, b), "{f} lanelet {id} {key}: {a:?} vs {b:?}");
                    vertices += 1;
                }
            }
        }
        let obstacles = theirs.get("static_obstacles").array();
        assert_eq!(obstacles.len(), map.static_obstacles.len(), "{f}");
        for o in obstacles {
            let id = o.get("id").num() as i64;
            let ours = map.static_obstacles.iter().find(|x| x.id == id).unwrap();
            let occ = ours.occupancy();
            let outlines = occ.outlines();
            let shapes = o.get("shapes").array();
            assert_eq!(shapes.len(), outlines.len(), "{f} obstacle {id}");
            if let Shape::Circle { radius, center } = occ {
                let s = &shapes[0];
                assert!(
                    (s.get("radius").num() - radius).abs() < 1e-12,
                    "{f} obstacle {id}"
                );
                assert!(close(center, s.get("center")), "{f} obstacle {id} centre");
                continue;
            }
            for (outline, s) in outlines.iter().zip(shapes) {
                assert!(
                    same_ring(outline, s.get("vertices").array()),
                    "{f} obstacle {id}: {outline:?} vs {:?}",
                    s.get("vertices")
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
                assert!((s.get("length").num() - length).abs() < 1e-12);
                assert!((s.get("width").num() - width).abs() < 1e-12);
                assert!(close(center, s.get("center")), "{f} obstacle {id} centre");
                assert!((s.get("orientation").num() - orientation).abs() < 1e-12);
            }
        }
        let ids: Vec<i64> = theirs
            .get("dynamic_obstacles")
            .array()
            .iter()
            .map(|v| v.num() as i64)
            .collect();
        assert_eq!(
            ids,
            map.dynamic_obstacles
                .iter()
                .map(|o| o.id)
                .collect::<Vec<_>>()
        );
        for p in theirs.get("planning_problems").array() {
            let id = p.get("id").num() as i64;
            let ours = map.planning_problems.iter().find(|x| x.id == id).unwrap();
            assert!(
                close(ours.initial.pose.position, p.get("position")),
                "{f} problem {id}"
            );
            assert!((ours.initial.pose.orientation - p.get("orientation").num()).abs() < 1e-12);
        }
        eprintln!(
            "{f}: {vertices} lanelet vertices and {} static obstacles equal commonroad-io's",
            obstacles.len()
        );
    }
}

/// A minimal JSON reader for the dump (the crate has no JSON dependency).
mod serde_like {
    #[derive(Debug, Clone)]
    pub enum Value {
        Num(f64),
        Str(String),
        Arr(Vec<Value>),
        Obj(Vec<(String, Value)>),
        Null,
    }

    impl Value {
        pub fn get(&self, key: &str) -> &Value {
            match self {
                Value::Obj(v) => v
                    .iter()
                    .find(|(k, _)| k == key)
                    .map(|(_, v)| v)
                    .unwrap_or_else(|| panic!("no {key}")),
                _ => panic!("not an object"),
            }
        }
        pub fn array(&self) -> &[Value] {
            match self {
                Value::Arr(v) => v,
                _ => panic!("not an array: {self:?}"),
            }
        }
        pub fn index(&self, i: usize) -> &Value {
            &self.array()[i]
        }
        pub fn num(&self) -> f64 {
            match self {
                Value::Num(x) => *x,
                _ => panic!("not a number: {self:?}"),
            }
        }
    }

    pub fn parse(s: &str) -> Value {
        let b = s.as_bytes();
        let mut i = 0;
        let v = value(b, &mut i);
        v
    }

    fn ws(b: &[u8], i: &mut usize) {
        while *i < b.len() && (b[*i] as char).is_whitespace() {
            *i += 1;
        }
    }

    fn value(b: &[u8], i: &mut usize) -> Value {
        ws(b, i);
        match b[*i] {
            b'{' => {
                *i += 1;
                let mut out = Vec::new();
                loop {
                    ws(b, i);
                    if b[*i] == b'}' {
                        *i += 1;
                        return Value::Obj(out);
                    }
                    let Value::Str(k) = value(b, i) else {
                        panic!("key")
                    };
                    ws(b, i);
                    *i += 1; // ':'
                    let v = value(b, i);
                    out.push((k, v));
                    ws(b, i);
                    if b[*i] == b',' {
                        *i += 1;
                    }
                }
            }
            b'[' => {
                *i += 1;
                let mut out = Vec::new();
                loop {
                    ws(b, i);
                    if b[*i] == b']' {
                        *i += 1;
                        return Value::Arr(out);
                    }
                    out.push(value(b, i));
                    ws(b, i);
                    if b[*i] == b',' {
                        *i += 1;
                    }
                }
            }
            b'"' => {
                *i += 1;
                let start = *i;
                while b[*i] != b'"' {
                    *i += 1;
                }
                *i += 1;
                Value::Str(String::from_utf8_lossy(&b[start..*i - 1]).into_owned())
            }
            b'n' => {
                *i += 4;
                Value::Null
            }
            _ => {
                let start = *i;
                while *i < b.len()
                    && matches!(b[*i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
                {
                    *i += 1;
                }
                Value::Num(std::str::from_utf8(&b[start..*i]).unwrap().parse().unwrap())
            }
        }
    }
}
