//! The closed loop of DESIGN "Receding horizon: `tractrix drive`".
//!
//! The road's sampling grid `s_i = s_0 + i ds` of the problem is the loop's clock. A cycle
//! starts when the truth vehicle's unit-1 axle reaches a cycle station `s_c` (every `step`
//! metres of reference arc length):
//!
//! 1. **measure**: the truth's pose (unit 1's axle position and every heading) with seeded
//!    Gaussian noise ([`PoseNoise`]), turned into the road-aligned state by
//!    [`RoadFrame::state_from_pose`]; the state at the measured pose's own foot point is
//!    the planner's state at `s_c` (their distance is of the order of the noise);
//! 2. **reveal**: the obstacles known at `s_c` (all, or those with some part within
//!    `reveal` m ahead of `s_c` and not yet behind the vehicle's reach);
//! 3. **plan**: [`Planner::replan`] over the window from `s_c` with the input already being
//!    applied on `[s_c, s_c + ds]` fixed (it was decided by the previous cycle), warm-started
//!    from the previous plan; the plan is **used** when the independent check verified it and
//!    its status is `optimal`, `time_limit` or `max_iterations` (a usable iterate, the
//!    normal end of an RTI cycle); otherwise the previous used plan is kept. On the move the
//!    check proves the plan only `verify_ahead` metres from `s_c` (by default the stretch
//!    the cycle drives, `step` and one interval; [`PlannerSettings::verify_ahead`]): the
//!    rest is planned again before it is driven. A kept plan's next stretch is checked
//!    before it is driven (its time counts as the cycle's check), against the obstacles
//!    known then, and the drive stops when it fails. A longer `verify_ahead` (up to the
//!    whole window) costs check time every cycle and buys a longer fallback: a plan proved
//!    over the whole window carries the vehicle through cycles whose new plans fail;
//! 4. **drive**: the truth drives the next `step` metres (the rest of the road on the last
//!    cycle) with the used plan's inputs, each held on its interval of reference arc length.
//!
//! Cycle 0 is the **start**: the vehicle has not moved yet, so it is planned cold, to
//! convergence and without a deadline (also with RTI). Every later cycle, **on the move**,
//! has the deadline `max_time` and, with RTI, one SQP iteration. A cycle is a **deadline
//! miss** when its plan is not used, or when it is on the move, a deadline is set and its
//! planning time exceeds it. The planning time is the wall time of handing the planner the
//! known obstacles and of `replan` (including the independent check of the plan), not the
//! simulation. The cycle-time statistics are over the cycles on the move; the start's time
//! is reported apart.

pub mod mismatch;
pub mod noise;
pub mod report;
pub mod truth;

pub use mismatch::{Mismatch, Parameter};
pub use noise::PoseNoise;
pub use report::{cycles_csv, DriveReport, CYCLES_HEADER};
pub use truth::{Truth, TruthState};

use crate::error::{short, Error, Result};
use crate::model::State;
use crate::ocp::{Corridor, Obstacle, Problem};
use crate::pipeline::PlanStatus;
use crate::plan::{Plan, PlanSample};
use crate::planner::{Planner, PlannerSettings};
use crate::road::RoadFrame;
use crate::vehicle::Vehicle;
use std::time::Instant;

/// Settings of a drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSettings {
    /// Planning window ahead of the vehicle's station, m.
    pub window: f64,
    /// Reference arc length driven per cycle, m (a multiple of the problem's `ds`).
    pub step: f64,
    /// Standard deviation of the measured position, m (headings: a tenth of it in rad).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Obstacles become known within this many metres ahead (`None`: all from the start).
    pub reveal: Option<f64>,
    /// Real-time iteration: one SQP iteration per cycle.
    pub rti: bool,
    /// Deadline of a cycle's planning, s.
    pub max_time: Option<f64>,
    /// How the truth vehicle differs from the planner's.
    pub mismatch: Mismatch,
    /// How far ahead a plan on the move must be proved before it is used, m: `None`, the
    /// stretch the cycle drives (`step` and one interval); more keeps a longer fallback for
    /// cycles whose new plan is not usable (a value of at least `window`: the whole window).
    /// See the module documentation.
    pub verify_ahead: Option<f64>,
}

