//! The interior-point iteration for one state dimension, in fused stage passes.
//!
//! `NZ` is the state dimension, `NX` the augmented state `(dz, u_prev[, t])` and `NW = NX + 1`
//! the stage vector `[u, x]`. One iteration makes a residual pass, a backward pass that forms
//! the stage Hessians, factors them and solves for the predictor's right-hand side, a forward
//! pass that rolls the step out and recovers every slack and multiplier step (accumulating
//! the step length and the complementarity sums on the way), and the same backward (vector
//! only) and forward passes for the corrector.
//!
//! Newton step (for every inequality `G v + s = h` with multiplier `z`):
//! `ds = -ri - G dv`, `dz = W G dv + vv` with `W = z / s`, `vv = (z ri - rc) / s`, leaving
//! `(H + G' W G) dv + E' dy = -(rd + G' vv)` for the Riccati recursion. An elastic row's slack
//! `sigma` is its own bound's slack; eliminating it leaves the row with the weight
//! `wa wb / (wa + wb)` and the gradient share `(wb vv - wa evv + wa rd_sigma) / (wa + wb)`.

use crate::qp::{Rows, StageQp, StageSolution};
use std::ops::Range;

/// Why the method cannot go on.
pub(super) type Fault = &'static str;

/// Smallest slack of a first iterate.
const START_SLACK: f64 = 1e-4;

/// Barrier parameter of a cold start, relative to the problem's cost scale.
const START_MU: f64 = 1e-3;

/// Barrier parameter of a warm start relative to the last objective, per pair.
const WARM_GAP: f64 = 1e-4;

/// Gondzio's centrality correctors (up to `IpmSettings::centrality_correctors` per iteration):
/// each aims at a step longer by `CENTRALITY_STRETCH` and is kept when it gains at least
/// `CENTRALITY_GAIN` of that, pulling the complementarity products into
/// `[BETA_MIN, BETA_MAX]` times the centring target.
const CENTRALITY_STRETCH: f64 = 0.2;
const CENTRALITY_GAIN: f64 = 0.1;
const BETA_MIN: f64 = 0.1;
const BETA_MAX: f64 = 10.0;

/// Fraction of the distance to the boundary a step may cover.
const STEP_FRACTION: f64 = 0.995;

/// A step no longer than this stalls the iteration.
const MIN_STEP: f64 = 1e-12;

/// In [`Stepping::Careful`], a corrector step that leaves more than this multiple of the
/// complementarity the predictor step would leave is replaced by the centred affine direction
/// ([`Rhs::Centring`]): HPIPM's conditional predictor-corrector. Mehrotra's second-order term
/// `ds_aff dz_aff` assumes the predictor's full step; when that step is short, the term is many
/// times the complementarity and the corrector overshoots.
const CORRECTOR_LIMIT: f64 = 2.0;

/// In [`Stepping::Careful`], a step is shortened (by [`BACKTRACK`]) until every
/// complementarity product is at least this fraction of their mean, or of the current
/// iterate's ratio if that is lower: the wide neighbourhood of the central path of long-step
/// methods.
const NEIGHBOURHOOD: f64 = 1e-3;

/// See [`NEIGHBOURHOOD`].
const BACKTRACK: f64 = 0.8;

/// How [`Kernel::iterate`] steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stepping {
    /// Mehrotra's predictor-corrector with Gondzio's centrality correctors, each step
    /// [`STEP_FRACTION`] of the way to the boundary.
    Fast,
    /// For a QP on which `Fast` failed: the corrector only when it does not overshoot
    /// ([`CORRECTOR_LIMIT`]), no centrality correctors, and steps that keep the iterate near
    /// the central path ([`NEIGHBOURHOOD`]). `Fast` can cycle on QPs that are nearly flat
    /// across a box of bounds (random stage QPs of rank-one costs): an aggressive step leaves
    /// one pair at 1e-3 of the mean complementarity, the next predictor is blocked by it at 5 %
    /// of its length, the step that follows jumps to the far side of the box at twice the
    /// complementarity, and so on, the gap stuck at 1e-1 until the iteration limit.
    Careful,
}

/// Which right-hand side a Newton solve uses.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rhs {
    /// `rc = s z`: the affine-scaling direction.
    Affine,
    /// `rc = s z + ds_aff dz_aff - target`: Mehrotra's corrector.
    Corrector(f64),
    /// `rc = s z - target`: the centred affine direction, without Mehrotra's second-order
    /// term ([`CORRECTOR_LIMIT`]).
    Centring(f64),
    /// The stationarity error of the last step only (iterative refinement).
    Refine,
    /// Only the complementarity targets in `gc_*`: a centrality correction (Gondzio).
    Centrality,
}

impl Rhs {
    /// Whether the residuals enter the right-hand side (else only targets or errors do).
    fn with_residuals(self) -> bool {
        matches!(self, Rhs::Affine | Rhs::Corrector(_) | Rhs::Centring(_))
    }
}

/// Primal and dual variables, also used for steps.
#[derive(Debug, Default)]
struct Point<const NZ: usize> {
    dz: Vec<[f64; NZ]>,
    u: Vec<f64>,
    t: f64,
    y: Vec<[f64; NZ]>,
    bs: Vec<[f64; 4]>,
    bz: Vec<[f64; 4]>,
    rs: Vec<f64>,
    rz: Vec<f64>,
    sg: Vec<f64>,
    ez: Vec<f64>,
}

// By hand: the derived `clone_from` would allocate a fresh copy, and the method copies
// iterates in place (best iterate, trial point) several times per iteration.
impl<const NZ: usize> Clone for Point<NZ> {
    fn clone(&self) -> Self {
        let mut p = Point::default();
        p.clone_from(self);
        p
    }

    fn clone_from(&mut self, o: &Self) {
        self.dz.clone_from(&o.dz);
        self.u.clone_from(&o.u);
        self.t = o.t;
        self.y.clone_from(&o.y);
        self.bs.clone_from(&o.bs);
        self.bz.clone_from(&o.bz);
        self.rs.clone_from(&o.rs);
        self.rz.clone_from(&o.rz);
        self.sg.clone_from(&o.sg);
        self.ez.clone_from(&o.ez);
    }
}

impl<const NZ: usize> Point<NZ> {
    fn resize(&mut self, n: usize, nr: usize) {
        fn set<T: Clone>(v: &mut Vec<T>, n: usize, x: T) {
            v.clear();
            v.resize(n, x);
        }
        set(&mut self.dz, n, [0.0; NZ]);
        set(&mut self.u, n - 1, 0.0);
        set(&mut self.y, n - 1, [0.0; NZ]);
        set(&mut self.bs, n - 1, [0.0; 4]);
        set(&mut self.bz, n - 1, [0.0; 4]);
        for v in [&mut self.rs, &mut self.rz, &mut self.sg, &mut self.ez] {
            set(v, nr, 0.0);
        }
        self.t = 0.0;
    }

    /// `self += alpha d`.
    fn add(&mut self, d: &Point<NZ>, alpha: f64) {
        fn axpy<const K: usize>(x: &mut [[f64; K]], d: &[[f64; K]], a: f64) {
            for (x, d) in x.iter_mut().zip(d) {
                for k in 0..K {
                    x[k] += a * d[k];
                }
            }
        }
        fn axpy1(x: &mut [f64], d: &[f64], a: f64) {
            for (x, d) in x.iter_mut().zip(d) {
                *x += a * d;
            }
        }
        axpy(&mut self.dz, &d.dz, alpha);
        axpy1(&mut self.u, &d.u, alpha);
        axpy(&mut self.y, &d.y, alpha);
        axpy(&mut self.bs, &d.bs, alpha);
        axpy(&mut self.bz, &d.bz, alpha);
        axpy1(&mut self.rs, &d.rs, alpha);
        axpy1(&mut self.rz, &d.rz, alpha);
        axpy1(&mut self.sg, &d.sg, alpha);
        axpy1(&mut self.ez, &d.ez, alpha);
        self.t += alpha * d.t;
    }

