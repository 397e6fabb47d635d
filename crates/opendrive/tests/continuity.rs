//! Continuity ground truth: each plan-view record states the start pose of
//! the next one, so the evaluated end pose of every geometry must match the
//! next record's start (1 mm, 1e-4 rad).

mod common;

use common::{angle_diff, clothoid_fresnel, doc, simple_lanes};
use tractrix_opendrive::{
    parse_file, parse_str, Geometry, GeometryKind, Network, DEGENERATE_LENGTH,
};

#[derive(Debug, Default, Clone, Copy)]
struct Worst {
    pos: f64,
    hdg: f64,
    pairs: usize,
    skipped: usize,
}

/// Worst end-to-start gaps over all consecutive geometry pairs.
fn worst_gaps(net: &Network) -> Worst {
    let mut w = Worst::default();
    for road in &net.roads {
        for pair in road.geometries.windows(2) {
            let (g, n) = (&pair[0], &pair[1]);
            let e = g.end();
            let d = (e.x - n.x).hypot(e.y - n.y);
            w.pos = w.pos.max(d);
            if g.length < DEGENERATE_LENGTH {
                // A point: its heading need not be the next record's.
                w.skipped += 1;
            } else {
                w.hdg = w.hdg.max(angle_diff(e.hdg, n.hdg).abs());
            }
            w.pairs += 1;
        }
    }
    w
}

/// Closed-form end pose of a line or arc record, computed here independently
/// of the library.
fn closed_form_end(g: &Geometry) -> Option<(f64, f64, f64)> {
    let (x, y, h, l) = (g.x, g.y, g.hdg, g.length);
    if l < DEGENERATE_LENGTH {
        return None;
    }
    match g.kind {
        GeometryKind::Line => Some((x + l * h.cos(), y + l * h.sin(), h)),
        GeometryKind::Arc { curvature: k } if k.abs() > 1e-9 => Some((
            x + ((h + k * l).sin() - h.sin()) / k,
            y - ((h + k * l).cos() - h.cos()) / k,
            h + k * l,
        )),
        _ => None,
    }
}

/// End point of a spiral record by the Fresnel power series, where that
/// series is well conditioned.
fn spiral_end_by_fresnel(g: &Geometry) -> Option<(f64, f64)> {
    let GeometryKind::Spiral {
        curv_start,
        curv_end,
    } = g.kind
    else {
        return None;
    };
    if g.length < DEGENERATE_LENGTH {
        return None;
    }
    let c = (curv_end - curv_start) / g.length;
    if c.abs() < 1e-12 {
        return None;
    }
    let scale = (std::f64::consts::PI / c.abs()).sqrt();
    let u0 = curv_start / c;
    if (u0 / scale).abs() > 2.5 || ((g.length + u0) / scale).abs() > 2.5 {
        return None;
    }
    let (dx, dy) = clothoid_fresnel(g.hdg, curv_start, c, g.length);
    Some((g.x + dx, g.y + dy))
}