impl Default for DriveSettings {
    fn default() -> Self {
        DriveSettings {
            window: 60.0,
            step: 2.0,
            noise: 0.0,
            seed: 0,
            reveal: None,
            rti: false,
            max_time: None,
            mismatch: Mismatch::default(),
            verify_ahead: None,
        }
    }
}

/// Relative tolerance of "a multiple of ds".
const GRID_TOLERANCE: f64 = 1e-6;

impl DriveSettings {
    /// Checks the settings against the problem; errors name `prefix` + the setting
    /// (`--window` for the command line).
    pub fn validate(&self, problem: &Problem, prefix: &str) -> Result<()> {
        let ds = problem.ds;
        let field = |name: &str| format!("{prefix}{name}");
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(Error::invalid(
                field("step"),
                format!(
                    "must be a positive distance in metres, got {}",
                    short(self.step)
                ),
            ));
        }
        let road = problem.s(problem.n) - problem.s0;
        if self.step > road {
            return Err(Error::invalid(
                field("step"),
                format!(
                    "{} m is longer than the road planned ({} m)",
                    short(self.step),
                    short(road)
                ),
            ));
        }
        let k = self.step / ds;
        if (k - k.round()).abs() > GRID_TOLERANCE * k.max(1.0) || k.round() < 1.0 {
            return Err(Error::invalid(
                field("step"),
                format!(
                    "{} m is not a whole number of sampling intervals (ds = {} m)",
                    short(self.step),
                    short(ds)
                ),
            ));
        }
        if !(self.window.is_finite() && self.window > 0.0) {
            return Err(Error::invalid(
                field("window"),
                format!(
                    "must be a positive distance in metres, got {}",
                    short(self.window)
                ),
            ));
        }
        let least = self.step + 2.0 * ds;
        if self.window < least - 1e-9 {
            return Err(Error::invalid(
                field("window"),
                format!(
                    "{} m must reach at least two sampling intervals past the step ({} m + 2 x {} m = {} m)",
                    short(self.window),
                    short(self.step),
                    short(ds),
                    short(least)
                ),
            ));
        }
        let length = problem.vehicle.overall_length();
        if self.window < length {
            return Err(Error::invalid(
                field("window"),
                format!(
                    "{} m is shorter than the vehicle ({length:.2} m)",
                    short(self.window)
                ),
            ));
        }
        if !(self.noise.is_finite() && self.noise >= 0.0 && self.noise <= 1.0) {
            return Err(Error::invalid(
                field("noise"),
                format!(
                    "must be a standard deviation in [0, 1] m, got {}",
                    short(self.noise)
                ),
            ));
        }
        if let Some(r) = self.reveal {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::invalid(
                    field("reveal"),
                    format!("must be a positive distance in metres, got {}", short(r)),
                ));
            }
        }
        if let Some(d) = self.verify_ahead {
            if !(d.is_finite() && d >= self.step) {
                return Err(Error::invalid(
                    field("verify-ahead"),
                    format!(
                        "must be a finite distance of at least the step ({} m), got {}",
                        short(self.step),
                        short(d)
                    ),
                ));
            }
        }
        if let Some(t) = self.max_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid(
                    field("max-time"),
                    format!("must be a positive time in seconds, got {}", short(t)),
                ));
            }
        }
        Ok(())
    }

    /// Sampling intervals per cycle.
    fn step_intervals(&self, ds: f64) -> usize {
        (self.step / ds).round() as usize
    }

    /// How far ahead a plan on the move is proved, m: [`DriveSettings::verify_ahead`], at
    /// least the longest stretch a cycle drives (`step` and one interval: the last cycle
    /// drives the rest of the road).
    pub fn proved_ahead(&self, ds: f64) -> f64 {
        let drives = (self.step_intervals(ds) + 1) as f64 * ds;
        self.verify_ahead.map_or(drives, |d| d.max(drives))
    }
}

