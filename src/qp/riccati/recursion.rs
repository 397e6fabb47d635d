//! The Riccati recursion that solves one interior-point Newton system of a [`StageQp`].
//!
//! The Newton system is itself an equality-constrained QP over the stages, with the stage
//! Hessians `Q_i` (the QP's cost plus the barrier weights of the stage's inequalities) and
//! gradients `g_i`. Each stage's inputs are written in the augmented state
//! `x_i = (dz_i, u_{i-1}, t)`: the rate rows couple `u_i` with `u_{i-1}` and the epigraph rows
//! every stage with `t`, and carrying both in the state makes every term local to one stage.
//! Stage vectors are ordered `[u_i, x_i]` (input first), so one Cholesky factorisation of the
//! stage matrix yields the feedback gain and, as its trailing block, the factor of the next
//! value-function Hessian (the square-root form: `P_i = L_i L_i'` is never formed, so it
//! cannot lose definiteness to round-off when barrier weights span many orders of magnitude).

use crate::qp::StageQp;

/// Largest stage vector this recursion handles (`nz + 3`): state dimensions up to 10.
pub(crate) const MAX_NW: usize = 13;

/// Why the recursion failed.
pub(crate) type Fault = &'static str;

/// Stage layout of the augmented state and the stage vector.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Dims {
    pub n: usize,
    pub nz: usize,
    /// Augmented state: `dz`, the previous input, and `t` when present.
    pub nx: usize,
    /// Stage vector `[u, x]`.
    pub nw: usize,
    pub epigraph: bool,
}

impl Dims {
    pub fn of(qp: &StageQp) -> Dims {
        let nx = qp.nz + 1 + usize::from(qp.epigraph);
        Dims {
            n: qp.n,
            nz: qp.nz,
            nx,
            nw: nx + 1,
            epigraph: qp.epigraph,
        }
    }

    /// Index of the previous input in the augmented state.
    #[inline]
    pub fn ip(&self) -> usize {
        self.nz
    }

    /// Index of the epigraph variable in the augmented state.
    #[inline]
    pub fn it(&self) -> usize {
        self.nz + 1
    }
}

/// Factors and solution buffers of the recursion, reused across solves.
#[derive(Debug, Default)]
pub(crate) struct Recursion {
    dims: Dims,
    /// Value-function factors `L_i` (`nx x nx`, lower, row-major).
    l: Vec<f64>,
    /// Feedback gains `K_i` (`nx`), input pivots `Quu_i`.
    k: Vec<f64>,
    quu: Vec<f64>,
    /// Vector pass: value-function gradients `p_i` (`nx`), feedforwards.
    p: Vec<f64>,
    kff: Vec<f64>,
    /// Augmented states of the forward pass (`nx` per stage).
    pub xs: Vec<f64>,
    /// Inputs of the forward pass.
    pub us: Vec<f64>,
}

/// The stage matrix `Q_i` in `[u, x]` order, `MAX_NW x MAX_NW` storage.
pub(crate) type StageMatrix = [[f64; MAX_NW]; MAX_NW];

impl Recursion {
    /// Sizes the buffers for `dims`.
    pub fn resize(&mut self, dims: Dims) {
        self.dims = dims;
        let (n, nx) = (dims.n, dims.nx);
        self.l.resize(n * nx * nx, 0.0);
        self.k.resize(n * nx, 0.0);
        self.quu.resize(n, 0.0);
        self.p.resize(n * nx, 0.0);
        self.kff.resize(n, 0.0);
        self.xs.resize(n * nx, 0.0);
        self.us.resize(n, 0.0);
    }

