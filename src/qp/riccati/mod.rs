//! A structure-exploiting QP backend: a Mehrotra predictor-corrector primal-dual
//! interior-point method whose Newton systems are solved by a Riccati recursion over the
//! SQP's stages, O(N) per iteration.
//!
//! The QP `minimise 1/2 x'Px + q'x  s.t.  E x = e,  G x <= h` is solved in the form
//! `G x + s = h, s >= 0` with multipliers `y` (equalities) and `z >= 0` (inequalities), in
//! Clarabel's sign convention `Px + q + E'y + G'z = 0`. Eliminating `ds` and `dz` from each
//! Newton system leaves an equality-constrained QP with the Hessian `P + G' diag(z/s) G`,
//! which is stage-wise: [`stages`] reads the stage structure from the matrices (guided by the
//! [`StageLayout`](crate::qp::StageLayout) the assembly passes) and solves that QP by a
//! backward Riccati recursion and a forward rollout. The residuals are computed on the sparse
//! matrices themselves, so a structure misread would show up as a failure to converge, never
//! as a wrong answer reported as solved.
//!
//! A QP with the same sparsity as the last one solved (the SQP's later subproblems keep their
//! rows, and a second-order correction changes only the right-hand side) starts from that
//! solution's slacks and multipliers instead of Mehrotra's cold start: 3-6 iterations instead
//! of 8-13 on the paper's U-turn. A warm start that has not converged after a few iterations
//! is abandoned for the cold start, so it never changes which QPs are solved.

mod stages;

use super::{ClarabelBackend, CscMatrix, QpBackend, QpProblem, QpSolution, QpStatus};
use stages::{Fault, Stages};

/// The stage-wise interior-point backend. Its buffers are kept between solves, so repeated
/// solves of same-sized QPs do not allocate.
///
/// A QP it does not solve to its tolerance (iteration limit, stalled steps, a QP that does
/// not fit the stage structure, a detected infeasibility) is handed to the `fallback` solver
/// when one is set, as it is by default: the SQP then sees the reference solver's verdict on
/// exactly those QPs, and the fast path never changes a result.
#[derive(Debug)]
pub struct RiccatiBackend {
    /// Interior-point iteration limit.
    pub max_iter: u32,
    /// Relative feasibility and gap tolerance.
    pub tolerance: f64,
    /// The solver of the QPs this one does not solve; `None` reports its own status.
    pub fallback: Option<ClarabelBackend>,
    /// Number of solves handed to the fallback so far.
    pub fallbacks: u64,
    /// Start a QP with the same sparsity as the last one solved from that one's slacks and
    /// multipliers (successive SQP subproblems and second-order corrections share most of
    /// their active set); a warm start that does not converge is retried cold.
    pub warm_start: bool,
    /// Solves that started warm, and those of them that had to be retried cold.
    pub warm_starts: (u64, u64),
    stages: Stages,
    v: Vectors,
    warm: Warm,
    failure: Option<&'static str>,
}

/// The last solved QP's pattern and final slacks and multipliers.
#[derive(Debug, Default)]
struct Warm {
    valid: bool,
    m: usize,
    n: usize,
    n_eq: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    s: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
    /// |objective| at the solution, the scale of its duality gap.
    objective: f64,
}

impl Warm {
    fn matches(&self, qp: &QpProblem<'_>) -> bool {
        self.valid
            && self.m == qp.a.m
            && self.n == qp.a.n
            && self.n_eq == qp.n_eq
            && self.colptr == qp.a.colptr
            && self.rowval == qp.a.rowval
    }

    fn store(&mut self, qp: &QpProblem<'_>, v: &Vectors) {
        self.valid = true;
        self.m = qp.a.m;
        self.n = qp.a.n;
        self.n_eq = qp.n_eq;
        self.colptr.clone_from(&qp.a.colptr);
        self.rowval.clone_from(&qp.a.rowval);
        self.s.clone_from(&v.s);
        self.z.clone_from(&v.z);
        self.y.clone_from(&v.y);
        self.objective = v.objective.abs();
    }
}

