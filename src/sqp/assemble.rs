//! Assembly of the stage QP of one SQP iteration around an evaluated iterate.
//!
//! Stage `st = i - 1` of the [`StageQp`] holds sample `i = 1 .. N`: its state step `dz_i`
//! and, for `i < N`, the curvature step `dkappa_i`. `dz_1 = 0` and `dkappa_0 = 0` are fixed by
//! the initial condition. Every block is written straight into the stage arrays.

use crate::body::Gradient;
use crate::model::MAX_NZ;
use crate::ocp::{
    find_clearance, ClearanceRecord, Evaluation, Evaluator, Objective, PointGradients, PointRecord,
    Problem,
};
use crate::qp::{QpBackend, QpStatus, StageQp, StageSolution};
use crate::sqp::{clamp_step, Settings};
use std::time::Instant;

/// One elastic corridor row of the last QP: the point record it constrains, its stage, and
/// whether it bounds the point from above.
#[derive(Debug, Clone, Copy)]
struct CorridorRow {
    row: usize,
    record: usize,
    stage: usize,
    upper: bool,
}

/// One elastic clearance row of the last QP: the record it constrains (an index into
/// `Evaluation::vertices`), with that record's stage and key to find it in other iterates.
#[derive(Debug, Clone, Copy)]
struct ClearanceRow {
    row: usize,
    record: usize,
    stage: usize,
    key: u64,
}

/// The deviation an epigraph row pair bounds by the epigraph variable, as an index into an
/// [`Evaluation`], so that its value can be read on any iterate.
#[derive(Debug, Clone, Copy)]
enum Deviation {
    /// The tractor axle's lateral offset at sample `i` (its first state).
    Tractor(usize),
    /// `trailer_e[i]`.
    LastAxle(usize),
    /// `middle_e[k]`.
    MiddleAxle(usize),
    /// `points[idx].e`.
    Point(usize),
}

impl Deviation {
    fn of(self, ev: &Evaluation) -> f64 {
        match self {
            Deviation::Tractor(i) => ev.states[i][0],
            Deviation::LastAxle(i) => ev.trailer_e[i],
            Deviation::MiddleAxle(k) => ev.middle_e[k],
            Deviation::Point(idx) => ev.points[idx].e,
        }
    }
}

/// The epigraph rows `+-(value + g . dz) - t <= 0` of one deviation in the last QP: the
/// first row's index (the second follows it), its stage and the deviation.
#[derive(Debug, Clone, Copy)]
struct EpigraphRows {
    row: usize,
    stage: usize,
    deviation: Deviation,
}

/// Which rows a second-order correction shifts ([`QpWorkspace::solve_soc`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Correction {
    /// The corridor and clearance rows.
    Constraints,
    /// Those and the epigraph rows.
    WithEpigraph,
}

/// Shifts row `row` (of stage `stage`) of `qp` so that, at the solution `sol`, its linear
/// prediction from the constraint value `c0` becomes the exact value `exact` at the trial.
fn shift_row(qp: &mut StageQp, sol: &StageSolution, row: usize, stage: usize, c0: f64, exact: f64) {
    let lin = c0 + qp.row_value(row, stage, sol);
    if (exact - lin).is_finite() {
        qp.rows.h[row] -= exact - lin;
    }
}

/// Buffers reused across SQP iterations.
#[derive(Default)]
pub(crate) struct QpWorkspace {
    qp: StageQp,
    sol: StageSolution,
    corridor: Vec<CorridorRow>,
    clearance_rows: Vec<ClearanceRow>,
    epigraph_rows: Vec<EpigraphRows>,
    /// Per point record: bit 0 set when its upper corridor row was in the last QP, bit 1 for
    /// the lower one.
    included: Vec<u8>,
    /// Scratch of the row selection: the wanted rows of one stage's points, and the
    /// constraint values along one side.
    want: Vec<u8>,
    side_values: Vec<f64>,
    last_iterations: u32,
    /// Whether the QPs are to be solved to the backend's full accuracy
    /// ([`StageQp::full_accuracy`]).
    pub(crate) full_accuracy: bool,
    /// Seconds spent inside the QP backend.
    pub(crate) qp_time: f64,
    /// Seconds spent assembling QPs.
    pub(crate) assemble_time: f64,
}

