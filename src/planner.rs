//! The on-board planner: a [`Problem`] for the whole road, its [`PlannerSettings`], and the
//! workspace kept between plans (OpEn's problem / workspace / optimizer split). [`Planner::plan`]
//! plans the whole road; [`Planner::replan`] plans a window ahead of a measured state,
//! warm-started from the last plan shifted by the distance travelled (DESIGN "Receding
//! horizon").

use crate::error::{short, Error, Result};
use crate::ocp::{Obstacle, Problem};
use crate::pipeline::{self, Checked, Outcome};
use crate::plan::Plan;
use crate::qp::{IpmSettings, QpBackend, QpChoice};
use crate::sqp::{self, clamp_step, Settings, Start, Workspace};
use crate::verify::{self, CheckReport, CheckScope};
use std::time::Instant;

/// How the planner plans.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// The SQP's settings; `max_time` is the deadline of every plan and replan
    /// (DESIGN "Bounded time").
    pub sqp: Settings,
    /// The QP backend.
    pub qp: QpChoice,
    /// The interior-point method's settings (with [`QpChoice::Riccati`]): by default
    /// [`IpmSettings::replanning`], without centrality correctors.
    pub ipm: IpmSettings,
    /// Length of the window a replan plans, m (cut at the road's end).
    pub window: f64,
    /// Real-time iteration: a replan that has a previous plan takes one SQP iteration from
    /// it, shifted, instead of iterating to convergence. Its outcome is
    /// [`PlanStatus::MaxIterations`](crate::pipeline::PlanStatus::MaxIterations) unless that
    /// iteration converged, and is verified like every plan: use it when
    /// [`Checked::verified`].
    pub rti: bool,
    /// Length of a replan's window the independent check proves, m from the window's start:
    /// the stretch driven before the next replan (a closed loop at a 2 m step needs a few
    /// metres of a 60 m window; the check of the rest costs as much as the SQP). `None`:
    /// the whole window. [`Planner::plan`] always checks the whole road. A plan kept for
    /// longer than this must have its next stretch checked before it is driven
    /// ([`check_stretch`]).
    pub verify_ahead: Option<f64>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            sqp: Settings::default(),
            qp: QpChoice::default(),
            ipm: IpmSettings::replanning(),
            window: 60.0,
            rti: false,
            verify_ahead: None,
        }
    }
}

