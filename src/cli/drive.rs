//! `tractrix drive`: the closed loop of DESIGN "Receding horizon".

use super::plan::{provenance, write_scenarios};
use super::{write, ScenarioArgs, EXIT_NOT_OPTIMAL};
use anyhow::{Context, Result};
use clap::Args;
use std::io::Write as _;
use std::path::PathBuf;
use tractrix::drive::{cycles_csv, drive, DriveReport, DriveSettings, Mismatch};
use tractrix::figures::{cycles_figure, plan_figure_with, PlanFigureOptions};
use tractrix::output::path_csv;
use tractrix::qp::QpChoice;

/// The driven motion.
pub const DRIVEN_FILE: &str = "driven.csv";
/// One row per cycle.
pub const CYCLES_FILE: &str = "cycles.csv";
/// The scenario with the truth vehicle: `tractrix check DIR/truth.toml DIR/driven.csv`.
pub const TRUTH_SCENARIO_FILE: &str = "truth.toml";

#[derive(Args, Clone, Debug)]
pub struct DriveArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Planning window ahead of the vehicle's station, m.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub window: f64,
    /// Reference arc length driven per cycle, m (a whole number of --ds).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub step: f64,
    /// Measurement noise: standard deviation of the measured position, m (each heading: a
    /// tenth of it, in rad).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub noise: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// The truth vehicle's parameters differ from the planner's: name=+delta,name=-delta,...
    /// (m; wheelbase, front_overhang, rear_overhang, width, hitch_offset, trailer_length,
    /// trailer_rear_overhang).
    #[arg(long, allow_hyphen_values = true)]
    pub mismatch: Option<String>,
    /// Obstacles become known when some part of them is within this many metres ahead
    /// (default: all known from the start).
    #[arg(long, allow_negative_numbers = true)]
    pub reveal: Option<f64>,
    /// Real-time iteration: one SQP iteration per cycle from the shifted solution.
    #[arg(long)]
    pub rti: bool,
    /// A plan on the move is used when the independent check proves it this many metres
    /// ahead (default: the stretch the cycle drives, --step and one interval; the window's
    /// length: the whole window). Longer costs check time and keeps a longer fallback for
    /// cycles whose new plan is not usable; a kept plan's next stretch is checked before it
    /// is driven.
    #[arg(long, allow_negative_numbers = true)]
    pub verify_ahead: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Print only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A distance or time for messages: plain, or scientific when huge (`--window 1e308`).
