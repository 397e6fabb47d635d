//! Width stations of a fitted road: the slope limit that turns steps of the drivable area
//! into ramps, and the thinning of stations that linear interpolation reproduces.

use super::{Clipped, EdgeSide};

/// Replaces `w` by the largest function below it whose slope stays within `slope` (its lower
/// Lipschitz envelope, by a forward and a backward pass over the stations): a step up in the
/// drivable area starts to widen at the step, a step down narrows before it. Returns the
/// stretches where width was removed.
pub(super) fn limit_slope(s: &[f64], w: &mut [f64], slope: f64, side: EdgeSide) -> Vec<Clipped> {
    let orig = w.to_vec();
    for j in 1..w.len() {
        w[j] = w[j].min(w[j - 1] + slope * (s[j] - s[j - 1]));
    }
    for j in (0..w.len().saturating_sub(1)).rev() {
        w[j] = w[j].min(w[j + 1] + slope * (s[j + 1] - s[j]));
    }
    let mut out: Vec<Clipped> = Vec::new();
    for j in 0..w.len() {
        let cut = orig[j] - w[j];
        if cut <= 1e-9 {
            continue;
        }
        match out.last_mut() {
            Some(c) if s[j] - c.s_end <= 1.0 => {
                c.s_end = s[j];
                c.max_cut = c.max_cut.max(cut);
            }
            _ => out.push(Clipped {
                side,
                s_start: s[j],
                s_end: s[j],
                max_cut: cut,
            }),
        }
    }
    out
}

/// Keeps the width stations needed to stay within `tol` of the linear interpolation of all of
/// them (greedy), always keeping repeated stations (steps) and the ends.
pub(super) fn thin(s: &[f64], l: &[f64], r: &[f64], tol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = s.len();
    let mut keep = vec![0usize];
    let mut a = 0;
    let mut j = 1;
    while j < n {
        // Can we go from a straight to j + 1, skipping j?
        let ok = j + 1 < n && j - a < MAX_THIN_RUN && s[j] > s[a] && s[j + 1] > s[j] && {
            (a + 1..=j).all(|m| {
                let t = (s[m] - s[a]) / (s[j + 1] - s[a]);
                (l[a] + t * (l[j + 1] - l[a]) - l[m]).abs() <= tol
                    && (r[a] + t * (r[j + 1] - r[a]) - r[m]).abs() <= tol
            })
        };
        if !ok {
            keep.push(j);
            a = j;
        }
        j += 1;
    }
    let mut os = Vec::with_capacity(keep.len());
    let mut ol = Vec::with_capacity(keep.len());
    let mut or = Vec::with_capacity(keep.len());
    for &m in &keep {
        os.push(s[m]);
        ol.push(l[m]);
        or.push(r[m]);
    }
    (os, ol, or)
}

/// Longest run of width stations merged into one (keeps thinning linear in time).
const MAX_THIN_RUN: usize = 400;