    /// The backward matrix pass. `stage(i, q)` adds stage `i`'s own Hessian (in `[u, x]`
    /// order; the last stage has no input, its `u` row and column are ignored) to the zeroed
    /// matrix `q`.
    pub fn factor(
        &mut self,
        qp: &StageQp,
        mut stage: impl FnMut(usize, &mut StageMatrix),
    ) -> Result<(), Fault> {
        let d = self.dims;
        let (n, nz, nx, nw) = (d.n, d.nz, d.nx, d.nw);
        let mut q: StageMatrix = [[0.0; MAX_NW]; MAX_NW];
        // Terminal stage: its state block only.
        stage(n - 1, &mut q);
        {
            let mut qx: StageMatrix = [[0.0; MAX_NW]; MAX_NW];
            for r in 0..nx {
                for c in 0..=r {
                    qx[r][c] = q[r + 1][c + 1];
                }
            }
            if qx.iter().take(nx).flatten().any(|v| !v.is_finite()) {
                return Err("a non-finite stage Hessian");
            }
            let lf = &mut self.l[(n - 1) * nx * nx..n * nx * nx];
            psd_cholesky(&mut qx, nx);
            for r in 0..nx {
                for c in 0..nx {
                    lf[r * nx + c] = if c <= r { qx[r][c] } else { 0.0 };
                }
            }
        }
        let mut m = [[0.0; MAX_NW]; MAX_NW];
        for i in (0..n - 1).rev() {
            for row in q.iter_mut().take(nw) {
                row[..nw].fill(0.0);
            }
            stage(i, &mut q);
            let a = qp.a_of(i);
            let b = &qp.b[i * nz..(i + 1) * nz];
            let ln = &self.l[(i + 1) * nx * nx..(i + 2) * nx * nx];
            // Columns of M = L' [B A] (nx x nw, [u, x] order): M'M = [B A]' P [B A]. The
            // column of the previous input is zero (no dynamics row reads it).
            for r in 0..nx {
                // (L' v)_r = sum_{m >= r} L[m][r] v[m].
                let mut mu = 0.0;
                for mm in r..nz {
                    mu += ln[mm * nx + r] * b[mm];
                }
                if r <= d.ip() {
                    // The previous-input copy of the next state is u.
                    mu += ln[d.ip() * nx + r];
                }
                m[r][0] = mu;
                for c in 0..nz {
                    let mut acc = 0.0;
                    for mm in r..nz {
                        acc += ln[mm * nx + r] * a[mm * nz + c];
                    }
                    m[r][1 + c] = acc;
                }
                m[r][1 + d.ip()] = 0.0;
                if d.epigraph {
                    m[r][1 + d.it()] = ln[d.it() * nx + r];
                }
            }
            for r in 0..nw {
                for c in 0..=r {
                    let mut acc = q[r][c];
                    for mm in 0..nx {
                        acc += m[mm][r] * m[mm][c];
                    }
                    q[r][c] = acc;
                }
            }
            if (0..nw).any(|r| (0..=r).any(|c| !q[r][c].is_finite())) {
                return Err("a non-finite Riccati factor");
            }
            let floor = 1e-14 * (1.0 + q[0][0].abs());
            q[0][0] = q[0][0].max(floor);
            psd_cholesky(&mut q, nw);
            let luu = q[0][0];
            if !(luu > 0.0) {
                return Err("an input without curvature");
            }
            self.quu[i] = luu * luu;
            let kg = &mut self.k[i * nx..(i + 1) * nx];
            for r in 0..nx {
                kg[r] = -q[r + 1][0] / luu;
            }
            let lf = &mut self.l[i * nx * nx..(i + 1) * nx * nx];
            for r in 0..nx {
                for c in 0..nx {
                    lf[r * nx + c] = if c <= r { q[r + 1][c + 1] } else { 0.0 };
                }
            }
        }
        Ok(())
    }