/// One cycle of the loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    /// Cycle number, from 0.
    pub index: usize,
    /// The cycle's station `s_c`, m.
    pub s: f64,
    /// The measured road-aligned state the cycle planned from (`e_y`, `e_psi`, `beta_1..`).
    pub measured: State,
    /// Station of the measured pose's foot point, m.
    pub measured_s: f64,
    /// Planning time: obstacles and `replan`, s.
    pub solve_time_s: f64,
    /// Of it, the SQP's own solve time, s.
    pub sqp_time_s: f64,
    /// Of it, the independent check of the plan, s.
    pub check_time_s: f64,
    /// SQP iterations of the cycle.
    pub sqp_iterations: usize,
    /// Interior-point iterations of the cycle's QPs.
    pub qp_iterations: u64,
    /// The plan's status (`None` when `replan` returned an error).
    pub status: Option<PlanStatus>,
    /// The error `replan` returned, if any.
    pub error: Option<String>,
    /// The independent check verified the plan.
    pub verified: bool,
    /// The plan was used (else the previous one was kept).
    pub used: bool,
    /// Not used, or over the deadline.
    pub deadline_miss: bool,
    /// Obstacles the planner knew.
    pub known_obstacles: usize,
}

/// What a drive produced.
#[derive(Debug, Clone)]
pub struct Drive {
    /// The problem with the truth vehicle and every obstacle: the driven motion is checked
    /// and measured against it.
    pub truth_problem: Problem,
    /// The motion driven, one row per sample (the `kappa` column the inputs applied).
    pub driven: Plan,
    /// The cycles.
    pub cycles: Vec<Cycle>,
    /// Why the drive stopped before the road's end (`None`: it reached the end).
    pub stopped: Option<String>,
}

impl Drive {
    /// Cycles that missed their deadline.
    pub fn deadline_misses(&self) -> usize {
        self.cycles.iter().filter(|c| c.deadline_miss).count()
    }

    /// The cycles on the move: all but the start (cycle 0).
    fn moving(&self) -> impl Iterator<Item = &Cycle> {
        self.cycles.iter().skip(1)
    }

    /// Planning time of the start (cycle 0: cold, to convergence, no deadline), s.
    pub fn start_time(&self) -> f64 {
        self.cycles.first().map_or(f64::NAN, |c| c.solve_time_s)
    }

    /// The planning times of the cycles on the move, sorted.
    fn sorted_times(&self) -> Vec<f64> {
        sorted(self.moving().map(|c| c.solve_time_s))
    }

    /// Median planning time of a cycle on the move, s.
    pub fn cycle_time_median(&self) -> f64 {
        median(&self.sorted_times())
    }

    /// Medians over the cycles on the move of the SQP's time, the check's and the rest of the
    /// planning time (building the window problem and the plan rows, the obstacles), s.
    pub fn cycle_time_split_median(&self) -> [f64; 3] {
        let rest = self
            .moving()
            .map(|c| c.solve_time_s - c.sqp_time_s - c.check_time_s);
        [
            median(&sorted(self.moving().map(|c| c.sqp_time_s))),
            median(&sorted(self.moving().map(|c| c.check_time_s))),
            median(&sorted(rest)),
        ]
    }

    /// 99th percentile over the cycles on the move (nearest rank: the smallest time that at
    /// least 99 % of them do not exceed), s.
    pub fn cycle_time_p99(&self) -> f64 {
        let t = self.sorted_times();
        if t.is_empty() {
            return f64::NAN;
        }
        let rank = ((0.99 * t.len() as f64).ceil() as usize).clamp(1, t.len());
        t[rank - 1]
    }

    /// Longest planning time of a cycle on the move, s.
    pub fn cycle_time_max(&self) -> f64 {
        self.sorted_times().last().copied().unwrap_or(f64::NAN)
    }
}

fn sorted(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut t: Vec<f64> = values.collect();
    t.sort_by(f64::total_cmp);
    t
}

fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// Where each obstacle lies along the road: its station extent.
fn obstacle_extents(problem: &Problem) -> Vec<(f64, f64)> {
    let lo = -problem.vehicle.overall_length() - 10.0;
    let hi = problem.road.length() + problem.vehicle.overall_length() + 10.0;
    problem
        .obstacles
        .iter()
        .map(|ob| {
            Corridor::build(
                &problem.road,
                std::slice::from_ref(ob),
                (lo, hi),
                problem.margin,
                problem.point_spacing(),
                problem.obstacle_model,
            )
            .obstacles
            .first()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |o| (o.s_min, o.s_max))
        })
        .collect()
}

