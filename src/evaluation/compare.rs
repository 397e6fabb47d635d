//! The five objectives side by side on one scenario (the paper's Table 3 and figure 4).

use super::batch::{par_map, Progress};
use crate::error::{Error, Result};
use crate::ocp::{Objective, Problem};
use crate::pipeline::{self, Outcome};
use crate::scenario::Scenario;
use crate::sqp::Settings;
use std::fmt::Write as _;

/// One objective's plan of a comparison.
#[derive(Debug, Clone)]
pub struct ObjectiveRun {
    /// The objective.
    pub objective: Objective,
    /// The problem that was solved (the scenario with this objective).
    pub problem: Problem,
    /// What the pipeline returned.
    pub outcome: Outcome,
}

/// The problems of a comparison: the scenario once per objective in `objectives` (all five
/// when empty), in the paper's order. `k` overrides the scenario's K of weighted-centering.
pub fn objective_problems(
    scenario: &Scenario,
    objectives: &[Objective],
    k: Option<f64>,
) -> Result<Vec<Problem>> {
    let list: Vec<Objective> = if objectives.is_empty() {
        Objective::ALL.to_vec()
    } else {
        Objective::ALL
            .into_iter()
            .filter(|o| objectives.contains(o))
            .collect()
    };
    let mut sc = scenario.clone();
    if let Some(k) = k {
        sc.planner.k = k;
    }
    list.into_iter()
        .map(|o| {
            let mut s = sc.clone();
            s.planner.objective = o.alias().to_string();
            s.problem()
        })
        .collect()
}

/// Solves every problem (in parallel on `threads` workers) and returns the runs in the
/// order given. `progress` hears of every SQP iteration and every finished run (labelled with
/// the objective's alias), from the worker threads.
pub fn compare(
    problems: Vec<Problem>,
    settings: &Settings,
    threads: Option<usize>,
    progress: &(dyn Fn(Progress<'_, ObjectiveRun>) + Sync),
) -> Result<Vec<ObjectiveRun>> {
    if problems.is_empty() {
        return Err(Error::invalid("objectives", "nothing to compare"));
    }
    // The L-infinity objectives take by far the longest: start them first so that the
    // short ones fill the other workers meanwhile.
    let mut order: Vec<usize> = (0..problems.len()).collect();
    order.sort_by_key(|&i| (!problems[i].objective.is_epigraph(), i));
    let runs = par_map(&order, threads, |&i| {
        let problem = problems[i].clone();
        let plan = problem.objective.alias();
        let outcome = pipeline::run_observed(&problem, settings, &mut |log| {
            progress(Progress::Iteration { plan, log })
        });
        let run = ObjectiveRun {
            objective: problem.objective,
            problem,
            outcome,
        };
        progress(Progress::Done { plan, result: &run });
        (i, run)
    })?;
    let mut runs = runs;
    runs.sort_by_key(|(i, _)| *i);
    Ok(runs.into_iter().map(|(_, r)| r).collect())
}

/// One row of the comparison table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// `j1` .. `j5`.
    pub alias: String,
    /// DESIGN name of the objective.
    pub objective: String,
    /// K, for weighted-centering only.
    pub k: Option<f64>,
    /// Largest offset of any body point to the left, m.
    pub max_left: f64,
    /// Largest offset to the right (positive = right of the reference line), m.
    pub max_right: f64,
    /// `a_L - a_R` in the `(s, e)` plane, m^2.
    pub area_left_minus_right: f64,
    /// `a_L`, m^2.
    pub area_left: f64,
    /// `a_R`, m^2.
    pub area_right: f64,
    /// Ground area left of the reference line, m^2.
    pub area_left_ground: f64,
    /// Ground area right of the reference line, m^2.
    pub area_right_ground: f64,
    /// Planning time, s.
    pub solve_time_s: f64,
    /// SQP iterations.
    pub sqp_iterations: usize,
    /// `J_e + J_kappa` at the plan.
    pub cost: f64,
    /// Pipeline status (`optimal` only when verified).
    pub status: crate::pipeline::PlanStatus,
    /// True when the independent check passed.
    pub verified: bool,
}

impl TableRow {
    /// The row of one run.
    pub fn from_run(run: &ObjectiveRun) -> TableRow {
        let m = &run.outcome.metrics;
        TableRow {
            alias: run.objective.alias().into(),
            objective: run.objective.name().into(),
            k: (run.objective == Objective::WeightedCentering).then_some(run.problem.k),
            max_left: m.max_left,
            max_right: m.max_right,
            area_left_minus_right: m.area_left_minus_right,
            area_left: m.area_left,
            area_right: m.area_right,
            area_left_ground: m.area_left_ground,
            area_right_ground: m.area_right_ground,
            solve_time_s: run.outcome.checked.solution.solve_time_s,
            sqp_iterations: run.outcome.checked.solution.iterations,
            cost: run.outcome.checked.solution.cost,
            status: run.outcome.checked.status,
            verified: run.outcome.checked.verified,
        }
    }

    /// `j3 weighted-centering (K = 0.45)` style label.
    pub fn label(&self) -> String {
        match self.k {
            Some(k) => format!("{} {} (K = {k})", self.alias, self.objective),
            None => format!("{} {}", self.alias, self.objective),
        }
    }
}

/// The comparison table as Markdown.
pub fn table_markdown(rows: &[TableRow]) -> String {
    let mut s = String::new();
    s.push_str(
        "| objective | max left [m] | max right [m] | a_L − a_R [m²] | area left [m²] | area right [m²] | solve time [s] | SQP iterations | cost | status |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {:+.1} | {:.1} | {:.1} | {:.2} | {} | {:.4} | {}{} |",
            r.label(),
            r.max_left,
            r.max_right,
            r.area_left_minus_right,
            r.area_left,
            r.area_right,
            r.solve_time_s,
            r.sqp_iterations,
            r.cost,
            r.status,
            if r.verified {
                ", verified"
            } else {
                ", NOT verified"
            }
        );
    }
    s
}

