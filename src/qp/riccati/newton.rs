//! The iterate of the interior-point method, its residuals, and the Newton step.
//!
//! Variables: the state steps `dz` (stage 0 fixed at zero), the inputs `u`, the epigraph
//! variable `t`, the elastic slacks `sigma`, the dynamics multipliers `y`, and the
//! complementarity pairs (slack `s`, multiplier `z`) of every inequality: four per input
//! (`u <= u_hi`, `-u <= -u_lo`, `u - u_prev <= r_hi`, `-(u - u_prev) <= -r_lo`), one per
//! state row, and one per elastic slack (`sigma >= 0`, with `sigma` its own slack).
//!
//! With `G v + s = h` for every inequality, the Newton step solves
//! `G dv + ds = -ri`, `z ds + s dz = -rc`, `H dv + E' dy + G' dz = -rd`, `E dv = -re`:
//! `ds = -ri - G dv` and `dz = W G dv + vv` with `W = z / s`, `vv = (z ri - rc) / s`, so that
//! `(H + G' W G) dv + E' dy = -(rd + G' vv)` remains: a stage QP for the recursion.

use super::recursion::{Dims, Fault, Recursion, StageMatrix};
use crate::qp::{StageQp, StageSolution};

/// Smallest slack of the first iterate.
const START_SLACK: f64 = 1e-4;

/// Barrier parameter of the first iterate, relative to the problem's cost scale.
const START_MU: f64 = 1e-3;

fn size(v: &mut Vec<f64>, n: usize) {
    v.clear();
    v.resize(n, 0.0);
}

/// Primal and dual variables (also used for steps).
#[derive(Debug, Default, Clone)]
pub(super) struct Iterate {
    d: Dims,
    pub dz: Vec<f64>,
    pub u: Vec<f64>,
    pub t: f64,
    pub sig: Vec<f64>,
    pub y: Vec<f64>,
    /// Bound pairs, four per input.
    pub bs: Vec<f64>,
    pub bz: Vec<f64>,
    /// Row pairs.
    pub rs: Vec<f64>,
    pub rz: Vec<f64>,
    /// Multiplier of each elastic slack's bound (`sigma` is the slack).
    pub ez: Vec<f64>,
}

impl Iterate {
    pub fn resize(&mut self, d: Dims, nr: usize) {
        self.d = d;
        let m = d.n - 1;
        size(&mut self.dz, d.n * d.nz);
        size(&mut self.u, m);
        size(&mut self.y, m * d.nz);
        size(&mut self.bs, 4 * m);
        size(&mut self.bz, 4 * m);
        for v in [&mut self.sig, &mut self.rs, &mut self.rz, &mut self.ez] {
            size(v, nr);
        }
        self.t = 0.0;
    }

    /// The first iterate (see the backend's documentation).
    pub fn start(&mut self, qp: &StageQp) {
        let d = self.d;
        let rows = &qp.rows;
        let nr = rows.len();
        self.t = 0.0;
        if d.epigraph {
            // Just above the largest value the hard epigraph rows bound.
            let mut t0 = f64::NEG_INFINITY;
            for j in 0..nr {
                if rows.ct[j] < 0.0 && !rows.elastic[j] {
                    t0 = t0.max(rows.h[j] / rows.ct[j]);
                }
            }
            if t0.is_finite() {
                self.t = t0 + 1e-3 * (1.0 + t0.abs());
            }
        }
        let mut scale: f64 = qp.qt.abs().max(1.0);
        for v in [&qp.qz, &qp.qu] {
            scale = v.iter().fold(scale, |a, b| a.max(b.abs()));
        }
        // Elastic rows make the penalty the problem's dual scale: a violated row's multiplier
        // is the penalty itself, and the barrier must be strong enough against those forces
        // for the first steps to stay near the start.
        if rows.elastic.iter().any(|&e| e) {
            scale = scale.max(qp.penalty / START_MU);
        }
        let mu = START_MU * scale;
        for j in 0..nr {
            let free = rows.h[j] - rows.ct[j] * self.t;
            if rows.elastic[j] {
                // The central point of min P sigma s.t. sigma >= 0, sigma >= -free at this
                // barrier parameter: s z = sigma ez = mu, z + ez = P, s - sigma = free.
                let p = qp.penalty;
                let fp = free * p;
                let z = 2.0 * mu * p / (fp + 2.0 * mu + (fp * fp + 4.0 * mu * mu).sqrt());
                let z = z.clamp(1e-300, p * (1.0 - 1e-12));
                self.rz[j] = z;
                self.ez[j] = p - z;
                self.rs[j] = mu / z;
                self.sig[j] = mu / (p - z);
            } else {
                self.rs[j] = free.max(START_SLACK);
                self.rz[j] = mu / self.rs[j];
                self.sig[j] = 0.0;
                self.ez[j] = 0.0;
            }
        }
        for i in 0..d.n - 1 {
            let room = [qp.u_hi[i], -qp.u_lo[i], qp.r_hi[i], -qp.r_lo[i]];
            for (k, r) in room.iter().enumerate() {
                let s = r.max(START_SLACK);
                self.bs[4 * i + k] = s;
                self.bz[4 * i + k] = mu / s;
            }
        }
        self.balance_duals(qp);
    }