    /// `self = x + alpha d`, with the arithmetic of [`Point::add`]: a copy and an update in
    /// one pass.
    fn set_sum(&mut self, x: &Point<NZ>, d: &Point<NZ>, alpha: f64) {
        fn sum<const K: usize>(out: &mut [[f64; K]], x: &[[f64; K]], d: &[[f64; K]], a: f64) {
            for ((o, x), d) in out.iter_mut().zip(x).zip(d) {
                for k in 0..K {
                    o[k] = x[k] + a * d[k];
                }
            }
        }
        fn sum1(out: &mut [f64], x: &[f64], d: &[f64], a: f64) {
            for ((o, x), d) in out.iter_mut().zip(x).zip(d) {
                *o = x + a * d;
            }
        }
        sum(&mut self.dz, &x.dz, &d.dz, alpha);
        sum1(&mut self.u, &x.u, &d.u, alpha);
        sum(&mut self.y, &x.y, &d.y, alpha);
        sum(&mut self.bs, &x.bs, &d.bs, alpha);
        sum(&mut self.bz, &x.bz, &d.bz, alpha);
        sum1(&mut self.rs, &x.rs, &d.rs, alpha);
        sum1(&mut self.rz, &x.rz, &d.rz, alpha);
        sum1(&mut self.sg, &x.sg, &d.sg, alpha);
        sum1(&mut self.ez, &x.ez, &d.ez, alpha);
        self.t = x.t + alpha * d.t;
    }

    /// The pairs of the rows `r`, each array sliced once (see [`StageRows`]).
    #[inline]
    fn pairs(&self, r: Range<usize>) -> Pairs<'_> {
        Pairs {
            rs: &self.rs[r.clone()],
            rz: &self.rz[r.clone()],
            sg: &self.sg[r.clone()],
            ez: &self.ez[r],
        }
    }
}

/// The pairs of a run of rows of a [`Point`]: slacks, multipliers, elastic slacks and their
/// multipliers, all of one length.
struct Pairs<'a> {
    rs: &'a [f64],
    rz: &'a [f64],
    sg: &'a [f64],
    ez: &'a [f64],
}

/// A run of rows of one stage, each array sliced once: the row loops index these, of one
/// length, without bounds checks (per row and array they were a tenth of the interior-point
/// method's instructions on tight roads).
struct StageRows<'a, const NZ: usize> {
    g: &'a [[f64; NZ]],
    gu: &'a [f64],
    ct: &'a [f64],
    h: &'a [f64],
    elastic: &'a [bool],
}

impl<'a, const NZ: usize> StageRows<'a, NZ> {
    #[inline]
    fn of(rows: &'a Rows, bl: &Blocks<'a, NZ>, r: Range<usize>) -> StageRows<'a, NZ> {
        StageRows {
            g: &bl.g[r.clone()],
            gu: &rows.gu[r.clone()],
            ct: &rows.ct[r.clone()],
            h: &rows.h[r.clone()],
            elastic: &rows.elastic[r],
        }
    }
}

/// Residuals: stationarity per variable, dynamics, inequalities.
#[derive(Debug, Clone, Default)]
struct Residual<const NZ: usize> {
    rd_dz: Vec<[f64; NZ]>,
    rd_u: Vec<f64>,
    rd_t: f64,
    rd_sg: Vec<f64>,
    re: Vec<[f64; NZ]>,
    bri: Vec<[f64; 4]>,
    rri: Vec<f64>,
}

impl<const NZ: usize> Residual<NZ> {
    fn resize(&mut self, n: usize, nr: usize) {
        fn set<T: Clone>(v: &mut Vec<T>, n: usize, x: T) {
            v.clear();
            v.resize(n, x);
        }
        set(&mut self.rd_dz, n, [0.0; NZ]);
        set(&mut self.rd_u, n - 1, 0.0);
        set(&mut self.re, n - 1, [0.0; NZ]);
        set(&mut self.bri, n - 1, [0.0; 4]);
        set(&mut self.rd_sg, nr, 0.0);
        set(&mut self.rri, nr, 0.0);
        self.rd_t = 0.0;
    }
}

/// Convergence measures of an iterate.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Measures {
    pub primal: f64,
    pub dual: f64,
    pub gap: f64,
    /// `max(1, |objective|, objective_scale)`, the scale of the gap.
    pub gap_scale: f64,
    /// The duality gap itself, `sum s z`.
    pub gap_sum: f64,
    pub objective: f64,
}

impl Measures {
    pub fn worst(&self) -> f64 {
        self.primal.max(self.dual).max(self.gap)
    }
}

/// The last solved QP's rows and multipliers, for warm starts.
#[derive(Debug, Clone, Default)]
struct Memory<const NZ: usize> {
    valid: bool,
    n: usize,
    stage_ptr: Vec<usize>,
    key: Vec<u64>,
    rs: Vec<f64>,
    rz: Vec<f64>,
    sg: Vec<f64>,
    ez: Vec<f64>,
    bs: Vec<[f64; 4]>,
    bz: Vec<[f64; 4]>,
    y: Vec<[f64; NZ]>,
    t: f64,
    objective: f64,
}

/// Workspace and iteration of one state dimension.
#[derive(Debug, Default)]
pub(super) struct Kernel<const NZ: usize, const NX: usize, const NW: usize> {
    n: usize,
    epi: bool,
    // Riccati factors: value-function factors (lower), gains, input pivots; the vector pass's
    // value gradients and feedforwards.
    l: Vec<[[f64; NX]; NX]>,
    kg: Vec<[f64; NX]>,
    quu: Vec<f64>,
    pv: Vec<[f64; NX]>,
    kff: Vec<f64>,
    // Barrier weights and the `vv` terms of the current right-hand side.
    bw: Vec<[f64; 4]>,
    bvv: Vec<[f64; 4]>,
    wa: Vec<f64>,
    wb: Vec<f64>,
    weff: Vec<f64>,
    rvv: Vec<f64>,
    evv: Vec<f64>,
    it: Point<NZ>,
    step: Point<NZ>,
    aff: Point<NZ>,
    corr: Point<NZ>,
    trial: Point<NZ>,
    best: Point<NZ>,
    res: Residual<NZ>,
    err: Residual<NZ>,
    /// Centrality-correction targets of the bounds, rows and elastic slacks.
    gc_b: Vec<[f64; 4]>,
    gc_r: Vec<f64>,
    gc_e: Vec<f64>,
    memory: Memory<NZ>,
    /// During the direct step ([`Kernel::unconstrained_start`]) the rows neither enter the
    /// Newton system nor take a step.
    without_rows: bool,
    /// Whether the best iterate is the current one (`it`), not `best`.
    best_is_current: bool,
}

/// Step length and complementarity sums of one forward pass.
#[derive(Debug, Clone, Copy)]
struct Roll {
    alpha: f64,
    /// `sum s z`, `sum (s dz + z ds)`, `sum ds dz`, and the number of pairs.
    s0: f64,
    s1: f64,
    s2: f64,
    count: usize,
}

impl Roll {
    fn mean_after(&self, a: f64) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.s0 + a * self.s1 + a * a * self.s2) / self.count as f64
        }
    }

    #[inline]
    fn pair(&mut self, s: f64, z: f64, ds: f64, dz: f64) {
        if ds < 0.0 && s + self.alpha * ds < 0.0 {
            self.alpha = -s / ds;
        }
        if dz < 0.0 && z + self.alpha * dz < 0.0 {
            self.alpha = -z / dz;
        }
        self.s0 += s * z;
        self.s1 += s * dz + z * ds;
        self.s2 += ds * dz;
        self.count += 1;
    }
}

/// A pair with its product raised to at least `mu` by moving the smaller factor.
#[inline]
fn raise(s: f64, z: f64, mu: f64) -> (f64, f64) {
    let (s, z) = (s.max(0.0), z.max(0.0));
    if s * z >= mu {
        (s, z)
    } else if s <= 0.0 && z <= 0.0 {
        (mu.sqrt(), mu.sqrt())
    } else if s < z {
        (mu / z, z)
    } else {
        (s, mu / s)
    }
}

/// Calls `pair(s, z, ds, dz)` for every row's pair of the iterate `it` and the step `st`,
/// each elastic row's slack pair right after its row's. The arrays are sliced to the rows
/// once, so that the loop indexes without bounds checks.
#[inline]
fn row_pairs<const NZ: usize>(
    it: &Point<NZ>,
    st: &Point<NZ>,
    elastic: &[bool],
    mut pair: impl FnMut(f64, f64, f64, f64),
) {
    let m = elastic.len();
    let Pairs { rs, rz, sg, ez } = it.pairs(0..m);
    let Pairs {
        rs: drs,
        rz: drz,
        sg: dsg,
        ez: dez,
    } = st.pairs(0..m);
    for j in 0..m {
        pair(rs[j], rz[j], drs[j], drz[j]);
        if elastic[j] {
            pair(sg[j], ez[j], dsg[j], dez[j]);
        }
    }
}

