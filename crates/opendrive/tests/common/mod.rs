//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// Folder with the project's real road files, `None` (with a note) when absent.
pub fn data_dir() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/roads"
    ));
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("note: {} not found, skipping real-file checks", p.display());
        None
    }
}

/// All `.xodr` files of the data folder, sorted (empty when absent).
pub fn xodr_files() -> Vec<PathBuf> {
    let Some(dir) = data_dir() else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "xodr"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// One real file by name, `None` (with a note) when absent.
pub fn real_file(name: &str) -> Option<PathBuf> {
    let p = data_dir()?.join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} not found, skipping", p.display());
        None
    }
}

/// Wraps road/junction elements into a minimal OpenDRIVE document.
pub fn doc(body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n<header revMajor=\"1\" revMinor=\"6\" name=\"test\"/>\n{body}\n</OpenDRIVE>\n"
    )
}

/// A lane section with one driving lane each side of width `w`.
pub fn simple_lanes(w: f64) -> String {
    format!(
        r#"<lanes><laneSection s="0"><left><lane id="1" type="driving"><width sOffset="0" a="{w}" b="0" c="0" d="0"/></lane></left>
<center><lane id="0" type="none"/></center>
<right><lane id="-1" type="driving"><width sOffset="0" a="{w}" b="0" c="0" d="0"/></lane></right></laneSection></lanes>"#
    )
}

/// Angle difference wrapped to (-pi, pi].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b).rem_euclid(2.0 * std::f64::consts::PI);
    if d > std::f64::consts::PI {
        d -= 2.0 * std::f64::consts::PI;
    }
    d
}

/// Fresnel integrals C(x) = int_0^x cos(pi t^2 / 2) dt and S(x) by their
/// power series (independent of the library's quadrature).
pub fn fresnel(x: f64) -> (f64, f64) {
    let z = std::f64::consts::FRAC_PI_2 * x * x;
    // C = sum (-1)^n z^(2n) x / ((2n)! (4n+1)), S = sum (-1)^n z^(2n+1) x / ((2n+1)! (4n+3))
    let (mut c, mut s) = (0.0, 0.0);
    let mut term = x; // z^k x / k!
    for k in 0..200 {
        let kf = k as f64;
        let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if k % 2 == 0 {
            c += sign * term / (2.0 * kf + 1.0);
        } else {
            s += sign * term / (2.0 * kf + 1.0);
        }
        term *= z / (kf + 1.0);
        if term.abs() < 1e-30 && k > 10 {
            break;
        }
    }
    (c, s)
}

/// Position along a clothoid with heading h(u) = h0 + k0 u + c u^2 / 2 after
/// length l from (0, 0), computed with Fresnel integrals.
pub fn clothoid_fresnel(h0: f64, k0: f64, c: f64, l: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    assert!(c.abs() > 1e-12);
    // heading = h0 + k0 u + c u^2/2 = h0 - k0^2/(2c) + c/2 (u + k0/c)^2
    let ac = c.abs();
    let sg = c.signum();
    let u0 = k0 / c; // shift: w = u + u0
    let phi = h0 - k0 * k0 / (2.0 * c);
    let scale = (PI / ac).sqrt();
    let (c1, s1) = fresnel((l + u0) / scale);
    let (c0, s0) = fresnel(u0 / scale);
    // int cos(phi + sg * pi/2 tau^2) dtau * scale
    let (dc, ds) = (c1 - c0, s1 - s0);
    let x = scale * (phi.cos() * dc - sg * phi.sin() * ds);
    let y = scale * (phi.sin() * dc + sg * phi.cos() * ds);
    (x, y)
}

/// Summary of [`check_route`].
#[derive(Debug, Default, Clone, Copy)]
pub struct RouteCheck {
    /// Largest |heading change - curvature * ds| beyond the bracket of the
    /// two samples' curvatures (radians), away from joints.
    pub worst_heading_residual: f64,
    /// Largest heading jump at joints between roads / lane sections.
    pub worst_joint_heading: f64,
    /// Number of joints.
    pub joints: usize,
    /// Number of kinks: intervals ending at a record boundary (geometry,
    /// lane offset, width or border record) where the lane centre's heading
    /// really jumps (reference curvature jumps while t' != 0, or t' jumps).
    pub kinks: usize,
    /// Largest such kink (radians).
    pub worst_kink: f64,
}