    /// Makes the first iterate dual feasible where that costs nothing: the epigraph rows'
    /// multipliers are scaled to sum to the epigraph variable's price, and the dynamics
    /// multipliers are the backward recursion that zeroes every state's stationarity
    /// residual. A start with the row multipliers at their central values but the costates
    /// at zero has a stationarity residual of the penalty times the number of violated rows
    /// in every stage, which the first Newton steps can only remove with enormous primal
    /// steps.
    fn balance_duals(&mut self, qp: &StageQp) {
        let d = self.d;
        let (n, nz) = (d.n, d.nz);
        let rows = &qp.rows;
        if d.epigraph {
            let sum: f64 = (0..rows.len())
                .filter(|&j| rows.ct[j] != 0.0 && !rows.elastic[j])
                .map(|j| -rows.ct[j] * self.rz[j])
                .sum();
            if sum > 0.0 && qp.qt > 0.0 {
                let f = qp.qt / sum;
                for j in 0..rows.len() {
                    if rows.ct[j] != 0.0 && !rows.elastic[j] {
                        self.rz[j] *= f;
                    }
                }
            }
        }
        // rd_dz_i = qz_i + sum_j z_j g_j + A_i' y_i - y_{i-1} = 0 at dz = 0, u = 0.
        let mut next = [0.0; super::recursion::MAX_NW];
        for i in (1..n).rev() {
            let mut v = [0.0; super::recursion::MAX_NW];
            v[..nz].copy_from_slice(&qp.qz[i * nz..(i + 1) * nz]);
            for j in rows.of_stage(i) {
                for c in 0..nz {
                    v[c] += self.rz[j] * rows.g[j * nz + c];
                }
            }
            if i + 1 < n {
                let a = qp.a_of(i);
                for c in 0..nz {
                    for r in 0..nz {
                        v[c] += a[r * nz + c] * next[r];
                    }
                }
            }
            self.y[(i - 1) * nz..i * nz].copy_from_slice(&v[..nz]);
            next = v;
        }
    }

    /// `self = base + alpha step`.
    pub fn assign_step(&mut self, base: &Iterate, step: &Iterate, alpha: f64) {
        fn axpy(out: &mut [f64], a: &[f64], b: &[f64], alpha: f64) {
            for ((o, x), d) in out.iter_mut().zip(a).zip(b) {
                *o = x + alpha * d;
            }
        }
        axpy(&mut self.dz, &base.dz, &step.dz, alpha);
        axpy(&mut self.u, &base.u, &step.u, alpha);
        axpy(&mut self.sig, &base.sig, &step.sig, alpha);
        axpy(&mut self.y, &base.y, &step.y, alpha);
        axpy(&mut self.bs, &base.bs, &step.bs, alpha);
        axpy(&mut self.bz, &base.bz, &step.bz, alpha);
        axpy(&mut self.rs, &base.rs, &step.rs, alpha);
        axpy(&mut self.rz, &base.rz, &step.rz, alpha);
        axpy(&mut self.ez, &base.ez, &step.ez, alpha);
        self.t = base.t + alpha * step.t;
    }

