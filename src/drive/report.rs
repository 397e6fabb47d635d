//! What a drive writes: `cycles.csv`, `report.json` (the plan report of the driven motion
//! plus the loop's figures) and the outcome of the driven motion that the plan figures draw.

use super::{Drive, DriveSettings};
use crate::ocp::{Evaluation, Evaluator};
use crate::output::Report;
use crate::pipeline::{self, Checked, Outcome, PlanStatus};
use crate::scenario::VehicleSpec;
use crate::sqp::{Solution, Status, Timing};
use crate::verify;
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;

/// The header of `cycles.csv` (DESIGN "Receding horizon"); vehicles of three units or more
/// add `beta_2 .. beta_{m-1}`.
pub const CYCLES_HEADER: &str =
    "cycle,s,solve_time_s,sqp_iterations,status,verified,e_y,e_psi,beta";

/// `cycles.csv` text: one row per cycle, the measured state it started from. A cycle whose
/// `replan` failed has the status `error`.
pub fn cycles_csv(drive: &Drive) -> String {
    let units = drive.truth_problem.vehicle.units();
    let mut out = String::from(CYCLES_HEADER);
    for j in 2..units {
        let _ = write!(out, ",beta_{j}");
    }
    out.push('\n');
    for c in &drive.cycles {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            c.index,
            c.s,
            c.solve_time_s,
            c.sqp_iterations,
            c.status.map_or("error", PlanStatus::name),
            c.verified,
            c.measured[0],
            c.measured[1],
            if units > 1 { c.measured[2] } else { 0.0 },
        );
        for j in 2..units {
            let _ = write!(out, ",{}", c.measured[1 + j]);
        }
        out.push('\n');
    }
    out
}

impl Drive {
    /// The driven motion as a plan outcome against the truth problem (the truth vehicle,
    /// every obstacle): the independent check, the metrics, the objective of its inputs (their
    /// rollout is the driven motion) and, when the check fails, the diagnosis. Iterations
    /// and solve time are the sums over the cycles. Its status is `optimal` when the drive
    /// reached the road's end and the check passed, else `verification_failed`. `None`
    /// when fewer than two rows were driven.
    pub fn outcome(&self) -> Option<Outcome> {
        let problem = &self.truth_problem;
        let plan = &self.driven;
        if plan.samples.len() < 2 {
            return None;
        }
        let started = Instant::now();
        let check = verify::check_problem(problem, plan);
        let verify_time_s = started.elapsed().as_secs_f64();
        let kappas = plan.inputs();
        let mut ev = Evaluation::default();
        let complete = self.stopped.is_none() && kappas.len() == problem.n;
        if complete {
            Evaluator::new(problem).evaluate(&kappas, false, &mut ev);
        } else {
            ev.j_e = f64::NAN;
            ev.j_kappa = kappas.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
            ev.violation_max = f64::NAN;
        }
        let solution = Solution {
            status: Status::Optimal,
            kappas,
            states: plan.samples.iter().map(|p| p.z).collect(),
            trailer_e: plan.samples.iter().map(|p| p.trailer_e_y()).collect(),
            cost: ev.cost(),
            j_e: ev.j_e,
            j_kappa: ev.j_kappa,
            violation_max: ev.violation_max,
            iterations: self.cycles.iter().map(|c| c.sqp_iterations).sum(),
            qp_iterations: self.cycles.iter().map(|c| c.qp_iterations).sum(),
            solve_time_s: self.cycles.iter().map(|c| c.solve_time_s).sum(),
            history: Vec::new(),
            penalty: 0.0,
            timing: Timing::default(),
        };
        let status = if complete && check.ok {
            PlanStatus::Optimal
        } else {
            PlanStatus::VerificationFailed
        };
        let diagnosis = if check.ok || !complete {
            Vec::new()
        } else {
            pipeline::diagnose(problem, &solution, &check)
        };
        let checked = Checked {
            status,
            verified: check.ok,
            solution,
            plan: plan.clone(),
            check,
            diagnosis,
            elastic_resolve: false,
            verify_time_s,
        };
        Some(checked.measured(problem))
    }
}

/// `cycle_time_split_median_s` of `report.json`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CycleTimeSplit {
    /// The SQP iterations.
    pub sqp: f64,
    /// The independent check of the plan.
    pub check: f64,
    /// The rest: building the window problem and the plan rows, the obstacles.
    pub rest: f64,
}