impl Default for RiccatiBackend {
    fn default() -> Self {
        RiccatiBackend {
            max_iter: 60,
            tolerance: 1e-9,
            fallback: Some(ClarabelBackend::default()),
            fallbacks: 0,
            warm_start: true,
            warm_starts: (0, 0),
            stages: Stages::default(),
            v: Vectors::default(),
            warm: Warm::default(),
            failure: None,
        }
    }
}

impl RiccatiBackend {
    /// The backend without a fallback, reporting its own status on every QP (for tests and
    /// comparisons).
    pub fn standalone() -> RiccatiBackend {
        RiccatiBackend {
            max_iter: 100,
            fallback: None,
            ..RiccatiBackend::default()
        }
    }

    /// Why the last solve returned [`QpStatus::Failed`], when it was something specific (a QP
    /// that does not fit the stage structure, a breakdown of the recursion).
    pub fn last_failure(&self) -> Option<&'static str> {
        self.failure
    }
}

/// Iterates, residuals and steps of the interior-point method.
#[derive(Debug, Default)]
struct Vectors {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
    /// Dual residual `Px + q + A'(y, z)`.
    rd: Vec<f64>,
    /// Equality residual `Ex - e`.
    re: Vec<f64>,
    /// Inequality residual `Gx + s - h`.
    ri: Vec<f64>,
    px: Vec<f64>,
    ax: Vec<f64>,
    aty: Vec<f64>,
    /// Barrier weights `z / s`, and `1 / s`.
    w: Vec<f64>,
    inv_s: Vec<f64>,
    /// Complementarity target of one Newton system.
    rc: Vec<f64>,
    /// `(z ri - rc) / s`, the inequality part of the reduced right-hand side.
    vv: Vec<f64>,
    /// Reduced gradient, and a full-length row vector for `A'` products.
    g: Vec<f64>,
    rowbuf: Vec<f64>,
    dx: Vec<f64>,
    dy: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
    ds_aff: Vec<f64>,
    dz_aff: Vec<f64>,
    /// The other candidate direction when the corrector is rejected.
    dx_alt: Vec<f64>,
    dy_alt: Vec<f64>,
    ds_alt: Vec<f64>,
    dz_alt: Vec<f64>,
    /// Correction of iterative refinement.
    dx_ref: Vec<f64>,
    dy_ref: Vec<f64>,
    /// Norms of the data and of the last `A'(y, z)`.
    norm_b: f64,
    norm_q: f64,
    norm_aty: f64,
    dual_scale: f64,
    /// The last scaled dual residual.
    dual_measure: f64,
    /// The primal objective at the last residual evaluation.
    objective: f64,
}

fn fill(v: &mut Vec<f64>, n: usize, value: f64) {
    v.clear();
    v.resize(n, value);
}