    /// `self += alpha step`.
    pub fn add_step(&mut self, step: &Iterate, alpha: f64) {
        fn axpy(out: &mut [f64], d: &[f64], alpha: f64) {
            for (o, x) in out.iter_mut().zip(d) {
                *o += alpha * x;
            }
        }
        axpy(&mut self.dz, &step.dz, alpha);
        axpy(&mut self.u, &step.u, alpha);
        axpy(&mut self.sig, &step.sig, alpha);
        axpy(&mut self.y, &step.y, alpha);
        axpy(&mut self.bs, &step.bs, alpha);
        axpy(&mut self.bz, &step.bz, alpha);
        axpy(&mut self.rs, &step.rs, alpha);
        axpy(&mut self.rz, &step.rz, alpha);
        axpy(&mut self.ez, &step.ez, alpha);
        self.t += alpha * step.t;
    }

    pub fn write(&self, qp: &StageQp, out: &mut StageSolution) {
        out.dz.copy_from_slice(&self.dz);
        out.u.copy_from_slice(&self.u);
        out.t = self.t;
        for j in 0..qp.rows.len() {
            out.sigma[j] = if qp.rows.elastic[j] { self.sig[j] } else { 0.0 };
            out.row_dual[j] = self.rz[j];
        }
    }
}

/// Convergence measures of an iterate.
#[derive(Debug, Clone, Copy)]
pub(super) struct Measures {
    pub primal: f64,
    pub dual: f64,
    pub gap: f64,
    /// The scale the gap is measured against: `max(1, |objective|)`.
    pub gap_scale: f64,
}

impl Measures {
    pub fn worst(&self) -> f64 {
        self.primal.max(self.dual).max(self.gap)
    }
}

/// Residuals of an iterate: stationarity per variable (`rd_*`), dynamics (`re`), and the
/// inequalities (`bri` for the bounds, `rri` for the rows).
#[derive(Debug, Default)]
pub(super) struct Residual {
    d: Dims,
    pub rd_dz: Vec<f64>,
    pub rd_u: Vec<f64>,
    pub rd_t: f64,
    pub rd_sig: Vec<f64>,
    pub re: Vec<f64>,
    pub bri: Vec<f64>,
    pub rri: Vec<f64>,
}

/// Running maxima of the residuals and their scales.
#[derive(Debug, Default)]
struct Norms {
    primal: f64,
    dual: f64,
    primal_scale: f64,
    dual_scale: f64,
    gap: f64,
    objective: f64,
}

impl Residual {
    pub fn resize(&mut self, d: Dims, nr: usize) {
        self.d = d;
        let m = d.n - 1;
        size(&mut self.rd_dz, d.n * d.nz);
        size(&mut self.rd_u, m);
        size(&mut self.re, m * d.nz);
        size(&mut self.bri, 4 * m);
        for v in [&mut self.rd_sig, &mut self.rri] {
            size(v, nr);
        }
    }

    /// Every residual of `it` and its convergence measures.
    pub fn compute(&mut self, qp: &StageQp, it: &Iterate) -> Measures {
        let mut nm = Norms {
            primal_scale: 1.0,
            dual_scale: 1.0,
            objective: qp.qt * it.t,
            ..Norms::default()
        };
        self.stationarity(qp, it, &mut nm);
        self.primal(qp, it, &mut nm);
        let gap_scale = 1.0_f64.max(nm.objective.abs());
        Measures {
            primal: nm.primal / nm.primal_scale,
            dual: nm.dual / nm.dual_scale,
            gap: nm.gap / gap_scale,
            gap_scale,
        }
    }

    /// The stationarity residuals of `it` only; the primal ones are set to zero (the
    /// right-hand side of a refinement step).
    pub fn compute_stationarity(&mut self, qp: &StageQp, it: &Iterate) {
        let mut nm = Norms::default();
        self.stationarity(qp, it, &mut nm);
        self.re.fill(0.0);
        self.bri.fill(0.0);
        self.rri.fill(0.0);
    }