/// Obstacles known at station `s`: those with some part within `reveal` m ahead and not
/// behind the vehicle's reach (its overall length behind unit 1's axle).
fn known_at(extents: &[(f64, f64)], s: f64, reveal: Option<f64>, reach: f64) -> Vec<usize> {
    (0..extents.len())
        .filter(|&j| match reveal {
            None => true,
            Some(r) => extents[j].0 <= s + r && extents[j].1 >= s - reach,
        })
        .collect()
}

/// The plan being driven: its first sample index on the road's grid, its rows and the
/// station up to which the independent check has proved them.
struct Used {
    start: usize,
    plan: Plan,
    verified_to: f64,
}

impl Used {
    /// Intervals the plan has.
    fn intervals(&self) -> usize {
        self.plan.samples.len().saturating_sub(1)
    }
}

/// Drives the problem's road in closed loop (see the module documentation). Errors are
/// bad settings or a planner that cannot be built; a drive that cannot go on (no usable
/// plan, the truth leaving the road's frame) ends early with [`Drive::stopped`] set.
pub fn drive(problem: &Problem, settings: &DriveSettings) -> Result<Drive> {
    settings.validate(problem, "drive.")?;
    let truth_vehicle: Vehicle = settings
        .mismatch
        .apply(&problem.vehicle, "drive.mismatch")?;
    let mut lp = Loop::new(problem, settings, &truth_vehicle)?;
    let mut idx = 0;
    let mut stopped = None;
    while idx < problem.n {
        match lp.cycle(idx) {
            Ok(next) => idx = next,
            Err(why) => {
                stopped = Some(why);
                break;
            }
        }
    }
    Ok(lp.finish(idx, stopped, truth_vehicle))
}

/// The state of a drive between cycles.
struct Loop<'a> {
    problem: &'a Problem,
    settings: &'a DriveSettings,
    planner: Planner,
    /// The planner's settings after the start.
    on_the_move: PlannerSettings,
    /// Station extent of each obstacle, for revealing them.
    extents: Vec<(f64, f64)>,
    truth: Truth,
    frame: RoadFrame<'a>,
    noise: PoseNoise,
    /// The driven motion so far, one row per sample.
    rows: Vec<PlanSample>,
    cycles: Vec<Cycle>,
    used: Option<Used>,
    /// The obstacles the planner was last given.
    known: Option<Vec<usize>>,
    /// The input applied on the interval the next cycle starts on.
    kappa: f64,
}

impl<'a> Loop<'a> {
    fn new(problem: &'a Problem, settings: &'a DriveSettings, truth: &Vehicle) -> Result<Self> {
        // The start (cycle 0, the vehicle still standing) is planned to convergence with no
        // deadline; the cycles on the move then get the deadline and RTI.
        let on_the_move = PlannerSettings {
            window: settings.window,
            rti: settings.rti,
            verify_ahead: Some(settings.proved_ahead(problem.ds)),
            sqp: crate::sqp::Settings {
                max_time: settings.max_time,
                ..Default::default()
            },
            ..Default::default()
        };
        let start = PlannerSettings {
            rti: false,
            verify_ahead: None,
            sqp: crate::sqp::Settings::default(),
            ..on_the_move.clone()
        };
        // Checked here, so that switching to them after the start cannot fail.
        on_the_move.validate()?;
        let line = &problem.road.line;
        Ok(Loop {
            planner: Planner::new(problem.clone(), start)?,
            on_the_move,
            extents: obstacle_extents(problem),
            truth: Truth::at_station(line, truth, problem.s0, &problem.z0)?,
            frame: RoadFrame::with_hint(line, problem.s0),
            noise: PoseNoise::new(settings.noise, settings.seed),
            rows: Vec::with_capacity(problem.n + 1),
            cycles: Vec::new(),
            used: None,
            known: None,
            kappa: problem.kappa0,
            problem,
            settings,
        })
    }

    /// One cycle at sample `idx`: measure, plan, drive. Returns the sample the next cycle
    /// starts at, or why the drive cannot go on.
    fn cycle(&mut self, idx: usize) -> std::result::Result<usize, String> {
        let s = self.problem.s(idx);
        let st = self.truth.state();
        let (mx, my, headings) = self.noise.measure(st.x, st.y, self.truth.headings());
        let measured = self.frame.state_from_pose(mx, my, &headings).map_err(|e| {
            format!("s = {s:.2} m: the measured pose has no road-aligned state: {e}")
        })?;
        self.plan(idx, measured.s, &measured.state)?;
        self.drive_step(idx)
    }

