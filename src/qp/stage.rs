//! The stage-wise QP of one SQP iteration, stored as the stages themselves.
//!
//! Stage `i = 0 .. n` holds the state step `dz_i` (`nz` components; the planner's sample
//! `i + 1`) and, for `i < n - 1`, the input step `u_i` (the planner's `dkappa_{i+1}`). The
//! first state is fixed, `dz_0 = 0` (it follows from the fixed initial state and first
//! input), and the dynamics are `dz_{i+1} = A_i dz_i + B_i u_i`. The QP is
//!
//! ```text
//! minimise  sum_i 1/2 dz_i' Hzz_i dz_i + dz_i' hzu_i u_i + qz_i' dz_i
//!                 + 1/2 huu_i u_i^2 + hup_i u_i u_{i-1} + 1/2 hpp_i u_{i-1}^2 + qu_i u_i
//!           + qt t + penalty * sum_(elastic rows j) sigma_j
//! s.t.      u_lo_i <= u_i <= u_hi_i,   r_lo_i <= u_i - u_{i-1} <= r_hi_i   (u_{-1} = 0)
//!           g_j' dz_i + gu_j u_i + ct_j t - [sigma_j] <= h_j   for the rows j of stage i
//!           sigma_j >= 0
//! ```
//!
//! where `t` is the epigraph variable of the L-infinity objectives (absent otherwise) and
//! `sigma_j` the elastic slack of an elastic row. Every part of the problem is local to one
//! stage or couples two neighbouring ones, so a Riccati recursion solves its Newton systems
//! in O(n), and the SQP assembles it without any sparse-matrix round trip.
//!
//! The step zero satisfies every hard row the planner builds (its iterates satisfy their own
//! curvature and rate limits), which the interior-point backend uses for its start.

/// Why a QP cannot be solved as it stands.
pub type Malformed = &'static str;

/// Constraint rows on a stage's state and input steps: `g' dz_i + gu u_i + ct t - [sigma] <= h`.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rows {
    /// Rows of stage `i` are `stage_ptr[i] .. stage_ptr[i + 1]`.
    pub stage_ptr: Vec<usize>,
    /// `nz` coefficients per row, on the stage's `dz`.
    pub g: Vec<f64>,
    /// Coefficient on the stage's input `u_i` (0 for most rows, and for every row of the last
    /// stage, which has no input): a constraint between two samples depends on the
    /// curvature held over the interval.
    pub gu: Vec<f64>,
    /// Coefficient of the epigraph variable (0 when the row does not involve it).
    pub ct: Vec<f64>,
    /// Right-hand side.
    pub h: Vec<f64>,
    /// Whether the row is elastic: relaxed by its own slack at the price `penalty` per unit.
    pub elastic: Vec<bool>,
    /// An identifier of what the row constrains, increasing within each stage: a backend may
    /// start a QP from the solution of the last one it solved by matching rows with equal
    /// keys (successive SQP subproblems share most of their rows).
    pub key: Vec<u64>,
}

impl Rows {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.h.len()
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.h.is_empty()
    }

    /// The rows of stage `i`.
    pub fn of_stage(&self, i: usize) -> std::ops::Range<usize> {
        self.stage_ptr[i]..self.stage_ptr[i + 1]
    }
}

/// One stage-wise QP (see the module documentation). Its buffers are reused: [`StageQp::reset`]
/// keeps the capacity, so assembling QPs of the same size again does not allocate.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageQp {
    /// Number of stages `n` (>= 2).
    pub n: usize,
    /// State dimension.
    pub nz: usize,
    /// Whether the epigraph variable `t` is present.
    pub epigraph: bool,
    /// `A_i`, `i = 0 .. n - 1`, row-major `nz x nz` each.
    pub a: Vec<f64>,
    /// `B_i`, `nz` each.
    pub b: Vec<f64>,
    /// `Hzz_i`, `i = 0 .. n`, row-major `nz x nz` each, symmetric positive semidefinite.
    pub hzz: Vec<f64>,
    /// `qz_i`, `nz` each.
    pub qz: Vec<f64>,
    /// `hzu_i`, `i = 0 .. n - 1`, `nz` each: the coupling of `dz_i` and `u_i`.
    pub hzu: Vec<f64>,
    /// `huu_i`, `i = 0 .. n - 1`.
    pub huu: Vec<f64>,
    /// `hup_i`: the coupling of `u_i` and `u_{i-1}` (unused for `i = 0`).
    pub hup: Vec<f64>,
    /// `hpp_i`: stage `i`'s curvature in `u_{i-1}` (unused for `i = 0`). Each stage's own
    /// `[u_i, u_{i-1}]` block must be positive semidefinite: the recursion factors stage by
    /// stage.
    pub hpp: Vec<f64>,
    /// `qu_i`.
    pub qu: Vec<f64>,
    /// Linear cost of the epigraph variable.
    pub qt: f64,
    /// Input bounds.
    pub u_lo: Vec<f64>,
    /// Input bounds.
    pub u_hi: Vec<f64>,
    /// Bounds on `u_i - u_{i-1}`.
    pub r_lo: Vec<f64>,
    /// Bounds on `u_i - u_{i-1}`.
    pub r_hi: Vec<f64>,
    /// State rows.
    pub rows: Rows,
    /// Price of one unit of elastic slack.
    pub penalty: f64,
    /// The scale of the objective the caller measures the solution's accuracy against (the
    /// SQP's merit): the duality gap is small enough once it is below the tolerance times the
    /// largest of 1, this scale and the QP's own objective. A QP near the SQP's solution has
    /// an objective near zero, and a gap relative to that alone would ask for far more
    /// accuracy than the step needs.
    pub objective_scale: f64,
    /// Whether the solution must meet the backend's tolerances in full. Otherwise an
    /// interior-point method may stop once its duality gap is small against the reduction
    /// the QP achieves (all the SQP's ratio test needs); near a solution where steps keep
    /// failing, that inexactness is what spoils them.
    #[serde(default)]
    pub full_accuracy: bool,
}