    fn stationarity(&mut self, qp: &StageQp, it: &Iterate, nm: &mut Norms) {
        let d = self.d;
        let (n, nz) = (d.n, d.nz);
        let rows = &qp.rows;
        self.rd_t = qp.qt;
        for i in 0..n {
            let dz = &it.dz[i * nz..(i + 1) * nz];
            let rd = &mut self.rd_dz[i * nz..(i + 1) * nz];
            let h = &qp.hzz[i * nz * nz..(i + 1) * nz * nz];
            for r in 0..nz {
                let mut hv = 0.0;
                for c in 0..nz {
                    hv += h[r * nz + c] * dz[c];
                }
                let q = qp.qz[i * nz + r];
                nm.objective += dz[r] * (0.5 * hv + q);
                nm.dual_scale = nm.dual_scale.max(hv.abs()).max(q.abs());
                rd[r] = hv + q;
            }
            if i + 1 < n {
                let a = qp.a_of(i);
                for c in 0..nz {
                    let mut acc = qp.hzu[i * nz + c] * it.u[i];
                    for r in 0..nz {
                        acc += a[r * nz + c] * it.y[i * nz + r];
                    }
                    rd[c] += acc;
                }
            }
            if i > 0 {
                for c in 0..nz {
                    rd[c] -= it.y[(i - 1) * nz + c];
                }
            }
            for j in rows.of_stage(i) {
                let g = &rows.g[j * nz..(j + 1) * nz];
                for c in 0..nz {
                    rd[c] += it.rz[j] * g[c];
                }
                self.rd_t += it.rz[j] * rows.ct[j];
                if rows.elastic[j] {
                    let r = qp.penalty - it.rz[j] - it.ez[j];
                    self.rd_sig[j] = r;
                    nm.dual = nm.dual.max(r.abs() / qp.penalty.max(1.0));
                    nm.objective += qp.penalty * it.sig[j];
                } else {
                    self.rd_sig[j] = 0.0;
                }
            }
            if i == 0 {
                // dz_0 is not a variable.
                rd.fill(0.0);
            }
            for r in rd.iter() {
                nm.dual = nm.dual.max(r.abs());
            }
        }
        nm.dual = nm.dual.max(self.rd_t.abs());
        nm.dual_scale = nm.dual_scale.max(qp.qt.abs());
        let m = n - 1;
        for i in 0..m {
            let u = it.u[i];
            let up = if i > 0 { it.u[i - 1] } else { 0.0 };
            let (un, hup_next, hpp_next) = if i + 1 < m {
                (it.u[i + 1], qp.hup[i + 1], qp.hpp[i + 1])
            } else {
                (0.0, 0.0, 0.0)
            };
            let dz = &it.dz[i * nz..(i + 1) * nz];
            let mut hzu = 0.0;
            for c in 0..nz {
                hzu += qp.hzu[i * nz + c] * dz[c];
            }
            let hv = (qp.huu[i] + hpp_next) * u + qp.hup[i] * up + hup_next * un + hzu;
            nm.objective += u * (0.5 * qp.huu[i] * u + qp.hup[i] * up + qp.qu[i] + hzu)
                + 0.5 * qp.hpp[i] * up * up;
            let mut rd = hv + qp.qu[i];
            for r in 0..nz {
                rd += qp.b[i * nz + r] * it.y[i * nz + r];
            }
            let b = &it.bz[4 * i..4 * i + 4];
            rd += b[0] - b[1] + b[2] - b[3];
            if i + 1 < m {
                let bn = &it.bz[4 * (i + 1)..4 * (i + 1) + 4];
                rd -= bn[2] - bn[3];
            }
            self.rd_u[i] = rd;
            nm.dual_scale = nm.dual_scale.max(hv.abs()).max(qp.qu[i].abs());
            nm.dual = nm.dual.max(rd.abs());
        }
    }