/// Sets the length of a buffer that is overwritten before it is read.
fn grow(v: &mut Vec<f64>, n: usize) {
    v.resize(n, 0.0);
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, b| a.max(b.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `out = P x` for `P` stored as its upper triangle.
fn sym_mul(p: &CscMatrix, x: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..p.n {
        for k in p.colptr[c]..p.colptr[c + 1] {
            let (r, v) = (p.rowval[k], p.nzval[k]);
            out[r] += v * x[c];
            if r != c {
                out[c] += v * x[r];
            }
        }
    }
}

/// `out = A' y`.
fn tr_mul(a: &CscMatrix, y: &[f64], out: &mut [f64]) {
    for (c, o) in out.iter_mut().enumerate().take(a.n) {
        let mut acc = 0.0;
        for k in a.colptr[c]..a.colptr[c + 1] {
            acc += a.nzval[k] * y[a.rowval[k]];
        }
        *o = acc;
    }
}

/// Largest step up to `alpha` that keeps `v + alpha dv >= 0` (`v > 0`).
fn max_step(v: &[f64], dv: &[f64], mut alpha: f64) -> f64 {
    for (&a, &d) in v.iter().zip(dv) {
        // Divide only where the current step would cross the boundary.
        if a + alpha * d < 0.0 {
            alpha = -a / d;
        }
    }
    alpha
}

/// A Newton step is refined when its stationarity residual exceeds this fraction of the
/// tolerance (in the dual residual's scale).
const REFINE_FRACTION: f64 = 0.1;

/// Newton steps are refined once the scaled dual residual is below this.
const REFINE_FROM: f64 = 1e-6;

/// Least slack and multiplier of the first iterate (a guard for degenerate shifts).
const START_FLOOR: f64 = 1e-8;

/// Fraction of the distance to the boundary a step may cover.
const STEP_FRACTION: f64 = 0.99;

/// Duality gap of a warm start's first iterate, relative to the last objective.
const WARM_GAP: f64 = 1e-4;

/// Iteration limit of a warm start (warm starts that converge take 3-20).
const WARM_MAX_ITER: u32 = 25;

/// Tolerance that still counts as `AlmostSolved` when the iteration limit stops the method.
const REDUCED_TOLERANCE: f64 = 1e-6;

/// Tolerance of the primal infeasibility certificate.
const INFEASIBILITY_TOLERANCE: f64 = 1e-8;

impl QpBackend for RiccatiBackend {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        self.failure = None;
        out.iterations = 0;
        let warm = self.warm_start && self.warm.matches(qp);
        let mut status = self.attempt(qp, out, warm);
        if warm {
            self.warm_starts.0 += 1;
            if status != QpStatus::Solved {
                self.warm_starts.1 += 1;
                self.failure = None;
                let used = out.iterations;
                status = self.attempt(qp, out, false);
                out.iterations += used;
            }
        }
        if status == QpStatus::Solved {
            self.warm.store(qp, &self.v);
        } else {
            self.warm.valid = false;
        }
        match &mut self.fallback {
            Some(fb) if status != QpStatus::Solved => {
                self.fallbacks += 1;
                let own = out.iterations;
                let st = fb.solve(qp, out);
                out.iterations += own;
                st
            }
            _ => status,
        }
    }

    fn name(&self) -> &'static str {
        "riccati"
    }
}

/// Convergence measures of the current iterate.
struct Measures {
    primal: f64,
    dual: f64,
    gap: f64,
}

impl RiccatiBackend {
    fn attempt(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution, warm: bool) -> QpStatus {
        match self.run(qp, out, warm) {
            Ok(status) => status,
            Err(fault) => {
                self.failure = Some(fault);
                QpStatus::Failed
            }
        }
    }

