//! Smoothing of steps and kinks of a centre line: where a source's records do not join, the
//! samples are moved along their normals by an offset `delta(s)` that cancels each defect
//! locally, half on each side of it (see the parent module).

use super::{CentreLine, Raw, Station, Target};

/// A step or kink to smooth.
#[derive(Debug, Clone, Copy)]
pub(super) struct Defect {
    /// Route s of the joint (the last sample before it).
    pub(super) s: f64,
    /// Length of the straight step the reader inserted (0 when the sides meet).
    pub(super) gap: f64,
    /// First sample on the far side.
    pub(super) first_after: usize,
    /// Sideways step (positive left) and heading kink.
    pub(super) step: f64,
    pub(super) kink: f64,
    /// Window half-length.
    pub(super) h: f64,
}

pub(super) fn defects(route: &CentreLine, raw: &[Raw]) -> Vec<Defect> {
    let n = raw.len();
    let mut out = Vec::new();
    for j in &route.joints {
        if j.index == 0 || j.index >= n {
            continue;
        }
        let (before, first_after, gap) = if j.gap > 0.0 {
            (j.index - 1, j.index, raw[j.index].s - raw[j.index - 1].s)
        } else {
            (j.index, j.index + 1, 0.0)
        };
        if first_after >= n {
            continue;
        }
        let b = &raw[before];
        let (step, kink) = if j.gap > 0.0 {
            let a = &raw[j.index];
            let nrm = [-b.th.sin(), b.th.cos()];
            let d = (a.x - b.x) * nrm[0] + (a.y - b.y) * nrm[1];
            (d, a.th - b.th)
        } else {
            (0.0, j.heading_jump)
        };
        if step.abs() < STEP_EPS && kink.abs() < KINK_EPS {
            continue;
        }
        let h_step = (2.9 * step.abs() / STEP_CURVATURE).sqrt();
        let h_kink = 1.5 * kink.abs() / KINK_CURVATURE;
        let h = h_step.max(h_kink).clamp(H_MIN, H_MAX);
        out.push(Defect {
            s: b.s,
            gap,
            first_after,
            step,
            kink,
            h,
        });
    }
    out
}

/// The samples moved by the smoothing offset of all `defects`, as pose targets (arc length
/// along the smoothed samples), and their width stations (the widths corrected by the same
/// offset, so that the road edges stay where the source puts them).
pub(super) fn smoothed(
    line: &CentreLine,
    raw: &[Raw],
    defects: &[Defect],
) -> (Vec<Target>, Vec<Station>) {
    let n = raw.len();
    let mut delta = vec![0.0; n];
    let mut ddelta = vec![0.0; n];
    for d in defects {
        // Samples within the window, each on its side of the joint.
        let lo = raw.partition_point(|p| p.s < d.s - d.h);
        let hi = raw.partition_point(|p| p.s <= d.s + d.h + d.gap);
        for m in lo..hi {
            let after = m >= d.first_after;
            let u = raw[m].s - d.s;
            let (v, dv) = offset(u, after, d.h, d.step, d.kink);
            delta[m] += v;
            ddelta[m] += dv;
        }
    }
    let mut targets: Vec<Target> = Vec::with_capacity(n);
    let mut stations: Vec<Station> = Vec::with_capacity(n);
    for (m, p) in raw.iter().enumerate() {
        let (sn, cs) = p.th.sin_cos();
        let dl = delta[m];
        let a = 1.0 - p.k * dl;
        targets.push(Target {
            x: p.x - dl * sn,
            y: p.y + dl * cs,
            th: p.th + ddelta[m].atan2(a),
            // arc length along the smoothed samples, filled below
            s: 0.0,
            speed: a.hypot(ddelta[m]),
            k: p.k,
        });
        stations.push(Station {
            target: 0,
            lw: (p.lw - dl).max(0.0),
            rw: (p.rw + dl).max(0.0),
        });
    }
    // Arc length of the smoothed samples: the offset curve's speed between ordinary samples,
    // the straight distance across a step (whose sideways part the offset removed).
    let mut gap_after = vec![false; n];
    for j in &line.joints {
        if j.gap > 0.0 && j.index < n {
            gap_after[j.index] = true;
        }
    }
    for m in 1..n {
        let (a, b) = (&targets[m - 1], &targets[m]);
        let ds = if gap_after[m] {
            (b.x - a.x).hypot(b.y - a.y)
        } else {
            (raw[m].s - raw[m - 1].s) * 0.5 * (a.speed + b.speed)
        };
        targets[m].s = targets[m - 1].s + ds.max(0.0);
    }
    (targets, stations)
}

/// `1 - smoothstep(t)` (quintic, C2 at both ends) and its first two derivatives.
fn fade(t: f64) -> (f64, f64) {
    if t >= 1.0 {
        return (0.0, 0.0);
    }
    let t = t.max(0.0);
    let s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
    let ds = 30.0 * t * t * (1.0 - t) * (1.0 - t);
    (1.0 - s, -ds)
}

/// Offset `delta` and its slope at distance `u` from a joint (`after`: the sample lies beyond
/// it), for a step `d` and kink `phi` smoothed over half-length `h`: `delta` jumps by `-d`
/// and its slope by `-phi` across the joint, and both vanish (C2) at `|u| = h`.
fn offset(u: f64, after: bool, h: f64, d: f64, phi: f64) -> (f64, f64) {
    let sg = if after { 1.0 } else { -1.0 };
    let a = u.abs();
    let (b, db) = fade(a / h);
    // f_step = sg/2 B, f_kink = |u|/2 B; d/du |u| = sg.
    let f_step = 0.5 * sg * b;
    let df_step = 0.5 * sg * sg * db / h;
    let f_kink = 0.5 * a * b;
    let df_kink = 0.5 * sg * (b + a / h * db);
    (-d * f_step - phi * f_kink, -d * df_step - phi * df_kink)
}

/// Steps and kinks below these are round-off and left to the fit.
const STEP_EPS: f64 = 1e-9;
const KINK_EPS: f64 = 1e-9;
/// Curvature added by smoothing a sideways step, 1/m (sets the window length).
const STEP_CURVATURE: f64 = 0.005;
/// Curvature added by smoothing a heading kink, 1/m.
const KINK_CURVATURE: f64 = 0.02;
/// Window half-length bounds, m.
const H_MIN: f64 = 0.5;
const H_MAX: f64 = 15.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_cancels_step_and_kink() {
        let (h, d, phi) = (3.0, 0.1, 0.02);
        let (vb, db) = offset(0.0, false, h, d, phi);
        let (va, da) = offset(0.0, true, h, d, phi);
        assert!((va - vb + d).abs() < 1e-15);
        assert!((da - db + phi).abs() < 1e-15);
        for u in [h, h + 1.0] {
            assert_eq!(offset(u, true, h, d, phi), (0.0, 0.0));
            assert_eq!(offset(-u, false, h, d, phi), (0.0, 0.0));
        }
    }
}
