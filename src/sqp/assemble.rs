//! Assembly of the sparse QP subproblem around an evaluated iterate.
//!
//! Variable layout (stage-wise, states stay variables — no condensing):
//! `[dz_1 .. dz_N (3 each) | dkappa_1 .. dkappa_{N-1} | t (epigraph objectives) | slacks]`.
//! `dz_0 = 0` and `dkappa_0 = 0` are fixed by the initial condition.

use crate::ocp::{Evaluation, Evaluator, Objective, Problem};
use crate::qp::{
    CscMatrix, QpBackend, QpProblem, QpSolution, QpStatus, StageLayout, TripletBuilder,
};
use crate::sqp::{clamp_step, Settings};

/// Buffers reused across SQP iterations.
pub(crate) struct QpWorkspace {
    p_trip: TripletBuilder,
    a_eq: TripletBuilder,
    a_in: TripletBuilder,
    p: CscMatrix,
    a: CscMatrix,
    q: Vec<f64>,
    b: Vec<f64>,
    b_in: Vec<f64>,
    sol: QpSolution,
    n_stage: usize,
    n_var_base: usize,
    last_iterations: u32,
    /// Row (in the stacked matrix) of each elastic corridor row.
    corridor_rows: Vec<usize>,
    /// For each corridor row: the point record it constrains, its sample, and whether it is
    /// the upper bound.
    corridor_meta: Vec<(usize, usize, bool)>,
    /// Per point record: bit 0 set when its upper corridor row was in the last QP, bit 1 for
    /// the lower one.
    included: Vec<u8>,
    /// Seconds spent inside the QP backend.
    pub(crate) qp_time: f64,
    /// Seconds spent assembling QPs.
    pub(crate) assemble_time: f64,
    n_eq: usize,
}

impl QpWorkspace {
    pub(crate) fn new(problem: &Problem) -> QpWorkspace {
        let n = problem.n;
        let epi = usize::from(problem.objective.is_epigraph());
        QpWorkspace {
            p_trip: TripletBuilder::default(),
            a_eq: TripletBuilder::default(),
            a_in: TripletBuilder::default(),
            p: CscMatrix::default(),
            a: CscMatrix::default(),
            q: Vec::new(),
            b: Vec::new(),
            b_in: Vec::new(),
            sol: QpSolution::default(),
            n_stage: n,
            n_var_base: 3 * n + (n - 1) + epi,
            last_iterations: 0,
            corridor_rows: Vec::new(),
            corridor_meta: Vec::new(),
            included: Vec::new(),
            qp_time: 0.0,
            assemble_time: 0.0,
            n_eq: 0,
        }
    }

    #[inline]
    fn zi(&self, i: usize, c: usize) -> usize {
        3 * (i - 1) + c
    }

    #[inline]
    fn ki(&self, i: usize) -> usize {
        3 * self.n_stage + i - 1
    }

    #[inline]
    fn ti(&self) -> usize {
        4 * self.n_stage - 1
    }

    /// True when `trial` violates a corridor bound whose row was not in the last QP: the
    /// step failed for want of a row, not because the trust region is too large.
    pub(crate) fn trial_hits_missing_rows(&self, trial: &Evaluation) -> bool {
        trial
            .points
            .iter()
            .zip(&self.included)
            .any(|(t, &inc)| (t.e > t.upper && inc & 1 == 0) || (t.e < t.lower && inc & 2 == 0))
    }