    fn run(
        &mut self,
        qp: &QpProblem<'_>,
        out: &mut QpSolution,
        warm: bool,
    ) -> Result<QpStatus, Fault> {
        self.stages.build(qp)?;
        let n = qp.p.n;
        let m = qp.a.m;
        let me = qp.n_eq;
        let mi = m - me;
        let v = &mut self.v;
        // Only the iterate needs initial values; every other buffer is written before it is
        // read, so it only has to be long enough.
        fill(&mut v.x, n, 0.0);
        fill(&mut v.y, me, 0.0);
        fill(&mut v.s, mi, 1.0);
        fill(&mut v.z, mi, 1.0);
        v.norm_b = norm_inf(qp.b);
        v.norm_q = norm_inf(qp.q);
        for vec in [
            &mut v.rd,
            &mut v.px,
            &mut v.aty,
            &mut v.g,
            &mut v.dx,
            &mut v.dx_alt,
            &mut v.dx_ref,
        ] {
            grow(vec, n);
        }
        for vec in [&mut v.re, &mut v.dy, &mut v.dy_alt, &mut v.dy_ref] {
            grow(vec, me);
        }
        grow(&mut v.ax, m);
        grow(&mut v.rowbuf, m);
        for vec in [
            &mut v.ri,
            &mut v.w,
            &mut v.inv_s,
            &mut v.rc,
            &mut v.vv,
            &mut v.ds,
            &mut v.dz,
            &mut v.ds_aff,
            &mut v.dz_aff,
            &mut v.ds_alt,
            &mut v.dz_alt,
        ] {
            grow(vec, mi);
        }
        // Start from x = 0 with every slack at least 1 and unit multipliers: the infeasible
        // start needs no phase one, and a unit scale suits the SQP's rows (metres and 1/m).
        if warm {
            self.warm_point();
        } else {
            for (s, &h) in v.s.iter_mut().zip(&qp.b[me..]) {
                *s = h.max(1.0);
            }
            self.start(qp)?;
        }
        let tol = self.tolerance;
        // A warm start that is not converging quickly is not worth finishing: the cold start
        // takes over.
        let max_iter = if warm {
            self.max_iter.min(WARM_MAX_ITER)
        } else {
            self.max_iter
        };
        let mut status = QpStatus::Failed;
        let mut iterations = 0;
        loop {
            let meas = self.residuals(qp);
            let worst = meas.primal.max(meas.dual).max(meas.gap);
            if !worst.is_finite() {
                return Err("non-finite iterates");
            }
            if worst <= tol {
                status = QpStatus::Solved;
                break;
            }
            if self.primal_infeasible(qp) {
                status = QpStatus::Infeasible;
                break;
            }
            if iterations >= max_iter {
                if worst <= REDUCED_TOLERANCE {
                    status = QpStatus::AlmostSolved;
                }
                break;
            }
            iterations += 1;
            if !self.iterate(qp)? {
                if worst <= REDUCED_TOLERANCE {
                    status = QpStatus::AlmostSolved;
                }
                break;
            }
        }
        let v = &self.v;
        out.x.clear();
        out.x.extend_from_slice(&v.x);
        out.y.clear();
        out.y.extend_from_slice(&v.y);
        out.y.extend_from_slice(&v.z);
        out.iterations = iterations;
        Ok(status)
    }

