//! The stage representation of an SQP subproblem, read from its sparse matrices, and the
//! Riccati recursion that solves the interior-point Newton systems over it.
//!
//! Stage `k` (1..=N) has the state `x_k = (dz_k, dkappa_{k-1}, t)` and, for `k < N`, the input
//! `u_k = dkappa_k`; the dynamics are the QP's equality rows plus the copies
//! `x_{k+1}[3] = u_k` and `x_{k+1}[4] = x_k[4]`. Carrying `dkappa_{k-1}` and `t` in the state
//! makes every inequality row and every Hessian entry of the QP local to one stage. The
//! elastic slacks only appear in rows of one stage and are eliminated there.

use crate::qp::{CscMatrix, QpProblem, StageLayout};
use nalgebra::{SMatrix, SVector};

/// State dimension.
pub(super) const NX: usize = 5;
/// Stage vector dimension (state and input).
pub(super) const NW: usize = 6;
/// Index of `dkappa_{k-1}` in the stage vector.
const IK: usize = 3;
/// Index of the epigraph variable in the stage vector.
const IT: usize = 4;
/// Index of the input `dkappa_k` in the stage vector.
const IU: usize = 5;

/// A lower-triangular factor, row-major.
type Tri = [[f64; NX]; NX];
type Vx = SVector<f64, NX>;
type Mw = SMatrix<f64, NW, NW>;
type Vw = SVector<f64, NW>;

/// "No slack" / "no stage" marker in the `u32` index arrays.
const NONE: u32 = u32::MAX;

/// Why a QP does not fit the stage structure or the recursion broke down.
pub(super) type Fault = &'static str;

/// Where a QP column lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Loc {
    /// Component `c` of `dz_k`.
    Dz(usize, usize),
    /// `dkappa_j`.
    Kappa(usize),
    /// The epigraph variable.
    T,
    /// Slack number `s`.
    Slack(usize),
}

/// The stage data of one QP and the buffers of the recursion; reused across solves.
#[derive(Debug, Default)]
pub(super) struct Stages {
    /// Number of stages `N`.
    pub n: usize,
    layout: Option<StageLayout>,
    n_var: usize,
    m_eq: usize,
    m_in: usize,
    // Row-wise copy of A (all rows).
    csr_ptr: Vec<usize>,
    csr_col: Vec<usize>,
    csr_val: Vec<f64>,
    cursor: Vec<usize>,
    /// Dynamics of block `i` (0..N): `dz_{i+1} = dyn_a dz_i + dyn_b dkappa_i + rhs / dyn_d`.
    dyn_a: Vec<[[f64; 3]; 3]>,
    dyn_b: Vec<[f64; 3]>,
    /// Coefficient of `dz_{i+1}` in each row of block `i`.
    dyn_d: Vec<[f64; 3]>,
    /// Stage of each inequality row.
    row_stage: Vec<u32>,
    /// Entries of each inequality row other than its slack, as stage-vector indices.
    row_ptr: Vec<usize>,
    ent_idx: Vec<u8>,
    ent_val: Vec<f64>,
    /// The slack of each inequality row (or `NONE`) and its coefficient.
    row_slack: Vec<u32>,
    row_slack_coef: Vec<f64>,
    /// Stage of each slack (`NONE` when only pure bound rows hold it).
    slack_stage: Vec<u32>,
    /// Diagonal Hessian entry of each slack.
    slack_pdiag: Vec<f64>,
    /// Rows (inequality numbering) of each slack and its coefficient there.
    slack_ptr: Vec<usize>,
    slack_rows: Vec<u32>,
    slack_coef: Vec<f64>,
    /// Curvature of each slack once the barrier terms are in (the Schur pivot).
    slack_d: Vec<f64>,
    /// Hessian of each stage from P (index = stage; 0 unused).
    hp: Vec<Mw>,
    /// Scratch for splitting the curvature steps' diagonal between neighbouring stages.
    kappa_diag: Vec<f64>,
    kappa_off: Vec<f64>,
    /// Inequality rows without a slack, and slacks, grouped by stage.
    stage_row_ptr: Vec<usize>,
    stage_rows: Vec<u32>,
    stage_slack_ptr: Vec<usize>,
    stage_slacks: Vec<u32>,
    /// For a slack with one coupled row: that row and its effective weight.
    slack_single: Vec<u32>,
    slack_eff: Vec<f64>,
    /// Riccati factors: value-function Hessians, feedback gains, input pivots.
    lp: Vec<Tri>,
    kg: Vec<Vx>,
    quu: Vec<f64>,
    /// Right-hand side of one solve: stage gradients, slack gradients, dynamics offsets.
    g: Vec<Vw>,
    slack_g: Vec<f64>,
    c: Vec<Vx>,
    /// Solution of one solve: value-function gradients, feedforwards, states, inputs,
    /// costates.
    pv: Vec<Vx>,
    kff: Vec<f64>,
    xs: Vec<Vx>,
    us: Vec<f64>,
    lam: Vec<Vx>,
}

