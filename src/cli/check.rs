//! `tractrix check SCENARIO PLAN.csv`.

use super::drive::{DRIVEN_FILE, TRUTH_SCENARIO_FILE};
use super::plan::{PLAN_FILE, RESOLVED_SCENARIO_FILE, SCENARIO_FILE, VIOLATING_PLAN_FILE};
use super::ScenarioArgs;
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use tractrix::scenario::check_plan_text;

#[derive(Args, Clone, Debug)]
pub struct CheckArgs {
    /// `SCENARIO.toml PLAN.csv`, or just `PLAN.csv` with `--builtin`, or the output
    /// directory of `tractrix plan` (its scenario.resolved.toml or scenario.toml and its
    /// path.csv or violating_path.csv) or of `tractrix drive` (its truth.toml and
    /// driven.csv).
    #[arg(num_args = 1..=2, required = true)]
    pub files: Vec<PathBuf>,
    /// A built-in scenario instead of a file.
    #[arg(long)]
    pub builtin: Option<String>,
    /// Print the full report (every failure with s, body and amount) as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Prints a line; a closed stdout is not an error worth a panic.
fn say(line: &str) {
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// The scenario and plan files of a plan directory: the resolved scenario when there is one
/// (a map source, checked without the map), the valid plan before the violating one; for
/// the directory of `tractrix drive`, the driven motion with the truth vehicle.
fn plan_directory(dir: &Path) -> Result<(PathBuf, PathBuf)> {
    let first = |names: &[&str]| names.iter().map(|n| dir.join(n)).find(|p| p.is_file());
    if let (Some(sc), Some(plan)) = (first(&[TRUTH_SCENARIO_FILE]), first(&[DRIVEN_FILE])) {
        return Ok((sc, plan));
    }
    let scenario = first(&[RESOLVED_SCENARIO_FILE, SCENARIO_FILE]).ok_or_else(|| {
        anyhow!(
            "{}: no {SCENARIO_FILE} in this directory (written by `tractrix plan --out DIR`)",
            dir.display()
        )
    })?;
    let plan = first(&[PLAN_FILE, VIOLATING_PLAN_FILE]).ok_or_else(|| {
        anyhow!(
            "{}: no {PLAN_FILE} or {VIOLATING_PLAN_FILE} in this directory",
            dir.display()
        )
    })?;
    Ok((scenario, plan))
}

pub fn run(args: &CheckArgs) -> Result<i32> {
    let (scenario_file, plan_file) = match (args.files.as_slice(), &args.builtin) {
        ([dir], None) if dir.is_dir() => {
            let (sc, plan) = plan_directory(dir)?;
            (Some(sc), plan)
        }
        ([plan], Some(_)) => (None, plan.clone()),
        ([sc, plan], None) => (Some(sc.clone()), plan.clone()),
        (_, Some(_)) => bail!("with --builtin give only the plan file"),
        (_, None) => bail!(
            "give the scenario file and the plan file (or --builtin NAME PLAN.csv, or a plan directory)"
        ),
    };
    let sargs = ScenarioArgs {
        scenario: scenario_file,
        builtin: args.builtin.clone(),
        ..Default::default()
    };
    let (name, _, problem) = sargs.problem()?;
    let text = std::fs::read_to_string(&plan_file)
        .with_context(|| format!("cannot read {}", plan_file.display()))?;
    let (plan, rep) = check_plan_text(&problem, &text, &plan_file.display().to_string())?;
    if args.json {
        let text = serde_json::to_string_pretty(&rep).context("cannot serialise the report")?;
        say(&text);
    } else {
        say(&format!(
            "{name}: {} rows, {} poses tested; re-integration error {:.2e} m, {:.2e} rad; min clearance {:.3} m (proved >= {:.3} m)",
            plan.samples.len(),
            rep.instants,
            rep.max_position_error,
            rep.max_heading_error,
            rep.min_clearance,
            rep.min_clearance_proved
        ));
        if rep.ok {
            say("OK: kinematics, road edges, obstacles, curvature and rate limits all hold");
        } else {
            for line in rep.summary() {
                say(&format!("FAIL: {line}"));
            }
        }
    }
    Ok(if rep.ok { 0 } else { 1 })
}
