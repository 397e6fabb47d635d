//! Reference-line geometry against independent computations: clothoids by composite Simpson
//! quadrature written here, joint continuity, closed-form arcs, and the local projection on a
//! road that overlaps itself.

use std::f64::consts::PI;
use tractrix::road::{ReferenceLine, SegmentSpec};

/// Position along a clothoid by composite Simpson's rule with 20 000 panels.
fn simpson_clothoid(theta0: f64, k0: f64, k1: f64, len: f64, u: f64) -> (f64, f64) {
    let c = (k1 - k0) / len;
    let th = |v: f64| theta0 + k0 * v + 0.5 * c * v * v;
    let n = 20_000;
    let h = u / n as f64;
    let (mut x, mut y) = (0.0, 0.0);
    for j in 0..=n {
        let w = if j == 0 || j == n {
            1.0
        } else if j % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let t = th(j as f64 * h);
        x += w * t.cos();
        y += w * t.sin();
    }
    (x * h / 3.0, y * h / 3.0)
}

#[test]
fn clothoid_matches_independent_quadrature() {
    for &(k0, k1, len, theta0) in &[
        (0.0, 0.065, 10.0, 0.0),
        (0.02, -0.08, 37.5, 1.2),
        (-0.1, 0.1, 120.0, -2.0),
        // Near the largest turn per knot interval that the series evaluation takes, and far
        // beyond it (the per-node trigonometry).
        (0.45, 0.49, 20.0, 0.3),
        (0.3, 1.2, 6.0, 0.5),
    ] {
        let line = ReferenceLine::new(
            (3.0, -4.0),
            theta0,
            &[SegmentSpec::Clothoid {
                length: len,
                curvature_start: k0,
                curvature_end: k1,
            }],
        );
        for j in 0..=20 {
            let u = len * j as f64 / 20.0;
            let f = line.frame(u);
            let (dx, dy) = simpson_clothoid(theta0, k0, k1, len, u);
            let err = (f.x - 3.0 - dx).hypot(f.y + 4.0 - dy);
            assert!(
                err < 1e-9,
                "clothoid ({k0}, {k1}, {len}) at u = {u}: error {err}"
            );
            let th = theta0 + k0 * u + 0.5 * (k1 - k0) / len * u * u;
            assert!((f.theta - th).abs() < 1e-12);
            assert!((f.kappa - (k0 + (k1 - k0) * u / len)).abs() < 1e-12);
        }
    }
}

/// A line, a clothoid into a curve and an arc of that curve.
fn entry_into_a_curve() -> Vec<SegmentSpec> {
    vec![
        SegmentSpec::Line { length: 12.3 },
        SegmentSpec::Clothoid {
            length: 15.0,
            curvature_start: 0.0,
            curvature_end: 0.07,
        },
        SegmentSpec::Arc {
            length: 30.0,
            curvature: 0.07,
        },
    ]
}

#[test]
fn joints_are_continuous_to_1e9() {
    let specs: Vec<SegmentSpec> = entry_into_a_curve()
        .into_iter()
        .chain([
            SegmentSpec::Clothoid {
                length: 20.0,
                curvature_start: 0.07,
                curvature_end: -0.04,
            },
            SegmentSpec::Arc {
                length: 25.0,
                curvature: -0.04,
            },
            SegmentSpec::Line { length: 5.0 },
        ])
        .collect();
    let line = ReferenceLine::new((0.0, 0.0), 0.4, &specs);
    let mut s = 0.0;
    for spec in &specs[..specs.len() - 1] {
        s += spec.length();
        let a = line.frame(s - 1e-10);
        let b = line.frame(s);
        assert!(
            (a.x - b.x).hypot(a.y - b.y) < 1e-9,
            "position jump at s = {s}"
        );
        assert!((a.theta - b.theta).abs() < 1e-9, "heading jump at s = {s}");
    }
    assert!((line.length() - specs.iter().map(|s| s.length()).sum::<f64>()).abs() < 1e-12);
}

/// `frame_tangent` (lines and arcs without separate sines and cosines) agrees with `frame`
/// and its heading on every kind of piece, on the extensions and on an arc of 5 km radius.
#[test]
fn frame_tangent_matches_frame() {
    let mut specs = entry_into_a_curve();
    specs.extend([
        SegmentSpec::Arc {
            length: 40.0,
            curvature: -2e-4,
        },
        SegmentSpec::Arc {
            length: 25.0,
            curvature: -0.2,
        },
    ]);
    let line = ReferenceLine::new((310.0, -42.0), 2.9, &specs);
    let mut s = -5.0;
    while s < line.length() + 5.0 {
        let f = line.frame(s);
        let (g, t) = line.frame_tangent(s);
        assert!((f.x - g.x).hypot(f.y - g.y) < 1e-9, "position at s = {s}");
        assert!(
            (f.theta - g.theta).abs() < 1e-12 && f.kappa == g.kappa,
            "s = {s}"
        );
        let (sn, cs) = f.theta.sin_cos();
        assert!(
            (t[0] - cs).abs() < 1e-15 && (t[1] - sn).abs() < 1e-15,
            "tangent at s = {s}"
        );
        s += 0.37;
    }
}

