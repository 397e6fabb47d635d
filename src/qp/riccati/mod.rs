//! The default QP backend: a Mehrotra predictor-corrector primal-dual interior-point method
//! on the [`StageQp`] itself, whose Newton systems a Riccati recursion over the stages solves
//! in O(n) ([`recursion`]).
//!
//! Everything is kept in stage form: residuals, barrier weights and steps are computed stage
//! by stage from the QP's own blocks, with no sparse matrix anywhere. The elastic slacks are
//! eliminated row by row (each couples with one row only); the bounds on the inputs and on
//! their rates enter their stage's Hessian directly.
//!
//! The start exploits what the SQP guarantees: the step zero satisfies every hard row. The
//! primal start is that step (the epigraph variable just above the current maximum), each
//! elastic row starts on the central path of its own one-dimensional problem, and every other
//! multiplier at the same barrier parameter. Starting at the SQP's own iterate instead of a
//! generic point keeps the iterates at the problem's scale, which is what lets the method
//! handle the nearly linear programs that thousands of violated elastic rows make.
//!
//! Near the solution the barrier weights of active bounds reach 1e15 and more, and the
//! multiplier steps recovered through them carry the round-off of the primal step multiplied
//! by that weight; one step of iterative refinement on the stationarity equations removes the
//! resulting floor under the dual residual.

mod newton;
mod recursion;

use super::{QpBackend, QpStatus, StageQp, StageSolution};
use newton::{Iterate, Newton, Residual};
use recursion::{Dims, Fault, MAX_NW};
use std::time::Instant;

/// Settings of the interior-point method.
#[derive(Debug, Clone, PartialEq)]
pub struct IpmSettings {
    /// Iteration limit.
    pub max_iter: u32,
    /// Relative feasibility, stationarity and gap tolerance.
    pub tolerance: f64,
    /// The tolerance that still counts as [`QpStatus::AlmostSolved`] when the iteration limit
    /// or a stalled step stops the method.
    pub reduced_tolerance: f64,
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iter: 100,
            tolerance: 1e-9,
            reduced_tolerance: 1e-6,
        }
    }
}

/// Counters over the solves of one backend.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IpmStats {
    /// QPs solved.
    pub solves: u64,
    /// Solves that did not reach [`QpStatus::Solved`].
    pub unsolved: u64,
    /// Interior-point iterations over all solves.
    pub iterations: u64,
}

/// The stage-wise interior-point backend. Its workspace is sized on the first solve and
/// reused, so solving QPs of the same size again allocates nothing.
#[derive(Debug, Default)]
pub struct RiccatiBackend {
    /// Settings.
    pub settings: IpmSettings,
    /// Counters.
    pub stats: IpmStats,
    ws: Workspace,
    failure: Option<Fault>,
}

impl RiccatiBackend {
    /// Why the last solve returned [`QpStatus::Failed`], when it was something specific.
    pub fn last_failure(&self) -> Option<&'static str> {
        self.failure
    }
}

/// Fraction of the distance to the boundary a step may cover.
const STEP_FRACTION: f64 = 0.995;

/// Newton steps are refined once the scaled dual residual is below this.
const REFINE_FROM: f64 = 1e-5;

/// The centring target never asks for complementarity products below this fraction of what
/// the gap tolerance allows on average: driving them further only inflates the barrier weights
/// of active constraints (and with them the round-off of the steps) past any use.
const TARGET_FLOOR: f64 = 0.1;

/// An iterate whose worst measure exceeds the best one's by this factor means the iteration
/// has lost its accuracy; the method stops with the best iterate.
const DETERIORATION: f64 = 1e3;

/// The iterate, its residuals and the Newton solver of one solve.
#[derive(Debug, Default)]
struct Workspace {
    it: Iterate,
    res: Residual,
    newton: Newton,
    /// The iterate after a full Newton step, whose stationarity residual is the error of the
    /// step (for refinement).
    trial: Iterate,
    trial_res: Residual,
    /// The iterate with the smallest worst measure so far.
    best: Iterate,
}