/// Row keys below this belong to epigraph rows.
const EPIGRAPH_KEYS: u64 = 1 << 40;

/// Row keys from this on belong to clearance rows (above every corridor row's).
const CLEARANCE_KEYS: u64 = 1 << 56;

/// A body point this close to its corridor bound always gets a row, m.
const NEAR: f64 = 0.1;

/// Tiny curvature on the curvature steps: it keeps the Newton systems of the nearly linear
/// L-infinity subproblems well posed without changing their solutions measurably.
const KAPPA_REGULARISATION: f64 = 1e-10;

impl QpWorkspace {
    pub(crate) fn new() -> QpWorkspace {
        QpWorkspace::default()
    }

    /// Ready for a new solve (of any problem): the buffers kept, the counters and the row
    /// bookkeeping of the last solve cleared.
    pub(crate) fn restart(&mut self) {
        self.included.clear();
        self.last_iterations = 0;
        self.full_accuracy = false;
        self.qp_time = 0.0;
        self.assemble_time = 0.0;
    }

    /// True when `trial` violates a corridor bound whose row was not in the last QP: the
    /// step failed for want of a row, not because the trust region is too large.
    pub(crate) fn trial_hits_missing_rows(&self, trial: &Evaluation) -> bool {
        let points =
            trial.points.iter().zip(&self.included).any(|(t, &inc)| {
                (t.e > t.upper && inc & 1 == 0) || (t.e < t.lower && inc & 2 == 0)
            });
        points
            || trial.clearances.iter().any(|t| {
                t.value > 0.0
                    && self
                        .clearance_rows
                        .binary_search_by(|r| (r.stage, r.key).cmp(&(t.stage, t.key)))
                        .is_err()
            })
    }