/// The rows of stage `i`, none `without` them (the direct step).
#[inline]
fn stage_rows(rows: &Rows, i: usize, without: bool) -> Range<usize> {
    if without {
        0..0
    } else {
        rows.of_stage(i)
    }
}

/// `(L L' v)` for a lower factor `L`.
#[inline]
fn p_mul<const NX: usize>(l: &[[f64; NX]; NX], v: &[f64; NX]) -> [f64; NX] {
    let mut t = [0.0; NX];
    for r in 0..NX {
        let mut acc = 0.0;
        for m in r..NX {
            acc += l[m][r] * v[m];
        }
        t[r] = acc;
    }
    let mut out = [0.0; NX];
    for r in 0..NX {
        let mut acc = 0.0;
        for m in 0..=r {
            acc += l[r][m] * t[m];
        }
        out[r] = acc;
    }
    out
}

/// A Cholesky pivot below this fraction of its diagonal entry is round-off: a direction
/// without curvature (see [`psd_cholesky`]).
const ZERO_PIVOT: f64 = 1e-20;

/// In-place lower Cholesky factor of a positive semidefinite matrix (lower triangle read). A
/// pivot that round-off drove to zero or below, or left below [`ZERO_PIVOT`] of its diagonal
/// entry, marks a direction without curvature, whose column is left zero.
///
/// The column below a pivot is divided by the pivot's root. Where the pivot is zero in exact
/// arithmetic, so is that column, and both are computed as round-off: of order `eps` relative
/// to the diagonal for the column, but with no floor for the pivot (1e-32 and 1e-47 of their
/// diagonals in a rank-one terminal cost, and in the QPs of 3- and 4-unit chains). Dividing
/// the one by the root of the other put entries of 1e7 into the factor of a Hessian of norm 1:
/// the value function had a curvature of 1e15 along a direction the QP leaves free, and the
/// Newton steps never moved along it. Below a pivot of at least `ZERO_PIVOT` of its diagonal,
/// round-off gives entries whose squares are at most `eps^2 / ZERO_PIVOT` (5e-12) of their
/// rows' diagonals.
#[inline]
fn psd_cholesky<const D: usize>(m: &mut [[f64; D]; D]) {
    for j in 0..D {
        let mut dj = m[j][j];
        for k in 0..j {
            dj -= m[j][k] * m[j][k];
        }
        if dj.is_nan() || dj <= 1e-300 || dj <= ZERO_PIVOT * m[j][j] {
            for row in m.iter_mut().skip(j) {
                row[j] = 0.0;
            }
            continue;
        }
        let r = dj.sqrt();
        let inv = 1.0 / r;
        m[j][j] = r;
        for i in j + 1..D {
            let mut v = m[i][j];
            for k in 0..j {
                v -= m[i][k] * m[j][k];
            }
            m[i][j] = v * inv;
        }
    }
}

/// The QP's blocks as fixed-size rows.
struct Blocks<'a, const NZ: usize> {
    a: &'a [[f64; NZ]],
    b: &'a [[f64; NZ]],
    hzz: &'a [[f64; NZ]],
    qz: &'a [[f64; NZ]],
    hzu: &'a [[f64; NZ]],
    g: &'a [[f64; NZ]],
}

impl<'a, const NZ: usize> Blocks<'a, NZ> {
    fn of(qp: &'a StageQp) -> Blocks<'a, NZ> {
        Blocks {
            a: qp.a.as_chunks::<NZ>().0,
            b: qp.b.as_chunks::<NZ>().0,
            hzz: qp.hzz.as_chunks::<NZ>().0,
            qz: qp.qz.as_chunks::<NZ>().0,
            hzu: qp.hzu.as_chunks::<NZ>().0,
            g: qp.rows.g.as_chunks::<NZ>().0,
        }
    }

    #[inline]
    fn a(&self, i: usize) -> &'a [[f64; NZ]] {
        &self.a[i * NZ..(i + 1) * NZ]
    }

    #[inline]
    fn hzz(&self, i: usize) -> &'a [[f64; NZ]] {
        &self.hzz[i * NZ..(i + 1) * NZ]
    }
}

/// What the driver needs to know of one iteration.
pub(super) enum Progress {
    /// A step of this length was taken.
    Step,
    /// No step is possible.
    Stalled,
}

impl<const NZ: usize, const NX: usize, const NW: usize> Kernel<NZ, NX, NW> {
    const IP: usize = 1 + NZ;
    const IT: usize = 2 + NZ;

    /// Sizes the buffers for `qp` (whose dimensions match the kernel's).
    pub fn prepare(&mut self, qp: &StageQp) {
        let (n, nr) = (qp.n, qp.rows.len());
        self.n = n;
        self.epi = qp.epigraph;
        debug_assert_eq!(NX, NZ + 1 + usize::from(qp.epigraph));
        self.best_is_current = false;
        fn set<T: Clone>(v: &mut Vec<T>, n: usize, x: T) {
            v.clear();
            v.resize(n, x);
        }
        set(&mut self.l, n, [[0.0; NX]; NX]);
        set(&mut self.kg, n, [0.0; NX]);
        set(&mut self.quu, n, 0.0);
        set(&mut self.pv, n, [0.0; NX]);
        set(&mut self.kff, n, 0.0);
        set(&mut self.bw, n - 1, [0.0; 4]);
        set(&mut self.bvv, n - 1, [0.0; 4]);
        for v in [
            &mut self.wa,
            &mut self.wb,
            &mut self.weff,
            &mut self.rvv,
            &mut self.evv,
        ] {
            set(v, nr, 0.0);
        }
        for p in [
            &mut self.it,
            &mut self.step,
            &mut self.aff,
            &mut self.corr,
            &mut self.trial,
            &mut self.best,
        ] {
            p.resize(n, nr);
        }
        self.res.resize(n, nr);
        self.err.resize(n, nr);
        set(&mut self.gc_b, n - 1, [0.0; 4]);
        set(&mut self.gc_r, nr, 0.0);
        set(&mut self.gc_e, nr, 0.0);
    }

    /// Whether the last solved QP can start this one.
    pub fn can_warm_start(&self, qp: &StageQp) -> bool {
        self.memory.valid && self.memory.n == qp.n
    }

    /// Forgets the last solution.
    pub fn forget(&mut self) {
        self.memory.valid = false;
    }

    /// Remembers the current iterate as the solution of `qp`.
    pub fn remember(&mut self, qp: &StageQp, objective: f64) {
        let m = &mut self.memory;
        m.valid = true;
        m.n = qp.n;
        m.stage_ptr.clone_from(&qp.rows.stage_ptr);
        m.key.clone_from(&qp.rows.key);
        m.rs.clone_from(&self.it.rs);
        m.rz.clone_from(&self.it.rz);
        m.sg.clone_from(&self.it.sg);
        m.ez.clone_from(&self.it.ez);
        m.bs.clone_from(&self.it.bs);
        m.bz.clone_from(&self.it.bz);
        m.y.clone_from(&self.it.y);
        m.t = self.it.t;
        m.objective = objective;
    }

    /// The largest value the hard epigraph rows bound (what the epigraph variable must at
    /// least be at the step zero).
    fn least_t(&self, qp: &StageQp) -> f64 {
        let rows = &qp.rows;
        let t0 = (0..rows.len())
            .filter(|&j| rows.ct[j] < 0.0 && !rows.elastic[j])
            .map(|j| rows.h[j] / rows.ct[j])
            .fold(f64::NEG_INFINITY, f64::max);
        if self.epi && t0.is_finite() {
            t0
        } else {
            0.0
        }
    }

    /// The epigraph variable's start: just above the largest value its hard rows bound.
    fn start_t(&self, qp: &StageQp) -> f64 {
        let t0 = self.least_t(qp);
        if self.epi {
            t0 + 1e-3 * (1.0 + t0.abs())
        } else {
            0.0
        }
    }

    /// The QP's objective at the step zero with the least slacks: the value every solution
    /// improves on, the scale of the reduction a solve must resolve.
    pub fn zero_step_objective(&self, qp: &StageQp) -> f64 {
        let rows = &qp.rows;
        let t = self.least_t(qp);
        let mut v = qp.qt * t;
        for j in 0..rows.len() {
            if rows.elastic[j] {
                v += qp.penalty * (rows.ct[j] * t - rows.h[j]).max(0.0);
            }
        }
        v
    }