fn num(x: f64) -> String {
    if x.abs() < 1e6 {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

/// Prints a line; a closed stdout is not an error worth a panic.
fn say(line: &str) {
    let _ = writeln!(std::io::stdout(), "{line}");
}

impl DriveArgs {
    /// The drive settings of the flags.
    pub fn settings(&self) -> Result<DriveSettings> {
        let mismatch = match &self.mismatch {
            Some(text) => Mismatch::parse(text, "--mismatch")?,
            None => Mismatch::default(),
        };
        Ok(DriveSettings {
            window: self.window,
            step: self.step,
            noise: self.noise,
            seed: self.seed,
            reveal: self.reveal,
            rti: self.rti,
            max_time: self.scenario.max_time,
            mismatch,
            verify_ahead: self.verify_ahead,
        })
    }
}

pub fn run(args: &DriveArgs) -> Result<i32> {
    let (name, scenario, problem) = args.scenario.problem()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let settings = args.settings()?;
    settings.validate(&problem, "--")?;
    // The truth vehicle is validated here too, so that its error names the flag.
    let truth_vehicle = settings.mismatch.apply(&problem.vehicle, "--mismatch")?;
    let driven = drive(&problem, &settings)?;
    let dir = &args.out;
    write_scenarios(dir, &name, &scenario)?;
    let mut truth_scenario = if scenario.is_map_source() {
        scenario.resolved()?
    } else {
        scenario.with_absolute_paths()
    };
    truth_scenario.vehicle = (&truth_vehicle).into();
    truth_scenario.name = Some(format!("{name} (truth vehicle)"));
    write(&dir.join(TRUTH_SCENARIO_FILE), &truth_scenario.to_toml())?;
    write(&dir.join(CYCLES_FILE), &cycles_csv(&driven))?;
    write(&dir.join(DRIVEN_FILE), &path_csv(&driven.driven))?;
    let mark = |ok: bool| {
        if ok {
            ""
        } else {
            " — NOT on the road / clear"
        }
    };
    let outcome = driven.outcome();
    if outcome.is_none() {
        for stale in ["report.json", "plan.svg"] {
            let path = dir.join(stale);
            if path.exists() {
                std::fs::remove_file(&path)
                    .with_context(|| format!("cannot remove the stale {}", path.display()))?;
            }
        }
    }
    if let Some(outcome) = &outcome {
        let report =
            DriveReport::new(&name, &driven, outcome, &settings).with_provenance(provenance(
                &args.scenario,
                &scenario,
                QpChoice::default(),
                driven.truth_problem.obstacle_model,
            )?);
        write(&dir.join("report.json"), &report.to_json())?;
        let [what, _] = tractrix::figures::plan_subtitles(&driven.truth_problem, outcome);
        let what = what.split(": status").next().unwrap_or(&what).to_string();
        let m = &outcome.metrics;
        let figure = PlanFigureOptions {
            subtitles: vec![
                format!(
                    "{what}; window {} m, step {} m, noise {} m, mismatch {}, reveal {}{}",
                    num(settings.window),
                    num(settings.step),
                    settings.noise,
                    if settings.mismatch.is_empty() {
                        "none".to_string()
                    } else {
                        settings.mismatch.to_string()
                    },
                    settings
                        .reveal
                        .map_or("all".to_string(), |r| format!("{} m", num(r))),
                    if settings.rti { ", RTI" } else { "" }
                ),
                format!(
                    "driven (truth vehicle): check {}, max left {:.2} m, max right {:.2} m, min clearance {:.3} m",
                    if outcome.checked.verified { "passed" } else { "FAILED" },
                    m.max_left,
                    m.max_right,
                    outcome.checked.check.min_clearance
                ),
            ],
            ..Default::default()
        };
        write(
            &dir.join("plan.svg"),
            &plan_figure_with(
                &format!(
                    "{name}: driven swept path{}",
                    mark(outcome.checked.verified)
                ),
                &driven.truth_problem,
                outcome,
                &figure,
            )
            .to_svg(),
        )?;
    }
    write(
        &dir.join("cycles.svg"),
        &cycles_figure(
            &format!("{name}: receding-horizon cycles"),
            &driven,
            settings.step,
            settings.max_time,
        )
        .to_svg(),
    )?;
    if !args.quiet {
        let times = if driven.cycles.len() > 1 {
            format!(
                "cycle time median {:.2} ms, p99 {:.2} ms, max {:.2} ms",
                1e3 * driven.cycle_time_median(),
                1e3 * driven.cycle_time_p99(),
                1e3 * driven.cycle_time_max()
            )
        } else {
            "no cycle on the move (one cycle drove the whole road)".to_string()
        };
        say(&format!(
            "{name}: {} cycles, window {} m, step {} m, ds {} m; start {:.1} ms, {times}; {} deadline misses",
            driven.cycles.len(),
            num(settings.window),
            num(settings.step),
            problem.ds,
            1e3 * driven.start_time(),
            driven.deadline_misses()
        ));
        if let Some(why) = &driven.stopped {
            say(&format!("STOPPED before the road's end: {why}"));
        }
        if let Some(o) = &outcome {
            say(&format!(
                "driven: cost {:.4}, max left {:.2} m, max right {:.2} m, min clearance {:.3} m; check with the truth vehicle {}",
                o.checked.solution.cost,
                o.metrics.max_left,
                o.metrics.max_right,
                o.checked.check.min_clearance,
                if o.checked.verified { "passed" } else { "FAILED" }
            ));
            for line in o.checked.check.summary() {
                say(&format!("  {line}"));
            }
        }
        let figures = if outcome.is_some() {
            "report.json, plan.svg, cycles.svg"
        } else {
            "cycles.svg (too little driven for report.json and plan.svg)"
        };
        say(&format!(
            "wrote {}/{{{DRIVEN_FILE}, {CYCLES_FILE}, {figures}, scenario.toml, {TRUTH_SCENARIO_FILE}}}",
            dir.display()
        ));
    }
    let ok = driven.stopped.is_none() && outcome.as_ref().is_some_and(|o| o.checked.verified);
    Ok(if ok { 0 } else { EXIT_NOT_OPTIMAL })
}