    /// Point records (indices into `Evaluation::points`) that have a corridor row in the last
    /// QP.
    pub(crate) fn corridor_points(&self) -> impl Iterator<Item = usize> + '_ {
        self.corridor.iter().map(|c| c.record)
    }

    /// Largest multiplier of the elastic corridor and clearance rows in the last
    /// solution.
    pub(crate) fn max_corridor_dual(&self) -> f64 {
        let rows = self.corridor.iter().map(|c| c.row);
        rows.chain(self.clearance_rows.iter().map(|v| v.row))
            .map(|row| self.sol.row_dual[row])
            .fold(0.0, f64::max)
    }

    /// Sum of the elastic slacks of the last solution: the corridor violation the QP's
    /// linearisation predicts for its step.
    pub(crate) fn slack_sum(&self) -> f64 {
        self.sol.sigma.iter().map(|v| v.max(0.0)).sum()
    }

    pub(crate) fn last_qp_iterations(&self) -> u32 {
        self.last_iterations
    }

    /// Largest |dkappa| of the last solution.
    pub(crate) fn step_kappa_max(&self) -> f64 {
        self.sol.u.iter().fold(0.0, |a, b| a.max(b.abs()))
    }

    /// The trial curvature sequence `kappa + dkappa`, cleaned onto the curvature and rate
    /// limits (the QP meets them to its tolerance; the plan must meet them exactly).
    pub(crate) fn trial_kappas(&self, problem: &Problem, kappas: &[f64], out: &mut Vec<f64>) {
        let v = &problem.vehicle;
        let rate = v.max_curvature_rate * problem.ds;
        out.clear();
        out.push(kappas[0]);
        for i in 1..kappas.len() {
            let prev = out[i - 1];
            out.push(clamp_step(
                kappas[i] + self.sol.u[i - 1],
                prev,
                rate,
                v.max_curvature,
            ));
        }
    }

    /// Builds and solves the QP; returns its status and the model merit at the solution.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        problem: &Problem,
        evaluator: &Evaluator<'_>,
        ev: &Evaluation,
        trial: Option<&Evaluation>,
        delta: f64,
        mu: f64,
        settings: &Settings,
        backend: &mut dyn QpBackend,
        deadline: Option<Instant>,
    ) -> (QpStatus, f64) {
        let t_asm = Instant::now();
        let model_const = self.assemble(problem, evaluator, ev, trial, delta, mu, settings);
        self.assemble_time += t_asm.elapsed().as_secs_f64();
        let status = self.solve_assembled(backend, deadline);
        self.last_iterations = self.sol.iterations;
        (status, model_const + self.qp.objective(&self.sol))
    }

    /// Solves the assembled QP into `self.sol`, timed.
    fn solve_assembled(
        &mut self,
        backend: &mut dyn QpBackend,
        deadline: Option<Instant>,
    ) -> QpStatus {
        let tq = Instant::now();
        let status = backend.solve(&self.qp, &mut self.sol, deadline);
        self.qp_time += tq.elapsed().as_secs_f64();
        status
    }

    /// The QP of the last [`QpWorkspace::assemble`].
    pub(crate) fn qp(&self) -> &StageQp {
        &self.qp
    }

    /// Builds the QP around `ev` (with the rows `trial` asks for, see [`QpWorkspace::solve`])
    /// into the workspace's buffers; returns the constant of the model merit (the objective
    /// terms the QP leaves out).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble(
        &mut self,
        problem: &Problem,
        evaluator: &Evaluator<'_>,
        ev: &Evaluation,
        trial: Option<&Evaluation>,
        delta: f64,
        mu: f64,
        settings: &Settings,
    ) -> f64 {
        let n = problem.n;
        let nz = problem.vehicle.state_dim();
        self.qp.reset(n, nz, problem.objective.is_epigraph());
        self.qp.penalty = mu;
        self.qp.objective_scale = 1.0 + ev.cost() + mu * ev.violation_sum;
        self.qp.full_accuracy = self.full_accuracy;
        self.dynamics(ev);
        self.input_limits(problem, ev, delta);
        self.curvature_smoothness(ev);
        let mut model_const = ev.j_kappa;
        if !problem.objective.is_epigraph() {
            model_const += ev.j_e;
            self.least_squares(problem, ev);
        } else {
            self.qp.qt = 1.0;
        }
        self.rows(problem, evaluator, ev, trial, settings);
        model_const
    }

    /// `dz_{i+1} = A_i dz_i + B_i dkappa_i` for `i = 1 .. N - 1` (stage `i - 1`).
    fn dynamics(&mut self, ev: &Evaluation) {
        let nz = self.qp.nz;
        for st in 0..self.qp.n - 1 {
            let jac = &ev.jacobians[st + 1];
            for r in 0..nz {
                for c in 0..nz {
                    self.qp.a[st * nz * nz + r * nz + c] = jac[r][c];
                }
                self.qp.b[st * nz + r] = jac[r][nz];
            }
        }
    }

    /// Curvature limits with the trust region, and the rate limits.
    fn input_limits(&mut self, problem: &Problem, ev: &Evaluation, delta: f64) {
        let v = &problem.vehicle;
        let kmax = v.max_curvature;
        let rate = v.max_curvature_rate * problem.ds;
        for st in 0..self.qp.n - 1 {
            let i = st + 1;
            let k = ev.kappas[i];
            self.qp.u_hi[st] = (kmax - k).min(delta);
            self.qp.u_lo[st] = -(kmax + k).min(delta);
            let d = k - ev.kappas[i - 1];
            self.qp.r_hi[st] = rate - d;
            self.qp.r_lo[st] = -(rate + d);
        }
    }

    /// `J_kappa = sum_{i=1}^{N-1} (kappa_i - kappa_{i-1})^2` with `dkappa_0 = 0`.
    fn curvature_smoothness(&mut self, ev: &Evaluation) {
        let qp = &mut self.qp;
        for st in 0..qp.n - 1 {
            let i = st + 1;
            let r = ev.kappas[i] - ev.kappas[i - 1];
            // (r + u_st - u_{st-1})^2, whole in stage st so that its block is semidefinite.
            qp.huu[st] += 2.0 + KAPPA_REGULARISATION;
            qp.qu[st] += 2.0 * r;
            if st >= 1 {
                qp.hpp[st] += 2.0;
                qp.hup[st] -= 2.0;
                qp.qu[st - 1] -= 2.0 * r;
            }
        }
    }

    /// Gauss-Newton blocks of the least-squares objectives.
    fn least_squares(&mut self, problem: &Problem, ev: &Evaluation) {
        let nz = self.qp.nz;
        let kw = problem.k;
        let (w_t, w_r) = match problem.objective {
            Objective::TractorCentering => (1.0, 0.0),
            Objective::TrailerCentering => (0.0, 1.0),
            _ => (1.0 - kw, kw),
        };
        for st in 0..self.qp.n {
            let i = st + 1;
            let g = ev.trailer_grad[i];
            let mut c = [0.0; MAX_NZ];
            for (a, ca) in c.iter_mut().enumerate() {
                *ca = w_r * g[a];
            }
            c[0] += w_t;
            let r = w_t * ev.states[i][0] + w_r * ev.trailer_e[i];
            for a in 0..nz {
                self.qp.qz[st * nz + a] += 2.0 * r * c[a];
                for b in 0..nz {
                    self.qp.hzz[st * nz * nz + a * nz + b] += 2.0 * c[a] * c[b];
                }
            }
        }
    }

    /// Epigraph rows (L-infinity objectives) and elastic corridor rows, stage by stage.
    fn rows(
        &mut self,
        problem: &Problem,
        evaluator: &Evaluator<'_>,
        ev: &Evaluation,
        trial: Option<&Evaluation>,
        settings: &Settings,
    ) {
        let n = problem.n;
        let np = evaluator.n_points();
        let objective = problem.objective;
        let level = ev.j_e - settings.epigraph_window;
        let act = settings.activation_distance;
        self.corridor.clear();
        self.clearance_rows.clear();
        self.epigraph_rows.clear();
        self.included.clear();
        self.included.resize(n * np, 0);
        let mut next_clearance = 0;
        for st in 0..n {
            let i = st + 1;
            match objective {
                Objective::MaxAxleDeviation => {
                    let ey = ev.states[i][0];
                    if ey.abs() >= level || trial.is_some_and(|tr| tr.states[i][0].abs() >= level) {
                        let mut g = [0.0; MAX_NZ];
                        g[0] = 1.0;
                        self.push_epigraph(&g, ey, 0, st, Deviation::Tractor(i));
                    }
                    let te = ev.trailer_e[i];
                    if te.abs() >= level || trial.is_some_and(|tr| tr.trailer_e[i].abs() >= level) {
                        self.push_epigraph(&ev.trailer_grad[i], te, 1, st, Deviation::LastAxle(i));
                    }
                    let mid = evaluator.middle_axles();
                    for k in i * mid..(i + 1) * mid {
                        let e = ev.middle_e[k];
                        if e.abs() >= level || trial.is_some_and(|tr| tr.middle_e[k].abs() >= level)
                        {
                            let what = 2 + (k - i * mid) as u64;
                            self.push_epigraph(
                                &ev.middle_grad[k],
                                e,
                                what,
                                st,
                                Deviation::MiddleAxle(k),
                            );
                        }
                    }
                }
                Objective::MaxSideDeviation => {
                    for p in 0..np {
                        if !evaluator.is_side_point(p) {
                            continue;
                        }
                        let idx = st * np + p;
                        let e = ev.points[idx].e;
                        let near = e.abs() >= level
                            || trial.is_some_and(|tr| tr.points[idx].e.abs() >= level);
                        if near {
                            let g = evaluator.gradients(ev, idx).grad;
                            self.push_epigraph(&g, e, p as u64, st, Deviation::Point(idx));
                        }
                    }
                }
                _ => {}
            }
            self.select_rows(evaluator, ev, trial, st, act);
            for p in 0..np {
                let idx = st * np + p;
                let want = self.want[p];
                self.included[idx] = want;
                if want == 0 {
                    continue;
                }
                let grads = evaluator.gradients(ev, idx);
                if want & 1 != 0 {
                    self.push_corridor(&ev.points[idx], &grads, idx, st, true);
                }
                if want & 2 != 0 {
                    self.push_corridor(&ev.points[idx], &grads, idx, st, false);
                }
            }
            while let Some(rec) = ev.clearances.get(next_clearance).filter(|r| r.stage == st) {
                let violated_in_trial = trial.is_some_and(|tr| {
                    find_clearance(&tr.clearances, st, rec.key).is_some_and(|t| t.value > 0.0)
                });
                if rec.value > -act || violated_in_trial {
                    self.push_clearance(rec, next_clearance);
                }
                next_clearance += 1;
            }
            self.qp.close_stage();
        }
    }

    /// Which corridor rows stage `st` gets, into `self.want` (bit 0: the upper bound, bit 1:
    /// the lower one, per body point).
    ///
    /// Every bound a trial step violated gets its row. Beyond those, a long side is checked
    /// against the bound it faces (the left side against the upper bound, the right side
    /// against the lower one; the other side is a body width farther away), and only at the
    /// points that can hold its maximum: along a straight side the constraint value is a
    /// smooth function of the position, linear on straight roads and curved by the road's
    /// curvature, so its maximum over the side lies at a corner or at an interior local
    /// maximum. The points next to such a maximum get rows too (a step moves the maximum
    /// along the side), and so does every point already within [`NEAR`] of its bound. A
    /// point this leaves out that a step pushes across its bound makes the trial step fail
    /// and the SQP retries with that row, so the converged plan is the same; the QPs have a
    /// third of the rows on roads where the whole vehicle is near the edges.
    fn select_rows(
        &mut self,
        evaluator: &Evaluator<'_>,
        ev: &Evaluation,
        trial: Option<&Evaluation>,
        st: usize,
        act: f64,
    ) {
        let np = evaluator.n_points();
        self.want.clear();
        self.want.resize(np, 0);
        if let Some(tr) = trial {
            for p in 0..np {
                let t = &tr.points[st * np + p];
                self.want[p] = u8::from(t.e > t.upper) | (u8::from(t.e < t.lower) << 1);
            }
        }
        for side in evaluator.sides() {
            let (bit, len) = (if side.left { 1 } else { 2 }, side.len);
            let value = |k: usize| {
                let r = &ev.points[st * np + side.start + k];
                if side.left {
                    r.e - r.upper
                } else {
                    r.lower - r.e
                }
            };
            self.side_values.clear();
            self.side_values.extend((0..len).map(value));
            let c = &self.side_values;
            let peak = |k: usize| k > 0 && k + 1 < len && c[k] > c[k - 1] && c[k] >= c[k + 1];
            // Where the bound itself bends (an obstacle's flank, a width ramp) the maximum can
            // jump between points: every point there keeps its row.
            let bent = |k: usize| {
                let g = evaluator.gradients(ev, st * np + side.start + k);
                if side.left {
                    g.grad_upper != g.grad
                } else {
                    g.grad_lower.iter().zip(&g.grad).any(|(l, g)| *l != -g)
                }
            };
            for k in 0..len {
                if c[k] <= -act {
                    continue;
                }
                let keep = k == 0
                    || k + 1 == len
                    || c[k] > -NEAR
                    || peak(k)
                    || peak(k - 1)
                    || (k + 1 < len && peak(k + 1))
                    || bent(k);
                if keep {
                    self.want[side.start + k] |= bit;
                }
            }
        }
    }

    /// `|value + g . dz| <= t` as two rows; `what` tells the quantity apart from the others
    /// of its stage.
    fn push_epigraph(
        &mut self,
        g: &Gradient,
        value: f64,
        what: u64,
        stage: usize,
        deviation: Deviation,
    ) {
        let nz = self.qp.nz;
        self.epigraph_rows.push(EpigraphRows {
            row: self.qp.rows.len(),
            stage,
            deviation,
        });
        let mut neg = *g;
        for v in neg.iter_mut() {
            *v = -*v;
        }
        // Epigraph rows come first in a stage: keys below every corridor row's.
        self.qp
            .push_row(&g[..nz], 0.0, -1.0, -value, false, 2 * what);
        self.qp
            .push_row(&neg[..nz], 0.0, -1.0, value, false, 2 * what + 1);
    }

    fn push_corridor(
        &mut self,
        rec: &PointRecord,
        grads: &PointGradients,
        record: usize,
        stage: usize,
        upper: bool,
    ) {
        let (g, rhs) = if upper {
            (&grads.grad_upper, rec.upper - rec.e)
        } else {
            (&grads.grad_lower, rec.e - rec.lower)
        };
        self.corridor.push(CorridorRow {
            row: self.qp.rows.len(),
            record,
            stage,
            upper,
        });
        // Keys above every epigraph row's (at most 2 per body point and axle).
        let key = EPIGRAPH_KEYS + 2 * record as u64 + u64::from(!upper);
        self.qp.push_row(&g[..self.qp.nz], 0.0, 0.0, rhs, true, key);
    }

    /// `value + grad . dz + grad_u u <= 0` for a clearance record, elastic.
    fn push_clearance(&mut self, rec: &ClearanceRecord, record: usize) {
        self.clearance_rows.push(ClearanceRow {
            row: self.qp.rows.len(),
            record,
            stage: rec.stage,
            key: rec.key,
        });
        let nz = self.qp.nz;
        let key = CLEARANCE_KEYS + rec.key;
        self.qp
            .push_row(&rec.grad[..nz], rec.grad_u, 0.0, -rec.value, true, key);
    }

    /// Second-order correction: shifts the right-hand side of every corridor and clearance
    /// row, and with [`Correction::WithEpigraph`] of every epigraph row, by the difference
    /// between the trial point's exact constraint value and its linear prediction, then
    /// solves the same QP again. Returns the status; the model value of the first solution stays the reference
    /// for the ratio test.
    pub(crate) fn solve_soc(
        &mut self,
        ev: &Evaluation,
        trial: &Evaluation,
        correction: Correction,
        backend: &mut dyn QpBackend,
        deadline: Option<Instant>,
    ) -> QpStatus {
        for k in 0..self.corridor.len() {
            let c = self.corridor[k];
            let (r, t) = (&ev.points[c.record], &trial.points[c.record]);
            let (c0, c1) = if c.upper {
                (r.e - r.upper, t.e - t.upper)
            } else {
                (r.lower - r.e, t.lower - t.e)
            };
            shift_row(&mut self.qp, &self.sol, c.row, c.stage, c0, c1);
        }
        for v in &self.clearance_rows {
            // A record the trial does not have (out of reach there) keeps its row as it was.
            let Some(t) = find_clearance(&trial.clearances, v.stage, v.key) else {
                continue;
            };
            let c0 = ev.clearances[v.record].value;
            shift_row(&mut self.qp, &self.sol, v.row, v.stage, c0, t.value);
        }
        if correction == Correction::WithEpigraph {
            self.shift_epigraph_rows(ev, trial);
        }
        let status = self.solve_assembled(backend, deadline);
        self.last_iterations = self.sol.iterations;
        status
    }

    /// The epigraph part of [`QpWorkspace::solve_soc`].
    fn shift_epigraph_rows(&mut self, ev: &Evaluation, trial: &Evaluation) {
        for e in &self.epigraph_rows {
            let (v0, v1) = (e.deviation.of(ev), e.deviation.of(trial));
            for (row, sign) in [(e.row, 1.0), (e.row + 1, -1.0)] {
                // `row_value` holds the row's `- t` as well: the constraint's value at the
                // trial is its deviation's less the same `t`.
                let exact = sign * v1 + self.qp.rows.ct[row] * self.sol.t;
                shift_row(&mut self.qp, &self.sol, row, e.stage, sign * v0, exact);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::RiccatiBackend;
    use crate::scenario::builtin;

    /// The largest |deviation| on `ev` over the epigraph rows of the last QP.
    fn largest(ws: &QpWorkspace, ev: &Evaluation) -> f64 {
        let deviations = ws.epigraph_rows.iter().map(|e| e.deviation.of(ev).abs());
        deviations.fold(0.0, f64::max)
    }

    /// The curvatures of the step in `ws`'s last solution from `kappas`, evaluated.
    fn evaluated_step(
        ws: &QpWorkspace,
        problem: &Problem,
        evaluator: &Evaluator<'_>,
        kappas: &[f64],
    ) -> Evaluation {
        let mut k = Vec::new();
        ws.trial_kappas(problem, kappas, &mut k);
        let mut ev = Evaluation::default();
        evaluator.evaluate(&k, false, &mut ev);
        ev
    }

    /// The correction of the epigraph rows makes the QP's epigraph variable predict the
    /// largest deviation of the corrected step, where the first QP's linear model misses the
    /// largest deviation of its own step: on paper-uturn j4, from the balanced least-squares
    /// optimum the SQP starts these objectives from, with trust radii of the size its j4
    /// iterations take. The first model's miss is of second order in the step; the corrected
    /// one's of higher order, so the fraction it leaves shrinks with the step.
    #[test]
    fn epigraph_correction_predicts_the_corrected_maximum() {
        let mut problem = builtin("paper-uturn").unwrap().problem().unwrap();
        problem.objective = Objective::WeightedCentering;
        problem.k = 0.5;
        let settings = Settings::default();
        let mut backend = RiccatiBackend::default();
        let start = crate::sqp::solve(&problem, &settings, &mut backend);
        problem.objective = Objective::MaxAxleDeviation;
        let evaluator = Evaluator::new(&problem);
        let mut ev = Evaluation::default();
        evaluator.evaluate(&start.kappas, true, &mut ev);
        let mut fractions = Vec::new();
        for delta in [0.01, 0.005, 0.0025] {
            let mut ws = QpWorkspace::new();
            let (status, _) = ws.solve(
                &problem,
                &evaluator,
                &ev,
                None,
                delta,
                settings.penalty,
                &settings,
                &mut backend,
                None,
            );
            assert!(status.is_usable());
            let trial = evaluated_step(&ws, &problem, &evaluator, &start.kappas);
            let miss = (largest(&ws, &trial) - ws.sol.t).abs();
            assert!(ws
                .solve_soc(&ev, &trial, Correction::WithEpigraph, &mut backend, None)
                .is_usable());
            let corrected = evaluated_step(&ws, &problem, &evaluator, &start.kappas);
            let corrected_miss = (largest(&ws, &corrected) - ws.sol.t).abs();
            println!(
                "trust {delta}: the step misses the maximum by {miss:e} m, the corrected one by {corrected_miss:e} m"
            );
            assert!(miss > 1e-3, "the step is too short to test: {miss:e} m");
            fractions.push(corrected_miss / miss);
        }
        assert!(
            fractions.windows(2).all(|w| w[1] < w[0]) && fractions[2] < 0.2,
            "fractions of the miss left by the correction, trust 0.01 / 0.005 / 0.0025: {fractions:?}"
        );
    }
}
