//! The default QP backend: a Mehrotra predictor-corrector primal-dual interior-point method
//! on the [`StageQp`] itself, whose Newton systems a Riccati recursion over the stages solves
//! in O(n).
//!
//! Everything is kept in stage form: residuals, barrier weights and steps are computed stage
//! by stage from the QP's own blocks, in a few fused passes per iteration ([`kernel`]), with
//! no sparse matrix anywhere. The kernel is compiled for each state dimension (2 to 6, a
//! chain of 1 to 5 units) with and without the epigraph variable, so its small dense blocks
//! are fixed-size arrays.
//!
//! The start exploits what the SQP guarantees: the step zero satisfies every hard row. The
//! primal start is that step (the epigraph variable just above the current maximum), each
//! elastic row starts on the central path of its own one-dimensional problem, and every other
//! multiplier at the same barrier parameter, set by the penalty when there are elastic rows.
//! Starting at the SQP's own iterate instead of a generic point keeps the iterates at the
//! problem's scale, which is what lets the method handle the nearly linear programs that
//! thousands of violated elastic rows make. A QP of the same size as the last one solved
//! starts instead from that solution's multipliers, row by row where the row keys match.
//!
//! Near the solution the barrier weights of active bounds reach 1e15 and more, and the
//! multiplier steps recovered through them carry the round-off of the primal step multiplied
//! by that weight; one step of iterative refinement on the stationarity equations removes the
//! resulting floor under the dual residual, and the centring target never asks for
//! complementarity below what the tolerance needs.
//!
//! Before any of this, a QP whose solution leaves every row and bound inactive (a wide lane,
//! a step inside the trust region) is solved by one Riccati solve of the problem without its
//! inequalities, checked against them (`IpmSettings::try_unconstrained`).
//!
//! A cold start that fails is retried cold, while time is left, with careful steps
//! (`Stepping::Careful` in [`kernel`]): slower, but safe from the cycling that Mehrotra's
//! corrector and Gondzio's correctors can fall into. Every QP the first run solves is solved
//! exactly as before.

mod kernel;

use super::{QpBackend, QpStatus, StageQp, StageSolution};
use kernel::{Fault, Kernel, Progress, Stepping};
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
    /// Start a QP of the same size as the last one solved from that solution (a warm start
    /// that does not converge within [`IpmSettings::warm_max_iter`] is retried cold).
    pub warm_start: bool,
    /// Iteration limit of a warm start.
    pub warm_max_iter: u32,
    /// A solve may stop as soon as the residuals meet the tolerance and the duality gap is
    /// below this fraction of the objective's reduction from the step zero: the QP's value,
    /// and with it the SQP's predicted reduction, is then known to that fraction, which is
    /// all the SQP's ratio test needs. Early SQP subproblems, with large reductions, are
    /// thereby spared the slow last digits of the gap.
    pub reduction_gap: f64,
    /// A QP without the epigraph variable is first solved as if it had no rows and no
    /// bounds, by one Riccati solve; when that solution satisfies every row and bound it is
    /// the QP's solution, exactly (on a wide lane the corridor gives the QP few rows or none,
    /// and near the optimum the steps stay inside the trust region). Else the interior-point
    /// method runs as usual.
    pub try_unconstrained: bool,
    /// Gondzio's centrality correctors tried per iteration (each kept only when it lengthens
    /// the step). Each costs a backward and a forward pass over the rows, about what the
    /// iteration itself costs, since a stage's factorisation is small beside its rows. Whole
    /// plans keep 2, the setting they were validated with; a [`crate::planner::Planner`]
    /// replans with none (see [`IpmSettings::replanning`]).
    pub centrality_correctors: u32,
}

impl IpmSettings {
    /// The settings of a [`crate::planner::Planner`]: the defaults without centrality
    /// correctors. Measured on the drive cases (docs/DRIVE.md): the same driven paths on wide
    /// lanes, and on the obstacle course 10 % fewer instructions per real-time-iteration
    /// cycle and 20 % fewer without real-time iteration, where the correctors cost more passes
    /// than they save iterations. (Whole plans keep them: without them two of the
    /// obstacle-course plans end in other local optima.)
    pub fn replanning() -> IpmSettings {
        IpmSettings {
            centrality_correctors: 0,
            ..IpmSettings::default()
        }
    }