    /// Backward vector pass and forward rollout for the stage gradients `g` (`nw` per stage,
    /// `[u, x]` order) and dynamics offsets `c` (`nz` per interval: the next `dz` is
    /// `A dz + B u + c`). Writes the augmented states and inputs into `xs` / `us` and the
    /// costates of the dynamics (`nz` per interval) into `dy`.
    pub fn solve(
        &mut self,
        qp: &StageQp,
        g: &[f64],
        c: &[f64],
        dy: &mut [f64],
    ) -> Result<(), Fault> {
        let d = self.dims;
        let (n, nz, nx, nw) = (d.n, d.nz, d.nx, d.nw);
        let last = n - 1;
        self.p[last * nx..n * nx].copy_from_slice(&g[last * nw + 1..last * nw + 1 + nx]);
        let mut tmp = [0.0; MAX_NW];
        for i in (0..last).rev() {
            let (lo, hi) = self.p.split_at_mut((i + 1) * nx);
            let pn = &hi[..nx];
            let ln = &self.l[(i + 1) * nx * nx..(i + 2) * nx * nx];
            // tmp = P_{i+1} cbar + p_{i+1}, cbar = (c_i, 0, 0).
            p_mul_offset(ln, nx, &c[i * nz..(i + 1) * nz], &mut tmp);
            for r in 0..nx {
                tmp[r] += pn[r];
            }
            let a = qp.a_of(i);
            let b = &qp.b[i * nz..(i + 1) * nz];
            let gi = &g[i * nw..(i + 1) * nw];
            // q_u = g_u + Bbar' tmp, Bbar = (b, 1, 0).
            let mut qu = gi[0] + tmp[d.ip()];
            for r in 0..nz {
                qu += b[r] * tmp[r];
            }
            let kff = -qu / self.quu[i];
            self.kff[i] = kff;
            let kg = &self.k[i * nx..(i + 1) * nx];
            let pi = &mut lo[i * nx..(i + 1) * nx];
            // p_i = g_x + Abar' tmp + K' q_u.
            for col in 0..nz {
                let mut acc = gi[1 + col];
                for r in 0..nz {
                    acc += a[r * nz + col] * tmp[r];
                }
                pi[col] = acc + kg[col] * qu;
            }
            pi[d.ip()] = gi[1 + d.ip()] + kg[d.ip()] * qu;
            if d.epigraph {
                pi[d.it()] = gi[1 + d.it()] + tmp[d.it()] + kg[d.it()] * qu;
            }
        }
        // Stage 0: dz_0 = 0 and u_{-1} = 0 are fixed; t minimises the value function.
        let x0 = &mut self.xs[..nx];
        x0.fill(0.0);
        if d.epigraph {
            let l0 = &self.l[..nx * nx];
            let it = d.it();
            let ptt: f64 = (0..=it).map(|m| l0[it * nx + m] * l0[it * nx + m]).sum();
            if !(ptt > 0.0 && ptt.is_finite()) {
                return Err("the epigraph variable has no curvature");
            }
            x0[it] = -self.p[it] / ptt;
        }
        for i in 0..last {
            let (cur, next) = self.xs.split_at_mut((i + 1) * nx);
            let xi = &cur[i * nx..];
            let kg = &self.k[i * nx..(i + 1) * nx];
            let mut u = self.kff[i];
            for r in 0..nx {
                u += kg[r] * xi[r];
            }
            self.us[i] = u;
            let a = qp.a_of(i);
            let b = &qp.b[i * nz..(i + 1) * nz];
            let xn = &mut next[..nx];
            for r in 0..nz {
                let mut acc = c[i * nz + r] + b[r] * u;
                for col in 0..nz {
                    acc += a[r * nz + col] * xi[col];
                }
                xn[r] = acc;
            }
            xn[d.ip()] = u;
            if d.epigraph {
                xn[d.it()] = xi[d.it()];
            }
        }
        self.us[last] = 0.0;
        if self.xs.iter().any(|v| !v.is_finite()) {
            return Err("a non-finite Newton step");
        }
        // Costates: lambda_{i+1} = P_{i+1} x_{i+1} + p_{i+1}; its dz part multiplies the
        // dynamics of interval i.
        for i in 0..last {
            let j = i + 1;
            let lj = &self.l[j * nx * nx..(j + 1) * nx * nx];
            let xj = &self.xs[j * nx..(j + 1) * nx];
            p_mul(lj, nx, xj, &mut tmp);
            for r in 0..nz {
                dy[i * nz + r] = tmp[r] + self.p[j * nx + r];
            }
        }
        Ok(())
    }
}

/// `out = L L' v` for `L` lower (`nx x nx`, row-major).
#[inline]
fn p_mul(l: &[f64], nx: usize, v: &[f64], out: &mut [f64; MAX_NW]) {
    let mut t = [0.0; MAX_NW];
    for r in 0..nx {
        let mut acc = 0.0;
        for m in r..nx {
            acc += l[m * nx + r] * v[m];
        }
        t[r] = acc;
    }
    for r in 0..nx {
        let mut acc = 0.0;
        for m in 0..=r {
            acc += l[r * nx + m] * t[m];
        }
        out[r] = acc;
    }
}

/// `out = L L' (c, 0, ..)` for an offset `c` on the first `c.len()` components.
#[inline]
fn p_mul_offset(l: &[f64], nx: usize, c: &[f64], out: &mut [f64; MAX_NW]) {
    let nz = c.len();
    let mut t = [0.0; MAX_NW];
    for r in 0..nz {
        let mut acc = 0.0;
        for m in r..nz {
            acc += l[m * nx + r] * c[m];
        }
        t[r] = acc;
    }
    for r in 0..nx {
        let mut acc = 0.0;
        for m in 0..=r.min(nz - 1) {
            acc += l[r * nx + m] * t[m];
        }
        out[r] = acc;
    }
}

/// In-place lower Cholesky factor of the positive semidefinite leading `dim x dim` block
/// (only its lower triangle is read). A pivot that round-off has driven to (or below) zero
/// relative to its diagonal marks a direction without curvature: its column is left zero.
#[inline]
pub(crate) fn psd_cholesky(m: &mut StageMatrix, dim: usize) {
    for j in 0..dim {
        let diag = m[j][j];
        let mut dj = diag;
        for k in 0..j {
            dj -= m[j][k] * m[j][k];
        }
        if dj.is_nan() || dj <= 1e-300 + 0.0 * diag.abs() {
            for row in m.iter_mut().take(dim).skip(j) {
                row[j] = 0.0;
            }
            continue;
        }
        let r = dj.sqrt();
        let inv = 1.0 / r;
        m[j][j] = r;
        for i in j + 1..dim {
            let mut v = m[i][j];
            for k in 0..j {
                v -= m[i][k] * m[j][k];
            }
            m[i][j] = v * inv;
        }
    }
}
