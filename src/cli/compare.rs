//! `tractrix compare`: all objectives on one scenario, side by side.

use super::{write, ScenarioArgs, EXIT_NOT_OPTIMAL};
use anyhow::{anyhow, bail, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use tractrix::error::short;
use tractrix::evaluation::batch::Progress;
use tractrix::evaluation::compare::TABLE_CSV_HEADER;
use tractrix::evaluation::figure::{comparison_figure, comparison_se_chart};
use tractrix::evaluation::{
    compare, objective_problems, table_csv, table_markdown, ObjectiveRun, TableRow,
};
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::ocp::{Objective, Problem};
use tractrix::output::{path_csv, Provenance, Report};
use tractrix::sqp::Settings;
use tractrix::viewer::{viewer_html, ViewerPlan};

#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Scenario TOML file.
    pub scenario: Option<PathBuf>,
    /// A built-in scenario instead of a file (see `tractrix scenarios list`).
    #[arg(long, conflicts_with = "scenario")]
    pub builtin: Option<String>,
    /// K of weighted-centering (j3), in [0, 1]; default: the scenario's.
    #[arg(long)]
    pub k: Option<f64>,
    /// Sampling distance, m; default: the scenario's.
    #[arg(long)]
    pub ds: Option<f64>,
    /// Run only these objectives (comma-separated names or aliases); default: all five.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Output directory: DIR/j1 .. DIR/j5, DIR/table.md, DIR/table.csv, DIR/comparison.svg.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only errors (no progress bar, no table).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Checks the numeric overrides shared by `compare`, `tune-k` and `report`, naming the flag.
pub fn check_overrides(k: Option<f64>, ds: Option<f64>, jobs: Option<usize>) -> Result<()> {
    if let Some(k) = k {
        if !k.is_finite() || !(0.0..=1.0).contains(&k) {
            bail!("--k: must lie in [0, 1], got {}", short(k));
        }
    }
    if let Some(ds) = ds {
        if !ds.is_finite() || ds <= 0.0 {
            bail!(
                "--ds: must be a positive distance in metres, got {}",
                short(ds)
            );
        }
    }
    if jobs == Some(0) {
        bail!("--jobs: must be at least 1");
    }
    Ok(())
}

/// Parses `--only`.
pub fn parse_objectives(list: &[String]) -> Result<Vec<Objective>> {
    list.iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            Objective::parse(s.trim()).ok_or_else(|| {
                anyhow!(
                    "--only: unknown objective \"{s}\" (known: j1..j5, {})",
                    Objective::ALL.map(|o| o.name()).join(", ")
                )
            })
        })
        .collect()
}

/// A progress bar over a batch of plans on stderr (hidden when quiet or not a terminal) that
/// also shows the SQP iteration of every plan still running, so that a long plan visibly
/// moves.
pub struct BatchBar {
    bar: ProgressBar,
    running: Mutex<BTreeMap<String, usize>>,
}

impl BatchBar {
    /// A bar over `n` plans.
    pub fn new(n: usize, quiet: bool) -> BatchBar {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(n as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} plans, eta {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        };
        BatchBar {
            bar,
            running: Mutex::new(BTreeMap::new()),
        }
    }

