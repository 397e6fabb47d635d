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
