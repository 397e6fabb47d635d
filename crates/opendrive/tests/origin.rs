//! Large (UTM-sized) coordinates are shifted to a local origin.

mod common;

use common::{doc, simple_lanes};
use tractrix_opendrive::{
    build_route, parse_file, parse_str, parse_str_with, LaneRef, ParseOptions, RouteOptions,
    RouteSpec,
};

fn utm() -> String {
    doc(&format!(
        r#"<road id="1" length="100" junction="-1"><planView>
<geometry s="0" x="361849.69" y="5296910.76" hdg="4.9797061809334840" length="50"><line/></geometry>
<geometry s="50" x="361862.5021813148" y="5296862.430208262" hdg="4.9797061809334840" length="50"><arc curvature="0.02"/></geometry>
</planView>{}</road>"#,
        simple_lanes(3.0)
    ))
}

#[test]
fn first_geometry_start_becomes_the_origin() {
    let net = parse_str(&utm()).unwrap();
    assert_eq!(net.origin, (361849.69, 5296910.76));
    let g = &net.roads[0].geometries;
    assert_eq!((g[0].x, g[0].y), (0.0, 0.0));
    // Everything stays small.
    let p = net.roads[0].reference(100.0);
    assert!(p.x.abs() < 200.0 && p.y.abs() < 200.0, "{p:?}");
    let (fx, fy) = net.to_file_coords(p.x, p.y);
    assert!(fx > 3.6e5 && fy > 5.29e6);
    let (lx, ly) = net.to_local_coords(fx, fy);
    assert!((lx - p.x).abs() < 1e-9 && (ly - p.y).abs() < 1e-9);
    // Same curve in file coordinates (origin 0,0) agrees to f64 precision.
    let raw = parse_str_with(
        &utm(),
        &ParseOptions {
            origin: Some((0.0, 0.0)),
        },
    )
    .unwrap();
    let q = raw.roads[0].reference(100.0);
    assert!((q.x - fx).abs() < 1e-8 && (q.y - fy).abs() < 1e-8);
    // Routes are in the local frame too.
    let line = build_route(
        &net,
        &RouteSpec::Follow(LaneRef::new("1", -1)),
        &RouteOptions::default(),
    )
    .unwrap();
    assert!(line
        .samples
        .iter()
        .all(|p| p.x.abs() < 200.0 && p.y.abs() < 200.0));
}

#[test]
fn kopplerstrasse_is_local_and_keeps_its_georeference() {
    let Some(path) = common::real_file("odr_poly3_border_kopplerstrasse.xodr") else {
        return;
    };
    let net = parse_file(path).unwrap();
    assert!(net.origin.0 > 3.6e5 && net.origin.1 > 5.29e6);
    assert_eq!(net.header.geo_reference.as_deref(), Some("epsg:25833"));
    assert_eq!(net.header.name, "Digibus Koppl Strecke 1 - Testdatei 1");
    for g in &net.roads[0].geometries {
        assert!(g.x.abs() < 500.0 && g.y.abs() < 500.0);
    }
}
