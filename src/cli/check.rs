//! `tractrix check SCENARIO PLAN.csv`.

use super::ScenarioArgs;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use tractrix::output::read_path_csv;
use tractrix::verify;

#[derive(Args, Clone, Debug)]
pub struct CheckArgs {
    /// `SCENARIO.toml PLAN.csv`, or just `PLAN.csv` with `--builtin`.
    #[arg(num_args = 1..=2, required = true)]
    pub files: Vec<PathBuf>,
    /// A built-in scenario instead of a file.
    #[arg(long)]
    pub builtin: Option<String>,
}

pub fn run(args: &CheckArgs) -> Result<i32> {
    let (scenario_file, plan_file) = match (args.files.as_slice(), &args.builtin) {
        ([plan], Some(_)) => (None, plan.clone()),
        ([sc, plan], None) => (Some(sc.clone()), plan.clone()),
        (_, Some(_)) => bail!("with --builtin give only the plan file"),
        (_, None) => bail!("give the scenario file and the plan file (or --builtin NAME PLAN.csv)"),
    };
    let sargs = ScenarioArgs {
        scenario: scenario_file,
        builtin: args.builtin.clone(),
        ..Default::default()
    };
    let (name, scenario) = sargs.load()?;
    let plan_path = plan_file;
    let problem = scenario.problem()?;
    let text = std::fs::read_to_string(&plan_path)
        .with_context(|| format!("cannot read {}", plan_path.display()))?;
    let plan = read_path_csv(&text, &plan_path.display().to_string())?;
    let rep = verify::check(&problem.road, &problem.vehicle, &problem.obstacles, &plan);
    println!(
        "{name}: {} rows; re-integration error {:.2e} m, {:.2e} rad",
        plan.samples.len(),
        rep.max_position_error,
        rep.max_heading_error
    );
    if rep.ok {
        println!("OK: kinematics, road edges, obstacles, curvature and rate limits all hold");
        Ok(0)
    } else {
        for line in rep.summary() {
            println!("FAIL: {line}");
        }
        Ok(1)
    }
}