impl StageQp {
    /// Sizes the QP for `n` stages of state dimension `nz` and zeroes its cost, bounds and
    /// rows (capacity kept).
    pub fn reset(&mut self, n: usize, nz: usize, epigraph: bool) {
        self.n = n;
        self.nz = nz;
        self.epigraph = epigraph;
        let m = n.saturating_sub(1);
        for (v, len) in [
            (&mut self.a, m * nz * nz),
            (&mut self.b, m * nz),
            (&mut self.hzz, n * nz * nz),
            (&mut self.qz, n * nz),
            (&mut self.hzu, m * nz),
            (&mut self.huu, m),
            (&mut self.hup, m),
            (&mut self.hpp, m),
            (&mut self.qu, m),
            (&mut self.u_lo, m),
            (&mut self.u_hi, m),
            (&mut self.r_lo, m),
            (&mut self.r_hi, m),
        ] {
            v.clear();
            v.resize(len, 0.0);
        }
        self.qt = 0.0;
        self.penalty = 0.0;
        self.objective_scale = 1.0;
        self.full_accuracy = false;
        self.rows.stage_ptr.clear();
        self.rows.stage_ptr.push(0);
        self.rows.g.clear();
        self.rows.gu.clear();
        self.rows.ct.clear();
        self.rows.h.clear();
        self.rows.elastic.clear();
        self.rows.key.clear();
    }

    /// Number of inputs (`n - 1`).
    pub fn inputs(&self) -> usize {
        self.n.saturating_sub(1)
    }

    /// Appends the row `g' dz + gu u + ct t - [sigma] <= h` with the identifier `key` (see
    /// [`Rows::key`]) to the current stage (the first stage not yet closed with
    /// [`StageQp::close_stage`]).
    #[inline]
    pub fn push_row(&mut self, g: &[f64], gu: f64, ct: f64, h: f64, elastic: bool, key: u64) {
        self.rows.g.extend_from_slice(g);
        self.rows.gu.push(gu);
        self.rows.ct.push(ct);
        self.rows.h.push(h);
        self.rows.elastic.push(elastic);
        self.rows.key.push(key);
    }

    /// Closes the rows of the current stage: rows pushed from now on belong to the next
    /// stage. Call it once per stage, in order, after that stage's rows.
    #[inline]
    pub fn close_stage(&mut self) {
        self.rows.stage_ptr.push(self.rows.h.len());
    }

    /// `A_i` as a slice.
    #[inline]
    pub fn a_of(&self, i: usize) -> &[f64] {
        let s = self.nz * self.nz;
        &self.a[i * s..(i + 1) * s]
    }