    /// Plans the cycle at sample `idx` from the measured state (at its foot point
    /// `measured_s`) and records it; the plan becomes the used one when it is usable.
    fn plan(
        &mut self,
        idx: usize,
        measured_s: f64,
        measured: &State,
    ) -> std::result::Result<(), String> {
        let (problem, settings) = (self.problem, self.settings);
        let s = problem.s(idx);
        let nz = problem.vehicle.state_dim();
        let started = Instant::now();
        let reach = problem.vehicle.overall_length();
        let now_known = known_at(&self.extents, s, settings.reveal, reach);
        let mut error = None;
        if self.known.as_ref() != Some(&now_known) {
            let obstacles: Vec<Obstacle> = now_known
                .iter()
                .map(|&j| problem.obstacles[j].clone())
                .collect();
            if let Err(e) = self.planner.set_obstacles(obstacles) {
                error = Some(e.to_string());
            }
            self.known = Some(now_known.clone());
        }
        let outcome = match error {
            Some(_) => None,
            None => self
                .planner
                .replan(s, &measured[..nz], self.kappa)
                .map_err(|e| error = Some(e.to_string()))
                .ok(),
        };
        let usable = outcome.as_ref().is_some_and(|o| {
            o.verified
                && matches!(
                    o.status,
                    PlanStatus::Optimal | PlanStatus::TimeLimit | PlanStatus::MaxIterations
                )
        });
        let mut kept_check_s = 0.0;
        match outcome.as_ref().filter(|_| usable) {
            Some(o) => {
                self.used = Some(Used {
                    start: idx,
                    verified_to: o.check.checked_until.unwrap_or(f64::INFINITY),
                    plan: o.plan.clone(),
                });
            }
            None => kept_check_s = self.prove_kept(idx),
        }
        let solve_time_s = started.elapsed().as_secs_f64();
        let late = idx > 0 && settings.max_time.is_some_and(|t| solve_time_s > t);
        if idx == 0 {
            self.planner
                .set_settings(self.on_the_move.clone())
                .map_err(|e| e.to_string())?;
        }
        self.cycles.push(Cycle {
            index: self.cycles.len(),
            s,
            measured: *measured,
            measured_s,
            solve_time_s,
            sqp_time_s: outcome.as_ref().map_or(0.0, |o| o.solution.solve_time_s),
            check_time_s: outcome.as_ref().map_or(0.0, |o| o.verify_time_s) + kept_check_s,
            sqp_iterations: outcome.as_ref().map_or(0, |o| o.solution.iterations),
            qp_iterations: outcome.as_ref().map_or(0, |o| o.solution.qp_iterations),
            status: outcome.as_ref().map(|o| o.status),
            error,
            verified: outcome.as_ref().is_some_and(|o| o.verified),
            used: usable,
            deadline_miss: !usable || late,
            known_obstacles: now_known.len(),
        });
        Ok(())
    }

    /// Intervals the cycle at sample `idx` drives: one step, or the rest of the road on the
    /// last cycle (after it fewer than two intervals would be left to plan).
    fn intervals_from(&self, idx: usize) -> usize {
        let step = self.settings.step_intervals(self.problem.ds);
        let remaining = self.problem.n - idx;
        if remaining <= step + 1 {
            remaining
        } else {
            step
        }
    }

    /// Proves the stretch the kept plan drives next (from sample `idx`) when its check did
    /// not reach that far; a stretch that fails or that the plan does not reach leaves it
    /// proved only as far as before, and the drive stops there. Returns the time it took, s.
    fn prove_kept(&mut self, idx: usize) -> f64 {
        let count = self.intervals_from(idx);
        let (from, to) = (self.problem.s(idx), self.problem.s(idx + count));
        let Some(used) = self.used.as_mut() else {
            return 0.0;
        };
        if used.verified_to >= to - 1e-9 {
            return 0.0;
        }
        let started = Instant::now();
        let known = self.planner.problem();
        if let Some(rep) = crate::planner::check_stretch(known, &used.plan, from, to) {
            if rep.ok {
                used.verified_to = to;
            }
        }
        started.elapsed().as_secs_f64()
    }