/// The header of `table.csv`.
pub const TABLE_CSV_HEADER: &str = "objective,alias,k,max_left,max_right,area_left_minus_right,area_left,area_right,area_left_ground,area_right_ground,solve_time_s,sqp_iterations,cost,status,verified";

/// The comparison table as CSV (full precision; `k` empty except for weighted-centering).
pub fn table_csv(rows: &[TableRow]) -> String {
    let mut s = String::new();
    s.push_str(TABLE_CSV_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.objective,
            r.alias,
            r.k.map(|k| k.to_string()).unwrap_or_default(),
            r.max_left,
            r.max_right,
            r.area_left_minus_right,
            r.area_left,
            r.area_right,
            r.area_left_ground,
            r.area_right_ground,
            r.solve_time_s,
            r.sqp_iterations,
            r.cost,
            r.status,
            r.verified
        );
    }
    s
}

/// How far a plan stays off the lane centre once the whole vehicle has left the last curve:
/// the paper's observation that the L-infinity objectives do not pull the vehicle back to
/// the centre after the turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AfterCurve {
    /// Arc length from which the window starts: the end of the last curved piece plus the
    /// vehicle's overall length (nothing of the vehicle is on the curve any more).
    pub s_from: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Root mean square of `e_y` over the window, m.
    pub rms_e_y: f64,
    /// Root mean square of `trailer_e_y` over the window, m.
    pub rms_trailer_e_y: f64,
    /// `e_y` at the last sample, m.
    pub final_e_y: f64,
    /// `trailer_e_y` at the last sample, m.
    pub final_trailer_e_y: f64,
}

impl AfterCurve {
    /// Measures a run. Without a curve the window is the whole plan.
    pub fn of(run: &ObjectiveRun) -> AfterCurve {
        let p = &run.problem;
        let s_from = match p.road.line.last_curve_end() {
            Some(exit) => exit + p.vehicle.overall_length(),
            None => f64::NEG_INFINITY,
        };
        let samples = &run.outcome.checked.plan.samples;
        let mut window: Vec<_> = samples.iter().filter(|x| x.s >= s_from).collect();
        if window.is_empty() {
            window = samples.iter().rev().take(1).collect();
        }
        let rms = |f: &dyn Fn(&crate::plan::PlanSample) -> f64| {
            (window.iter().map(|x| f(x).powi(2)).sum::<f64>() / window.len().max(1) as f64).sqrt()
        };
        let last = samples.last();
        AfterCurve {
            s_from,
            samples: window.len(),
            rms_e_y: rms(&|x| x.z[0]),
            rms_trailer_e_y: rms(&|x| x.trailer_e_y()),
            final_e_y: last.map_or(f64::NAN, |x| x.z[0]),
            final_trailer_e_y: last.map_or(f64::NAN, |x| x.trailer_e_y()),
        }
    }

    /// The larger |offset| of the two axles at the last sample.
    pub fn final_offset(&self) -> f64 {
        self.final_e_y.abs().max(self.final_trailer_e_y.abs())
    }
}