#[inline]
fn resize<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    v.clear();
    v.resize(n, value);
}

/// Sets the length of a buffer that every use overwrites before reading it, without
/// clearing what it holds.
#[inline]
fn grow<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    v.resize(n, value);
}

impl Stages {
    /// Locates column `col` (`None` when the layout does not cover it).
    #[inline]
    fn loc(&self, col: usize) -> Option<Loc> {
        let l = self.layout?;
        let n = self.n;
        if col < 3 * n {
            Some(Loc::Dz(col / 3 + 1, col % 3))
        } else if col >= l.kappa_offset && col < l.kappa_offset + (n - 1) {
            Some(Loc::Kappa(col - l.kappa_offset + 1))
        } else if l.epigraph == Some(col) {
            Some(Loc::T)
        } else if col >= l.slack_offset && col < l.slack_offset + l.slacks {
            Some(Loc::Slack(col - l.slack_offset))
        } else {
            None
        }
    }

    /// The stage that holds all of `locs` (none a slack) together with each one's index in
    /// that stage's vector, written into `idx`.
    fn assign(&self, locs: &[Loc], idx: &mut [usize]) -> Result<usize, Fault> {
        let mut dz_stage = None;
        let mut kmax = 0;
        for l in locs {
            match *l {
                Loc::Dz(k, _) => {
                    if dz_stage.is_some_and(|d| d != k) {
                        return Err("an entry couples two stages' dz");
                    }
                    dz_stage = Some(k);
                }
                Loc::Kappa(j) => kmax = kmax.max(j),
                Loc::T => {}
                Loc::Slack(_) => return Err("an unexpected slack entry"),
            }
        }
        let stage = dz_stage.unwrap_or(kmax.max(1));
        for (l, out) in locs.iter().zip(idx.iter_mut()) {
            *out = match *l {
                Loc::Dz(_, c) => c,
                Loc::Kappa(j) if j == stage && j < self.n => IU,
                Loc::Kappa(j) if j + 1 == stage => IK,
                Loc::Kappa(_) => return Err("a curvature step outside its stage"),
                Loc::T => IT,
                Loc::Slack(_) => return Err("an unexpected slack entry"),
            };
        }
        Ok(stage)
    }

    /// Reads `qp` into the stage representation, checking that it fits.
    pub(super) fn build(&mut self, qp: &QpProblem<'_>) -> Result<(), Fault> {
        if !qp.is_well_formed() {
            return Err("the QP's dimensions do not agree");
        }
        let l = qp.layout.ok_or("the QP has no stage layout")?;
        let n = l.stages;
        let n_var = qp.p.n;
        if n < 1 {
            return Err("no stages");
        }
        let epi = usize::from(l.epigraph.is_some());
        // Checked arithmetic: a layout is input like any other and must not overflow.
        let base = n.checked_mul(4).map(|v| v - 1);
        let fits = base.is_some_and(|base| {
            l.kappa_offset == 3 * n
                && l.epigraph.is_none_or(|t| t == base)
                && l.slack_offset == base + epi
                && l.slack_offset.checked_add(l.slacks) == Some(n_var)
        });
        if !fits {
            return Err("the layout does not match the column blocks");
        }
        if qp.p.m != n_var
            || qp.a.n != n_var
            || qp.q.len() != n_var
            || qp.b.len() != qp.a.m
            || qp.n_eq != 3 * n
            || qp.a.m < qp.n_eq
            || !csc_ok(qp.p)
            || !csc_ok(qp.a)
        {
            return Err("inconsistent dimensions");
        }
        if qp.q.iter().chain(qp.b).any(|v| !v.is_finite()) {
            return Err("a non-finite cost or right-hand side");
        }
        self.layout = Some(l);
        self.n = n;
        self.n_var = n_var;
        self.m_eq = qp.n_eq;
        self.m_in = qp.a.m - qp.n_eq;
        self.transpose(qp.a)?;
        self.read_dynamics()?;
        self.read_rows()?;
        self.read_slacks(qp.a)?;
        self.read_hessian(qp.p)?;
        let m = n + 1;
        grow(&mut self.lp, m, [[0.0; NX]; NX]);
        grow(&mut self.kg, m, Vx::zeros());
        grow(&mut self.quu, m, 0.0);
        grow(&mut self.g, m, Vw::zeros());
        grow(&mut self.c, m, Vx::zeros());
        grow(&mut self.pv, m, Vx::zeros());
        grow(&mut self.kff, m, 0.0);
        grow(&mut self.xs, m + 1, Vx::zeros());
        grow(&mut self.us, m, 0.0);
        grow(&mut self.lam, m, Vx::zeros());
        grow(&mut self.slack_g, l.slacks, 0.0);
        grow(&mut self.slack_d, l.slacks, 0.0);
        grow(&mut self.slack_single, l.slacks, NONE);
        grow(&mut self.slack_eff, l.slacks, 0.0);
        self.index_stages();
        Ok(())
    }

