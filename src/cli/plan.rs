//! `tractrix plan`.

use super::{write, PlanArgs, EXIT_NOT_OPTIMAL};
use anyhow::{Context, Result};
use std::io::Write as _;
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::output::{path_csv, Report};
use tractrix::pipeline;
use tractrix::sqp::Settings;

/// The plan of a verified run.
pub const PLAN_FILE: &str = "path.csv";
/// The least-violation plan of a run that found no valid plan (`--allow-violation`).
pub const VIOLATING_PLAN_FILE: &str = "violating_path.csv";

/// Prints a line; a closed stdout (`| head`) is not an error worth a panic.
fn say(line: &str) {
    let _ = writeln!(std::io::stdout(), "{line}");
}

pub fn run(args: &PlanArgs) -> Result<i32> {
    let (name, scenario, problem) = args.scenario.problem()?;
    if !args.quiet {
        for line in scenario.road_notes()? {
            say(&line);
        }
    }
    let qp = tractrix::qp::QpChoice::parse(&args.qp)
        .ok_or_else(|| anyhow::anyhow!("--qp: unknown backend \"{}\"", args.qp))?;
    let outcome = pipeline::run_qp(&problem, &Settings::default(), qp);
    let report = Report::new(&name, &problem, &outcome);
    let dir = &args.out;
    // Only a plan that passed the independent check is written as path.csv. A plan that
    // violates a constraint is written only on request, under a name that cannot be mistaken
    // for a valid plan, and the report says so.
    let violating = !outcome.verified;
    let plan_file = match (violating, args.allow_violation) {
        (false, _) => Some(PLAN_FILE),
        (true, true) => Some(VIOLATING_PLAN_FILE),
        (true, false) => None,
    };
    for stale in [PLAN_FILE, VIOLATING_PLAN_FILE] {
        let path = dir.join(stale);
        if plan_file != Some(stale) && path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove the stale {}", path.display()))?;
        }
    }
    if let Some(file) = plan_file {
        write(&dir.join(file), &path_csv(&outcome.plan))?;
    }
    let mut json = serde_json::to_value(&report).context("cannot serialise the report")?;
    if let Some(obj) = json.as_object_mut() {
        obj.insert("violating".into(), violating.into());
        obj.insert("plan_file".into(), plan_file.into());
        obj.insert("elastic_resolve".into(), outcome.elastic_resolve.into());
    }
    let text = serde_json::to_string_pretty(&json).context("cannot serialise the report")?;
    write(&dir.join("report.json"), &text)?;
    let mark = if violating {
        " — VIOLATES CONSTRAINTS, not a valid plan"
    } else {
        ""
    };
    let title = format!("{name}: planned swept path{mark}");
    write(
        &dir.join("plan.svg"),
        &plan_figure(&title, &problem, &outcome).to_svg(),
    )?;
    write(
        &dir.join("profiles.svg"),
        &profiles_figure(&format!("{name}: state profiles{mark}"), &problem, &outcome).to_svg(),
    )?;
    if !args.quiet {
        say(&format!(
            "{name}: {} ({}), N = {}, ds = {} m",
            problem.objective.name(),
            problem.objective.alias(),
            problem.n,
            problem.ds
        ));
        say(&format!(
            "status {}{}, {} SQP iterations, solve time {:.3} s",
            outcome.status,
            if outcome.verified {
                ", verified"
            } else {
                ", NOT verified"
            },
            outcome.solution.iterations,
            outcome.solution.solve_time_s
        ));
        let m = &outcome.metrics;
        say(&format!(
            "max left {:.2} m, max right {:.2} m, a_L - a_R {:.1} m^2, min clearance {:.2} m",
            m.max_left, m.max_right, m.area_left_minus_right, m.min_clearance
        ));
        for d in &outcome.diagnosis {
            say(&format!(
                "  {} ({}) violated over s = {:.1} .. {:.1} m by {:.3}{}",
                d.constraint,
                d.body,
                d.s_start,
                d.s_end,
                d.violation,
                if d.constraint.starts_with("curvature") {
                    " 1/m"
                } else {
                    " m"
                }
            ));
        }
        match plan_file {
            Some(PLAN_FILE) => say(&format!(
                "wrote {}/{{path.csv, report.json, plan.svg, profiles.svg}}",
                dir.display()
            )),
            Some(f) => say(&format!(
                "WARNING: {}/{f} VIOLATES the constraints above (least-violation plan, --allow-violation); also wrote report.json, plan.svg, profiles.svg",
                dir.display()
            )),
            None => say(&format!(
                "no valid plan: wrote {}/{{report.json, plan.svg, profiles.svg}} (--allow-violation writes the least-violation plan)",
                dir.display()
            )),
        }
        for (side, c) in [("left", "road_left"), ("right", "road_right")] {
            let need = outcome
                .diagnosis
                .iter()
                .filter(|d| d.constraint == c)
                .map(|d| d.violation)
                .fold(0.0, f64::max);
            if need > 0.0 {
                println!("  the drivable area would have to be {need:.2} m wider on the {side} (margin included)");
            }
        }
    }
    Ok(if outcome.status == "optimal" && outcome.verified {
        0
    } else {
        EXIT_NOT_OPTIMAL
    })
}