    /// Point records (indices into `Evaluation::points`) that have a corridor row in the last
    /// QP.
    pub(crate) fn corridor_points(&self) -> impl Iterator<Item = usize> + '_ {
        self.corridor_meta.iter().map(|m| m.0)
    }

    /// Largest multiplier of the elastic corridor rows in the last solution.
    pub(crate) fn max_corridor_dual(&self) -> f64 {
        self.corridor_rows
            .iter()
            .filter_map(|&r| self.sol.y.get(r))
            .fold(0.0, |a, &b| a.max(b))
    }

    /// Sum of the elastic slacks of the last solution: the corridor violation the QP's
    /// linearisation predicts for its step.
    pub(crate) fn slack_sum(&self) -> f64 {
        self.sol
            .x
            .get(self.n_var_base..)
            .map_or(0.0, |s| s.iter().map(|v| v.max(0.0)).sum())
    }

    pub(crate) fn last_qp_iterations(&self) -> u32 {
        self.last_iterations
    }

    /// Largest |dkappa| of the last solution.
    pub(crate) fn step_kappa_max(&self) -> f64 {
        let n = self.n_stage;
        (1..n)
            .map(|i| self.sol.x[self.ki(i)].abs())
            .fold(0.0, f64::max)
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
                kappas[i] + self.sol.x[self.ki(i)],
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
    ) -> (QpStatus, f64) {
        let t_asm = std::time::Instant::now();
        let model_const = self.assemble(problem, evaluator, ev, trial, delta, mu, settings);
        self.assemble_time += t_asm.elapsed().as_secs_f64();
        let status = self.solve_assembled(backend);
        self.last_iterations = self.sol.iterations;
        let x = &self.sol.x;
        if x.len() != self.p.n {
            return (QpStatus::Failed, f64::INFINITY);
        }
        let value = 0.5 * self.p.quad_form_upper(x)
            + self.q.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>();
        (status, model_const + value)
    }

    /// Solves the assembled QP into `self.sol`, timed.
    fn solve_assembled(&mut self, backend: &mut dyn QpBackend) -> QpStatus {
        let tq = std::time::Instant::now();
        // The solution's buffers move out and back so that the QP can borrow the rest.
        let mut sol = std::mem::take(&mut self.sol);
        let status = backend.solve(&self.qp(), &mut sol);
        self.sol = sol;
        self.qp_time += tq.elapsed().as_secs_f64();
        status
    }

    /// The QP of the last [`QpWorkspace::assemble`].
    pub(crate) fn qp(&self) -> QpProblem<'_> {
        QpProblem {
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            n_eq: self.n_eq,
            layout: Some(self.layout()),
        }
    }

    /// Builds the QP around `ev` (with the rows `trial` asks for, see [`QpWorkspace::solve`])
    /// into the workspace's buffers; returns the constant of the model merit (the objective
    /// terms the QP's `1/2 x'Px + q'x` leaves out).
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
        let v = &problem.vehicle;
        let kmax = v.max_curvature;
        let rate = v.max_curvature_rate * problem.ds;
        let np = evaluator.n_points();
        let objective = problem.objective;

        self.p_trip.clear();
        self.a_eq.clear();
        self.a_in.clear();
        self.q.clear();
        self.q.resize(self.n_var_base, 0.0);
        self.b.clear();
        self.b_in.clear();
        let mut n_var = self.n_var_base;
        let mut n_in = 0usize;

        // Dynamics: dz_{i+1} - A_i dz_i - B_i dkappa_i = 0.
        for i in 0..n {
            let jac = &ev.jacobians[i];
            for r in 0..3 {
                let row = 3 * i + r;
                self.a_eq.push(row, self.zi(i + 1, r), 1.0);
                if i >= 1 {
                    for c in 0..3 {
                        if jac[r][c] != 0.0 {
                            self.a_eq.push(row, self.zi(i, c), -jac[r][c]);
                        }
                    }
                    self.a_eq.push(row, self.ki(i), -jac[r][3]);
                }
            }
        }
        let n_eq = 3 * n;
        for _ in 0..n_eq {
            self.b.push(0.0);
        }

        // Curvature limits with the trust region, and rate limits.
        for i in 1..n {
            let k = ev.kappas[i];
            self.push_in(&[(self.ki(i), 1.0)], (kmax - k).min(delta), &mut n_in);
            self.push_in(&[(self.ki(i), -1.0)], (kmax + k).min(delta), &mut n_in);
            let d = k - ev.kappas[i - 1];
            if i >= 2 {
                let (a, b) = (self.ki(i), self.ki(i - 1));
                self.push_in(&[(a, 1.0), (b, -1.0)], rate - d, &mut n_in);
                self.push_in(&[(a, -1.0), (b, 1.0)], rate + d, &mut n_in);
            } else {
                let a = self.ki(i);
                self.push_in(&[(a, 1.0)], rate - d, &mut n_in);
                self.push_in(&[(a, -1.0)], rate + d, &mut n_in);
            }
        }

        // J_kappa = sum_{i=1}^{N-1} (kappa_i - kappa_{i-1})^2, in 1/2 x'Px + q'x form.
        for i in 1..n {
            let r = ev.kappas[i] - ev.kappas[i - 1];
            let a = self.ki(i);
            self.p_trip.push(a, a, 2.0);
            self.q[a] += 2.0 * r;
            if i >= 2 {
                let b = self.ki(i - 1);
                self.p_trip.push(b, b, 2.0);
                self.p_trip.push(b, a, -2.0);
                self.q[b] -= 2.0 * r;
            }
        }

        // J_e.
        let kw = problem.k;
        let mut model_const = ev.j_kappa;
        match objective {
            Objective::TractorCentering
            | Objective::TrailerCentering
            | Objective::WeightedCentering => {
                model_const += ev.j_e;
                for i in 1..=n {
                    let (w_t, w_r) = match objective {
                        Objective::TractorCentering => (1.0, 0.0),
                        Objective::TrailerCentering => (0.0, 1.0),
                        _ => (1.0 - kw, kw),
                    };
                    let g = ev.trailer_grad[i];
                    let c = [w_t + w_r * g[0], w_r * g[1], w_r * g[2]];
                    let r = w_t * ev.states[i][0] + w_r * ev.trailer_e[i];
                    for a in 0..3 {
                        let col = self.zi(i, a);
                        self.q[col] += 2.0 * r * c[a];
                        for b in a..3 {
                            let val = 2.0 * c[a] * c[b];
                            if val != 0.0 {
                                self.p_trip.push(self.zi(i, a), self.zi(i, b), val);
                            }
                        }
                    }
                }
            }
            Objective::MaxAxleDeviation | Objective::MaxSideDeviation => {
                let t = self.ti();
                self.q[t] = 1.0;
                let level = ev.j_e - settings.epigraph_window;
                let trial_level = level;
                for i in 1..=n {
                    if objective == Objective::MaxAxleDeviation {
                        let ey = ev.states[i][0];
                        let near = ey.abs() >= level
                            || trial.is_some_and(|tr| tr.states[i][0].abs() >= trial_level);
                        if near {
                            let zc = self.zi(i, 0);
                            self.push_in(&[(zc, 1.0), (t, -1.0)], -ey, &mut n_in);
                            self.push_in(&[(zc, -1.0), (t, -1.0)], ey, &mut n_in);
                        }
                        let te = ev.trailer_e[i];
                        let near = te.abs() >= level
                            || trial.is_some_and(|tr| tr.trailer_e[i].abs() >= trial_level);
                        if near {
                            let g = ev.trailer_grad[i];
                            self.push_epi(i, g, te, t, &mut n_in);
                        }
                    } else {
                        for p in 0..np {
                            if !evaluator.is_side_point(p) {
                                continue;
                            }
                            let rec = &ev.points[(i - 1) * np + p];
                            let near = rec.e.abs() >= level
                                || trial.is_some_and(|tr| {
                                    tr.points[(i - 1) * np + p].e.abs() >= trial_level
                                });
                            if near {
                                self.push_epi(i, rec.grad, rec.e, t, &mut n_in);
                            }
                        }
                    }
                }
            }
        }

        // Elastic corridor rows for body points near their bounds.
        let act = settings.activation_distance;
        self.corridor_rows.clear();
        self.corridor_meta.clear();
        self.included.clear();
        self.included.resize(n * np, 0);
        for i in 1..=n {
            for p in 0..np {
                let idx = (i - 1) * np + p;
                let rec = &ev.points[idx];
                let tr = trial.map(|t| &t.points[idx]);
                let up_near = rec.upper - rec.e < act || tr.is_some_and(|t| t.e > t.upper);
                let lo_near = rec.e - rec.lower < act || tr.is_some_and(|t| t.e < t.lower);
                self.included[idx] = u8::from(up_near) | (u8::from(lo_near) << 1);
                for (near, grad, rhs, is_upper) in [
                    (up_near, rec.grad_upper, rec.upper - rec.e, true),
                    (lo_near, rec.grad_lower, rec.e - rec.lower, false),
                ] {
                    if !near {
                        continue;
                    }
                    let sc = n_var;
                    n_var += 1;
                    self.q.push(mu);
                    let row = n_in;
                    self.corridor_rows.push(n_eq + row);
                    self.corridor_meta.push((idx, i, is_upper));
                    for (c, g) in grad.iter().enumerate() {
                        if *g != 0.0 {
                            self.a_in.push(row, self.zi(i, c), *g);
                        }
                    }
                    self.a_in.push(row, sc, -1.0);
                    self.b_in.push(rhs);
                    n_in += 1;
                    self.push_in(&[(sc, -1.0)], 0.0, &mut n_in);
                }
            }
        }
        self.n_eq = n_eq;

        // Stack equality and inequality rows.
        let mut merged = std::mem::take(&mut self.a_eq);
        merge_rows(&mut merged, &self.a_in, n_eq);
        self.b.extend_from_slice(&self.b_in);
        merged.compress_into(n_eq + n_in, n_var, &mut self.a);
        merged.clear();
        self.a_eq = merged;
        // Tiny regularisation on the curvature steps keeps the KKT system well posed for the
        // nearly linear L-infinity subproblems without changing the solution measurably.
        for i in 1..n {
            let a = self.ki(i);
            self.p_trip.push(a, a, 1e-10);
        }
        self.p_trip.compress_into(n_var, n_var, &mut self.p);
        model_const
    }

    /// Second-order correction: shifts the right-hand side of every corridor row by the
    /// difference between the trial point's exact constraint value and its linear prediction,
    /// then solves the same QP again. Returns the status; the model value of the first
    /// solution stays the reference for the ratio test.
    pub(crate) fn solve_soc(
        &mut self,
        ev: &Evaluation,
        trial: &Evaluation,
        backend: &mut dyn QpBackend,
    ) -> QpStatus {
        for k in 0..self.corridor_rows.len() {
            let (idx, i, upper) = self.corridor_meta[k];
            let (r, t) = (&ev.points[idx], &trial.points[idx]);
            let (g, c0, c1) = if upper {
                (r.grad_upper, r.e - r.upper, t.e - t.upper)
            } else {
                (r.grad_lower, r.lower - r.e, t.lower - t.e)
            };
            let mut lin = c0;
            for (c, gc) in g.iter().enumerate() {
                lin += gc * self.sol.x[self.zi(i, c)];
            }
            let row = self.corridor_rows[k];
            if (c1 - lin).is_finite() {
                self.b[row] -= c1 - lin;
            }
        }
        let status = self.solve_assembled(backend);
        self.last_iterations += self.sol.iterations;
        status
    }

    /// Where the blocks of the assembled QP's columns sit, for structure-exploiting backends.
    fn layout(&self) -> StageLayout {
        let n = self.n_stage;
        StageLayout {
            stages: n,
            kappa_offset: 3 * n,
            epigraph: (self.n_var_base > 4 * n - 1).then(|| self.ti()),
            slack_offset: self.n_var_base,
            slacks: self.p.n.saturating_sub(self.n_var_base),
        }
    }

    fn push_in(&mut self, entries: &[(usize, f64)], rhs: f64, n_in: &mut usize) {
        for &(c, v) in entries {
            self.a_in.push(*n_in, c, v);
        }
        self.b_in.push(rhs);
        *n_in += 1;
    }

    /// `|value + g . dz_i| <= t` as two rows.
    fn push_epi(&mut self, i: usize, g: [f64; 3], value: f64, t: usize, n_in: &mut usize) {
        for sign in [1.0, -1.0] {
            for (c, gc) in g.iter().enumerate() {
                if *gc != 0.0 {
                    self.a_in.push(*n_in, self.zi(i, c), sign * gc);
                }
            }
            self.a_in.push(*n_in, t, -1.0);
            self.b_in.push(-sign * value);
            *n_in += 1;
        }
    }
}

/// Appends the inequality triplets below the equality rows.
fn merge_rows(target: &mut TripletBuilder, rows: &TripletBuilder, offset: usize) {
    rows.for_each(|r, c, v| target.push(r + offset, c, v));
}