impl QpBackend for RiccatiBackend {
    fn solve(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<Instant>,
    ) -> QpStatus {
        self.failure = None;
        out.reset_for(qp);
        let status = match qp.check() {
            Err(e) => Err(e),
            Ok(()) => self.run(qp, out, deadline),
        };
        self.stats.solves += 1;
        let status = status.unwrap_or_else(|fault| {
            self.failure = Some(fault);
            QpStatus::Failed
        });
        self.stats.iterations += u64::from(out.iterations);
        if status != QpStatus::Solved {
            self.stats.unsolved += 1;
        }
        status
    }

    fn name(&self) -> &'static str {
        "riccati"
    }
}

impl RiccatiBackend {
    fn run(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<Instant>,
    ) -> Result<QpStatus, Fault> {
        let d = Dims::of(qp);
        if d.nw > MAX_NW {
            return Err("a state dimension above the recursion's limit");
        }
        let ws = &mut self.ws;
        ws.it.resize(d, qp.rows.len());
        ws.res.resize(d, qp.rows.len());
        ws.trial.resize(d, qp.rows.len());
        ws.trial_res.resize(d, qp.rows.len());
        ws.newton.resize(d, qp.rows.len());
        ws.best.resize(d, qp.rows.len());
        ws.it.start(qp);
        let set = &self.settings;
        let mut iterations = 0;
        let mut best = f64::INFINITY;
        let status = loop {
            let m = ws.res.compute(qp, &ws.it);
            if std::env::var("TRACE").is_ok() { let mx = |v: &[f64]| v.iter().enumerate().fold((0usize, 0.0f64), |a, (i, b)| if b.abs() > a.1 { (i, b.abs()) } else { a }); eprintln!("  ipm {iterations:3} pri {:.2e} dual {:.2e} gap {:.2e} | dz {:?} u {:?} t {:.1e} sig {:?}", m.primal, m.dual, m.gap, mx(&ws.res.rd_dz), mx(&ws.res.rd_u), ws.res.rd_t, mx(&ws.res.rd_sig)); }
            if !m.worst().is_finite() {
                return Err("non-finite iterates");
            }
            if m.worst() <= set.tolerance {
                break QpStatus::Solved;
            }
            if m.worst() < best {
                best = m.worst();
                ws.best.clone_from(&ws.it);
            } else if m.worst() > DETERIORATION * best {
                ws.it.clone_from(&ws.best);
                break reduced_status(best, set);
            }
            if deadline.is_some_and(|t| Instant::now() >= t) {
                break QpStatus::TimeLimit;
            }
            if iterations >= set.max_iter {
                break reduced_status(best, set);
            }
            iterations += 1;
            let floor = TARGET_FLOOR * set.tolerance * m.gap_scale;
            if !ws.iterate(qp, m.dual <= REFINE_FROM, floor)? {
                break reduced_status(best, set);
            }
        };
        if status != QpStatus::Solved && best.is_finite() {
            ws.it.clone_from(&ws.best);
        }
        ws.it.write(qp, out);
        out.iterations = iterations;
        Ok(status)
    }
}

/// The status of a solve that stopped early with the best iterate's worst measure `best`.
fn reduced_status(best: f64, set: &IpmSettings) -> QpStatus {
    if best <= set.tolerance {
        QpStatus::Solved
    } else if best <= set.reduced_tolerance {
        QpStatus::AlmostSolved
    } else {
        QpStatus::Failed
    }
}