    fn transpose(&mut self, a: &CscMatrix) -> Result<(), Fault> {
        let m = a.m;
        resize(&mut self.csr_ptr, m + 1, 0);
        for &r in &a.rowval {
            self.csr_ptr[r + 1] += 1;
        }
        for r in 0..m {
            self.csr_ptr[r + 1] += self.csr_ptr[r];
        }
        let nnz = a.rowval.len();
        resize(&mut self.csr_col, nnz, 0);
        resize(&mut self.csr_val, nnz, 0.0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.csr_ptr[..m]);
        for c in 0..a.n {
            for k in a.colptr[c]..a.colptr[c + 1] {
                let v = a.nzval[k];
                if !v.is_finite() {
                    return Err("a non-finite constraint coefficient");
                }
                let r = a.rowval[k];
                let pos = self.cursor[r];
                self.csr_col[pos] = c;
                self.csr_val[pos] = v;
                self.cursor[r] += 1;
            }
        }
        Ok(())
    }

    fn read_dynamics(&mut self) -> Result<(), Fault> {
        let n = self.n;
        resize(&mut self.dyn_a, n, [[0.0; 3]; 3]);
        resize(&mut self.dyn_b, n, [0.0; 3]);
        resize(&mut self.dyn_d, n, [0.0; 3]);
        for i in 0..n {
            for r in 0..3 {
                let row = 3 * i + r;
                let mut d = 0.0;
                let mut a = [0.0; 3];
                let mut b = 0.0;
                for k in self.csr_ptr[row]..self.csr_ptr[row + 1] {
                    let v = self.csr_val[k];
                    match self.loc(self.csr_col[k]) {
                        Some(Loc::Dz(s, c)) if s == i + 1 && c == r => d += v,
                        Some(Loc::Dz(s, c)) if s == i && i >= 1 => a[c] += v,
                        Some(Loc::Kappa(j)) if j == i => b += v,
                        _ if v == 0.0 => {}
                        _ => return Err("an equality row that is not a stage dynamics row"),
                    }
                }
                if d == 0.0 {
                    return Err("a dynamics row without its next-state entry");
                }
                for c in 0..3 {
                    self.dyn_a[i][r][c] = -a[c] / d;
                }
                self.dyn_b[i][r] = -b / d;
                self.dyn_d[i][r] = d;
            }
        }
        Ok(())
    }

    fn read_rows(&mut self) -> Result<(), Fault> {
        let (m_eq, m_in) = (self.m_eq, self.m_in);
        self.row_stage.clear();
        self.row_ptr.clear();
        self.ent_idx.clear();
        self.ent_val.clear();
        self.row_slack.clear();
        self.row_slack_coef.clear();
        self.row_ptr.push(0);
        let mut locs = [Loc::T; NW];
        let mut vals = [0.0; NW];
        let mut idx = [0usize; NW];
        for ri in 0..m_in {
            let row = m_eq + ri;
            let mut cnt = 0;
            let mut slack = NONE;
            let mut slack_coef = 0.0;
            for k in self.csr_ptr[row]..self.csr_ptr[row + 1] {
                let v = self.csr_val[k];
                if v == 0.0 {
                    continue;
                }
                match self.loc(self.csr_col[k]) {
                    None => return Err("a column outside the layout"),
                    Some(Loc::Slack(s)) => {
                        if slack != NONE {
                            return Err("a row with two slacks");
                        }
                        slack = s as u32;
                        slack_coef = v;
                    }
                    Some(l) => {
                        if cnt == NW {
                            return Err("a row with too many entries");
                        }
                        locs[cnt] = l;
                        vals[cnt] = v;
                        cnt += 1;
                    }
                }
            }
            let stage = if cnt == 0 {
                NONE
            } else {
                self.assign(&locs[..cnt], &mut idx[..cnt])? as u32
            };
            for e in 0..cnt {
                self.ent_idx.push(idx[e] as u8);
                self.ent_val.push(vals[e]);
            }
            self.row_ptr.push(self.ent_idx.len());
            self.row_stage.push(stage);
            self.row_slack.push(slack);
            self.row_slack_coef.push(slack_coef);
        }
        Ok(())
    }