    fn primal(&mut self, qp: &StageQp, it: &Iterate, nm: &mut Norms) {
        let d = self.d;
        let (n, nz) = (d.n, d.nz);
        let rows = &qp.rows;
        for i in 0..n - 1 {
            let a = qp.a_of(i);
            for r in 0..nz {
                let mut acc = qp.b[i * nz + r] * it.u[i] - it.dz[(i + 1) * nz + r];
                for c in 0..nz {
                    acc += a[r * nz + c] * it.dz[i * nz + c];
                }
                self.re[i * nz + r] = acc;
                nm.primal = nm.primal.max(acc.abs());
            }
        }
        for i in 0..n {
            let dz = &it.dz[i * nz..(i + 1) * nz];
            for j in rows.of_stage(i) {
                let g = &rows.g[j * nz..(j + 1) * nz];
                let mut gv = rows.ct[j] * it.t - it.sig[j];
                for c in 0..nz {
                    gv += g[c] * dz[c];
                }
                let r = gv + it.rs[j] - rows.h[j];
                self.rri[j] = r;
                nm.primal = nm.primal.max(r.abs());
                nm.primal_scale = nm.primal_scale.max(rows.h[j].abs()).max(it.rs[j]);
                nm.gap += it.rs[j] * it.rz[j];
                if rows.elastic[j] {
                    nm.gap += it.sig[j] * it.ez[j];
                }
            }
        }
        for i in 0..n - 1 {
            let u = it.u[i];
            let up = if i > 0 { it.u[i - 1] } else { 0.0 };
            let s = &it.bs[4 * i..4 * i + 4];
            let ri = [
                u + s[0] - qp.u_hi[i],
                -u + s[1] + qp.u_lo[i],
                u - up + s[2] - qp.r_hi[i],
                -(u - up) + s[3] + qp.r_lo[i],
            ];
            for k in 0..4 {
                self.bri[4 * i + k] = ri[k];
                nm.primal = nm.primal.max(ri[k].abs());
                nm.primal_scale = nm.primal_scale.max(s[k]);
                nm.gap += s[k] * it.bz[4 * i + k];
            }
            for b in [qp.u_hi[i], qp.u_lo[i], qp.r_hi[i], qp.r_lo[i]] {
                nm.primal_scale = nm.primal_scale.max(b.abs());
            }
        }
    }
}

/// Barrier weights, complementarity targets, the recursion and the step.
#[derive(Debug, Default)]
pub(super) struct Newton {
    d: Dims,
    rec: Recursion,
    /// Barrier weights of the bound pairs and effective weights of the rows.
    bw: Vec<f64>,
    rw: Vec<f64>,
    /// `vv` of each pair and each row's share of its stage gradient.
    bvv: Vec<f64>,
    rvv: Vec<f64>,
    evv: Vec<f64>,
    rvt: Vec<f64>,
    /// Complementarity targets `rc` of the bounds, rows and elastic slacks.
    rc_b: Vec<f64>,
    rc_r: Vec<f64>,
    rc_e: Vec<f64>,
    /// Stage gradients `[u, x]`.
    g: Vec<f64>,
    /// The step, and a refinement correction.
    pub step: Iterate,
    corr: Iterate,
}

impl Newton {
    pub fn resize(&mut self, d: Dims, nr: usize) {
        self.d = d;
        self.rec.resize(d);
        let m = d.n - 1;
        for v in [&mut self.bw, &mut self.bvv, &mut self.rc_b] {
            size(v, 4 * m);
        }
        for v in [
            &mut self.rw,
            &mut self.rvv,
            &mut self.evv,
            &mut self.rvt,
            &mut self.rc_r,
            &mut self.rc_e,
        ] {
            size(v, nr);
        }
        size(&mut self.g, d.n * d.nw);
        self.step.resize(d, nr);
        self.corr.resize(d, nr);
    }

    /// Barrier weights of `it` and the backward matrix pass of the recursion.
    pub fn factor(&mut self, qp: &StageQp, it: &Iterate) -> Result<(), Fault> {
        let d = self.d;
        let nz = d.nz;
        let rows = &qp.rows;
        for k in 0..it.bs.len() {
            self.bw[k] = it.bz[k] / it.bs[k];
        }
        for j in 0..rows.len() {
            let wa = it.rz[j] / it.rs[j];
            self.rw[j] = if rows.elastic[j] {
                let wb = it.ez[j] / it.sig[j];
                wa * wb / (wa + wb)
            } else {
                wa
            };
        }
        let (bw, rw) = (&self.bw, &self.rw);
        let (ip, itx) = (1 + d.ip(), 1 + d.it());
        let n = d.n;
        self.rec.factor(qp, |i, q: &mut StageMatrix| {
            let h = &qp.hzz[i * nz * nz..(i + 1) * nz * nz];
            for r in 0..nz {
                for c in 0..=r {
                    q[1 + r][1 + c] += h[r * nz + c];
                }
            }
            for j in rows.of_stage(i) {
                let w = rw[j];
                let g = &rows.g[j * nz..(j + 1) * nz];
                for r in 0..nz {
                    let wg = w * g[r];
                    for c in 0..=r {
                        q[1 + r][1 + c] += wg * g[c];
                    }
                }
                if d.epigraph && rows.ct[j] != 0.0 {
                    let wc = w * rows.ct[j];
                    for c in 0..nz {
                        q[itx][1 + c] += wc * g[c];
                    }
                    q[itx][itx] += wc * rows.ct[j];
                }
            }
            if i + 1 < n {
                let b = &bw[4 * i..4 * i + 4];
                let rate = b[2] + b[3];
                q[0][0] += qp.huu[i] + b[0] + b[1] + rate;
                for c in 0..nz {
                    q[1 + c][0] += qp.hzu[i * nz + c];
                }
                q[ip][0] += qp.hup[i] - rate;
                q[ip][ip] += qp.hpp[i] + rate;
            }
        })
    }

