//! One clothoid piece of the chained fit: the clothoid from a given start pose that ends
//! exactly on a target pose (Newton on its start curvature, end curvature and length), and the
//! longest run of targets one such piece covers within the tolerance.

use super::{FitOptions, Target, MIN_PIECE};

/// A solved piece.
#[derive(Debug, Clone, Copy)]
pub(super) struct PieceFit {
    pub(super) k0: f64,
    pub(super) k1: f64,
    pub(super) length: f64,
    /// Largest lateral distance to the samples it covers.
    pub(super) max_dev: f64,
    pub(super) converged: bool,
}

/// The longest run of samples from `i` (up to `last`) that one clothoid from `start` covers
/// within the tolerance: exponential search, then bisection.
pub(super) fn longest_piece(
    poses: &[Target],
    i: usize,
    last: usize,
    start: (f64, f64, f64),
    opts: &FitOptions,
) -> (usize, PieceFit) {
    let mut best_j = i + 1;
    let mut best = solve(poses, i, i + 1, start);
    let ok = |f: &PieceFit| f.converged && f.max_dev <= opts.tolerance;
    if !ok(&best) {
        return (best_j, best);
    }
    let mut step = 1;
    let mut bad: Option<usize> = None;
    loop {
        step *= 2;
        let j = (i + step).min(last);
        if j <= best_j || poses[j].s - poses[i].s > opts.max_piece {
            if j > best_j {
                bad = Some(j);
            }
            break;
        }
        let f = solve(poses, i, j, start);
        if ok(&f) {
            best_j = j;
            best = f;
            if j == last {
                break;
            }
        } else {
            bad = Some(j);
            break;
        }
    }
    if let Some(mut hi) = bad {
        let mut lo = best_j;
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if poses[mid].s - poses[i].s > opts.max_piece {
                hi = mid;
                continue;
            }
            let f = solve(poses, i, mid, start);
            if ok(&f) {
                lo = mid;
                best = f;
            } else {
                hi = mid;
            }
        }
        best_j = lo;
    }
    (best_j, best)
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1].
const GL: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// A clothoid from a start pose, evaluated by quadrature.
struct Clothoid {
    x0: f64,
    y0: f64,
    th0: f64,
    k0: f64,
    k1: f64,
    len: f64,
}

/// End pose of a clothoid and the derivatives of its end position with respect to
/// `(k0, k1, length)`.
struct EndJac {
    x: f64,
    y: f64,
    th: f64,
    dp: [[f64; 2]; 3],
    dth: [f64; 3],
}

impl Clothoid {
    /// The clothoid from pose `(x, y, heading)` with curvature `k0` .. `k1` over `len`.
    fn from_start(start: (f64, f64, f64), k0: f64, k1: f64, len: f64) -> Clothoid {
        Clothoid {
            x0: start.0,
            y0: start.1,
            th0: start.2,
            k0,
            k1,
            len,
        }
    }

    fn theta(&self, u: f64) -> f64 {
        self.th0 + self.k0 * u + 0.5 * (self.k1 - self.k0) * u * u / self.len
    }

    /// Positions at increasing local arc lengths `us`.
    fn positions(&self, us: &[f64]) -> Vec<(f64, f64, f64)> {
        let mut out = Vec::with_capacity(us.len());
        let (mut x, mut y, mut a) = (self.x0, self.y0, 0.0);
        for &b in us {
            // sub-intervals of at most 0.5 m
            let m = ((b - a) / 0.5).ceil().max(1.0) as usize;
            let h = (b - a) / m as f64;
            for q in 0..m {
                let lo = a + q as f64 * h;
                let mid = lo + 0.5 * h;
                for (t, w) in GL {
                    let th = self.theta(mid + 0.5 * h * t);
                    x += 0.5 * h * w * th.cos();
                    y += 0.5 * h * w * th.sin();
                }
            }
            a = b;
            out.push((x, y, self.theta(b)));
        }
        out
    }

    fn end_jac(&self) -> EndJac {
        let l = self.len;
        let m = (l / 0.5).ceil().max(1.0) as usize;
        let h = l / m as f64;
        let (mut x, mut y) = (self.x0, self.y0);
        let mut dp = [[0.0; 2]; 3];
        for q in 0..m {
            let mid = (q as f64 + 0.5) * h;
            for (t, w) in GL {
                let u = mid + 0.5 * h * t;
                let th = self.theta(u);
                let (sn, cs) = th.sin_cos();
                let wt = 0.5 * h * w;
                x += wt * cs;
                y += wt * sn;
                // d(position)/d(param) = integral of the normal times d(theta)/d(param)
                let g = [
                    u - 0.5 * u * u / l,
                    0.5 * u * u / l,
                    -0.5 * (self.k1 - self.k0) * u * u / (l * l),
                ];
                for (d, gk) in dp.iter_mut().zip(g) {
                    d[0] += wt * (-sn) * gk;
                    d[1] += wt * cs * gk;
                }
            }
        }
        let th = self.theta(l);
        dp[2][0] += th.cos();
        dp[2][1] += th.sin();
        EndJac {
            x,
            y,
            th,
            dp,
            dth: [0.5 * l, 0.5 * l, 0.5 * (self.k0 + self.k1)],
        }
    }
}