    fn read_slacks(&mut self, a: &CscMatrix) -> Result<(), Fault> {
        let l = self.layout.ok_or("no layout")?;
        resize(&mut self.slack_stage, l.slacks, NONE);
        self.slack_ptr.clear();
        self.slack_rows.clear();
        self.slack_coef.clear();
        self.slack_ptr.push(0);
        for s in 0..l.slacks {
            let col = l.slack_offset + s;
            for k in a.colptr[col]..a.colptr[col + 1] {
                let (r, v) = (a.rowval[k], a.nzval[k]);
                if v == 0.0 {
                    continue;
                }
                if r < self.m_eq {
                    return Err("a slack in an equality row");
                }
                let ri = r - self.m_eq;
                let st = self.row_stage[ri];
                if st != NONE {
                    if self.slack_stage[s] != NONE && self.slack_stage[s] != st {
                        return Err("a slack shared by two stages");
                    }
                    self.slack_stage[s] = st;
                }
                self.slack_rows.push(ri as u32);
                self.slack_coef.push(v);
            }
            self.slack_ptr.push(self.slack_rows.len());
        }
        Ok(())
    }

    fn read_hessian(&mut self, p: &CscMatrix) -> Result<(), Fault> {
        let n = self.n;
        resize(&mut self.hp, n + 1, Mw::zeros());
        resize(
            &mut self.slack_pdiag,
            self.layout.map_or(0, |l| l.slacks),
            0.0,
        );
        resize(&mut self.kappa_diag, n + 1, 0.0);
        resize(&mut self.kappa_off, n + 1, 0.0);
        let mut idx = [0usize; 2];
        for c in 0..p.n {
            for k in p.colptr[c]..p.colptr[c + 1] {
                let (r, v) = (p.rowval[k], p.nzval[k]);
                if !v.is_finite() {
                    return Err("a non-finite Hessian entry");
                }
                if v == 0.0 {
                    continue;
                }
                if r > c {
                    return Err("a Hessian entry below the diagonal");
                }
                let (lr, lc) = match (self.loc(r), self.loc(c)) {
                    (Some(a), Some(b)) => (a, b),
                    _ => return Err("a Hessian entry outside the layout"),
                };
                match (lr, lc) {
                    (Loc::Slack(s), Loc::Slack(t)) if s == t => {
                        self.slack_pdiag[s] += v;
                        continue;
                    }
                    (Loc::Slack(_), _) | (_, Loc::Slack(_)) => {
                        return Err("a Hessian entry coupling a slack")
                    }
                    (Loc::Kappa(i), Loc::Kappa(j)) if i == j => {
                        self.kappa_diag[i] += v;
                        continue;
                    }
                    (Loc::Kappa(i), Loc::Kappa(j)) if i + 1 == j => {
                        self.kappa_off[j] += v;
                    }
                    _ => {}
                }
                let stage = self.assign(&[lr, lc], &mut idx)?;
                let h = &mut self.hp[stage];
                h[(idx[0], idx[1])] += v;
                if idx[0] != idx[1] {
                    h[(idx[1], idx[0])] += v;
                }
            }
        }
        // A diagonal entry of dkappa_j may sit in stage j (as the input) or stage j + 1 (as the
        // previous step). Moving to stage j + 1 as much as its coupling to dkappa_{j+1} there
        // keeps every stage Hessian positive semidefinite for the rate penalty
        // sum (dkappa_j - dkappa_{j-1})^2, which a one-sided placement would not; the
        // recursion is much better conditioned with semidefinite stage costs.
        for j in 1..n {
            let d = self.kappa_diag[j];
            let moved = self.kappa_off[j + 1].abs().min(d.max(0.0));
            self.hp[j][(IU, IU)] += d - moved;
            self.hp[j + 1][(IK, IK)] += moved;
        }
        Ok(())
    }