#[test]
fn arcs_are_circles_and_ends_extend_as_tangents() {
    let r = 1.0 / 0.065;
    let line = ReferenceLine::new(
        (0.0, 0.0),
        0.0,
        &[
            SegmentSpec::Line { length: 10.0 },
            SegmentSpec::Arc {
                length: PI * r,
                curvature: 1.0 / r,
            },
        ],
    );
    for j in 0..=10 {
        let u = PI * r * j as f64 / 10.0;
        let f = line.frame(10.0 + u);
        assert!(((f.x - 10.0).hypot(f.y - r) - r).abs() < 1e-10);
        // The left normal points at the centre.
        let n = f.normal();
        let c = f.offset(r);
        assert!(
            (c[0] - 10.0).abs() < 1e-9 && (c[1] - r).abs() < 1e-9,
            "{n:?}"
        );
    }
    let before = line.frame(-5.0);
    assert!((before.x + 5.0).abs() < 1e-12 && before.y.abs() < 1e-12 && before.kappa == 0.0);
    let end = line.frame(line.length());
    let after = line.frame(line.length() + 3.0);
    assert!((after.x - (end.x - 3.0)).abs() < 1e-9 && (after.y - end.y).abs() < 1e-9);
}

#[test]
fn local_projection_follows_the_hint_on_a_self_overlapping_road() {
    // A 450-degree turn: the second pass lies on top of the first.
    let k = 0.056;
    let r = 1.0 / k;
    let line = ReferenceLine::new(
        (0.0, 0.0),
        0.0,
        &[
            SegmentSpec::Line { length: 50.0 },
            SegmentSpec::Arc {
                length: 2.5 * PI * r,
                curvature: k,
            },
            SegmentSpec::Line { length: 50.0 },
        ],
    );
    // A point 2 m left of the reference line a quarter turn into the arc, and the same
    // point seen from the second pass one full turn later.
    let s1 = 50.0 + 0.5 * PI * r;
    let s2 = s1 + 2.0 * PI * r;
    let p = line.frame(s1).offset(2.0);
    let q = line.frame(s2).offset(2.0);
    assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9);
    let a = line.project_local(p, s1 + 3.0, 12.0).expect("projects");
    let b = line.project_local(p, s2 - 3.0, 12.0).expect("projects");
    assert!((a.s - s1).abs() < 1e-9 && (a.e - 2.0).abs() < 1e-9);
    assert!((b.s - s2).abs() < 1e-9 && (b.e - 2.0).abs() < 1e-9);
    // A point inside the centre of curvature has no valid foot point on this arc.
    let centre = line.frame(s1).offset(r + 0.5);
    assert!(line.project_local(centre, s1, 12.0).is_none());
}

/// A projection onto a clothoid (Newton's method, which keeps the frame of its last step)
/// returns the frame of the line at the foot point's station and that frame's tangent, bit
/// for bit, and the station and offset the point was made from.
#[test]
fn clothoid_projection_returns_the_frame_at_its_foot_point() {
    let line = ReferenceLine::new((3.0, -2.0), 0.4, &entry_into_a_curve());
    let mut projected = 0;
    for j in 0..60 {
        let s = 12.6 + 0.24 * j as f64;
        for e in [-3.1, -0.7, 0.0, 1.3, 4.2] {
            let p = line.frame(s).offset(e);
            for hint in [s - 1.5, s + 0.8] {
                let pr = line.project_local(p, hint, 5.0).expect("projects");
                assert!(
                    (pr.s - s).abs() < 1e-9 && (pr.e - e).abs() < 1e-9,
                    "s {s}, e {e}"
                );
                assert_eq!(
                    pr.frame,
                    line.frame(pr.s),
                    "frame at s {s}, e {e}, hint {hint}"
                );
                let (sn, cs) = pr.frame.theta.sin_cos();
                assert_eq!(pr.tangent, [cs, sn]);
                projected += 1;
            }
        }
    }
    assert_eq!(projected, 600);
}

/// The station and offset alone (`station_offset`, which on arcs takes the offset from the
/// distance to the centre) agree with the full projection: the same station bit for bit, the
/// offset to round-off, and `None` exactly where it has none; checked on a line, a clothoid,
/// an arc, a 20 km arc (which takes the full projection's offset) and both tangent
/// extensions, against the offsets the points were made from.
#[test]
fn station_and_offset_alone_agree_with_the_projection() {
    let mut specs = entry_into_a_curve();
    specs.push(SegmentSpec::Arc {
        length: 40.0,
        curvature: 5e-5,
    });
    let line = ReferenceLine::new((3.0, -2.0), 0.4, &specs);
    let mut compared = 0;
    for j in 0..110 {
        let s = -6.0 + j as f64;
        for e in [-6.0, -1.2, 0.0, 0.9, 5.5, 13.0, 14.8] {
            let p = line.frame(s).offset(e);
            for hint in [s - 1.5, s + 0.8] {
                let full = line.project_local(p, hint, 5.0);
                let alone = line.station_offset(p, hint, 5.0);
                match (full, alone) {
                    (Some(pr), Some((so, eo))) => {
                        assert_eq!(pr.s, so, "s {s}, e {e}, hint {hint}");
                        assert!((pr.e - eo).abs() < 1e-12, "s {s}, e {e}: {} {eo}", pr.e);
                        if (pr.s - s).abs() < 1e-6 {
                            assert!((eo - e).abs() < 1e-9, "s {s}, e {e}: {eo}");
                        }
                        compared += 1;
                    }
                    (None, None) => {}
                    (a, b) => panic!("s {s}, e {e}, hint {hint}: {a:?} against {b:?}"),
                }
            }
        }
    }
    assert!(compared > 1400, "{compared}");
}