/// Whether road s `s` is (within 1e-6 m) the start of a plan-view geometry,
/// lane offset, lane section, or width / border record of the road.
pub fn is_record_boundary(road: &tractrix_opendrive::Road, s: f64) -> bool {
    let near = |x: f64| (x - s).abs() < 1e-6;
    road.geometries.iter().any(|g| near(g.s))
        || road.lane_offsets.iter().any(|r| near(r.start))
        || road.sections.iter().any(|sec| {
            near(sec.s)
                || sec
                    .left
                    .iter()
                    .chain(sec.right.iter())
                    .flat_map(|l| l.widths.iter().chain(l.borders.iter()))
                    .any(|r| near(sec.s + r.start))
        })
}

/// Checks the invariants every route must satisfy: finite samples, strictly
/// increasing s spaced at most `step` (except across joints), heading change
/// consistent with curvature, widths non-negative and positive where the
/// lane has width.
pub fn check_route(
    net: &tractrix_opendrive::Network,
    line: &tractrix_opendrive::RouteLine,
    step: f64,
    what: &str,
) -> RouteCheck {
    let sm = &line.samples;
    assert!(sm.len() >= 2, "{what}: only {} samples", sm.len());
    let mut rc = RouteCheck::default();
    assert_eq!(sm[0].s, 0.0, "{what}");
    for (i, p) in sm.iter().enumerate() {
        for v in [
            p.s,
            p.x,
            p.y,
            p.heading,
            p.curvature,
            p.left_width,
            p.right_width,
            p.road_s,
        ] {
            assert!(v.is_finite(), "{what}: sample {i} not finite: {p:?}");
        }
        assert!(p.left_width >= 0.0 && p.right_width >= 0.0, "{what}: {p:?}");
        let road = net.road(&p.road_id).expect("sample road exists");
        let sec = road.section_index_at(p.road_s).unwrap();
        // The lane's own width there (in the sample's section or a neighbour at a boundary).
        let w = [sec.saturating_sub(1), sec, sec + 1]
            .iter()
            .filter_map(|&k| road.lane_borders_in_section(k, p.road_s))
            .filter_map(|b| b.lane(p.lane).map(|l| l.width()))
            .fold(0.0f64, f64::max);
        if w > 1e-3 {
            assert!(
                p.left_width > 0.0 && p.right_width > 0.0,
                "{what}: zero width where the lane is {w} m wide: {p:?}"
            );
        }
    }
    for i in 1..sm.len() {
        let (a, b) = (&sm[i - 1], &sm[i]);
        let ds = b.s - a.s;
        assert!(
            ds > 0.0,
            "{what}: s not increasing at {i}: {} -> {}",
            a.s,
            b.s
        );
        let chord = (b.x - a.x).hypot(b.y - a.y);
        // (files have gaps of up to ~1 mm between geometry records; s does not
        // include those jumps)
        assert!(
            chord <= ds * (1.0 + 1e-6) + 2e-3,
            "{what}: chord {chord} > ds {ds} at {i}"
        );
        let joint = a.road_id != b.road_id || a.lane != b.lane;
        let dth = b.heading - a.heading;
        if joint {
            rc.joints += 1;
            rc.worst_joint_heading = rc.worst_joint_heading.max(dth.abs());
        } else {
            assert!(
                ds <= step * (1.0 + 1e-6),
                "{what}: spacing {ds} > {step} at {i}"
            );
        }
        let (klo, khi) = (a.curvature.min(b.curvature), a.curvature.max(b.curvature));
        let rate = dth / ds;
        let excess = if rate < klo {
            (klo - rate) * ds
        } else if rate > khi {
            (rate - khi) * ds
        } else {
            0.0
        };
        if joint {
            // Between roads the lane centre may have a small gap (different
            // widths) and a kink (a tapering lane meets a straight one).
            let allowance = a.curvature.abs().max(b.curvature.abs()) * ds + 2e-3;
            let e = (dth.abs() - allowance).max(0.0);
            if e > 0.0 {
                assert!(
                    dth.abs() < 0.2,
                    "{what}: kink of {dth} rad at joint {i}: {a:?} {b:?}"
                );
                rc.kinks += 1;
                rc.worst_kink = rc.worst_kink.max(dth.abs());
            }
            continue;
        }
        let road = net.road(&b.road_id).unwrap();
        let at_boundary = is_record_boundary(road, b.road_s) || is_record_boundary(road, a.road_s);
        if excess > 1e-6 && at_boundary {
            assert!(
                excess < 0.2,
                "{what}: kink of {excess} rad at road {} s={}",
                b.road_id,
                b.road_s
            );
            rc.kinks += 1;
            rc.worst_kink = rc.worst_kink.max(excess);
            continue;
        }
        rc.worst_heading_residual = rc.worst_heading_residual.max(excess);
    }
    assert!(
        rc.worst_heading_residual < 1e-4,
        "{what}: heading change inconsistent with curvature by {} rad",
        rc.worst_heading_residual
    );
    rc
}