    /// `out = G x` for the inequality rows `G` (one entry per row).
    pub(super) fn ineq_mul(&self, x: &[f64], out: &mut [f64]) {
        let base = self.m_eq;
        for (ri, o) in out.iter_mut().enumerate().take(self.m_in) {
            let r = base + ri;
            let mut acc = 0.0;
            for k in self.csr_ptr[r]..self.csr_ptr[r + 1] {
                acc += self.csr_val[k] * x[self.csr_col[k]];
            }
            *o = acc;
        }
    }

    /// `out += G' v` for the inequality rows `G`.
    pub(super) fn ineq_tr_mul_add(&self, v: &[f64], out: &mut [f64]) {
        let base = self.m_eq;
        for (ri, &vr) in v.iter().enumerate().take(self.m_in) {
            let r = base + ri;
            for k in self.csr_ptr[r]..self.csr_ptr[r + 1] {
                out[self.csr_col[k]] += self.csr_val[k] * vr;
            }
        }
    }

    /// Stage-vector entries of inequality row `ri`.
    #[inline]
    fn row(&self, ri: usize) -> (&[u8], &[f64]) {
        let (a, b) = (self.row_ptr[ri], self.row_ptr[ri + 1]);
        (&self.ent_idx[a..b], &self.ent_val[a..b])
    }

    /// Factorises the Newton system for the barrier weights `w` (one per inequality row):
    /// the slack pivots, then the backward Riccati recursion, which assembles each stage's
    /// Hessian as it reaches the stage.
    pub(super) fn factor(&mut self, w: &[f64]) -> Result<(), Fault> {
        for s in 0..self.slack_pdiag.len() {
            let (sa, sb) = (self.slack_ptr[s], self.slack_ptr[s + 1]);
            let mut d_pure = self.slack_pdiag[s];
            let mut coupled = 0;
            let mut d_coupled = 0.0;
            let mut last = 0;
            for k in sa..sb {
                let ri = self.slack_rows[k] as usize;
                let wc2 = w[ri] * self.slack_coef[k] * self.slack_coef[k];
                if self.row_stage[ri] == NONE {
                    d_pure += wc2;
                } else {
                    coupled += 1;
                    d_coupled += wc2;
                    last = ri;
                }
            }
            let d = d_pure + d_coupled;
            if !(d > 0.0 && d.is_finite()) {
                return Err("a slack without curvature");
            }
            self.slack_d[s] = d;
            if coupled == 1 {
                // w a a' - (w c)^2 a a' / d in a form that does not cancel when the row's
                // weight dwarfs the slack bound's (an active violated row).
                self.slack_single[s] = last as u32;
                self.slack_eff[s] = w[last] * d_pure / d;
            } else {
                self.slack_single[s] = NONE;
            }
        }
        self.riccati_factor(w)
    }

    /// `h += weight a a'` for inequality row `ri`.
    #[inline]
    fn add_row(&self, h: &mut Mw, ri: usize, weight: f64) {
        let (a, b) = (self.row_ptr[ri], self.row_ptr[ri + 1]);
        for p in a..b {
            let (ip, vp) = (self.ent_idx[p] as usize, weight * self.ent_val[p]);
            for q in a..b {
                h[(ip, self.ent_idx[q] as usize)] += vp * self.ent_val[q];
            }
        }
    }

    /// Stage `k`'s Hessian: its part of P, its rows' barrier terms, its slacks eliminated.
    fn stage_hessian(&self, k: usize, w: &[f64]) -> Mw {
        let mut h = self.hp[k];
        for &ri in &self.stage_rows[self.stage_row_ptr[k]..self.stage_row_ptr[k + 1]] {
            self.add_row(&mut h, ri as usize, w[ri as usize]);
        }
        for &s in &self.stage_slacks[self.stage_slack_ptr[k]..self.stage_slack_ptr[k + 1]] {
            let s = s as usize;
            if self.slack_single[s] != NONE {
                self.add_row(&mut h, self.slack_single[s] as usize, self.slack_eff[s]);
                continue;
            }
            let mut hs = Vw::zeros();
            for j in self.slack_ptr[s]..self.slack_ptr[s + 1] {
                let ri = self.slack_rows[j] as usize;
                if self.row_stage[ri] == NONE {
                    continue;
                }
                let wr = w[ri];
                let (idx, val) = self.row(ri);
                for (&i, &v) in idx.iter().zip(val) {
                    hs[i as usize] += wr * v * self.slack_coef[j];
                }
                self.add_row(&mut h, ri, wr);
            }
            h -= hs * hs.transpose() / self.slack_d[s];
        }
        h
    }