/// Solves the clothoid from `start` that ends on pose `j` (position and heading), and
/// measures its distance to the samples `i+1 .. j-1`.
fn solve(poses: &[Target], i: usize, j: usize, start: (f64, f64, f64)) -> PieceFit {
    let q = &poses[j];
    let (tq, nq) = ([q.th.cos(), q.th.sin()], [-q.th.sin(), q.th.cos()]);
    let chord = (q.x - start.0).hypot(q.y - start.1);
    let len0 = (q.s - poses[i].s).max(chord).max(MIN_PIECE * 0.5);
    // First guess: the file's curvatures at both ends; then a small-angle guess from the
    // end pose in the start frame (better next to smoothed joints).
    let dth = q.th - start.2;
    let (sn, cs) = start.2.sin_cos();
    let ylat = -(q.x - start.0) * sn + (q.y - start.1) * cs;
    let a = 2.0 * dth / len0;
    let b = 6.0 * ylat / (len0 * len0);
    let guesses = [(poses[i].k, q.k), (b - a, 2.0 * a - b)];
    let mut last = (0.0, 0.0, len0);
    let mut found = None;
    for (g0, g1) in guesses {
        let r = newton(start, q, tq, nq, g0, g1, len0);
        last = (r.0, r.1, r.2);
        if r.3 {
            found = Some((r.0, r.1, r.2));
            break;
        }
    }
    let Some((k0, k1, len)) = found else {
        // Not solved: keep a usable piece (its end error is reported).
        let (k0, k1, len) = last;
        return PieceFit {
            k0: if k0.is_finite() { k0 } else { 0.0 },
            k1: if k1.is_finite() { k1 } else { 0.0 },
            length: if len.is_finite() && len > 0.0 {
                len
            } else {
                chord.max(MIN_PIECE)
            },
            max_dev: f64::INFINITY,
            converged: false,
        };
    };
    let mut max_dev: f64 = 0.0;
    if j > i + 1 {
        let span = q.s - poses[i].s;
        let us: Vec<f64> = (i + 1..j)
            .map(|m| (poses[m].s - poses[i].s) / span * len)
            .collect();
        let c = Clothoid::from_start(start, k0, k1, len);
        for (m, (x, y, th)) in (i + 1..j).zip(c.positions(&us)) {
            let p = &poses[m];
            let d = -(p.x - x) * th.sin() + (p.y - y) * th.cos();
            max_dev = max_dev.max(d.abs());
        }
    }
    PieceFit {
        k0,
        k1,
        length: len,
        max_dev,
        converged: true,
    }
}

/// Newton on `(k0, k1, length)` for the clothoid from `start` ending on pose `q` (position
/// along and across `q`'s tangent `tq` / normal `nq`, and heading). Returns the last iterate
/// and whether it converged.
fn newton(
    start: (f64, f64, f64),
    q: &Target,
    tq: [f64; 2],
    nq: [f64; 2],
    mut k0: f64,
    mut k1: f64,
    mut len: f64,
) -> (f64, f64, f64, bool) {
    for _ in 0..30 {
        let c = Clothoid::from_start(start, k0, k1, len);
        let e = c.end_jac();
        let (dx, dy) = (e.x - q.x, e.y - q.y);
        let r = [
            dx * tq[0] + dy * tq[1],
            dx * nq[0] + dy * nq[1],
            e.th - q.th,
        ];
        if r[0].abs() < 1e-10 && r[1].abs() < 1e-10 && r[2].abs() < 1e-12 {
            return (k0, k1, len, true);
        }
        let mut jm = [[0.0; 3]; 3];
        for p in 0..3 {
            jm[0][p] = e.dp[p][0] * tq[0] + e.dp[p][1] * tq[1];
            jm[1][p] = e.dp[p][0] * nq[0] + e.dp[p][1] * nq[1];
            jm[2][p] = e.dth[p];
        }
        let Some(d) = solve3(jm, r) else {
            break;
        };
        k0 -= d[0];
        k1 -= d[1];
        // Keep the length positive: shrink instead of crossing zero.
        len = if len - d[2] > 0.1 * len {
            len - d[2]
        } else {
            0.5 * len
        };
        if !(k0.is_finite() && k1.is_finite() && len.is_finite()) || k0.abs().max(k1.abs()) > 1e3 {
            break;
        }
    }
    (k0, k1, len, false)
}

/// Solves a 3x3 linear system by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if a[p][c].abs() < 1e-300 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = a[r][c] / a[c][c];
            for k in c..3 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        let mut v = b[c];
        for k in c + 1..3 {
            v -= a[c][k] * x[k];
        }
        x[c] = v / a[c][c];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve3_solves() {
        let a = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = solve3(a, [3.0, 5.0, 5.0]).unwrap();
        for (v, w) in x.iter().zip([1.0, 1.0, 1.0]) {
            assert!((v - w).abs() < 1e-12);
        }
    }
}