    /// Drives the truth from sample `idx` with the used plan's inputs for one step (the rest
    /// of the road on the last cycle). Returns the sample it reached.
    fn drive_step(&mut self, idx: usize) -> std::result::Result<usize, String> {
        let problem = self.problem;
        let line = &problem.road.line;
        let s = problem.s(idx);
        let count = self.intervals_from(idx);
        let Some(plan) = self.used.as_ref() else {
            return Err(format!("s = {s:.2} m: no usable plan yet"));
        };
        let offset = idx - plan.start;
        if plan.intervals() < offset + count {
            return Err(format!(
                "s = {s:.2} m: the last usable plan (from s = {:.2} m) ends before the next cycle",
                problem.s(plan.start)
            ));
        }
        if plan.verified_to < problem.s(idx + count) - 1e-9 {
            return Err(format!(
                "s = {s:.2} m: the last usable plan (from s = {:.2} m) fails the independent check on its next stretch (proved up to s = {:.2} m)",
                problem.s(plan.start),
                plan.verified_to
            ));
        }
        for i in 0..count {
            let k = plan.plan.samples[offset + i].kappa;
            self.rows
                .push(self.truth.sample(line, problem.s(idx + i), k));
            self.truth
                .drive_to(line, k, problem.s(idx + i + 1))
                .map_err(|e| e.to_string())?;
        }
        // The last row repeats the last input.
        self.kappa = plan.plan.samples[offset + count].kappa;
        Ok(idx + count)
    }

    /// The drive: the last row (where the truth stands at sample `idx`, unless the drive
    /// stopped inside a step) appended.
    fn finish(mut self, idx: usize, stopped: Option<String>, truth_vehicle: Vehicle) -> Drive {
        let problem = self.problem;
        let last_kappa = self.rows.last().map_or(problem.kappa0, |r| r.kappa);
        if stopped.is_none() || self.rows.len() == idx {
            let line = &problem.road.line;
            self.rows
                .push(self.truth.sample(line, problem.s(idx), last_kappa));
        }
        let mut truth_problem = problem.clone();
        truth_problem.vehicle = truth_vehicle;
        Drive {
            truth_problem,
            driven: Plan {
                ds: problem.ds,
                samples: self.rows,
            },
            cycles: self.cycles,
            stopped,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::builtin;
    use crate::verify;

    /// A plan that drives straight on: it leaves the U-turn's road where the curve begins.
    fn straight_on(problem: &Problem) -> Plan {
        let line = &problem.road.line;
        let kappas = vec![0.0; problem.n];
        let states = problem
            .model()
            .rollout(line, problem.s0, problem.ds, &problem.z0, &kappas);
        Plan::new(
            line,
            &problem.vehicle,
            problem.s0,
            problem.ds,
            &kappas,
            &states,
        )
    }

    #[test]
    fn a_kept_plan_is_driven_only_as_far_as_its_stretches_pass_the_check() {
        let mut sc = builtin("paper-uturn").unwrap();
        sc.planner.ds = 0.2;
        let problem = sc.problem().unwrap();
        let settings = DriveSettings::default();
        let plan = straight_on(&problem);
        let whole = verify::check(&problem.road, &problem.vehicle, &[], &plan);
        let first = whole
            .failures
            .first()
            .expect("driving straight leaves the road");
        let mut lp = Loop::new(&problem, &settings, &problem.vehicle).unwrap();
        lp.used = Some(Used {
            start: 0,
            plan,
            verified_to: problem.s0,
        });
        let mut idx = 0;
        let stop = loop {
            lp.prove_kept(idx);
            match lp.drive_step(idx) {
                Ok(next) => {
                    assert!(
                        problem.s(next) < first.s,
                        "drove to s = {} past the first failure at s = {} ({})",
                        problem.s(next),
                        first.s,
                        first.constraint
                    );
                    idx = next;
                }
                Err(why) => break why,
            }
        };
        assert!(stop.contains("fails the independent check"), "{stop}");
        let to = problem.s(idx + lp.intervals_from(idx));
        assert!(
            problem.s(idx) <= first.s + 1e-9 && first.s <= to + 1e-9,
            "stopped at s = {} .. {to}, the first failure is at s = {}",
            problem.s(idx),
            first.s
        );
    }
}