/// Every file: gaps of numerically evaluated kinds (spiral, poly3,
/// paramPoly3) must be below 1 mm / 1e-4 rad. Lines and arcs are first
/// checked against their closed form (1e-9 m); their gaps are then the file's
/// own rounding, which reaches 1.01 mm / 1.06e-4 rad in Town07 (RoadRunner
/// export), so they are held to 2 mm / 2e-4 rad.
#[test]
fn every_real_file_is_continuous() {
    let files = common::xodr_files();
    if files.is_empty() {
        return;
    }
    let mut failures = Vec::new();
    for f in &files {
        let net = parse_file(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let w = worst_gaps(&net);
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let mut numeric = Worst::default();
        let mut fresnel_checked = 0;
        for road in &net.roads {
            for pair in road.geometries.windows(2) {
                let (g, n) = (&pair[0], &pair[1]);
                let e = g.end();
                let d = (e.x - n.x).hypot(e.y - n.y);
                let dh = if g.length < DEGENERATE_LENGTH {
                    0.0
                } else {
                    angle_diff(e.hdg, n.hdg).abs()
                };
                if let Some((cx, cy, ch)) = closed_form_end(g) {
                    let err = (e.x - cx).hypot(e.y - cy).max(angle_diff(e.hdg, ch).abs());
                    if err > 1e-9 {
                        failures.push(format!(
                            "{name} road {}: closed-form mismatch {err:e}",
                            road.id
                        ));
                    }
                    if d > 2e-3 || dh > 2e-4 {
                        failures.push(format!(
                            "{name} road {}: {} gap {d:e} m {dh:e} rad",
                            road.id,
                            g.kind.tag()
                        ));
                    }
                } else {
                    if let Some((ix, iy)) = spiral_end_by_fresnel(g) {
                        let err = (e.x - ix).hypot(e.y - iy);
                        if err > 1e-8 {
                            failures.push(format!(
                                "{name} road {}: spiral vs Fresnel {err:e}",
                                road.id
                            ));
                        }
                        fresnel_checked += 1;
                    }
                    numeric.pos = numeric.pos.max(d);
                    numeric.hdg = numeric.hdg.max(dh);
                    numeric.pairs += 1;
                    if d > 1e-3 || dh > 1e-4 {
                        failures.push(format!(
                            "{name} road {}: {} gap {d:e} m {dh:e} rad",
                            road.id,
                            g.kind.tag()
                        ));
                    }
                }
            }
        }
        println!(
            "{name:40} pairs {:4}  worst gap {:.3e} m {:.3e} rad ({} degenerate)  | spiral/poly/degenerate: {} pairs, worst {:.3e} m {:.3e} rad, {} spirals checked by Fresnel series",
            w.pairs, w.pos, w.hdg, w.skipped, numeric.pairs, numeric.pos, numeric.hdg, fresnel_checked
        );
    }
    assert!(failures.is_empty(), "discontinuities: {failures:#?}");
}

fn fmt(v: f64) -> String {
    format!("{v:.17e}")
}

/// A road of the given geometry records (each record: start pose, length and
/// the kind's XML), followed by a line whose start is `end`.
fn road_xml(records: &[(f64, f64, f64, f64, String)], end: (f64, f64, f64)) -> String {
    let mut s = 0.0;
    let mut geo = String::new();
    for (x, y, h, l, kind) in records {
        geo.push_str(&format!(
            r#"<geometry s="{}" x="{}" y="{}" hdg="{}" length="{}">{kind}</geometry>
"#,
            fmt(s),
            fmt(*x),
            fmt(*y),
            fmt(*h),
            fmt(*l)
        ));
        s += l;
    }
    geo.push_str(&format!(
        r#"<geometry s="{}" x="{}" y="{}" hdg="{}" length="10"><line/></geometry>"#,
        fmt(s),
        fmt(end.0),
        fmt(end.1),
        fmt(end.2)
    ));
    doc(&format!(
        r#"<road id="1" length="{}" junction="-1"><planView>{geo}</planView>{}</road>"#,
        fmt(s + 10.0),
        simple_lanes(3.0)
    ))
}

fn check_continuous(xml: &str, what: &str) {
    let net = parse_str(xml).unwrap();
    let w = worst_gaps(&net);
    println!(
        "{what}: worst position gap {:.3e} m, heading gap {:.3e} rad",
        w.pos, w.hdg
    );
    assert!(w.pos < 1e-9, "{what}: {w:?}");
    assert!(w.hdg < 1e-10, "{what}: {w:?}");
}

/// Rotates a local (u, v) by h and adds (x, y).
fn place(x: f64, y: f64, h: f64, u: f64, v: f64) -> (f64, f64) {
    (x + u * h.cos() - v * h.sin(), y + u * h.sin() + v * h.cos())
}

#[test]
fn line_and_arc_records_chain() {
    // line 20 m at heading 0.3, then a left arc of radius 25 over 30 m, then a right arc.
    let (x0, y0, h0): (f64, f64, f64) = (5.0, -3.0, 0.3);
    let (x1, y1) = (x0 + 20.0 * h0.cos(), y0 + 20.0 * h0.sin());
    let (k, l): (f64, f64) = (0.04, 30.0);
    let h1 = h0 + k * l;
    let (x2, y2) = (
        x1 + (h1.sin() - h0.sin()) / k,
        y1 - (h1.cos() - h0.cos()) / k,
    );
    let (k2, l2): (f64, f64) = (-0.1, 12.0);
    let h2 = h1 + k2 * l2;
    let (x3, y3) = (
        x2 + (h2.sin() - h1.sin()) / k2,
        y2 - (h2.cos() - h1.cos()) / k2,
    );
    let xml = road_xml(
        &[
            (x0, y0, h0, 20.0, "<line/>".into()),
            (x1, y1, h0, l, format!(r#"<arc curvature="{k}"/>"#)),
            (x2, y2, h1, l2, format!(r#"<arc curvature="{k2}"/>"#)),
        ],
        (x3, y3, h2),
    );
    check_continuous(&xml, "line+arc");
}

#[test]
fn spiral_records_chain_including_nonzero_start_curvature() {
    // 0 -> 0.02 over 40 m, then 0.02 -> 0.05 over 30 m, then 0.05 -> -0.03 over 50 m.
    let segs = [(0.0, 0.02, 40.0), (0.02, 0.05, 30.0), (0.05, -0.03, 50.0)];
    let (mut x, mut y, mut h) = (100.0, 50.0, -1.0);
    let mut recs = Vec::new();
    for (k0, k1, l) in segs {
        recs.push((
            x,
            y,
            h,
            l,
            format!(r#"<spiral curvStart="{k0}" curvEnd="{k1}"/>"#),
        ));
        let c = (k1 - k0) / l;
        let (dx, dy) = clothoid_fresnel(h, k0, c, l);
        x += dx;
        y += dy;
        h += k0 * l + 0.5 * c * l * l;
    }
    let xml = road_xml(&recs, (x, y, h));
    check_continuous(&xml, "spirals");
}

/// Arc length of v(u) = a + b u + c u^2 + d u^3 from 0 to u by composite Simpson.
fn poly3_arclen(b: f64, c: f64, d: f64, u: f64) -> f64 {
    let n = 20_000;
    let h = u / n as f64;
    let f = |x: f64| {
        let dv = b + 2.0 * c * x + 3.0 * d * x * x;
        (1.0 + dv * dv).sqrt()
    };
    let mut s = f(0.0) + f(u);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn poly3_record_chains_using_arc_length_not_u() {
    // v(u) = 0.3 u^2/30 - 0.002 u^3: u_end = 25, length = its arc length.
    let (a, b, c, d) = (0.0, 0.05, 0.01, -0.0004);
    let u_end = 25.0;
    let len = poly3_arclen(b, c, d, u_end);
    assert!(len > u_end + 0.1, "the test needs a visibly curved poly3");
    let (x0, y0, h0) = (3.0e5, 5.3e6, 2.0);
    let v_end = a + b * u_end + c * u_end * u_end + d * u_end.powi(3);
    let (x1, y1) = place(x0, y0, h0, u_end, v_end);
    let h1 = h0 + (b + 2.0 * c * u_end + 3.0 * d * u_end * u_end).atan();
    let xml = road_xml(
        &[(
            x0,
            y0,
            h0,
            len,
            format!(r#"<poly3 a="{a}" b="{b}" c="{c}" d="{d}"/>"#),
        )],
        (x1, y1, h1),
    );
    check_continuous(&xml, "poly3");
    // Intermediate points: the u whose arc length is `len / 3`, found here by
    // bisection on the Simpson arc length.
    let net = parse_str(&xml).unwrap();
    let g = &net.roads[0].geometries[0];
    let target = len / 3.0;
    let (mut lo, mut hi) = (0.0, u_end);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if poly3_arclen(b, c, d, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let u = 0.5 * (lo + hi);
    let v = a + b * u + c * u * u + d * u.powi(3);
    let (px, py) = place(0.0, 0.0, h0, u, v);
    let p = g.eval(target);
    assert!((p.x - px).hypot(p.y - py) < 1e-9, "{p:?} vs ({px}, {py})");
    let k = (2.0 * c + 6.0 * d * u) / (1.0 + (b + 2.0 * c * u + 3.0 * d * u * u).powi(2)).powf(1.5);
    assert!((p.curvature - k).abs() < 1e-12);
}

fn param_arclen(u: [f64; 4], v: [f64; 4], p_end: f64) -> f64 {
    let n = 20_000;
    let h = p_end / n as f64;
    let f = |p: f64| {
        let du = u[1] + 2.0 * u[2] * p + 3.0 * u[3] * p * p;
        let dv = v[1] + 2.0 * v[2] * p + 3.0 * v[3] * p * p;
        du.hypot(dv)
    };
    let mut s = f(0.0) + f(p_end);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn param_poly3_records_chain_both_p_ranges() {
    let cub = |p: f64, c: [f64; 4]| c[0] + c[1] * p + c[2] * p * p + c[3] * p * p * p;
    let dcub = |p: f64, c: [f64; 4]| c[1] + 2.0 * c[2] * p + 3.0 * c[3] * p * p;
    // arcLength: p in [0, L], p nearly (not exactly) arc length.
    let u1 = [0.0, 1.0, -0.002, 0.00001];
    let v1 = [0.0, 0.0, 0.008, -0.0001];
    let l1 = 40.0;
    // normalized: p in [0, 1].
    let u2 = [0.0, 30.0, -4.0, 1.0];
    let v2 = [0.0, 0.0, 6.0, -2.0];
    let l2 = param_arclen(u2, v2, 1.0);
    let (x0, y0, h0) = (-20.0, 7.0, 0.5);
    let (x1, y1) = place(x0, y0, h0, cub(l1, u1), cub(l1, v1));
    let h1 = h0 + dcub(l1, v1).atan2(dcub(l1, u1));
    let (x2, y2) = place(x1, y1, h1, cub(1.0, u2), cub(1.0, v2));
    let h2 = h1 + dcub(1.0, v2).atan2(dcub(1.0, u2));
    let pp = |u: [f64; 4], v: [f64; 4], r: &str| {
        format!(
            r#"<paramPoly3 aU="{}" bU="{}" cU="{}" dU="{}" aV="{}" bV="{}" cV="{}" dV="{}" pRange="{r}"/>"#,
            u[0], u[1], u[2], u[3], v[0], v[1], v[2], v[3]
        )
    };
    // For arcLength the record's length is also the end of p (the true arc
    // length of p in [0, 40] is a little different).
    assert!((param_arclen(u1, v1, l1) - l1).abs() > 1e-3);
    let len1 = l1;
    let xml = road_xml(
        &[
            (x0, y0, h0, len1, pp(u1, v1, "arcLength")),
            (x1, y1, h1, l2, pp(u2, v2, "normalized")),
        ],
        (x2, y2, h2),
    );
    check_continuous(&xml, "paramPoly3");
    // Arc length really is arc length: halfway along the normalized record,
    // the integrated length from its start is l2 / 2.
    let net = parse_str(&xml).unwrap();
    let g = &net.roads[0].geometries[1];
    let n = 2000;
    let mut acc = 0.0;
    let mut prev = g.eval(0.0);
    for i in 1..=n {
        let p = g.eval(0.5 * l2 * i as f64 / n as f64);
        acc += (p.x - prev.x).hypot(p.y - prev.y);
        prev = p;
    }
    assert!(
        (acc - 0.5 * l2).abs() < 1e-4,
        "chord sum {acc} vs {}",
        0.5 * l2
    );
}

#[test]
fn degenerate_geometries_are_points_without_nan() {
    let xml = doc(&format!(
        r#"<road id="7" length="10" junction="-1"><planView>
<geometry s="0" x="1" y="2" hdg="0.5" length="3.5e-11"><arc curvature="0.1"/></geometry>
<geometry s="3.5e-11" x="1" y="2" hdg="0.5" length="0"><spiral curvStart="0" curvEnd="0.1"/></geometry>
<geometry s="3.5e-11" x="1" y="2" hdg="0.5" length="1e-9"><poly3 a="0" b="0" c="1" d="0"/></geometry>
<geometry s="3.6e-11" x="1" y="2" hdg="0.5" length="0"><paramPoly3 aU="0" bU="1" cU="0" dU="0" aV="0" bV="0" cV="0" dV="0" pRange="normalized"/></geometry>
<geometry s="3.6e-11" x="1" y="2" hdg="0.5" length="10"><line/></geometry>
</planView>{}</road>"#,
        simple_lanes(3.0)
    ));
    let net = parse_str(&xml).unwrap();
    let road = &net.roads[0];
    for g in &road.geometries {
        for ds in [0.0, 1e-12, g.length, 1.0] {
            let p = g.eval(ds);
            assert!(
                p.x.is_finite() && p.y.is_finite() && p.hdg.is_finite() && p.curvature.is_finite()
            );
        }
    }
    let p = road.reference(5.0);
    assert!((p.x - (5.0 * 0.5f64.cos())).abs() < 1e-9);
    assert!(worst_gaps(&net).pos < 1e-8);
}