    /// `rc = s z`: the affine-scaling (predictor) targets.
    pub fn target_affine(&mut self, qp: &StageQp, it: &Iterate) {
        for k in 0..it.bs.len() {
            self.rc_b[k] = it.bs[k] * it.bz[k];
        }
        for j in 0..qp.rows.len() {
            self.rc_r[j] = it.rs[j] * it.rz[j];
            self.rc_e[j] = it.sig[j] * it.ez[j];
        }
    }

    /// `rc = s z + ds dz - target` with the current step as the affine one: Mehrotra's
    /// corrector.
    pub fn target_corrector(&mut self, qp: &StageQp, it: &Iterate, target: f64) {
        let st = &self.step;
        for k in 0..it.bs.len() {
            self.rc_b[k] = it.bs[k] * it.bz[k] + st.bs[k] * st.bz[k] - target;
        }
        for j in 0..qp.rows.len() {
            self.rc_r[j] = it.rs[j] * it.rz[j] + st.rs[j] * st.rz[j] - target;
            self.rc_e[j] = if qp.rows.elastic[j] {
                it.sig[j] * it.ez[j] + st.sig[j] * st.ez[j] - target
            } else {
                0.0
            };
        }
    }

    /// The Newton step for the residuals `res` and the current targets, into `self.step`.
    pub fn solve(&mut self, qp: &StageQp, it: &Iterate, res: &Residual) -> Result<(), Fault> {
        let mut step = std::mem::take(&mut self.step);
        let r = self.solve_into(qp, it, res, false, &mut step);
        self.step = step;
        r
    }

    /// One step of iterative refinement: `err` holds the stationarity residual of the full
    /// step; the correction solves the same system with only that right-hand side.
    pub fn refine(&mut self, qp: &StageQp, it: &Iterate, err: &Residual) -> Result<(), Fault> {
        let mut corr = std::mem::take(&mut self.corr);
        let r = self.solve_into(qp, it, err, true, &mut corr);
        if r.is_ok() {
            self.step.add_step(&corr, 1.0);
        }
        self.corr = corr;
        r
    }