    /// Checks the values; the error names the field as `{prefix}.{field}`.
    pub fn validate(&self, prefix: &str) -> crate::Result<()> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(crate::Error::invalid(
                    format!("{prefix}.{field}"),
                    format!("must be a positive finite number, got {v}"),
                ))
            }
        };
        positive("tolerance", self.tolerance)?;
        positive("reduced_tolerance", self.reduced_tolerance)?;
        if !(self.reduction_gap.is_finite() && self.reduction_gap >= 0.0) {
            return Err(crate::Error::invalid(
                format!("{prefix}.reduction_gap"),
                format!("must be a finite number >= 0, got {}", self.reduction_gap),
            ));
        }
        if self.max_iter == 0 {
            return Err(crate::Error::invalid(
                format!("{prefix}.max_iter"),
                "must be at least 1, got 0",
            ));
        }
        Ok(())
    }
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iter: 100,
            tolerance: 1e-9,
            reduced_tolerance: 1e-6,
            warm_start: true,
            warm_max_iter: 30,
            reduction_gap: 1e-3,
            try_unconstrained: true,
            centrality_correctors: 2,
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
    /// Solves that started warm, and of those the ones retried cold.
    pub warm_starts: u64,
    /// Warm starts retried cold.
    pub warm_retries: u64,
    /// Cold starts that failed, retried with careful steps.
    pub careful_retries: u64,
    /// Solves ended by the unconstrained step ([`IpmSettings::try_unconstrained`]); each
    /// counts one iteration.
    pub direct: u64,
}

/// The stage-wise interior-point backend. Its workspace is sized on the first solve and
/// reused, so solving QPs of the same size again allocates nothing.
#[derive(Debug, Default)]
pub struct RiccatiBackend {
    /// Settings.
    pub settings: IpmSettings,
    /// Counters.
    pub stats: IpmStats,
    kernels: Kernels,
    failure: Option<Fault>,
}

impl RiccatiBackend {
    /// A backend with the given settings.
    pub fn with_settings(settings: IpmSettings) -> RiccatiBackend {
        RiccatiBackend {
            settings,
            ..RiccatiBackend::default()
        }
    }

    /// Why the last solve returned [`QpStatus::Failed`], when it was something specific.
    pub fn last_failure(&self) -> Option<&'static str> {
        self.failure
    }
}

/// Newton steps are refined once the scaled dual residual is below this.
const REFINE_FROM: f64 = 1e-5;

/// The centring target never asks for complementarity products below this fraction of what
/// the gap tolerance allows on average: driving them further only inflates the barrier weights
/// of active constraints (and with them the round-off of the steps) past any use.
const TARGET_FLOOR: f64 = 0.1;

/// An iterate whose worst measure exceeds the best one's by this factor means the iteration
/// has lost its accuracy; the method stops with the best iterate.
const DETERIORATION: f64 = 1e3;

/// The best iterate is kept only once it is this close to the tolerance (copying it costs a
/// pass over the workspace).
const KEEP_BELOW: f64 = 1e-3;

/// A warm start whose primal residual exceeds this (the QP moved away from the remembered
/// one: a rejected or a large step) is not tried: the cold start is cheaper.
const WARM_PRIMAL: f64 = 1e-3;

/// A warm start that has not reduced its worst measure by [`WARM_PROGRESS`] within this many
/// iterations is abandoned for the cold start.
const WARM_PATIENCE: u32 = 6;

/// See [`WARM_PATIENCE`].
const WARM_PROGRESS: f64 = 1e-2;

macro_rules! kernels {
    ($($field:ident: $nz:literal, $epi:literal => $nx:literal, $nw:literal;)*) => {
        /// One lazily created kernel per state dimension and epigraph variant.
        #[derive(Debug, Default)]
        struct Kernels {
            $($field: Option<Box<Kernel<$nz, $nx, $nw>>>,)*
        }

        impl RiccatiBackend {
            fn dispatch(
                &mut self,
                qp: &StageQp,
                out: &mut StageSolution,
                deadline: Option<Instant>,
            ) -> Result<QpStatus, Fault> {
                match (qp.nz, qp.epigraph) {
                    $(($nz, $epi) => {
                        let k = self.kernels.$field.get_or_insert_with(Default::default);
                        solve_with(k, &self.settings, &mut self.stats, qp, out, deadline)
                    })*
                    _ => Err("a state dimension the backend is not built for"),
                }
            }
        }
    };
}