    /// A row at the central point of its own one-dimensional problem for barrier parameter
    /// `mu`, the step zero leaving it `free` room.
    fn central_row(&mut self, qp: &StageQp, j: usize, free: f64, mu: f64) {
        let it = &mut self.it;
        if qp.rows.elastic[j] {
            // min P sigma s.t. sigma >= 0, sigma >= -free: s z = sigma ez = mu, z + ez = P,
            // s - sigma = free, solved in closed form.
            // The smaller of z and ez is computed from the root formula without cancellation.
            let p = qp.penalty;
            let fp = free * p;
            let small = 2.0 * mu * p / (fp.abs() + 2.0 * mu + (fp * fp + 4.0 * mu * mu).sqrt());
            let (z, ez) = if free >= 0.0 {
                (small, p - small)
            } else {
                (p - small, small)
            };
            it.rz[j] = z;
            it.ez[j] = ez;
            it.rs[j] = mu / z;
            it.sg[j] = mu / ez;
        } else {
            it.rs[j] = free.max(START_SLACK);
            it.rz[j] = mu / it.rs[j];
            it.sg[j] = 0.0;
            it.ez[j] = 0.0;
        }
    }

    /// The cold start: the step zero, every pair at one barrier parameter.
    pub fn cold_start(&mut self, qp: &StageQp) {
        let rows = &qp.rows;
        let mut scale: f64 = qp.qt.abs().max(1.0);
        for v in [&qp.qz, &qp.qu] {
            scale = v.iter().fold(scale, |a, b| a.max(b.abs()));
        }
        // Elastic rows make the penalty the problem's dual scale: a violated row's multiplier
        // is the penalty itself, and the barrier must hold against those forces for the first
        // steps to stay near the start.
        if rows.elastic.iter().any(|&e| e) {
            scale = scale.max(qp.penalty / START_MU);
        }
        let mu = START_MU * scale;
        self.zero_primal(qp);
        for j in 0..rows.len() {
            let free = rows.h[j] - rows.ct[j] * self.it.t;
            self.central_row(qp, j, free, mu);
        }
        for i in 0..self.n - 1 {
            let room = [qp.u_hi[i], -qp.u_lo[i], qp.r_hi[i], -qp.r_lo[i]];
            for k in 0..4 {
                let s = room[k].max(START_SLACK);
                self.it.bs[i][k] = s;
                self.it.bz[i][k] = mu / s;
            }
        }
        self.it.y.fill([0.0; NZ]);
        self.balance_epigraph(qp);
    }

    fn zero_primal(&mut self, qp: &StageQp) {
        self.it.dz.fill([0.0; NZ]);
        self.it.u.fill(0.0);
        self.it.t = self.start_t(qp);
    }

    /// The epigraph rows' multipliers scaled to sum to the price of the epigraph variable.
    fn balance_epigraph(&mut self, qp: &StageQp) {
        if !self.epi || qp.qt <= 0.0 {
            return;
        }
        let rows = &qp.rows;
        let hard = |j: usize| rows.ct[j] != 0.0 && !rows.elastic[j];
        let sum: f64 = (0..rows.len())
            .filter(|&j| hard(j))
            .map(|j| -rows.ct[j] * self.it.rz[j])
            .sum();
        if sum > 0.0 {
            let f = qp.qt / sum;
            for j in 0..rows.len() {
                if hard(j) {
                    self.it.rz[j] *= f;
                }
            }
        }
    }

    /// Starts at the solution of the QP without its inequalities when that solution satisfies
    /// them all (returns false, and leaves the start to the caller, when it does not, when a
    /// row or bound has no room at the step zero, or with an epigraph variable): all
    /// multipliers zero, each slack the room of its row or bound at the step zero, and one
    /// Newton step, which on a quadratic is exact. Such a point meets every optimality
    /// condition with a zero gap, so it is the solution itself: where no row and no bound
    /// binds (a wide lane, a step inside the trust region) one Riccati solve replaces an
    /// interior-point run.
    pub fn unconstrained_start(&mut self, qp: &StageQp) -> bool {
        if self.epi || !self.zero_multipliers(qp) {
            return false;
        }
        self.residuals(qp);
        let bl = Blocks::<NZ>::of(qp);
        let newton = Rhs::Centring(0.0);
        self.without_rows = true;
        let solved =
            self.backward(qp, &bl, newton, true).is_ok() && self.forward(qp, &bl, newton).is_ok();
        self.without_rows = false;
        solved && self.take_step_inside(qp, &bl)
    }

    /// The step zero with every multiplier zero and every slack its row's or bound's room;
    /// false when one of them has none.
    fn zero_multipliers(&mut self, qp: &StageQp) -> bool {
        let rows = &qp.rows;
        if !rows.h.iter().all(|&h| h > 0.0) {
            return false;
        }
        self.zero_primal(qp);
        for i in 0..self.n - 1 {
            let room = [qp.u_hi[i], -qp.u_lo[i], qp.r_hi[i], -qp.r_lo[i]];
            if !room.iter().all(|&r| r > 0.0) {
                return false;
            }
            self.it.bs[i] = room;
            self.it.bz[i] = [0.0; 4];
            self.bw[i] = [0.0; 4];
        }
        let it = &mut self.it;
        it.rs.copy_from_slice(&rows.h);
        for v in [&mut it.rz, &mut it.sg, &mut it.ez] {
            v.fill(0.0);
        }
        it.y.fill([0.0; NZ]);
        true
    }