    /// Groups the inequality rows without a slack and the slacks with a stage by stage.
    fn index_stages(&mut self) {
        let n = self.n;
        resize(&mut self.stage_row_ptr, n + 2, 0);
        resize(&mut self.stage_slack_ptr, n + 2, 0);
        for ri in 0..self.m_in {
            if self.row_slack[ri] == NONE && self.row_stage[ri] != NONE {
                self.stage_row_ptr[self.row_stage[ri] as usize + 1] += 1;
            }
        }
        for &st in &self.slack_stage {
            if st != NONE {
                self.stage_slack_ptr[st as usize + 1] += 1;
            }
        }
        for k in 0..=n {
            self.stage_row_ptr[k + 1] += self.stage_row_ptr[k];
            self.stage_slack_ptr[k + 1] += self.stage_slack_ptr[k];
        }
        resize(&mut self.stage_rows, self.stage_row_ptr[n + 1], 0);
        resize(&mut self.stage_slacks, self.stage_slack_ptr[n + 1], 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.stage_row_ptr[..=n]);
        for ri in 0..self.m_in {
            if self.row_slack[ri] == NONE && self.row_stage[ri] != NONE {
                let st = self.row_stage[ri] as usize;
                self.stage_rows[self.cursor[st]] = ri as u32;
                self.cursor[st] += 1;
            }
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.stage_slack_ptr[..=n]);
        for (s, &st) in self.slack_stage.iter().enumerate() {
            if st != NONE {
                let st = st as usize;
                self.stage_slacks[self.cursor[st]] = s as u32;
                self.cursor[st] += 1;
            }
        }
    }

    /// `A_k' v` for the augmented dynamics of block `k` (its copy rows are `x[3] = u`,
    /// `x[4] = x[4]`).
    #[inline]
    fn at_mul(&self, k: usize, v: &Vx) -> Vx {
        let a = &self.dyn_a[k];
        let mut out = Vx::zeros();
        for c in 0..3 {
            out[c] = a[0][c] * v[0] + a[1][c] * v[1] + a[2][c] * v[2];
        }
        out[IT] = v[IT];
        out
    }

    /// `B_k' v`.
    #[inline]
    fn bt_mul(&self, k: usize, v: &Vx) -> f64 {
        let b = &self.dyn_b[k];
        b[0] * v[0] + b[1] * v[1] + b[2] * v[2] + v[IK]
    }

    /// `A_k x + B_k u + c`.
    #[inline]
    fn step(&self, k: usize, x: &Vx, u: f64, c: &Vx) -> Vx {
        let (a, b) = (&self.dyn_a[k], &self.dyn_b[k]);
        let mut out = *c;
        for r in 0..3 {
            out[r] += a[r][0] * x[0] + a[r][1] * x[1] + a[r][2] * x[2] + b[r] * u;
        }
        out[IK] += u;
        out[IT] += x[IT];
        out
    }