    /// Residuals of the current iterate and its scaled convergence measures.
    fn residuals(&mut self, qp: &QpProblem<'_>) -> Measures {
        let me = qp.n_eq;
        let v = &mut self.v;
        sym_mul(qp.p, &v.x, &mut v.px);
        v.rowbuf[..me].copy_from_slice(&v.y);
        v.rowbuf[me..].copy_from_slice(&v.z);
        // A x and A'(y, z) in one pass over A.
        v.ax.iter_mut().for_each(|e| *e = 0.0);
        let a = qp.a;
        let (mut n_px, mut n_aty, mut n_rd, mut pobj) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0);
        for c in 0..a.n {
            let xc = v.x[c];
            let mut acc = 0.0;
            for k in a.colptr[c]..a.colptr[c + 1] {
                let (r, val) = (a.rowval[k], a.nzval[k]);
                v.ax[r] += val * xc;
                acc += val * v.rowbuf[r];
            }
            v.aty[c] = acc;
            let rd = v.px[c] + qp.q[c] + acc;
            v.rd[c] = rd;
            n_px = n_px.max(v.px[c].abs());
            n_aty = n_aty.max(acc.abs());
            n_rd = n_rd.max(rd.abs());
            pobj += (0.5 * v.px[c] + qp.q[c]) * xc;
        }
        let (mut n_ax, mut n_res) = (0.0_f64, 0.0_f64);
        for i in 0..me {
            let r = v.ax[i] - qp.b[i];
            v.re[i] = r;
            n_ax = n_ax.max(v.ax[i].abs());
            n_res = n_res.max(r.abs());
        }
        let (mut n_s, mut gap) = (0.0_f64, 0.0);
        for i in 0..v.ri.len() {
            let ax = v.ax[me + i];
            let r = ax + v.s[i] - qp.b[me + i];
            v.ri[i] = r;
            n_ax = n_ax.max(ax.abs());
            n_res = n_res.max(r.abs());
            n_s = n_s.max(v.s[i]);
            gap += v.s[i] * v.z[i];
        }
        v.norm_aty = n_aty;
        let primal_scale = 1.0_f64.max(v.norm_b).max(n_ax).max(n_s);
        let dual_scale = 1.0_f64.max(v.norm_q).max(n_px).max(n_aty);
        v.dual_scale = dual_scale;
        v.dual_measure = n_rd / dual_scale;
        v.objective = pobj;
        Measures {
            primal: n_res / primal_scale,
            dual: n_rd / dual_scale,
            gap: gap / 1.0_f64.max(pobj.abs()),
        }
    }

    /// The first iterate of a warm start: no step, the last solution's slacks and
    /// multipliers, each complementarity product raised to at least a small fraction of the
    /// objective's scale (a point on the boundary would stall the method) by moving the
    /// smaller factor.
    fn warm_point(&mut self) {
        let v = &mut self.v;
        let w = &self.warm;
        let mi = v.s.len();
        v.y.copy_from_slice(&w.y);
        let floor = WARM_GAP * w.objective.max(1.0) / mi.max(1) as f64;
        for i in 0..mi {
            let (mut s, mut z) = (w.s[i].max(0.0), w.z[i].max(0.0));
            if s * z < floor {
                if s <= 0.0 && z <= 0.0 {
                    (s, z) = (floor.sqrt(), floor.sqrt());
                } else if s < z {
                    s = floor / z;
                } else {
                    z = floor / s;
                }
            }
            v.s[i] = s;
            v.z[i] = z;
        }
    }

    /// A Farkas certificate in the current multipliers: `A'(y, z) ~ 0` with `b'(y, z) < 0`.
    fn primal_infeasible(&self, qp: &QpProblem<'_>) -> bool {
        let v = &self.v;
        let scale = norm_inf(&v.y).max(norm_inf(&v.z));
        if scale.is_nan() || scale <= 0.0 {
            return false;
        }
        let me = qp.n_eq;
        let bty = (dot(&qp.b[..me], &v.y) + dot(&qp.b[me..], &v.z)) / scale;
        bty < -INFEASIBILITY_TOLERANCE
            && v.norm_aty / scale < -INFEASIBILITY_TOLERANCE * bty
            && v.z.iter().all(|&z| z >= 0.0)
    }

    /// Moves the first iterate by the full affine-scaling step from a unit start and shifts
    /// the slacks and multipliers back into the interior (Mehrotra's starting point): the
    /// step makes the equality rows exact and puts slacks and multipliers at the problem's
    /// own scale (the corridor rows' multipliers at the penalty weight), which saves most of
    /// the early, short steps of a blind start.
    fn start(&mut self, qp: &QpProblem<'_>) -> Result<(), Fault> {
        let _ = self.residuals(qp);
        let mi = self.v.s.len();
        {
            let v = &mut self.v;
            for i in 0..mi {
                v.inv_s[i] = 1.0 / v.s[i];
                v.w[i] = v.z[i] * v.inv_s[i];
                v.rc[i] = v.s[i] * v.z[i];
            }
        }
        self.stages.factor(&self.v.w)?;
        self.stages.set_offsets(&self.v.re);
        self.newton(qp, true)?;
        let v = &mut self.v;
        for (x, d) in v.x.iter_mut().zip(&v.dx) {
            *x += d;
        }
        for (y, d) in v.y.iter_mut().zip(&v.dy) {
            *y += d;
        }
        // Mehrotra's shift: make every slack and multiplier positive, then raise them all by
        // the same amounts so that no complementarity product starts far below the mean.
        let (mut smin, mut zmin) = (f64::INFINITY, f64::INFINITY);
        for i in 0..mi {
            v.s[i] += v.ds[i];
            v.z[i] += v.dz[i];
            smin = smin.min(v.s[i]);
            zmin = zmin.min(v.z[i]);
        }
        let shift_s = (-1.5 * smin).max(0.0);
        let shift_z = (-1.5 * zmin).max(0.0);
        let (mut sz, mut s_sum, mut z_sum) = (0.0, 0.0, 0.0);
        for i in 0..mi {
            let (a, b) = (v.s[i] + shift_s, v.z[i] + shift_z);
            sz += a * b;
            s_sum += a;
            z_sum += b;
        }
        let hs = if z_sum > 0.0 { 0.5 * sz / z_sum } else { 1.0 };
        let hz = if s_sum > 0.0 { 0.5 * sz / s_sum } else { 1.0 };
        for i in 0..mi {
            v.s[i] = (v.s[i] + shift_s + hs).max(START_FLOOR);
            v.z[i] = (v.z[i] + shift_z + hz).max(START_FLOOR);
        }
        Ok(())
    }

    /// One predictor-corrector iteration; false when no progress is possible.
    fn iterate(&mut self, qp: &QpProblem<'_>) -> Result<bool, Fault> {
        let mi = self.v.s.len();
        {
            let v = &mut self.v;
            for i in 0..mi {
                v.inv_s[i] = 1.0 / v.s[i];
                v.w[i] = v.z[i] * v.inv_s[i];
            }
        }
        self.stages.factor(&self.v.w)?;
        self.stages.set_offsets(&self.v.re);
        let mu = if mi > 0 {
            dot(&self.v.s, &self.v.z) / mi as f64
        } else {
            0.0
        };
        // Predictor: the affine-scaling direction (its multiplier step is not needed).
        {
            let v = &mut self.v;
            for i in 0..mi {
                v.rc[i] = v.s[i] * v.z[i];
            }
        }
        self.newton(qp, false)?;
        let v = &mut self.v;
        let alpha_aff = max_step(&v.z, &v.dz, max_step(&v.s, &v.ds, 1.0));
        let mut mu_aff = 0.0;
        for i in 0..mi {
            mu_aff += (v.s[i] + alpha_aff * v.ds[i]) * (v.z[i] + alpha_aff * v.dz[i]);
        }
        let sigma = if mi > 0 && mu > 0.0 {
            (mu_aff / mi as f64 / mu).clamp(0.0, 1.0).powi(3)
        } else {
            0.0
        };
        // Corrector: centring plus the second-order term of the affine step.
        std::mem::swap(&mut v.ds, &mut v.ds_aff);
        std::mem::swap(&mut v.dz, &mut v.dz_aff);
        for i in 0..mi {
            v.rc[i] = v.s[i] * v.z[i] + v.ds_aff[i] * v.dz_aff[i] - sigma * mu;
        }
        self.newton(qp, true)?;
        let v = &mut self.v;
        let mut alpha_max = max_step(&v.z, &v.dz, max_step(&v.s, &v.ds, f64::INFINITY));
        if alpha_max < 0.5 * alpha_aff.min(1.0) || alpha_max < 1e-3 {
            // The second-order term can spoil a poor affine step (it is of the square of that
            // step's size); plain centring is then the safer direction.
            std::mem::swap(&mut v.dx, &mut v.dx_alt);
            std::mem::swap(&mut v.dy, &mut v.dy_alt);
            std::mem::swap(&mut v.ds, &mut v.ds_alt);
            std::mem::swap(&mut v.dz, &mut v.dz_alt);
            for i in 0..mi {
                v.rc[i] = v.s[i] * v.z[i] - sigma * mu;
            }
            self.newton(qp, true)?;
            let v = &mut self.v;
            let alpha_c = max_step(&v.z, &v.dz, max_step(&v.s, &v.ds, f64::INFINITY));
            if alpha_c > alpha_max {
                alpha_max = alpha_c;
            } else {
                std::mem::swap(&mut v.dx, &mut v.dx_alt);
                std::mem::swap(&mut v.dy, &mut v.dy_alt);
                std::mem::swap(&mut v.ds, &mut v.ds_alt);
                std::mem::swap(&mut v.dz, &mut v.dz_alt);
            }
        }
        let v = &mut self.v;
        let alpha = (STEP_FRACTION * alpha_max).min(1.0);
        if alpha.is_nan() || alpha <= 1e-12 {
            return Ok(false);
        }
        for (x, d) in v.x.iter_mut().zip(&v.dx) {
            *x += alpha * d;
        }
        for (y, d) in v.y.iter_mut().zip(&v.dy) {
            *y += alpha * d;
        }
        for i in 0..mi {
            v.s[i] += alpha * v.ds[i];
            v.z[i] += alpha * v.dz[i];
        }
        Ok(true)
    }

    /// Solves one Newton system for the complementarity target in `rc` (the factorisation
    /// and offsets are set): `dx`, `dy` from the recursion, then `ds`, `dz`.
    fn newton(&mut self, qp: &QpProblem<'_>, duals: bool) -> Result<(), Fault> {
        let me = qp.n_eq;
        let v = &mut self.v;
        let mi = v.s.len();
        for i in 0..mi {
            v.vv[i] = (v.z[i] * v.ri[i] - v.rc[i]) * v.inv_s[i];
        }
        v.g.copy_from_slice(&v.rd);
        self.stages.ineq_tr_mul_add(&v.vv, &mut v.g);
        self.stages.gather(&v.g, &v.w)?;
        self.stages
            .solve(&v.w, &mut v.dx, duals.then_some(&mut v.dy[..]))?;
        self.stages.ineq_mul(&v.dx, &mut v.rowbuf[me..]);
        for i in 0..mi {
            let gdx = v.rowbuf[me + i];
            v.ds[i] = -v.ri[i] - gdx;
            v.dz[i] = v.w[i] * gdx + v.vv[i];
        }
        // Early iterates are far from the tolerance; refinement only pays once the dual
        // residual approaches it.
        if duals && self.v.dual_measure <= REFINE_FROM {
            self.refine(qp)?;
        }
        Ok(())
    }

    /// One step of iterative refinement on the stationarity block of the Newton system.
    /// Recovering `dz = W G dx + ...` multiplies the error of `G dx` by barrier weights that
    /// reach 1e15 and more near the solution; the resulting error in `P dx + A'(dy, dz)`
    /// would otherwise put a floor under the dual residual well above the tolerance.
    fn refine(&mut self, qp: &QpProblem<'_>) -> Result<(), Fault> {
        let me = qp.n_eq;
        let v = &mut self.v;
        let mi = v.s.len();
        sym_mul(qp.p, &v.dx, &mut v.px);
        v.rowbuf[..me].copy_from_slice(&v.dy);
        v.rowbuf[me..].copy_from_slice(&v.dz);
        tr_mul(qp.a, &v.rowbuf, &mut v.aty);
        let mut worst = 0.0_f64;
        for i in 0..v.g.len() {
            let r = v.px[i] + v.aty[i] + v.rd[i];
            v.g[i] = r;
            worst = worst.max(r.abs());
        }
        if worst.is_nan() || worst <= REFINE_FRACTION * self.tolerance * v.dual_scale {
            return Ok(());
        }
        // The correction solves the same system with the stationarity residual as its only
        // right-hand side.
        self.stages.zero_offsets();
        self.stages.gather(&v.g, &v.w)?;
        self.stages
            .solve(&v.w, &mut v.dx_ref, Some(&mut v.dy_ref[..]))?;
        self.stages.set_offsets(&v.re);
        self.stages.ineq_mul(&v.dx_ref, &mut v.rowbuf[me..]);
        for (d, c) in v.dx.iter_mut().zip(&v.dx_ref) {
            *d += c;
        }
        for (d, c) in v.dy.iter_mut().zip(&v.dy_ref) {
            *d += c;
        }
        for i in 0..mi {
            let gdx = v.rowbuf[me + i];
            v.ds[i] -= gdx;
            v.dz[i] += v.w[i] * gdx;
        }
        Ok(())
    }
}