impl PlannerSettings {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let distance = |field: &str, d: f64| {
            if d.is_finite() && d > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    field,
                    format!("must be a positive finite distance, got {}", short(d)),
                ))
            }
        };
        distance("settings.window", self.window)?;
        self.ipm.validate("settings.ipm")?;
        if let Some(d) = self.verify_ahead {
            distance("settings.verify_ahead", d)?;
        }
        if let Some(t) = self.sqp.max_time {
            if !t.is_finite() || t <= 0.0 {
                return Err(Error::invalid(
                    "settings.sqp.max_time",
                    format!(
                        "must be a positive finite time in seconds, got {}",
                        short(t)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The curvature plan of the last solve, to warm-start the next one.
#[derive(Debug, Clone)]
struct LastPlan {
    s0: f64,
    kappas: Vec<f64>,
}

/// A planner for one road and vehicle that plans again and again (see the [crate] example).
pub struct Planner {
    problem: Problem,
    settings: PlannerSettings,
    backend: Box<dyn QpBackend + Send>,
    work: Workspace,
    last: Option<LastPlan>,
}

impl Planner {
    /// A planner of `problem` (the whole road, from its start state) with `settings`.
    pub fn new(problem: Problem, settings: PlannerSettings) -> Result<Planner> {
        settings.validate()?;
        let backend = settings.qp.backend_with(&settings.ipm);
        Ok(Planner {
            problem,
            settings,
            backend,
            work: Workspace::new(),
            last: None,
        })
    }

    /// The whole-road problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// Replaces the settings (validated; an error keeps the old ones): the workspace and the
    /// last plan, the next warm start, stay. A closed loop plans its start without a
    /// deadline, then sets one for the cycles on the move.
    pub fn set_settings(&mut self, settings: PlannerSettings) -> Result<()> {
        settings.validate()?;
        if settings.qp != self.settings.qp || settings.ipm != self.settings.ipm {
            self.backend = settings.qp.backend_with(&settings.ipm);
        }
        self.settings = settings;
        Ok(())
    }

    /// Replaces the obstacles the planner knows of (those revealed so far); each is checked
    /// as [`Problem::builder`] checks obstacles, and an error leaves the known ones as they
    /// were.
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<()> {
        let p = &self.problem;
        let mut builder = Problem::builder(p.road.clone(), p.vehicle.clone())
            .ds(p.ds)
            .require_fit(false);
        for ob in &obstacles {
            builder = builder.obstacle(ob.clone());
        }
        builder.build()?;
        self.problem.obstacles = obstacles;
        Ok(())
    }

    /// Plans the whole problem from its start state, cold, and measures the plan.
    pub fn plan(&mut self) -> Outcome {
        let problem = self.problem.clone();
        let settings = self.settings.sqp.clone();
        self.solve(&problem, Start::Cold, &settings, false, None)
            .measured(&problem)
    }

    /// The problem a [`Planner::replan`] from station `s` solves: the window of
    /// `settings.window` metres (at most to the road's end) from the state `state =
    /// (e_y, e_psi, beta_1, ..)` with `kappa` the curvature applied on the first interval.
    /// Errors name the value that is out of range, and say when fewer than two intervals of
    /// the road remain.
    pub fn window(&self, s: f64, state: &[f64], kappa: f64) -> Result<Problem> {
        let p = &self.problem;
        let remaining = p.road.length() - s;
        if remaining < 2.0 * p.ds && s.is_finite() {
            return Err(Error::invalid(
                "planner.start",
                format!(
                    "s = {} m leaves {} m of road, less than two intervals of {} m: the road ends here",
                    short(s),
                    short(remaining.max(0.0)),
                    short(p.ds)
                ),
            ));
        }
        let mut window = Problem::builder(p.road.clone(), p.vehicle.clone())
            .objective(p.objective)
            .k(p.k)
            .ds(p.ds)
            .margin(p.margin)
            .obstacle_model(p.obstacle_model)
            .start(s)
            .horizon(self.settings.window.min(remaining))
            .initial_state(state)
            .initial_kappa(kappa)
            .require_fit(false)
            .build()?;
        // Checked when they were set.
        window.obstacles = p.obstacles.clone();
        Ok(window)
    }

    /// Plans the window from station `s` (see [`Planner::window`]), warm-started from the
    /// last plan shifted to `s`; with [`PlannerSettings::rti`] one SQP iteration from it.
    /// The plan is checked independently (use it when [`Checked::verified`]; over the first
    /// [`PlannerSettings::verify_ahead`] metres when that is set) but not measured: the
    /// swept areas cost as much as the check and are not needed on board
    /// ([`Checked::measured`] adds them).
    pub fn replan(&mut self, s: f64, state: &[f64], kappa: f64) -> Result<Checked> {
        let window = self.window(s, state, kappa)?;
        let settings = self.settings.sqp.clone();
        let until = self.settings.verify_ahead.map(|d| s + d);
        Ok(match &self.last {
            Some(last) => {
                let shifted = Start::From(shift(last, &window));
                self.solve(&window, shifted, &settings, self.settings.rti, until)
            }
            None => self.solve(&window, Start::Cold, &settings, false, until),
        })
    }

    /// Solves `problem` in the planner's buffers (one SQP iteration when `rti`), checks it
    /// up to the station `until` and remembers its plan.
    fn solve(
        &mut self,
        problem: &Problem,
        start: Start,
        settings: &Settings,
        rti: bool,
        until: Option<f64>,
    ) -> Checked {
        let outcome = if rti {
            // One real-time iteration is verified as it is: the elastic re-solve of an
            // undecided run would be a full solve.
            let settings = &Settings {
                max_iterations: 1,
                ..pipeline::reserving_the_check(problem, settings, until)
            };
            let started = Instant::now();
            let solution = sqp::solve_in(
                problem,
                settings,
                self.backend.as_mut(),
                &mut self.work,
                start,
                started,
                &mut |_| {},
            );
            let scope = CheckScope {
                until,
                deadline: settings.deadline(started),
            };
            pipeline::check_scoped(problem, solution, scope)
        } else {
            pipeline::check_in(
                problem,
                settings,
                self.backend.as_mut(),
                &mut self.work,
                start,
                until,
                &mut |_| {},
            )
        };
        self.last = Some(LastPlan {
            s0: problem.s0,
            kappas: outcome.solution.kappas.clone(),
        });
        outcome
    }
}

/// The independent check of the stretch `[from, to]` of a plan that was verified only up to
/// `from` (a replan's [`PlannerSettings::verify_ahead`]): its rows from the last at or
/// before `from` to the first at or past `to`, against `problem`'s road, vehicle and
/// obstacles. A closed loop that keeps a plan because its new one is not usable checks the
/// kept plan's next stretch with it before driving it. `None` when the plan has no rows
/// over the stretch (it ends before `from`, or the stretch is empty).
pub fn check_stretch(problem: &Problem, plan: &Plan, from: f64, to: f64) -> Option<CheckReport> {
    let samples = &plan.samples;
    let first = samples
        .iter()
        .rposition(|r| r.s <= from + STATION_TOLERANCE)?;
    let last = samples
        .iter()
        .position(|r| r.s >= to - STATION_TOLERANCE)
        .unwrap_or(samples.len() - 1);
    if last <= first {
        return None;
    }
    let stretch = Plan {
        ds: plan.ds,
        samples: samples[first..=last].to_vec(),
    };
    Some(verify::check(
        &problem.road,
        &problem.vehicle,
        &problem.obstacles,
        &stretch,
    ))
}

/// Stations closer than this are the same row, m.
const STATION_TOLERANCE: f64 = 1e-9;

/// The last plan's curvatures at the stations of `window` (held constant on their
/// intervals), continued past its end by the road's curvature, with the window's fixed first
/// input and within the curvature and rate limits.
fn shift(last: &LastPlan, window: &Problem) -> Vec<f64> {
    let v = &window.vehicle;
    let rate = v.max_curvature_rate * window.ds;
    let mut out = Vec::with_capacity(window.n);
    out.push(window.kappa0);
    for i in 1..window.n {
        let s = window.s(i);
        let j = ((s - last.s0) / window.ds + 1e-9).floor();
        let target = if j >= 0.0 && (j as usize) < last.kappas.len() {
            last.kappas[j as usize]
        } else {
            window.road.line.kappa(s + 0.5 * window.ds)
        };
        out.push(clamp_step(target, out[i - 1], rate, v.max_curvature));
    }
    out
}