    /// The backward recursion in square-root form: each value-function Hessian is kept as a
    /// Cholesky factor `P_k = L_k L_k'`, and `L_k` is the trailing block of the Cholesky
    /// factor of the stage's `[u; x]` Hessian. Forming `P_k = Qxx - Qxu Qux / Quu` explicitly
    /// loses semidefiniteness to round-off once the barrier weights span many orders of
    /// magnitude, and an indefinite `P` makes the recursion blow up; a factor cannot.
    fn riccati_factor(&mut self, w: &[f64]) -> Result<(), Fault> {
        let n = self.n;
        let h = self.stage_hessian(n, w);
        let mut hn = [[0.0; NX]; NX];
        for (i, row) in hn.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = h[(i, j)];
            }
        }
        self.lp[n] = psd_cholesky(&hn);
        // Stage-vector index of each row of the reordered stage Hessian `[u; x]`.
        const ORDER: [usize; NW] = [IU, 0, 1, 2, IK, IT];
        for k in (1..n).rev() {
            let l = &self.lp[k + 1];
            let (a3, b3) = (&self.dyn_a[k], &self.dyn_b[k]);
            // Columns of M = L' [B A] (M' M = [B A]' P [B A]); the column of x[3] is zero
            // because no dynamics row reads the previous curvature step.
            let mut m = [[0.0; NX]; NW];
            for r in 0..NX {
                let (l0, l1, l2, l3, l4) = (l[0][r], l[1][r], l[2][r], l[3][r], l[4][r]);
                m[0][r] = l0 * b3[0] + l1 * b3[1] + l2 * b3[2] + l3;
                for j in 0..3 {
                    m[1 + j][r] = l0 * a3[0][j] + l1 * a3[1][j] + l2 * a3[2][j];
                }
                m[5][r] = l4;
            }
            let h = self.stage_hessian(k, w);
            let mut q = [[0.0; NW]; NW];
            for i in 0..NW {
                for j in 0..=i {
                    let mut v = h[(ORDER[i], ORDER[j])];
                    for r in 0..NX {
                        v += m[i][r] * m[j][r];
                    }
                    q[i][j] = v;
                    q[j][i] = v;
                }
            }
            if q.iter().flatten().any(|v| !v.is_finite()) {
                return Err("a non-finite Riccati factor");
            }
            // The curvature steps carry a small regularisation in the SQP's Hessian; a pivot
            // below a fraction of it is round-off, floored so that the recursion stays
            // defined.
            let floor = 1e-12 * (1.0 + h[(IU, IU)].abs());
            q[0][0] = q[0][0].max(floor);
            let lq = psd_cholesky(&q);
            let luu = lq[0][0];
            let mut gain = Vx::zeros();
            let mut lx = [[0.0; NX]; NX];
            for i in 0..NX {
                gain[ORDER[i + 1]] = -lq[i + 1][0] / luu;
                for j in 0..=i {
                    lx[i][j] = lq[i + 1][j + 1];
                }
            }
            // `lx` is the factor in the order (x0, x1, x2, x3, x4) = ORDER[1..], which is the
            // stage order.
            self.lp[k] = lx;
            self.kg[k] = gain;
            self.quu[k] = luu * luu;
        }
        Ok(())
    }

    /// Writes the gradient `g` of the reduced Newton system (one entry per QP column) into
    /// the stages and eliminates the slacks from it with the weights `w`.
    pub(super) fn gather(&mut self, g: &[f64], w: &[f64]) -> Result<(), Fault> {
        for k in 1..=self.n {
            self.g[k] = Vw::zeros();
        }
        for (col, &v) in g.iter().enumerate().take(self.n_var) {
            match self.loc(col) {
                Some(Loc::Dz(k, c)) => self.g[k][c] += v,
                Some(Loc::Kappa(j)) => self.g[j][IU] += v,
                Some(Loc::T) => self.g[1][IT] += v,
                Some(Loc::Slack(s)) => self.slack_g[s] = v,
                None => return Err("a column outside the layout"),
            }
        }
        for s in 0..self.slack_g.len() {
            if self.slack_stage[s] == NONE {
                continue;
            }
            let st = self.slack_stage[s] as usize;
            let f = self.slack_g[s] / self.slack_d[s];
            for k in self.slack_ptr[s]..self.slack_ptr[s + 1] {
                let ri = self.slack_rows[k] as usize;
                if self.row_stage[ri] == NONE {
                    continue;
                }
                let wc = w[ri] * self.slack_coef[k] * f;
                let (a, b) = (self.row_ptr[ri], self.row_ptr[ri + 1]);
                for p in a..b {
                    self.g[st][self.ent_idx[p] as usize] -= wc * self.ent_val[p];
                }
            }
        }
        Ok(())
    }

    /// Sets the dynamics offsets from the equality residual `re`: the step must satisfy
    /// `E dx = -re`.
    pub(super) fn set_offsets(&mut self, re: &[f64]) {
        for i in 0..self.n {
            let mut c = Vx::zeros();
            for r in 0..3 {
                c[r] = -re[3 * i + r] / self.dyn_d[i][r];
            }
            self.c[i] = c;
        }
    }

    /// Zero dynamics offsets (a step that keeps `E dx = 0`).
    pub(super) fn zero_offsets(&mut self) {
        for c in &mut self.c {
            *c = Vx::zeros();
        }
    }

    /// Backward and forward passes for the gathered right-hand side; the step's columns go to
    /// `dx` and the equality rows' multipliers to `dy`.
    pub(super) fn solve(
        &mut self,
        w: &[f64],
        dx: &mut [f64],
        dy: Option<&mut [f64]>,
    ) -> Result<(), Fault> {
        let n = self.n;
        self.pv[n] = self.g[n].fixed_rows::<NX>(0).into_owned();
        for k in (1..n).rev() {
            let tmp = p_mul(&self.lp[k + 1], &self.c[k]) + self.pv[k + 1];
            let gk = &self.g[k];
            let qx = gk.fixed_rows::<NX>(0) + self.at_mul(k, &tmp);
            let qu = gk[IU] + self.bt_mul(k, &tmp);
            self.kff[k] = -qu / self.quu[k];
            self.pv[k] = qx + self.kg[k] * qu;
        }
        let mut x = self.c[0];
        x[IK] = 0.0;
        x[IT] = 0.0;
        if self.layout.is_some_and(|l| l.epigraph.is_some()) {
            // Row IT of P_1 = L L'.
            let l = &self.lp[1];
            let mut prow = [0.0; NX];
            for (j, p) in prow.iter_mut().enumerate() {
                *p = (0..=j.min(IT)).map(|m| l[IT][m] * l[j][m]).sum();
            }
            let ptt = prow[IT];
            if !(ptt > 0.0 && ptt.is_finite()) {
                return Err("the epigraph variable has no curvature");
            }
            let mut r = self.pv[1][IT];
            for j in 0..IT {
                r += prow[j] * x[j];
            }
            x[IT] = -r / ptt;
        }
        self.xs[1] = x;
        for k in 1..n {
            let u = self.kg[k].dot(&self.xs[k]) + self.kff[k];
            self.us[k] = u;
            self.xs[k + 1] = self.step(k, &self.xs[k], u, &self.c[k]);
        }
        if self.xs[n].iter().any(|v| !v.is_finite()) {
            return Err("a non-finite Newton step");
        }
        if let Some(dy) = dy {
            for k in 1..=n {
                self.lam[k] = p_mul(&self.lp[k], &self.xs[k]) + self.pv[k];
            }
            for i in 0..n {
                for r in 0..3 {
                    dy[3 * i + r] = -self.lam[i + 1][r] / self.dyn_d[i][r];
                }
            }
        }
        for (col, out) in dx.iter_mut().enumerate().take(self.n_var) {
            *out = match self.loc(col) {
                Some(Loc::Dz(k, c)) => self.xs[k][c],
                Some(Loc::Kappa(j)) => self.us[j],
                Some(Loc::T) => self.xs[1][IT],
                Some(Loc::Slack(s)) => self.slack_step(s, w),
                None => return Err("a column outside the layout"),
            };
        }
        Ok(())
    }

    /// The slack's step recovered from its stage's step.
    fn slack_step(&self, s: usize, w: &[f64]) -> f64 {
        let mut acc = self.slack_g[s];
        if self.slack_stage[s] != NONE {
            let st = self.slack_stage[s] as usize;
            let mut wv = Vw::zeros();
            wv.fixed_rows_mut::<NX>(0).copy_from(&self.xs[st]);
            if st < self.n {
                wv[IU] = self.us[st];
            }
            for k in self.slack_ptr[s]..self.slack_ptr[s + 1] {
                let ri = self.slack_rows[k] as usize;
                if self.row_stage[ri] == NONE {
                    continue;
                }
                let (idx, val) = self.row(ri);
                let dot: f64 = idx.iter().zip(val).map(|(&i, v)| v * wv[i as usize]).sum();
                acc += w[ri] * self.slack_coef[k] * dot;
            }
        }
        -acc / self.slack_d[s]
    }
}