    /// Takes the Newton step of [`Kernel::unconstrained_start`] (from the step zero) and
    /// whether every bound and row keeps a positive slack after it; the rows, left out of the
    /// step, get their slacks here, with zero multipliers and, when elastic, no slack priced
    /// at the penalty. (When it is false the caller starts afresh.)
    fn take_step_inside(&mut self, qp: &StageQp, bl: &Blocks<'_, NZ>) -> bool {
        let bounds_inside = self
            .it
            .bs
            .iter()
            .zip(&self.step.bs)
            .all(|(s, d)| (0..4).all(|k| s[k] + d[k] > 0.0));
        if !bounds_inside {
            return false;
        }
        let it = &mut self.it;
        it.add(&self.step, 1.0);
        let rows = &qp.rows;
        for i in 0..self.n {
            let u = it.u.get(i).copied().unwrap_or(0.0);
            for j in rows.of_stage(i) {
                let g = &bl.g[j];
                let a: f64 = rows.gu[j] * u + (0..NZ).map(|c| g[c] * it.dz[i][c]).sum::<f64>();
                let slack = rows.h[j] - a;
                // Not `slack <= 0.0`: a NaN slack fails too.
                if slack.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                    return false;
                }
                it.rs[j] = slack;
                it.rz[j] = 0.0;
                it.sg[j] = 0.0;
                it.ez[j] = if rows.elastic[j] { qp.penalty } else { 0.0 };
            }
        }
        true
    }

    /// A warm start from the remembered solution: the step zero again, and the slacks and
    /// multipliers of the last solution, row by row where the keys match (new rows start at
    /// their central point), each complementarity product raised to a small fraction of the
    /// last objective's scale by moving the smaller factor (a point on the boundary would
    /// stall the method). The slacks are the last solution's, not the new rows' room at the
    /// step zero: where the last step was taken the two agree to second order, and where they
    /// do not (a rejected step, a changed trust region) the remembered pair stays centred and
    /// the primal residual is left to the first Newton step.
    pub fn warm_start(&mut self, qp: &StageQp) {
        let rows = &qp.rows;
        let nr = rows.len();
        let count = (4 * (self.n - 1) + nr).max(1);
        let mu = WARM_GAP * self.memory.objective.abs().max(1.0) / count as f64;
        self.zero_primal(qp);
        let m = std::mem::take(&mut self.memory);
        for i in 0..self.n {
            let (a0, a1) = (m.stage_ptr[i], m.stage_ptr[i + 1]);
            let mut old = a0;
            for j in rows.of_stage(i) {
                while old < a1 && m.key[old] < rows.key[j] {
                    old += 1;
                }
                let free = rows.h[j] - rows.ct[j] * self.it.t;
                if old < a1 && m.key[old] == rows.key[j] {
                    let it = &mut self.it;
                    let (s, z) = raise(m.rs[old], m.rz[old], mu);
                    it.rs[j] = s;
                    it.rz[j] = z;
                    if rows.elastic[j] {
                        let (sg, ez) = raise(m.sg[old], m.ez[old], mu);
                        it.sg[j] = sg;
                        it.ez[j] = ez;
                    } else {
                        it.sg[j] = 0.0;
                        it.ez[j] = 0.0;
                    }
                } else {
                    self.central_row(qp, j, free, mu);
                }
            }
        }
        for i in 0..self.n - 1 {
            for k in 0..4 {
                let (s, z) = raise(m.bs[i][k], m.bz[i][k], mu);
                self.it.bs[i][k] = s;
                self.it.bz[i][k] = z;
            }
        }
        self.it.y.clone_from(&m.y);
        if self.epi {
            // The remembered maximum, whose rows' slacks the remembered ones are.
            self.it.t = m.t;
        }
        self.memory = m;
    }

    /// Residuals of the current iterate into `self.res`, and its measures.
    pub fn residuals(&mut self, qp: &StageQp) -> Measures {
        let bl = Blocks::<NZ>::of(qp);
        compute_residuals(qp, &bl, &self.it, &mut self.res, true)
    }

    /// Saves the current iterate as the best one. Nothing is copied: the next step writes
    /// its iterate into the best one's buffer and swaps the two (see [`Kernel::take_step`]).
    pub fn keep_best(&mut self) {
        self.best_is_current = true;
    }

    /// Returns to the best iterate.
    pub fn restore_best(&mut self) {
        if !self.best_is_current {
            self.it.clone_from(&self.best);
        }
    }

    /// `it += alpha step`; when `it` is the best iterate, the new one goes to the other
    /// buffer, which then keeps the best.
    fn take_step(&mut self, alpha: f64) {
        if std::mem::replace(&mut self.best_is_current, false) {
            self.best.set_sum(&self.it, &self.step, alpha);
            std::mem::swap(&mut self.it, &mut self.best);
        } else {
            self.it.add(&self.step, alpha);
        }
    }

    /// Writes the current iterate into `out`.
    pub fn write(&self, qp: &StageQp, out: &mut StageSolution) {
        for (o, d) in out.dz.chunks_exact_mut(NZ).zip(&self.it.dz) {
            o.copy_from_slice(d);
        }
        out.u.copy_from_slice(&self.it.u);
        out.t = self.it.t;
        for j in 0..qp.rows.len() {
            out.sigma[j] = if qp.rows.elastic[j] {
                self.it.sg[j]
            } else {
                0.0
            };
            out.row_dual[j] = self.it.rz[j];
        }
    }

    /// One predictor-corrector iteration, the complementarity target no lower than `floor`
    /// on average, with up to `correctors` centrality correctors (none when careful) and one
    /// refinement step when `refine`.
    pub fn iterate(
        &mut self,
        qp: &StageQp,
        refine: bool,
        floor: f64,
        stepping: Stepping,
        correctors: usize,
    ) -> Result<Progress, Fault> {
        let bl = Blocks::<NZ>::of(qp);
        self.weights(qp);
        self.backward(qp, &bl, Rhs::Affine, true)?;
        let predictor = self.forward(qp, &bl, Rhs::Affine)?;
        let mu = predictor.mean_after(0.0);
        let a_aff = predictor.alpha.min(1.0);
        let mu_aff = predictor.mean_after(a_aff);
        let sigma = if mu > 0.0 {
            (mu_aff / mu).clamp(0.0, 1.0).powi(3)
        } else {
            0.0
        };
        let target = (sigma * mu).max(floor / predictor.count.max(1) as f64);
        std::mem::swap(&mut self.aff, &mut self.step);
        self.backward(qp, &bl, Rhs::Corrector(target), false)?;
        let mut roll = self.forward(qp, &bl, Rhs::Corrector(target))?;
        let careful = stepping == Stepping::Careful;
        if careful
            && roll.mean_after((STEP_FRACTION * roll.alpha).min(1.0)) > CORRECTOR_LIMIT * mu_aff
        {
            self.backward(qp, &bl, Rhs::Centring(target), false)?;
            roll = self.forward(qp, &bl, Rhs::Centring(target))?;
        }
        let correctors = if careful { 0 } else { correctors };
        for _ in 0..correctors {
            if roll.alpha >= 1.0 {
                break;
            }
            let aim = (roll.alpha + CENTRALITY_STRETCH).min(1.0);
            self.centrality_targets(qp, aim, target);
            self.backward(qp, &bl, Rhs::Centrality, false)?;
            std::mem::swap(&mut self.step, &mut self.corr);
            self.forward(qp, &bl, Rhs::Centrality)?;
            std::mem::swap(&mut self.step, &mut self.corr);
            // The corrected step goes to `trial`, and becomes the step if it is longer.
            self.trial.set_sum(&self.step, &self.corr, 1.0);
            std::mem::swap(&mut self.step, &mut self.trial);
            let alpha = self.step_length(qp);
            if alpha >= roll.alpha + CENTRALITY_GAIN * CENTRALITY_STRETCH {
                roll.alpha = alpha;
            } else {
                std::mem::swap(&mut self.step, &mut self.trial);
                break;
            }
        }
        if refine {
            self.trial.set_sum(&self.it, &self.step, 1.0);
            compute_residuals(qp, &bl, &self.trial, &mut self.err, false);
            self.backward(qp, &bl, Rhs::Refine, false)?;
            std::mem::swap(&mut self.step, &mut self.corr);
            self.forward(qp, &bl, Rhs::Refine)?;
            std::mem::swap(&mut self.step, &mut self.corr);
            self.step.add(&self.corr, 1.0);
            roll.alpha = self.step_length(qp);
        }
        let mut alpha = (STEP_FRACTION * roll.alpha).min(1.0);
        if careful {
            alpha = self.neighbourhood_step(qp, alpha);
        }
        if alpha.is_nan() || alpha <= MIN_STEP {
            return Ok(Progress::Stalled);
        }
        self.take_step(alpha);
        Ok(Progress::Step)
    }

    /// Gondzio's targets for a step of length `aim` along `self.step`: the complementarity
    /// products that step would leave outside `[BETA_MIN, BETA_MAX] * target` are pulled back
    /// into it; the rest keep theirs.
    fn centrality_targets(&mut self, qp: &StageQp, aim: f64, target: f64) {
        let (lo, hi) = (BETA_MIN * target, BETA_MAX * target);
        let pull = |s: f64, z: f64, ds: f64, dz: f64| {
            let p = (s + aim * ds) * (z + aim * dz);
            if p < lo {
                lo - p
            } else if p > hi {
                (hi - p).max(-hi)
            } else {
                0.0
            }
        };
        let (it, st) = (&self.it, &self.step);
        for i in 0..self.n - 1 {
            for k in 0..4 {
                self.gc_b[i][k] = pull(it.bs[i][k], it.bz[i][k], st.bs[i][k], st.bz[i][k]);
            }
        }
        let m = qp.rows.len();
        let (elastic, gc_r, gc_e) = (
            &qp.rows.elastic[..m],
            &mut self.gc_r[..m],
            &mut self.gc_e[..m],
        );
        let Pairs { rs, rz, sg, ez } = it.pairs(0..m);
        let Pairs {
            rs: drs,
            rz: drz,
            sg: dsg,
            ez: dez,
        } = st.pairs(0..m);
        for j in 0..m {
            gc_r[j] = pull(rs[j], rz[j], drs[j], drz[j]);
            gc_e[j] = if elastic[j] {
                pull(sg[j], ez[j], dsg[j], dez[j])
            } else {
                0.0
            };
        }
    }

    /// The smallest complementarity product and the mean of all after a step `a` along
    /// `self.step` (`None` without pairs).
    fn centrality_after(&self, qp: &StageQp, a: f64) -> Option<(f64, f64)> {
        let (it, st) = (&self.it, &self.step);
        let (mut min, mut sum, mut count) = (f64::INFINITY, 0.0, 0usize);
        let mut pair = |s: f64, z: f64, ds: f64, dz: f64| {
            let p = (s + a * ds) * (z + a * dz);
            min = min.min(p);
            sum += p;
            count += 1;
        };
        for i in 0..self.n - 1 {
            for k in 0..4 {
                pair(it.bs[i][k], it.bz[i][k], st.bs[i][k], st.bz[i][k]);
            }
        }
        row_pairs(it, st, &qp.rows.elastic, pair);
        (count > 0).then(|| (min, sum / count as f64))
    }

    /// The longest step up to `alpha` along `self.step`, shortened by [`BACKTRACK`], that
    /// stays in the [`NEIGHBOURHOOD`] (a step below [`MIN_STEP`] ends the search).
    fn neighbourhood_step(&self, qp: &StageQp, alpha: f64) -> f64 {
        let Some((min, mean)) = self.centrality_after(qp, 0.0) else {
            return alpha;
        };
        let gamma = NEIGHBOURHOOD.min(min / mean);
        let mut a = alpha;
        while a > MIN_STEP {
            match self.centrality_after(qp, a) {
                Some((min, mean)) if min < gamma * mean => a *= BACKTRACK,
                _ => break,
            }
        }
        a
    }

    /// Largest step along `self.step` that keeps every pair positive.
    fn step_length(&self, qp: &StageQp) -> f64 {
        let mut r = Roll {
            alpha: f64::INFINITY,
            s0: 0.0,
            s1: 0.0,
            s2: 0.0,
            count: 0,
        };
        let (it, st) = (&self.it, &self.step);
        for i in 0..self.n - 1 {
            for k in 0..4 {
                r.pair(it.bs[i][k], it.bz[i][k], st.bs[i][k], st.bz[i][k]);
            }
        }
        row_pairs(it, st, &qp.rows.elastic, |s, z, ds, dz| {
            r.pair(s, z, ds, dz)
        });
        r.alpha
    }

    /// The barrier weights of the current iterate.
    fn weights(&mut self, qp: &StageQp) {
        let it = &self.it;
        for i in 0..self.n - 1 {
            for k in 0..4 {
                self.bw[i][k] = it.bz[i][k] / it.bs[i][k];
            }
        }
        let m = qp.rows.len();
        let Pairs { rs, rz, sg, ez } = it.pairs(0..m);
        let (wa, wb, weff) = (&mut self.wa[..m], &mut self.wb[..m], &mut self.weff[..m]);
        let elastic = &qp.rows.elastic[..m];
        for j in 0..m {
            wa[j] = rz[j] / rs[j];
            if elastic[j] {
                wb[j] = ez[j] / sg[j];
                weff[j] = wa[j] * wb[j] / (wa[j] + wb[j]);
            } else {
                wb[j] = 0.0;
                weff[j] = wa[j];
            }
        }
    }

    /// The `vv` terms of stage `i`'s pairs for the right-hand side `rhs`, and the stage
    /// gradient `[u, dz, u_prev, t]` they give.
    #[inline]
    fn stage_gradient(
        &mut self,
        qp: &StageQp,
        bl: &Blocks<'_, NZ>,
        i: usize,
        rhs: Rhs,
    ) -> [f64; NW] {
        let (it, a) = (&self.it, &self.aff);
        let rows = &qp.rows;
        let res = if rhs == Rhs::Refine {
            &self.err
        } else {
            &self.res
        };
        let centrality = rhs == Rhs::Centrality;
        let mut g = [0.0; NW];
        if !centrality {
            g[1..1 + NZ].copy_from_slice(&res.rd_dz[i]);
            if i == 0 && self.epi {
                g[Self::IT] = res.rd_t;
            }
        }
        // Sliced to the stage's rows once (see `StageRows`).
        let r = stage_rows(rows, i, self.without_rows);
        if !r.is_empty() {
            let StageRows {
                g: gr,
                gu,
                ct,
                elastic,
                ..
            } = StageRows::of(rows, bl, r.clone());
            let Pairs { rs, rz, sg, ez } = it.pairs(r.clone());
            let Pairs {
                rs: a_rs,
                rz: a_rz,
                sg: a_sg,
                ez: a_ez,
            } = a.pairs(r.clone());
            let (rri, rd_sg, gc_r, gc_e) = (
                &self.res.rri[r.clone()],
                &res.rd_sg[r.clone()],
                &self.gc_r[r.clone()],
                &self.gc_e[r.clone()],
            );
            let (wa, wb) = (&self.wa[r.clone()], &self.wb[r.clone()]);
            let (rvv, evv) = (&mut self.rvv[r.clone()], &mut self.evv[r.clone()]);
            for k in 0..gr.len() {
                let (s, z) = (rs[k], rz[k]);
                let (ri, rc) = match rhs {
                    Rhs::Affine => (rri[k], s * z),
                    Rhs::Corrector(tau) => (rri[k], s * z + a_rs[k] * a_rz[k] - tau),
                    Rhs::Centring(tau) => (rri[k], s * z - tau),
                    Rhs::Refine => (0.0, 0.0),
                    Rhs::Centrality => (0.0, -gc_r[k]),
                };
                let vv = (z * ri - rc) / s;
                rvv[k] = vv;
                let share = if elastic[k] {
                    let (sg, ez) = (sg[k], ez[k]);
                    let rce = match rhs {
                        Rhs::Affine => sg * ez,
                        Rhs::Corrector(tau) => sg * ez + a_sg[k] * a_ez[k] - tau,
                        Rhs::Centring(tau) => sg * ez - tau,
                        Rhs::Refine => 0.0,
                        Rhs::Centrality => -gc_e[k],
                    };
                    let e = -rce / sg;
                    evv[k] = e;
                    let rdsg = if centrality { 0.0 } else { rd_sg[k] };
                    (wb[k] * vv - wa[k] * e + wa[k] * rdsg) / (wa[k] + wb[k])
                } else {
                    vv
                };
                for c in 0..NZ {
                    g[1 + c] += gr[k][c] * share;
                }
                g[0] += gu[k] * share;
                if self.epi {
                    g[Self::IT] += ct[k] * share;
                }
            }
        }
        if i + 1 < self.n {
            let (s, z) = (&it.bs[i], &it.bz[i]);
            let mut vv = [0.0; 4];
            for k in 0..4 {
                let (ri, rc) = match rhs {
                    Rhs::Affine => (self.res.bri[i][k], s[k] * z[k]),
                    Rhs::Corrector(tau) => (
                        self.res.bri[i][k],
                        s[k] * z[k] + a.bs[i][k] * a.bz[i][k] - tau,
                    ),
                    Rhs::Centring(tau) => (self.res.bri[i][k], s[k] * z[k] - tau),
                    Rhs::Refine => (0.0, 0.0),
                    Rhs::Centrality => (0.0, -self.gc_b[i][k]),
                };
                vv[k] = (z[k] * ri - rc) / s[k];
            }
            self.bvv[i] = vv;
            let rd_u = if centrality { 0.0 } else { res.rd_u[i] };
            g[0] += rd_u + vv[0] - vv[1] + vv[2] - vv[3];
            g[Self::IP] = -(vv[2] - vv[3]);
        }
        g
    }

    /// Stage `i`'s own Hessian `[u, dz, u_prev, t]` (lower triangle).
    #[inline]
    fn stage_hessian(&self, qp: &StageQp, bl: &Blocks<'_, NZ>, i: usize) -> [[f64; NW]; NW] {
        let mut q = [[0.0; NW]; NW];
        let h = bl.hzz(i);
        for r in 0..NZ {
            for c in 0..=r {
                q[1 + r][1 + c] = h[r][c];
            }
        }
        let rows = &qp.rows;
        // Sliced to the stage's rows once (see `StageRows`).
        let r = stage_rows(rows, i, self.without_rows);
        if !r.is_empty() {
            let weff = &self.weff[r.clone()];
            let StageRows {
                g: gr, gu: gus, ct, ..
            } = StageRows::of(rows, bl, r);
            for k in 0..gr.len() {
                let w = weff[k];
                let g = &gr[k];
                for r in 0..NZ {
                    let wg = w * g[r];
                    for c in 0..=r {
                        q[1 + r][1 + c] += wg * g[c];
                    }
                }
                if self.epi && ct[k] != 0.0 {
                    let wc = w * ct[k];
                    for c in 0..NZ {
                        q[Self::IT][1 + c] += wc * g[c];
                    }
                    q[Self::IT][Self::IT] += wc * ct[k];
                }
                let gu = gus[k];
                if gu != 0.0 {
                    let wu = w * gu;
                    q[0][0] += wu * gu;
                    for c in 0..NZ {
                        q[1 + c][0] += wu * g[c];
                    }
                    if self.epi {
                        q[Self::IT][0] += wu * ct[k];
                    }
                }
            }
        }
        if i + 1 < self.n {
            let b = &self.bw[i];
            let rate = b[2] + b[3];
            q[0][0] += qp.huu[i] + b[0] + b[1] + rate;
            let hzu = &bl.hzu[i];
            for c in 0..NZ {
                q[1 + c][0] += hzu[c];
            }
            q[Self::IP][0] = qp.hup[i] - rate;
            q[Self::IP][Self::IP] = qp.hpp[i] + rate;
        }
        q
    }

    /// The backward pass: stage gradients for `rhs` and, with `factor`, the stage Hessians
    /// and their factorisation; the value-function gradients and feedforwards always.
    fn backward(
        &mut self,
        qp: &StageQp,
        bl: &Blocks<'_, NZ>,
        rhs: Rhs,
        factor: bool,
    ) -> Result<(), Fault> {
        let n = self.n;
        let last = n - 1;
        let g = self.stage_gradient(qp, bl, last, rhs);
        if factor {
            let q = self.stage_hessian(qp, bl, last);
            let mut qx = [[0.0; NX]; NX];
            for r in 0..NX {
                for c in 0..=r {
                    qx[r][c] = q[r + 1][c + 1];
                }
            }
            psd_cholesky(&mut qx);
            for r in 0..NX {
                for c in r + 1..NX {
                    qx[r][c] = 0.0;
                }
            }
            self.l[last] = qx;
        }
        self.pv[last].copy_from_slice(&g[1..]);
        for i in (0..last).rev() {
            let g = self.stage_gradient(qp, bl, i, rhs);
            let a = bl.a(i);
            let b = &bl.b[i];
            if factor {
                self.factor_stage(qp, bl, i, a, b)?;
            }
            // tmp = P_{i+1} (c, 0, 0) + p_{i+1} with c the dynamics offset.
            let mut cbar = [0.0; NX];
            if rhs.with_residuals() {
                cbar[..NZ].copy_from_slice(&self.res.re[i]);
            }
            let mut tmp = p_mul(&self.l[i + 1], &cbar);
            for r in 0..NX {
                tmp[r] += self.pv[i + 1][r];
            }
            let mut qu = g[0] + tmp[NZ];
            for r in 0..NZ {
                qu += b[r] * tmp[r];
            }
            self.kff[i] = -qu / self.quu[i];
            let kg = &self.kg[i];
            let mut p = [0.0; NX];
            for col in 0..NZ {
                let mut acc = g[1 + col];
                for r in 0..NZ {
                    acc += a[r][col] * tmp[r];
                }
                p[col] = acc + kg[col] * qu;
            }
            p[NZ] = g[Self::IP] + kg[NZ] * qu;
            if self.epi {
                p[NZ + 1] = g[Self::IT] + tmp[NZ + 1] + kg[NZ + 1] * qu;
            }
            self.pv[i] = p;
        }
        Ok(())
    }

    /// Forms stage `i`'s matrix `Q = H_i + [B A]' P_{i+1} [B A]` and factors it.
    #[inline]
    fn factor_stage(
        &mut self,
        qp: &StageQp,
        bl: &Blocks<'_, NZ>,
        i: usize,
        a: &[[f64; NZ]],
        b: &[f64; NZ],
    ) -> Result<(), Fault> {
        let mut q = self.stage_hessian(qp, bl, i);
        let ln = &self.l[i + 1];
        // M = L' [B A] (NX x NW, [u, x] order), M'M = [B A]' P [B A]. The previous-input
        // column is zero: no dynamics row reads it.
        let mut m = [[0.0; NW]; NX];
        for r in 0..NX {
            let mut mu = 0.0;
            for mm in r..NZ {
                mu += ln[mm][r] * b[mm];
            }
            if r <= NZ {
                mu += ln[NZ][r];
            }
            m[r][0] = mu;
            for c in 0..NZ {
                let mut acc = 0.0;
                for mm in r..NZ {
                    acc += ln[mm][r] * a[mm][c];
                }
                m[r][1 + c] = acc;
            }
            if self.epi {
                m[r][Self::IT] = ln[NZ + 1][r];
            }
        }
        for r in 0..NW {
            for c in 0..=r {
                let mut acc = q[r][c];
                for row in &m {
                    acc += row[r] * row[c];
                }
                q[r][c] = acc;
            }
        }
        if !q.iter().flatten().all(|v| v.is_finite()) {
            return Err("a non-finite Riccati factor");
        }
        let floor = 1e-14 * (1.0 + q[0][0].abs());
        q[0][0] = q[0][0].max(floor);
        psd_cholesky(&mut q);
        let luu = q[0][0];
        if luu.is_nan() || luu <= 0.0 {
            return Err("an input without curvature");
        }
        self.quu[i] = luu * luu;
        let mut kg = [0.0; NX];
        let mut l = [[0.0; NX]; NX];
        for r in 0..NX {
            kg[r] = -q[r + 1][0] / luu;
            for c in 0..=r {
                l[r][c] = q[r + 1][c + 1];
            }
        }
        self.kg[i] = kg;
        self.l[i] = l;
        Ok(())
    }

    /// The forward pass: the step for the gradients of the last backward pass, every pair's
    /// slack and multiplier step, the step length and the complementarity sums; the
    /// dynamics multipliers' step except for the predictor, which does not need it.
    fn forward(&mut self, qp: &StageQp, bl: &Blocks<'_, NZ>, rhs: Rhs) -> Result<Roll, Fault> {
        let n = self.n;
        let rows = &qp.rows;
        let mut x = [0.0; NX];
        if self.epi {
            let l0 = &self.l[0];
            let it = NZ + 1;
            let ptt: f64 = (0..=it).map(|m| l0[it][m] * l0[it][m]).sum();
            if !(ptt > 0.0 && ptt.is_finite()) {
                return Err("the epigraph variable has no curvature");
            }
            x[it] = -self.pv[0][it] / ptt;
        }
        let dt = x.get(NZ + 1).copied().filter(|_| self.epi).unwrap_or(0.0);
        let mut roll = Roll {
            alpha: f64::INFINITY,
            s0: 0.0,
            s1: 0.0,
            s2: 0.0,
            count: 0,
        };
        let (it, res) = (&self.it, &self.res);
        let refine = !rhs.with_residuals();
        let st = &mut self.step;
        st.t = dt;
        let mut du_prev = 0.0;
        for i in 0..n {
            let mut dz = [0.0; NZ];
            dz.copy_from_slice(&x[..NZ]);
            st.dz[i] = dz;
            let mut du = 0.0;
            if i + 1 < n {
                let kg = &self.kg[i];
                let mut u = self.kff[i];
                for r in 0..NX {
                    u += kg[r] * x[r];
                }
                st.u[i] = u;
                let a = bl.a(i);
                let b = &bl.b[i];
                let mut xn = [0.0; NX];
                for r in 0..NZ {
                    let mut acc = b[r] * u;
                    if !refine {
                        acc += res.re[i][r];
                    }
                    for c in 0..NZ {
                        acc += a[r][c] * x[c];
                    }
                    xn[r] = acc;
                }
                xn[NZ] = u;
                if self.epi {
                    xn[NZ + 1] = x[NZ + 1];
                }
                if rhs != Rhs::Affine {
                    let lam = p_mul(&self.l[i + 1], &xn);
                    for r in 0..NZ {
                        st.y[i][r] = lam[r] + self.pv[i + 1][r];
                    }
                }
                // Bounds of input i.
                let gdv = [u, -u, u - du_prev, -(u - du_prev)];
                for k in 0..4 {
                    let ri = if refine { 0.0 } else { res.bri[i][k] };
                    let ds = -ri - gdv[k];
                    let dzk = self.bw[i][k] * gdv[k] + self.bvv[i][k];
                    st.bs[i][k] = ds;
                    st.bz[i][k] = dzk;
                    roll.pair(it.bs[i][k], it.bz[i][k], ds, dzk);
                }
                du_prev = u;
                du = u;
                x = xn;
            }
            // Sliced to the stage's rows once (see `StageRows`).
            let r = stage_rows(rows, i, self.without_rows);
            if r.is_empty() {
                continue;
            }
            let StageRows {
                g, gu, ct, elastic, ..
            } = StageRows::of(rows, bl, r.clone());
            let (wa, wb, rvv, evv) = (
                &self.wa[r.clone()],
                &self.wb[r.clone()],
                &self.rvv[r.clone()],
                &self.evv[r.clone()],
            );
            let (rri, rd_sg, err_sg) = (
                &res.rri[r.clone()],
                &res.rd_sg[r.clone()],
                &self.err.rd_sg[r.clone()],
            );
            let Pairs {
                rs: it_rs,
                rz: it_rz,
                sg: it_sg,
                ez: it_ez,
            } = it.pairs(r.clone());
            let (sg, rs, rz, ez) = (
                &mut st.sg[r.clone()],
                &mut st.rs[r.clone()],
                &mut st.rz[r.clone()],
                &mut st.ez[r.clone()],
            );
            for k in 0..g.len() {
                let mut a = ct[k] * dt + gu[k] * du;
                for c in 0..NZ {
                    a += g[k][c] * dz[c];
                }
                let ri = if refine { 0.0 } else { rri[k] };
                if elastic[k] {
                    let rdsg = match rhs {
                        Rhs::Refine => err_sg[k],
                        Rhs::Centrality => 0.0,
                        _ => rd_sg[k],
                    };
                    let dsg = (wa[k] * a + rvv[k] + evv[k] - rdsg) / (wa[k] + wb[k]);
                    let ar = a - dsg;
                    let ds = -ri - ar;
                    let dzr = wa[k] * ar + rvv[k];
                    let dez = -wb[k] * dsg + evv[k];
                    sg[k] = dsg;
                    rs[k] = ds;
                    rz[k] = dzr;
                    ez[k] = dez;
                    roll.pair(it_rs[k], it_rz[k], ds, dzr);
                    roll.pair(it_sg[k], it_ez[k], dsg, dez);
                } else {
                    let ds = -ri - a;
                    let dzr = wa[k] * a + rvv[k];
                    sg[k] = 0.0;
                    ez[k] = 0.0;
                    rs[k] = ds;
                    rz[k] = dzr;
                    roll.pair(it_rs[k], it_rz[k], ds, dzr);
                }
            }
        }
        if !roll.alpha.is_finite() && roll.alpha != f64::INFINITY {
            return Err("a non-finite Newton step");
        }
        if st.u.iter().any(|v| !v.is_finite()) {
            return Err("a non-finite Newton step");
        }
        Ok(roll)
    }
}

