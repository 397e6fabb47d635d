//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The three CommonRoad files of the project's road data.
pub const FILES: [&str; 3] = [
    "cr_smoke_straight_static_obstacle.xml",
    "cr_truck_loading_bay_static_obstacles.xml",
    "cr_urban_sharp_corners_starnberg.xml",
];

/// One real file by name, `None` (with a note) when absent.
pub fn real_file(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/roads"
    ))
    .join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} not found, skipping", p.display());
        None
    }
}

/// A document with the given elements inside `<commonRoad>`.
pub fn doc(body: &str) -> String {
    format!(
        "<?xml version='1.0' encoding='UTF-8'?>\n<commonRoad commonRoadVersion=\"2020a\" benchmarkID=\"T\">\n{body}\n</commonRoad>\n"
    )
}

/// A straight lanelet along x from `x0` to `x1` between y = `y0` and `y0 + w`.
pub fn straight_lanelet(id: i64, x0: f64, x1: f64, y0: f64, w: f64, extra: &str) -> String {
    format!(
        "<lanelet id=\"{id}\">\n<leftBound><point><x>{x0}</x><y>{yl}</y></point><point><x>{x1}</x><y>{yl}</y></point></leftBound>\n<rightBound><point><x>{x0}</x><y>{y0}</y></point><point><x>{x1}</x><y>{y0}</y></point></rightBound>\n{extra}\n</lanelet>",
        yl = y0 + w
    )
}