/// The truth model in `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TruthReport {
    /// Every parameter of the truth vehicle (the scenario schema's `[vehicle]` table).
    pub vehicle: VehicleSpec,
    /// The changes from the planner's vehicle (`--mismatch`), as given.
    pub mismatch: String,
    /// Sub-step of its RK4 integration, m.
    pub substep: f64,
}

/// `report.json` of a drive: the plan report of the driven motion (`status` replaced by
/// `completed` / `stopped`), then the loop's figures and settings.
#[derive(Debug, Clone, Serialize)]
pub struct DriveReport {
    /// The report `tractrix plan` writes, of the driven motion against the truth problem.
    #[serde(flatten)]
    pub plan: Report,
    /// True when the drive reached the road's end.
    pub completed: bool,
    /// Why it stopped early.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
    /// Number of cycles.
    pub cycles: usize,
    /// Planning time of the start (cycle 0: cold, no deadline), s.
    pub start_time_s: f64,
    /// Median planning time of a cycle on the move (cycles 1..), s.
    pub cycle_time_median_s: f64,
    /// 99th percentile (nearest rank) over the cycles on the move, s.
    pub cycle_time_p99_s: f64,
    /// Longest planning time of a cycle on the move, s.
    pub cycle_time_max_s: f64,
    /// Medians over the cycles on the move of where the planning time went, s.
    pub cycle_time_split_median_s: CycleTimeSplit,
    /// Cycles whose plan was not used or that exceeded `max_time`.
    pub deadline_misses: usize,
    /// Cycles whose plan was not used (the previous one kept).
    pub plans_kept: usize,
    /// The truth model.
    pub truth: TruthReport,
    /// Planning window, m.
    pub window: f64,
    /// Distance driven per cycle, m.
    pub step: f64,
    /// Measurement noise (position), m.
    pub noise: f64,
    /// Noise of each heading, rad.
    pub noise_heading: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Obstacles revealed this far ahead, m (null: all known from the start).
    pub reveal: Option<f64>,
    /// One SQP iteration per cycle.
    pub rti: bool,
    /// Deadline per cycle, s.
    pub max_time: Option<f64>,
    /// How far ahead a plan on the move was proved before it was used, m.
    pub verify_ahead: f64,
}

impl DriveReport {
    /// The report of a drive whose driven motion is `outcome` (from [`Drive::outcome`]).
    pub fn new(name: &str, drive: &Drive, outcome: &Outcome, settings: &DriveSettings) -> Self {
        DriveReport {
            plan: Report::new(name, &drive.truth_problem, outcome),
            completed: drive.stopped.is_none(),
            stopped: drive.stopped.clone(),
            cycles: drive.cycles.len(),
            start_time_s: drive.start_time(),
            cycle_time_median_s: drive.cycle_time_median(),
            cycle_time_p99_s: drive.cycle_time_p99(),
            cycle_time_max_s: drive.cycle_time_max(),
            cycle_time_split_median_s: {
                let [sqp, check, rest] = drive.cycle_time_split_median();
                CycleTimeSplit { sqp, check, rest }
            },
            deadline_misses: drive.deadline_misses(),
            plans_kept: drive.cycles.iter().filter(|c| !c.used).count(),
            truth: TruthReport {
                vehicle: (&drive.truth_problem.vehicle).into(),
                mismatch: settings.mismatch.to_string(),
                substep: super::truth::SUBSTEP,
            },
            window: settings.window,
            step: settings.step,
            noise: settings.noise,
            noise_heading: settings.noise * super::noise::HEADING_PER_POSITION,
            seed: settings.seed,
            reveal: settings.reveal,
            rti: settings.rti,
            max_time: settings.max_time,
            verify_ahead: settings.proved_ahead(drive.truth_problem.ds),
        }
    }

    /// The report with what produced the plans.
    pub fn with_provenance(mut self, provenance: crate::output::Provenance) -> Self {
        self.plan = self.plan.with_provenance(provenance);
        self
    }

    /// Pretty JSON, `status` being `completed` or `stopped` (non-finite numbers null).
    pub fn to_json(&self) -> String {
        let mut value = match serde_json::to_value(self) {
            Ok(v) => v,
            Err(e) => return format!("{{\"error\": \"{e}\"}}"),
        };
        if let Some(obj) = value.as_object_mut() {
            let status = if self.completed {
                "completed"
            } else {
                "stopped"
            };
            obj.insert("status".into(), status.into());
        }
        serde_json::to_string_pretty(&value).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