/// The residuals of `it` into `res`; with `primal`, also the dynamics and inequality
/// residuals and the measures (else those residuals are left zero: the right-hand side of a
/// refinement step).
fn compute_residuals<const NZ: usize>(
    qp: &StageQp,
    bl: &Blocks<'_, NZ>,
    it: &Point<NZ>,
    res: &mut Residual<NZ>,
    primal: bool,
) -> Measures {
    let n = qp.n;
    let rows = &qp.rows;
    let (mut n_res, mut n_dual, mut p_scale, mut d_scale) = (0.0_f64, 0.0_f64, 1.0_f64, 1.0_f64);
    let mut gap = 0.0;
    let mut obj = qp.qt * it.t;
    res.rd_t = qp.qt;
    for i in 0..n {
        let dz = &it.dz[i];
        let h = bl.hzz(i);
        let q = &bl.qz[i];
        let mut rd = [0.0; NZ];
        for r in 0..NZ {
            let mut hv = 0.0;
            for c in 0..NZ {
                hv += h[r][c] * dz[c];
            }
            obj += dz[r] * (0.5 * hv + q[r]);
            d_scale = d_scale.max(hv.abs()).max(q[r].abs());
            rd[r] = hv + q[r];
        }
        if i + 1 < n {
            let a = bl.a(i);
            let hzu = &bl.hzu[i];
            let y = &it.y[i];
            for c in 0..NZ {
                let mut acc = hzu[c] * it.u[i];
                for r in 0..NZ {
                    acc += a[r][c] * y[r];
                }
                rd[c] += acc;
            }
        }
        if i > 0 {
            for c in 0..NZ {
                rd[c] -= it.y[i - 1][c];
            }
        }
        let u = if i + 1 < n { it.u[i] } else { 0.0 };
        // Sliced to the stage's rows once (see `StageRows`).
        let r = rows.of_stage(i);
        if !r.is_empty() {
            let StageRows {
                g: gr,
                gu,
                ct,
                h,
                elastic,
            } = StageRows::of(rows, bl, r.clone());
            let Pairs { rs, rz, sg, ez } = it.pairs(r.clone());
            let (rd_sg, rri) = (&mut res.rd_sg[r.clone()], &mut res.rri[r.clone()]);
            for k in 0..gr.len() {
                let g = &gr[k];
                let mut gv = ct[k] * it.t + gu[k] * u - sg[k];
                for c in 0..NZ {
                    gv += g[c] * dz[c];
                    rd[c] += rz[k] * g[c];
                }
                res.rd_t += rz[k] * ct[k];
                if elastic[k] {
                    let r = qp.penalty - rz[k] - ez[k];
                    rd_sg[k] = r;
                    n_dual = n_dual.max(r.abs() / qp.penalty.max(1.0));
                    obj += qp.penalty * sg[k];
                    gap += sg[k] * ez[k];
                } else {
                    rd_sg[k] = 0.0;
                }
                if primal {
                    let r = gv + rs[k] - h[k];
                    rri[k] = r;
                    n_res = n_res.max(r.abs());
                    p_scale = p_scale.max(h[k].abs()).max(rs[k]);
                    gap += rs[k] * rz[k];
                }
            }
        }
        if i == 0 {
            // dz_0 is not a variable.
            rd = [0.0; NZ];
        }
        for r in rd {
            n_dual = n_dual.max(r.abs());
        }
        res.rd_dz[i] = rd;
        if i + 1 < n {
            stage_input_residuals(qp, bl, it, res, i, primal, &mut obj, &mut d_scale);
            n_dual = n_dual.max(res.rd_u[i].abs());
            if primal {
                let a = bl.a(i);
                let b = &bl.b[i];
                let mut re = [0.0; NZ];
                for r in 0..NZ {
                    let mut acc = b[r] * it.u[i] - it.dz[i + 1][r];
                    for c in 0..NZ {
                        acc += a[r][c] * dz[c];
                    }
                    re[r] = acc;
                    n_res = n_res.max(acc.abs());
                }
                res.re[i] = re;
                for k in 0..4 {
                    n_res = n_res.max(res.bri[i][k].abs());
                    p_scale = p_scale.max(it.bs[i][k]);
                    gap += it.bs[i][k] * it.bz[i][k];
                }
                for v in [qp.u_hi[i], qp.u_lo[i], qp.r_hi[i], qp.r_lo[i]] {
                    p_scale = p_scale.max(v.abs());
                }
            }
        }
    }
    n_dual = n_dual.max(res.rd_t.abs());
    d_scale = d_scale.max(qp.qt.abs());
    let gap_scale = 1.0_f64.max(obj.abs()).max(qp.objective_scale.abs());
    Measures {
        primal: n_res / p_scale,
        dual: n_dual / d_scale,
        gap: gap / gap_scale,
        gap_scale,
        gap_sum: gap,
        objective: obj,
    }
}