    /// Takes one event of the batch; `note` says how a finished plan ended.
    pub fn update<T>(&self, event: Progress<'_, T>, note: impl FnOnce(&T) -> String) {
        let mut running = self.running.lock().unwrap_or_else(|e| e.into_inner());
        let last = match event {
            Progress::Iteration { plan, log } => {
                running.insert(plan.to_string(), log.iteration);
                None
            }
            Progress::Done { plan, result } => {
                running.remove(plan);
                self.bar.inc(1);
                Some(format!("{plan}: {}", note(result)))
            }
        };
        let live: Vec<String> = running
            .iter()
            .map(|(plan, it)| format!("{plan} SQP {it}"))
            .collect();
        let mut msg = last.unwrap_or_default();
        if !live.is_empty() {
            if !msg.is_empty() {
                msg.push_str("; ");
            }
            msg.push_str(&format!("running {}", live.join(", ")));
        }
        if !msg.is_empty() {
            self.bar.set_message(msg);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Writes the outputs of `tractrix plan` for one run into `dir` (the report with what
/// produced it, when given).
pub fn write_plan_outputs(
    dir: &Path,
    name: &str,
    problem: &Problem,
    run: &ObjectiveRun,
    provenance: Option<Provenance>,
) -> Result<()> {
    let o = &run.outcome;
    write(&dir.join("path.csv"), &path_csv(&o.checked.plan))?;
    let mut report = Report::new(name, problem, o);
    report.provenance = provenance;
    write(&dir.join("report.json"), &report.to_json())?;
    write(
        &dir.join("plan.svg"),
        &plan_figure(&format!("{name}: planned swept path"), problem, o).to_svg(),
    )?;
    write(
        &dir.join("profiles.svg"),
        &profiles_figure(&format!("{name}: state profiles"), problem, o).to_svg(),
    )?;
    Ok(())
}

pub fn run(args: &CompareArgs) -> Result<i32> {
    check_overrides(args.k, args.ds, args.jobs)?;
    let objectives = parse_objectives(&args.only)?;
    let sargs = ScenarioArgs {
        scenario: args.scenario.clone(),
        builtin: args.builtin.clone(),
        ds: args.ds,
        ..Default::default()
    };
    let (name, scenario) = sargs.load()?;
    let problems = objective_problems(&scenario, &objectives, args.k)?;
    let bar = BatchBar::new(problems.len(), args.quiet);
    let runs = compare(problems, &Settings::default(), args.jobs, &|event| {
        bar.update(event, |r| {
            format!(
                "{} ({:.1} s)",
                r.outcome.checked.status, r.outcome.checked.solution.solve_time_s
            )
        })
    })?;
    bar.finish();
    let dir = &args.out;
    for r in &runs {
        let mut sc = scenario.clone();
        sc.planner.objective = r.objective.alias().to_string();
        sc.planner.k = r.problem.k;
        let made = super::plan::provenance(
            &sargs,
            &sc,
            tractrix::qp::QpChoice::default(),
            tractrix::ocp::ObstacleModel::default(),
        )?;
        write_plan_outputs(
            &dir.join(r.objective.alias()),
            &name,
            &r.problem,
            r,
            Some(made),
        )?;
    }
    let rows: Vec<TableRow> = runs.iter().map(TableRow::from_run).collect();
    let md = format!(
        "# {name}: objectives compared\n\n{}\nAreas in the road-aligned (s, e) plane (DESIGN \"Metrics\"); solve time is planning only.\n",
        table_markdown(&rows)
    );
    write(&dir.join("table.md"), &md)?;
    write(&dir.join("table.csv"), &table_csv(&rows))?;
    debug_assert!(table_csv(&rows).starts_with(TABLE_CSV_HEADER));
    write(
        &dir.join("comparison.svg"),
        &comparison_figure(&format!("{name}: swept envelopes of the objectives"), &runs).to_svg(),
    )?;
    write(
        &dir.join("comparison_se.svg"),
        &comparison_se_chart(&format!("{name}: swept envelopes along the road"), &runs).to_svg(),
    )?;
    if let Some(first) = runs.first() {
        let plans: Vec<ViewerPlan> = runs
            .iter()
            .map(|r| ViewerPlan::from_outcome(r.objective.alias(), &r.outcome))
            .collect();
        write(
            &dir.join("plan.html"),
            &viewer_html(
                &format!("{name}: objectives compared"),
                "choose the objective above; the slider keeps s",
                &first.problem,
                &plans,
            ),
        )?;
    }
    if !args.quiet {
        print!("{}", table_markdown(&rows));
        println!(
            "wrote {d}/{{{}}}/, {d}/table.md, {d}/table.csv, {d}/comparison.svg, {d}/comparison_se.svg, {d}/plan.html",
            runs.iter().map(|r| r.objective.alias()).collect::<Vec<_>>().join(","),
            d = dir.display()
        );
    }
    let all_ok = runs.iter().all(|r| r.outcome.is_verified_optimum());
    Ok(if all_ok { 0 } else { EXIT_NOT_OPTIMAL })
}