kernels! {
    k2: 2, false => 3, 4;
    k2e: 2, true => 4, 5;
    k3: 3, false => 4, 5;
    k3e: 3, true => 5, 6;
    k4: 4, false => 5, 6;
    k4e: 4, true => 6, 7;
    k5: 5, false => 6, 7;
    k5e: 5, true => 7, 8;
    k6: 6, false => 7, 8;
    k6e: 6, true => 8, 9;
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
            Ok(()) => self.dispatch(qp, out, deadline),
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

/// Solves `qp` with the kernel of its dimension: directly when its solution is that of its
/// dynamics and cost alone, else warm when possible, cold when not or when the warm start
/// does not converge.
fn solve_with<const NZ: usize, const NX: usize, const NW: usize>(
    k: &mut Kernel<NZ, NX, NW>,
    set: &IpmSettings,
    stats: &mut IpmStats,
    qp: &StageQp,
    out: &mut StageSolution,
    deadline: Option<Instant>,
) -> Result<QpStatus, Fault> {
    let warm = set.warm_start && k.can_warm_start(qp);
    k.prepare(qp);
    let mut iterations = 0;
    let mut result = match solve_direct(k, set, qp) {
        Some(solved) => {
            stats.direct += 1;
            iterations = 1;
            Ok(solved)
        }
        None if warm => solve_warm(k, set, stats, qp, deadline, &mut iterations),
        None => Err("cold"),
    };
    if result.is_err() {
        k.cold_start(qp);
        result = attempt(
            k,
            set,
            qp,
            deadline,
            Attempt::Cold(set.max_iter),
            &mut iterations,
        );
    }
    let time_left = deadline.is_none_or(|t| Instant::now() < t);
    if matches!(result, Ok((QpStatus::Failed, _))) && time_left {
        stats.careful_retries += 1;
        k.cold_start(qp);
        result = attempt(
            k,
            set,
            qp,
            deadline,
            Attempt::Careful(set.max_iter),
            &mut iterations,
        );
    }
    let (status, objective) = match result {
        Ok(r) => r,
        Err(e) => {
            k.forget();
            out.iterations = iterations;
            return Err(e);
        }
    };
    if status == QpStatus::Solved {
        k.remember(qp, objective);
    } else {
        k.forget();
    }
    k.write(qp, out);
    out.iterations = iterations;
    Ok(status)
}

/// The solution and objective of `qp` from one Newton step without its inequalities
/// ([`IpmSettings::try_unconstrained`]), when that step satisfies them all and meets the
/// tolerance.
fn solve_direct<const NZ: usize, const NX: usize, const NW: usize>(
    k: &mut Kernel<NZ, NX, NW>,
    set: &IpmSettings,
    qp: &StageQp,
) -> Option<(QpStatus, f64)> {
    if !set.try_unconstrained || !k.unconstrained_start(qp) {
        return None;
    }
    let m = k.residuals(qp);
    (m.worst() <= set.tolerance).then_some((QpStatus::Solved, m.objective))
}

/// A run from the last solution ([`Kernel::warm_start`]); an error when it is too far from
/// this QP's or does not converge (the caller then starts cold).
fn solve_warm<const NZ: usize, const NX: usize, const NW: usize>(
    k: &mut Kernel<NZ, NX, NW>,
    set: &IpmSettings,
    stats: &mut IpmStats,
    qp: &StageQp,
    deadline: Option<Instant>,
    iterations: &mut u32,
) -> Result<(QpStatus, f64), Fault> {
    stats.warm_starts += 1;
    k.warm_start(qp);
    let r = if k.residuals(qp).primal > WARM_PRIMAL {
        Err("warm start too far")
    } else {
        attempt(
            k,
            set,
            qp,
            deadline,
            Attempt::Warm(set.warm_max_iter),
            iterations,
        )
    };
    match r {
        Ok((QpStatus::Solved, _)) | Ok((QpStatus::TimeLimit, _)) => r,
        _ => {
            stats.warm_retries += 1;
            Err("warm start did not converge")
        }
    }
}

/// A cold, warm or careful (cold, [`Stepping::Careful`]) run with its iteration limit.
#[derive(Debug, Clone, Copy)]
enum Attempt {
    Cold(u32),
    Warm(u32),
    Careful(u32),
}

/// Iterates from the kernel's start; returns the status and the QP objective of the iterate
/// left in the kernel. `iterations` counts on. A warm run that stalls returns an error.
fn attempt<const NZ: usize, const NX: usize, const NW: usize>(
    k: &mut Kernel<NZ, NX, NW>,
    set: &IpmSettings,
    qp: &StageQp,
    deadline: Option<Instant>,
    kind: Attempt,
    iterations: &mut u32,
) -> Result<(QpStatus, f64), Fault> {
    let (max_iter, warm, stepping) = match kind {
        Attempt::Cold(m) => (m, false, Stepping::Fast),
        Attempt::Warm(m) => (m, true, Stepping::Fast),
        Attempt::Careful(m) => (m, false, Stepping::Careful),
    };
    let mut first = f64::NAN;
    let mut best = f64::INFINITY;
    let mut best_m = None;
    let zero = k.zero_step_objective(qp);
    let mut kept = false;
    let mut local = 0;
    let (mut dual_best, mut dual_still) = (f64::INFINITY, 0);
    // An iteration is not interrupted: stop before one that would end past the deadline.
    let mut last = Instant::now();
    let mut iteration_time = std::time::Duration::ZERO;
    let status = loop {
        let now = Instant::now();
        if local > 0 {
            iteration_time = now - last;
        }
        last = now;
        let m = k.residuals(qp);
        if !m.worst().is_finite() {
            return Err("non-finite iterates");
        }
        let reduction_gap = if qp.full_accuracy {
            0.0
        } else {
            set.reduction_gap
        };
        let gap_allowed = (set.tolerance * m.gap_scale).max(reduction_gap * (zero - m.objective));
        if m.worst() <= set.tolerance
            || (m.primal <= set.tolerance && m.dual <= set.tolerance && m.gap_sum <= gap_allowed)
        {
            return Ok((QpStatus::Solved, m.objective));
        }
        if local == 0 {
            first = m.worst();
        } else if warm && local == WARM_PATIENCE && m.worst() > WARM_PROGRESS * first {
            return Err("warm start without progress");
        }
        if m.worst() < best {
            best = m.worst();
            best_m = Some(m);
            if best <= KEEP_BELOW {
                k.keep_best();
                kept = true;
            }
        } else if kept && m.worst() > DETERIORATION * best {
            break None;
        }
        if deadline.is_some_and(|t| Instant::now() + iteration_time >= t) {
            break Some(QpStatus::TimeLimit);
        }
        if local >= max_iter {
            break None;
        }
        local += 1;
        *iterations += 1;
        let floor = TARGET_FLOOR * set.tolerance * m.gap_scale;
        // Only stationarity left, and it no longer improves: the Newton steps are at the
        // accuracy floor of the factorisation (seen on a 4-unit chain, dual 1e-5).
        if m.primal <= set.tolerance && m.gap <= set.tolerance {
            if m.dual < DUAL_PROGRESS * dual_best {
                dual_best = m.dual;
                dual_still = 0;
            } else {
                dual_still += 1;
                // This iterate, not the best by the worst residual: it is the feasible one.
                // A stall that is not yet usable may still resolve: iterate on.
                let status = reduced_status(&m, set);
                if dual_still >= DUAL_PATIENCE && status.is_usable() {
                    return Ok((status, m.objective));
                }
            }
        }
        if let Progress::Stalled = k.iterate(
            qp,
            m.dual <= REFINE_FROM,
            floor,
            stepping,
            set.centrality_correctors as usize,
        )? {
            break None;
        }
    };
    let Some(m) = best_m else {
        return Err("no iterate");
    };
    if kept {
        k.restore_best();
    }
    Ok((
        status.unwrap_or_else(|| reduced_status(&m, set)),
        m.objective,
    ))
}

/// A point that is primal feasible and nearly stationary is usable with a relative gap up to
/// this: its objective is then an upper bound of the optimum, that close.
const USABLE_GAP: f64 = 1e-4;

/// A primal feasible point at the gap tolerance whose stationarity has stalled is usable up to
/// this scaled dual residual: the SQP's ratio test judges its step by the true reduction.
/// (j2 on a 4-unit chain stalls between 3e-4 and 9e-4 with the QP objective converged to
/// 1e-5 relative.)
const STALLED_DUAL: f64 = 1e-3;

/// Iterations without a 10 % gain in stationarity, with everything else converged, after which
/// a solve stops.
const DUAL_PATIENCE: u32 = 5;
/// What counts as a gain in stationarity.
const DUAL_PROGRESS: f64 = 0.9;

/// The status of a solve that stopped early with the best iterate's measures `m` (see
/// [`USABLE_GAP`]).
fn reduced_status(m: &kernel::Measures, set: &IpmSettings) -> QpStatus {
    if m.worst() <= set.tolerance {
        QpStatus::Solved
    } else if m.worst() <= set.reduced_tolerance
        || (m.primal <= set.tolerance && m.dual <= set.reduced_tolerance && m.gap <= USABLE_GAP)
        || (m.primal <= set.tolerance && m.gap <= set.tolerance && m.dual <= STALLED_DUAL)
    {
        QpStatus::AlmostSolved
    } else {
        QpStatus::Failed
    }
}
