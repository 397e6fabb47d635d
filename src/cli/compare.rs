//! `tractrix compare`: all objectives on one scenario, side by side.

use super::{write, ScenarioArgs, EXIT_NOT_OPTIMAL};
use anyhow::{anyhow, bail, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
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
            bail!("--k: must lie in [0, 1], got {k}");
        }
    }
    if let Some(ds) = ds {
        if !ds.is_finite() || ds <= 0.0 {
            bail!("--ds: must be a positive distance in metres, got {ds}");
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

/// A progress bar over `n` runs on stderr (hidden when quiet or not a terminal).
pub fn progress(n: usize, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(n as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} plans, eta {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb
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
    write(&dir.join("path.csv"), &path_csv(&o.plan))?;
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
    let pb = progress(problems.len(), args.quiet);
    let runs = compare(problems, &Settings::default(), args.jobs, &|r| {
        pb.inc(1);
        pb.set_message(format!(
            "{} {} ({:.1} s)",
            r.objective.alias(),
            r.outcome.status,
            r.outcome.solution.solve_time_s
        ));
    })?;
    pb.finish_and_clear();
    let dir = &args.out;
    for r in &runs {
        let mut sc = scenario.clone();
        sc.planner.objective = r.objective.alias().to_string();
        sc.planner.k = r.problem.k;
        let made = super::plan::provenance(&sargs, &sc, tractrix::qp::QpChoice::default())?;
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
    let all_ok = runs
        .iter()
        .all(|r| r.outcome.status == "optimal" && r.outcome.verified);
    Ok(if all_ok { 0 } else { EXIT_NOT_OPTIMAL })
}