impl Workspace {
    /// One predictor-corrector iteration with complementarity products aimed no lower than
    /// `floor` on average; false when no progress is possible.
    fn iterate(&mut self, qp: &StageQp, refine: bool, floor: f64) -> Result<bool, Fault> {
        let nw = &mut self.newton;
        nw.factor(qp, &self.it)?;
        let (gap, count) = nw.products_after(qp, &self.it, 0.0);
        let mu = if count > 0 { gap / count as f64 } else { 0.0 };
        // Predictor: the affine-scaling direction.
        nw.target_affine(qp, &self.it);
        nw.solve(qp, &self.it, &self.res)?;
        let alpha_aff = nw.step_length(qp, &self.it);
        let (gap_aff, _) = nw.products_after(qp, &self.it, alpha_aff);
        let sigma = if count > 0 && mu > 0.0 {
            (gap_aff / count as f64 / mu).clamp(0.0, 1.0).powi(3)
        } else {
            0.0
        };
        // Corrector: centring plus the second-order term of the affine step.
        let target = (sigma * mu).max(if count > 0 { floor / count as f64 } else { 0.0 });
        nw.target_corrector(qp, &self.it, target);
        nw.solve(qp, &self.it, &self.res)?;
        if std::env::var("TRACE").is_ok() {
            self.trial.assign_step(&self.it, &nw.step, 1.0);
            self.trial_res.compute_stationarity(qp, &self.trial);
            let mx = |v: &[f64]| v.iter().enumerate().fold((0usize, 0.0f64), |a, (i, b)| if b.abs() > a.1 { (i, b.abs()) } else { a });
            eprintln!("     step err: dz {:?} u {:?} t {:.1e} sig {:?}", mx(&self.trial_res.rd_dz), mx(&self.trial_res.rd_u), self.trial_res.rd_t, mx(&self.trial_res.rd_sig));
        }
        if refine {
            self.trial.assign_step(&self.it, &nw.step, 1.0);
            self.trial_res.compute_stationarity(qp, &self.trial);
            nw.refine(qp, &self.it, &self.trial_res)?;
        }
        let alpha = (STEP_FRACTION * nw.step_length(qp, &self.it)).min(1.0);
        if std::env::var("TRACE").is_ok() {
            let st = &nw.step; let it = &self.it;
            let mut worst = (f64::INFINITY, "", 0usize);
            let mut chk = |v: &[f64], dv: &[f64], name: &'static str| { for (k, (&a, &d)) in v.iter().zip(dv).enumerate() { if d < 0.0 && -a / d < worst.0 { worst = (-a / d, name, k); } } };
            chk(&it.bs, &st.bs, "bs"); chk(&it.bz, &st.bz, "bz"); chk(&it.rs, &st.rs, "rs"); chk(&it.rz, &st.rz, "rz"); chk(&it.sig, &st.sig, "sig"); chk(&it.ez, &st.ez, "ez");
            let k = worst.2;
            let vals = match worst.1 { "rs" | "rz" | "sig" | "ez" => format!("rs {:.3e} rz {:.3e} sig {:.3e} ez {:.3e} | d {:.3e} {:.3e} {:.3e} {:.3e} h {:.3e} el {}", it.rs[k], it.rz[k], it.sig[k], it.ez[k], st.rs[k], st.rz[k], st.sig[k], st.ez[k], qp.rows.h[k], qp.rows.elastic[k]), _ => format!("bs {:.3e} bz {:.3e} | d {:.3e} {:.3e}", it.bs[k], it.bz[k], st.bs[k], st.bz[k]) };
            eprintln!("     alpha_aff {alpha_aff:.3e} sigma {sigma:.3e} alpha {alpha:.3e} blocked by {} {} {}", worst.1, k, vals);
        }
        if !(alpha > 1e-12) {
            return Ok(false);
        }
        self.it.add_step(&nw.step, alpha);
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small pseudo-random stage QP.
    fn random_qp(seed: u64, n: usize, nz: usize, epigraph: bool, rows: usize) -> StageQp {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut rnd = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut qp = StageQp::default();
        qp.reset(n, nz, epigraph);
        for v in qp.a.iter_mut() {
            *v = rnd() * 0.5;
        }
        for i in 0..n - 1 {
            for r in 0..nz {
                qp.a[i * nz * nz + r * nz + r] += 1.0;
            }
        }
        for v in qp.b.iter_mut() {
            *v = rnd();
        }
        for i in 0..n {
            let c: Vec<f64> = (0..nz).map(|_| rnd()).collect();
            for r in 0..nz {
                qp.qz[i * nz + r] = rnd();
                for cc in 0..nz {
                    qp.hzz[i * nz * nz + r * nz + cc] = 2.0 * c[r] * c[cc];
                }
            }
        }
        for i in 0..n - 1 {
            qp.huu[i] = 2.0;
            if i > 0 {
                qp.hup[i] = -2.0;
                qp.hpp[i] = 2.0;
            }
            qp.qu[i] = rnd();
            qp.u_lo[i] = -0.5 - rnd().abs();
            qp.u_hi[i] = 0.5 + rnd().abs();
            qp.r_lo[i] = -0.3 - rnd().abs();
            qp.r_hi[i] = 0.3 + rnd().abs();
        }
        qp.penalty = 10.0;
        if epigraph {
            qp.qt = 1.0;
        }
        for _ in 0..n {
            for _ in 0..rows {
                let g: Vec<f64> = (0..nz).map(|_| rnd()).collect();
                let elastic = rnd() > 0.0 || !epigraph;
                let ct = if elastic { 0.0 } else { -1.0 };
                qp.push_row(&g, ct, rnd() + if elastic { 0.0 } else { 1.0 }, elastic);
            }
            qp.close_stage();
        }
        qp
    }

    /// The Newton step satisfies the linearised stationarity equations to round-off, for
    /// iterates whose barrier weights span many orders of magnitude.
    #[test]
    fn newton_steps_solve_their_system() {
        for seed in 0..40u64 {
            let epi = seed % 2 == 0;
            let qp = random_qp(seed, 7, 3, epi, 2);
            qp.check().unwrap();
            let d = Dims::of(&qp);
            let nr = qp.rows.len();
            let mut ws = Workspace::default();
            ws.it.resize(d, nr);
            ws.res.resize(d, nr);
            ws.trial.resize(d, nr);
            ws.trial_res.resize(d, nr);
            ws.newton.resize(d, nr);
            ws.it.start(&qp);
            // Spread the pairs over many orders of magnitude.
            let mut k = 0u32;
            let mut spread = |v: &mut Vec<f64>| {
                for x in v.iter_mut() {
                    k += 1;
                    *x *= 10f64.powi((k * 7 % 13) as i32 - 6);
                }
            };
            spread(&mut ws.it.bs);
            spread(&mut ws.it.rz);
            spread(&mut ws.it.sig);
            let m = ws.res.compute(&qp, &ws.it);
            assert!(m.worst().is_finite());
            ws.newton.factor(&qp, &ws.it).unwrap();
            ws.newton.target_affine(&qp, &ws.it);
            ws.newton.solve(&qp, &ws.it, &ws.res).unwrap();
            let scale = ws
                .res
                .rd_u
                .iter()
                .chain(&ws.res.rd_dz)
                .fold(1.0f64, |a, b| a.max(b.abs()));
            let step_error = |ws: &mut Workspace| {
                ws.trial.assign_step(&ws.it, &ws.newton.step, 1.0);
                ws.trial_res.compute_stationarity(&qp, &ws.trial);
                let r = &ws.trial_res;
                r.rd_u
                    .iter()
                    .chain(&r.rd_dz)
                    .chain(&r.rd_sig)
                    .fold(r.rd_t.abs(), |a, b| a.max(b.abs()))
                    / scale
            };
            let err = step_error(&mut ws);
            assert!(err <= 1e-6, "seed {seed}: step error {err:e}");
            // One refinement step removes what round-off in the large barrier weights left.
            ws.newton.refine(&qp, &ws.it, &ws.trial_res).unwrap();
            let refined = step_error(&mut ws);
            assert!(refined <= 1e-12, "seed {seed}: refined step error {refined:e}");
        }
    }
}