/// Stationarity of input `i` and, with `primal`, its bound residuals.
#[allow(clippy::too_many_arguments)]
#[inline]
fn stage_input_residuals<const NZ: usize>(
    qp: &StageQp,
    bl: &Blocks<'_, NZ>,
    it: &Point<NZ>,
    res: &mut Residual<NZ>,
    i: usize,
    primal: bool,
    obj: &mut f64,
    d_scale: &mut f64,
) {
    let m = qp.n - 1;
    let u = it.u[i];
    let up = if i > 0 { it.u[i - 1] } else { 0.0 };
    let (un, hup_next, hpp_next) = if i + 1 < m {
        (it.u[i + 1], qp.hup[i + 1], qp.hpp[i + 1])
    } else {
        (0.0, 0.0, 0.0)
    };
    let dz = &it.dz[i];
    let hzu_v: f64 = (0..NZ).map(|c| bl.hzu[i][c] * dz[c]).sum();
    let hv = (qp.huu[i] + hpp_next) * u + qp.hup[i] * up + hup_next * un + hzu_v;
    *obj +=
        u * (0.5 * qp.huu[i] * u + qp.hup[i] * up + qp.qu[i] + hzu_v) + 0.5 * qp.hpp[i] * up * up;
    let mut rd = hv + qp.qu[i];
    let b = &bl.b[i];
    for r in 0..NZ {
        rd += b[r] * it.y[i][r];
    }
    let r = qp.rows.of_stage(i);
    for (z, gu) in it.rz[r.clone()].iter().zip(&qp.rows.gu[r]) {
        rd += z * gu;
    }
    let z = &it.bz[i];
    rd += z[0] - z[1] + z[2] - z[3];
    if i + 1 < m {
        let zn = &it.bz[i + 1];
        rd -= zn[2] - zn[3];
    }
    res.rd_u[i] = rd;
    *d_scale = d_scale.max(hv.abs()).max(qp.qu[i].abs());
    if primal {
        let s = &it.bs[i];
        res.bri[i] = [
            u + s[0] - qp.u_hi[i],
            -u + s[1] + qp.u_lo[i],
            u - up + s[2] - qp.r_hi[i],
            -(u - up) + s[3] + qp.r_lo[i],
        ];
    }
}