    fn solve_into(
        &mut self,
        qp: &StageQp,
        it: &Iterate,
        res: &Residual,
        zero_targets: bool,
        out: &mut Iterate,
    ) -> Result<(), Fault> {
        let d = self.d;
        let (n, nz, nw, nx) = (d.n, d.nz, d.nw, d.nx);
        let rows = &qp.rows;
        let rc = |v: &[f64], k: usize| if zero_targets { 0.0 } else { v[k] };
        for k in 0..it.bs.len() {
            self.bvv[k] = (it.bz[k] * res.bri[k] - rc(&self.rc_b, k)) / it.bs[k];
        }
        for j in 0..rows.len() {
            let vv = (it.rz[j] * res.rri[j] - rc(&self.rc_r, j)) / it.rs[j];
            self.rvv[j] = vv;
            self.rvt[j] = if rows.elastic[j] {
                // sigma is its own slack: its pair has no primal residual.
                let evv = -rc(&self.rc_e, j) / it.sig[j];
                let wa = it.rz[j] / it.rs[j];
                let wb = it.ez[j] / it.sig[j];
                self.evv[j] = evv;
                (wb * vv - wa * evv + wa * res.rd_sig[j]) / (wa + wb)
            } else {
                vv
            };
        }
        // Stage gradients [u, dz, u_prev, t].
        let (ip, itx) = (1 + d.ip(), 1 + d.it());
        for i in 0..n {
            let g = &mut self.g[i * nw..(i + 1) * nw];
            g.fill(0.0);
            g[1..1 + nz].copy_from_slice(&res.rd_dz[i * nz..(i + 1) * nz]);
            if i == 0 && d.epigraph {
                g[itx] = res.rd_t;
            }
            for j in rows.of_stage(i) {
                let v = self.rvt[j];
                for c in 0..nz {
                    g[1 + c] += rows.g[j * nz + c] * v;
                }
                if d.epigraph {
                    g[itx] += rows.ct[j] * v;
                }
            }
            if i + 1 < n {
                let b = &self.bvv[4 * i..4 * i + 4];
                g[0] = res.rd_u[i] + b[0] - b[1] + b[2] - b[3];
                g[ip] = -(b[2] - b[3]);
            }
        }
        self.rec.solve(qp, &self.g, &res.re, &mut out.y)?;
        for i in 0..n {
            out.dz[i * nz..(i + 1) * nz].copy_from_slice(&self.rec.xs[i * nx..i * nx + nz]);
        }
        out.u.copy_from_slice(&self.rec.us[..n - 1]);
        out.t = if d.epigraph { self.rec.xs[d.it()] } else { 0.0 };
        // Slack and multiplier steps of every pair.
        for i in 0..n - 1 {
            let du = out.u[i];
            let dup = if i > 0 { out.u[i - 1] } else { 0.0 };
            let gdv = [du, -du, du - dup, -(du - dup)];
            for k in 0..4 {
                let p = 4 * i + k;
                out.bs[p] = -res.bri[p] - gdv[k];
                out.bz[p] = self.bw[p] * gdv[k] + self.bvv[p];
            }
        }
        for i in 0..n {
            let dz = &out.dz[i * nz..(i + 1) * nz];
            for j in rows.of_stage(i) {
                let g = &rows.g[j * nz..(j + 1) * nz];
                let mut a = rows.ct[j] * out.t;
                for c in 0..nz {
                    a += g[c] * dz[c];
                }
                let wa = it.rz[j] / it.rs[j];
                if rows.elastic[j] {
                    let wb = it.ez[j] / it.sig[j];
                    let ds = (wa * a + self.rvv[j] + self.evv[j] - res.rd_sig[j]) / (wa + wb);
                    let ar = a - ds;
                    out.sig[j] = ds;
                    out.rs[j] = -res.rri[j] - ar;
                    out.rz[j] = wa * ar + self.rvv[j];
                    out.ez[j] = -wb * ds + self.evv[j];
                } else {
                    out.sig[j] = 0.0;
                    out.rs[j] = -res.rri[j] - a;
                    out.rz[j] = wa * a + self.rvv[j];
                    out.ez[j] = 0.0;
                }
            }
        }
        Ok(())
    }

    /// Largest step in `(0, 1]` along `self.step` that keeps every pair of `it` positive.
    pub fn step_length(&self, qp: &StageQp, it: &Iterate) -> f64 {
        fn limit(v: &[f64], dv: &[f64], mut alpha: f64) -> f64 {
            for (&a, &d) in v.iter().zip(dv) {
                if a + alpha * d < 0.0 {
                    alpha = -a / d;
                }
            }
            alpha
        }
        let st = &self.step;
        let mut a = limit(&it.bs, &st.bs, 1.0);
        a = limit(&it.bz, &st.bz, a);
        a = limit(&it.rs, &st.rs, a);
        a = limit(&it.rz, &st.rz, a);
        for j in 0..qp.rows.len() {
            if qp.rows.elastic[j] {
                if it.sig[j] + a * st.sig[j] < 0.0 {
                    a = -it.sig[j] / st.sig[j];
                }
                if it.ez[j] + a * st.ez[j] < 0.0 {
                    a = -it.ez[j] / st.ez[j];
                }
            }
        }
        a
    }

    /// The sum and number of the complementarity products after a step of length `a`.
    pub fn products_after(&self, qp: &StageQp, it: &Iterate, a: f64) -> (f64, usize) {
        let st = &self.step;
        let mut sum = 0.0;
        for k in 0..it.bs.len() {
            sum += (it.bs[k] + a * st.bs[k]) * (it.bz[k] + a * st.bz[k]);
        }
        let mut count = it.bs.len();
        for j in 0..qp.rows.len() {
            sum += (it.rs[j] + a * st.rs[j]) * (it.rz[j] + a * st.rz[j]);
            count += 1;
            if qp.rows.elastic[j] {
                sum += (it.sig[j] + a * st.sig[j]) * (it.ez[j] + a * st.ez[j]);
                count += 1;
            }
        }
        (sum, count)
    }
}
