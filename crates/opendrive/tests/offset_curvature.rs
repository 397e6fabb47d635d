//! The closed-form curvature of an offset curve against numerical estimates.

mod common;

use common::{angle_diff, doc};
use tractrix_opendrive::{
    build_route, offset_curve_curvature, parse_str, Edges, Geometry, GeometryKind, LaneRef,
    RouteOptions, RouteSpec,
};

#[test]
fn constant_offset_from_a_circle() {
    // Radius 20, offset 3 to the left (inside a left turn): radius 17.
    let k = offset_curve_curvature(0.05, 0.0, 3.0, 0.0, 0.0);
    assert!((k - 1.0 / 17.0).abs() < 1e-15);
    // 3 to the right: radius 23.
    let k = offset_curve_curvature(0.05, 0.0, -3.0, 0.0, 0.0);
    assert!((k - 1.0 / 23.0).abs() < 1e-15);
    // Straight reference, t = a s^2 / 2 gives the parabola's curvature a / (1 + (a s)^2)^1.5.
    let (a, s) = (0.1, 4.0);
    let k = offset_curve_curvature(0.0, 0.0, 0.5 * a * s * s, a * s, a);
    assert!((k - a / (1.0 + (a * s) * (a * s)).powf(1.5)).abs() < 1e-15);
}

/// Offset curve P(s) = r(s) + t(s) N(s) around a clothoid, with t, t', t''
/// analytic; its curvature from finite differences of the tangent angle
/// over arc length must match the formula.
#[test]
fn formula_matches_finite_differences_on_a_clothoid() {
    let g = Geometry::new(
        0.0,
        0.0,
        0.0,
        0.3,
        80.0,
        GeometryKind::Spiral {
            curv_start: -0.02,
            curv_end: 0.06,
        },
    );
    let t = |s: f64| 2.0 + 0.8 * (0.1 * s).sin() + 0.001 * s * s;
    let dt = |s: f64| 0.08 * (0.1 * s).cos() + 0.002 * s;
    let ddt = |s: f64| -0.008 * (0.1 * s).sin() + 0.002;
    let p = |s: f64| {
        let r = g.eval(s);
        (r.x - t(s) * r.hdg.sin(), r.y + t(s) * r.hdg.cos())
    };
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for i in 1..40 {
        let s = 2.0 * i as f64;
        let (p0, p1, p2, p3) = (
            p(s - 1.5 * h),
            p(s - 0.5 * h),
            p(s + 0.5 * h),
            p(s + 1.5 * h),
        );
        let th_a = (p1.1 - p0.1).atan2(p1.0 - p0.0);
        let th_b = (p3.1 - p2.1).atan2(p3.0 - p2.0);
        // arc length between the two chord midpoints
        let mid = |a: (f64, f64), b: (f64, f64)| (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        let (ma, mb) = (mid(p0, p1), mid(p2, p3));
        let dsig = (mb.0 - ma.0).hypot(mb.1 - ma.1);
        let numeric = angle_diff(th_b, th_a) / dsig;
        let r = g.eval(s);
        let exact = offset_curve_curvature(r.curvature, r.dcurvature, t(s), dt(s), ddt(s));
        worst = worst.max((numeric - exact).abs());
        assert!(
            (numeric - exact).abs() < 1e-5,
            "s={s}: numeric {numeric} vs formula {exact}"
        );
    }
    println!("worst |formula - finite difference| = {worst:.2e} 1/m");
}

/// Route samples on a road whose lane centre moves laterally (cubic lane
/// offset and widths) along a spiral: sample curvature against the
/// finite-difference turn rate of the sampled positions, in both directions.
#[test]
fn route_curvature_matches_sampled_positions() {
    let xml = doc(r#"<road id="1" length="60" junction="-1">
<planView><geometry s="0" x="0" y="0" hdg="0" length="60"><spiral curvStart="0.01" curvEnd="0.05"/></geometry></planView>
<lanes>
  <laneOffset s="0" a="0.2" b="0.01" c="0.001" d="-0.00002"/>
  <laneSection s="0">
    <left><lane id="1" type="driving"><width sOffset="0" a="3.0" b="0.02" c="0.0005" d="-0.00001"/></lane></left>
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="-0.01" c="0.0004" d="0"/></lane></right>
  </laneSection>
</lanes></road>"#);
    let net = parse_str(&xml).unwrap();
    for lane in [-1, 1] {
        let opts = RouteOptions {
            step: 0.02,
            edges: Edges::Lane,
            ..Default::default()
        };
        let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("1", lane)), &opts).unwrap();
        let sm = &line.samples;
        let mut worst: f64 = 0.0;
        for i in 2..sm.len() - 2 {
            let th_a = (sm[i].y - sm[i - 2].y).atan2(sm[i].x - sm[i - 2].x);
            let th_b = (sm[i + 2].y - sm[i].y).atan2(sm[i + 2].x - sm[i].x);
            let ds = 0.5 * (sm[i + 2].s - sm[i - 2].s);
            let numeric = angle_diff(th_b, th_a) / ds;
            worst = worst.max((numeric - sm[i].curvature).abs());
            // heading against the chord direction
            let chord = (sm[i + 1].y - sm[i - 1].y).atan2(sm[i + 1].x - sm[i - 1].x);
            assert!(angle_diff(sm[i].heading, chord).abs() < 1e-5);
        }
        println!("lane {lane}: worst |curvature - finite difference| = {worst:.2e} 1/m");
        assert!(worst < 1e-5, "lane {lane}: {worst}");
        // Left lane is driven backwards: the road turns left, so it turns right.
        let mid = &sm[sm.len() / 2];
        assert_eq!(
            mid.curvature > 0.0,
            lane < 0,
            "lane {lane}: {}",
            mid.curvature
        );
    }
}
