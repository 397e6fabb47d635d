//! Spiral (clothoid) evaluation against independently computed Fresnel
//! integrals (power series in `common`).

mod common;

use common::{clothoid_fresnel, fresnel};
use tractrix_opendrive::{Geometry, GeometryKind};

fn spiral(x: f64, y: f64, h: f64, l: f64, k0: f64, k1: f64) -> Geometry {
    Geometry::new(
        0.0,
        x,
        y,
        h,
        l,
        GeometryKind::Spiral {
            curv_start: k0,
            curv_end: k1,
        },
    )
}

#[test]
fn fresnel_series_sanity() {
    // Known values: C(1) = 0.7798934003768228, S(1) = 0.4382591473903548.
    let (c, s) = fresnel(1.0);
    assert!((c - 0.779_893_400_376_822_8).abs() < 1e-14, "{c}");
    assert!((s - 0.438_259_147_390_354_8).abs() < 1e-14, "{s}");
    let (c, s) = fresnel(0.0);
    assert_eq!((c, s), (0.0, 0.0));
}

#[test]
fn spiral_from_zero_curvature_matches_fresnel_everywhere() {
    for &(l, k1, h0) in &[
        (50.0, 0.01, 0.0),
        (20.0, 0.1, 1.2),
        (80.0, -0.05, -2.5),
        (5.7, -0.059, 0.008),
    ] {
        let g = spiral(10.0, -4.0, h0, l, 0.0, k1);
        let c = k1 / l;
        for i in 0..=40 {
            let ds = l * i as f64 / 40.0;
            let p = g.eval(ds);
            let (dx, dy) = clothoid_fresnel(h0, 0.0, c, ds.max(1e-300));
            let err = (p.x - (10.0 + dx)).hypot(p.y - (-4.0 + dy));
            assert!(err < 1e-9, "L={l} k1={k1} ds={ds}: error {err:e} m");
            // heading h0 + c s^2 / 2 and linear curvature
            assert!((p.hdg - (h0 + 0.5 * c * ds * ds)).abs() < 1e-12);
            assert!((p.curvature - c * ds).abs() < 1e-12);
            assert!((p.dcurvature - c).abs() < 1e-15);
        }
        // Ends at heading k L / 2.
        assert!((g.end().hdg - (h0 + 0.5 * k1 * l)).abs() < 1e-12);
    }
}

#[test]
fn spiral_starting_at_nonzero_curvature_matches_fresnel() {
    for &(l, k0, k1) in &[
        (30.0, 0.02, 0.05),
        (25.0, 0.05, 0.02),
        (40.0, -0.03, 0.01),
        (12.0, 0.0809785185, 0.0),
        (60.0, 0.01, 0.03),
    ] {
        let h0 = 0.7;
        let g = spiral(0.0, 0.0, h0, l, k0, k1);
        let c = (k1 - k0) / l;
        for i in 1..=30 {
            let ds = l * i as f64 / 30.0;
            let p = g.eval(ds);
            let (x, y) = clothoid_fresnel(h0, k0, c, ds);
            let err = (p.x - x).hypot(p.y - y);
            assert!(err < 1e-9, "k0={k0} k1={k1} ds={ds}: error {err:e} m");
        }
        let e = g.end();
        assert!((e.hdg - (h0 + 0.5 * (k0 + k1) * l)).abs() < 1e-12);
        assert!((e.curvature - k1).abs() < 1e-12);
    }
}

#[test]
fn spiral_with_equal_curvatures_is_an_arc_and_zero_is_a_line() {
    let r = 25.0;
    let g = spiral(0.0, 0.0, 0.0, std::f64::consts::PI * r, 1.0 / r, 1.0 / r);
    let e = g.end();
    assert!(e.x.abs() < 1e-9 && (e.y - 2.0 * r).abs() < 1e-9, "{e:?}");
    let g = spiral(1.0, 2.0, 0.5, 10.0, 0.0, 0.0);
    let e = g.end();
    assert!((e.x - (1.0 + 10.0 * 0.5f64.cos())).abs() < 1e-12);
    assert!((e.y - (2.0 + 10.0 * 0.5f64.sin())).abs() < 1e-12);
}

#[test]
fn long_sharp_spiral_stays_accurate() {
    // 200 m from 0 to 0.2 1/m: turns by 20 rad (several loops).
    let (l, k1) = (200.0, 0.2);
    let g = spiral(0.0, 0.0, 0.0, l, 0.0, k1);
    let c = k1 / l;
    // Series is ill-conditioned for large arguments: compare with a very fine
    // composite Simpson integration instead.
    let n = 400_000;
    let h = l / n as f64;
    let (mut x, mut y) = (0.0, 0.0);
    for i in 0..=n {
        let s = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let th = 0.5 * c * s * s;
        x += w * th.cos();
        y += w * th.sin();
    }
    let (x, y) = (x * h / 3.0, y * h / 3.0);
    let e = g.end();
    assert!((e.x - x).hypot(e.y - y) < 1e-9, "{e:?} vs ({x}, {y})");
}