    /// Checks that the sizes agree, every number is finite and the bounds are ordered.
    pub fn check(&self) -> Result<(), Malformed> {
        let (n, nz) = (self.n, self.nz);
        if n < 2 || nz == 0 {
            return Err("a stage QP needs at least two stages and one state");
        }
        let m = n - 1;
        let sizes = [
            (self.a.len(), m * nz * nz),
            (self.b.len(), m * nz),
            (self.hzz.len(), n * nz * nz),
            (self.qz.len(), n * nz),
            (self.hzu.len(), m * nz),
            (self.huu.len(), m),
            (self.hup.len(), m),
            (self.hpp.len(), m),
            (self.qu.len(), m),
            (self.u_lo.len(), m),
            (self.u_hi.len(), m),
            (self.r_lo.len(), m),
            (self.r_hi.len(), m),
        ];
        if sizes.iter().any(|(a, b)| a != b) {
            return Err("the stage blocks do not match the dimensions");
        }
        let r = &self.rows;
        let nr = r.h.len();
        if r.stage_ptr.len() != n + 1
            || r.stage_ptr[0] != 0
            || r.stage_ptr[n] != nr
            || r.stage_ptr.windows(2).any(|w| w[0] > w[1])
            || r.g.len() != nr * nz
            || r.gu.len() != nr
            || r.ct.len() != nr
            || r.elastic.len() != nr
            || r.key.len() != nr
        {
            return Err("the rows do not match the stages");
        }
        for i in 0..n {
            let keys = &r.key[r.stage_ptr[i]..r.stage_ptr[i + 1]];
            if keys.windows(2).any(|w| w[0] >= w[1]) {
                return Err("row keys that do not increase within a stage");
            }
        }
        if r.gu[r.stage_ptr[n - 1]..].iter().any(|&c| c != 0.0) {
            return Err("a row of the last stage uses an input");
        }
        if !self.epigraph && r.ct.iter().any(|&c| c != 0.0) {
            return Err("a row uses the epigraph variable of a QP without one");
        }
        let finite = [
            &self.a, &self.b, &self.hzz, &self.qz, &self.hzu, &self.huu, &self.hup, &self.hpp,
            &self.qu, &self.u_lo, &self.u_hi, &self.r_lo, &self.r_hi, &r.g, &r.gu, &r.ct, &r.h,
        ];
        let scalars_finite =
            self.qt.is_finite() && self.penalty.is_finite() && self.objective_scale.is_finite();
        if finite.iter().any(|v| v.iter().any(|x| !x.is_finite()))
            || !scalars_finite
            || self.penalty < 0.0
        {
            return Err("a non-finite coefficient");
        }
        let ordered = |lo: &[f64], hi: &[f64]| lo.iter().zip(hi).all(|(l, h)| l <= h);
        if !ordered(&self.u_lo, &self.u_hi) || !ordered(&self.r_lo, &self.r_hi) {
            return Err("contradictory bounds");
        }
        if r.elastic.iter().any(|&e| e) && self.penalty <= 0.0 {
            return Err("elastic rows without a penalty");
        }
        Ok(())
    }

    /// The objective at a point (every term, the elastic penalty included).
    pub fn objective(&self, x: &StageSolution) -> f64 {
        let nz = self.nz;
        let mut v = self.qt * x.t;
        for i in 0..self.n {
            let dz = &x.dz[i * nz..(i + 1) * nz];
            let h = &self.hzz[i * nz * nz..(i + 1) * nz * nz];
            for r in 0..nz {
                let mut hr = 0.0;
                for c in 0..nz {
                    hr += h[r * nz + c] * dz[c];
                }
                v += dz[r] * (0.5 * hr + self.qz[i * nz + r]);
            }
            if i + 1 < self.n {
                let u = x.u[i];
                let up = if i > 0 { x.u[i - 1] } else { 0.0 };
                let hzu: f64 = (0..nz).map(|c| self.hzu[i * nz + c] * dz[c]).sum();
                v += hzu * u
                    + 0.5 * self.huu[i] * u * u
                    + self.hup[i] * u * up
                    + 0.5 * self.hpp[i] * up * up
                    + self.qu[i] * u;
            }
        }
        for (j, &e) in self.rows.elastic.iter().enumerate() {
            if e {
                v += self.penalty * x.sigma[j];
            }
        }
        v
    }

    /// The value of row `j` (its left-hand side without the slack) at a point of stage
    /// `stage`.
    pub fn row_value(&self, j: usize, stage: usize, x: &StageSolution) -> f64 {
        let nz = self.nz;
        let g = &self.rows.g[j * nz..(j + 1) * nz];
        let dz = &x.dz[stage * nz..(stage + 1) * nz];
        let gu = self.rows.gu[j];
        let input = if gu != 0.0 { gu * x.u[stage] } else { 0.0 };
        g.iter().zip(dz).map(|(a, b)| a * b).sum::<f64>() + input + self.rows.ct[j] * x.t
    }
}

/// The primal solution of a [`StageQp`] and the multipliers the SQP reads.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageSolution {
    /// `dz_i`, `nz` per stage (`dz_0 = 0`).
    pub dz: Vec<f64>,
    /// `u_i`, `i = 0 .. n - 1`.
    pub u: Vec<f64>,
    /// The epigraph variable (0 without one).
    pub t: f64,
    /// The elastic slack of every row (0 for hard rows).
    pub sigma: Vec<f64>,
    /// The multiplier (>= 0) of every row.
    pub row_dual: Vec<f64>,
    /// Interior-point (or other) iterations.
    pub iterations: u32,
}

impl StageSolution {
    /// Sizes the buffers for `qp` and zeroes them.
    pub fn reset_for(&mut self, qp: &StageQp) {
        for (v, len) in [
            (&mut self.dz, qp.n * qp.nz),
            (&mut self.u, qp.inputs()),
            (&mut self.sigma, qp.rows.len()),
            (&mut self.row_dual, qp.rows.len()),
        ] {
            v.clear();
            v.resize(len, 0.0);
        }
        self.t = 0.0;
        self.iterations = 0;
    }
}