/// `L L' v`.
#[inline]
fn p_mul(l: &Tri, v: &Vx) -> Vx {
    let mut t = [0.0; NX];
    for (r, tr) in t.iter_mut().enumerate() {
        for m in r..NX {
            *tr += l[m][r] * v[m];
        }
    }
    let mut out = Vx::zeros();
    for r in 0..NX {
        for m in 0..=r {
            out[r] += l[r][m] * t[m];
        }
    }
    out
}

/// Lower Cholesky factor of a positive semidefinite matrix (row-major): a pivot that
/// round-off has driven to (or below) zero relative to its diagonal marks a direction
/// without curvature, whose column is left zero.
#[inline]
fn psd_cholesky<const D: usize>(m: &[[f64; D]; D]) -> [[f64; D]; D] {
    let mut l = [[0.0; D]; D];
    for j in 0..D {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= 1e-13 * m[j][j].abs() {
            continue;
        }
        let r = d.sqrt();
        let inv = 1.0 / r;
        l[j][j] = r;
        for i in j + 1..D {
            let mut v = m[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v * inv;
        }
    }
    l
}

/// True when `m`'s arrays are consistent (so indexing them cannot panic).
fn csc_ok(m: &CscMatrix) -> bool {
    m.colptr.len() == m.n + 1
        && m.colptr.first() == Some(&0)
        && m.colptr.windows(2).all(|w| w[0] <= w[1])
        && m.colptr.last() == Some(&m.rowval.len())
        && m.rowval.len() == m.nzval.len()
        && m.rowval.iter().all(|&r| r < m.m)
}
