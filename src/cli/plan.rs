//! `tractrix plan`.

use super::{write, PlanArgs, EXIT_NOT_OPTIMAL};
use anyhow::Result;
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::output::{path_csv, Report};
use tractrix::pipeline;
use tractrix::sqp::Settings;

pub fn run(args: &PlanArgs) -> Result<i32> {
    let (name, scenario, problem) = args.scenario.problem()?;
    if scenario.road.xodr.is_some() && !args.quiet {
        for line in scenario.xodr_road()?.notes() {
            println!("{line}");
        }
    }
    let outcome = pipeline::run(&problem, &Settings::default());
    let report = Report::new(&name, &problem, &outcome);
    let dir = &args.out;
    write(&dir.join("path.csv"), &path_csv(&outcome.plan))?;
    write(&dir.join("report.json"), &report.to_json())?;
    let title = format!("{name}: planned swept path");
    write(
        &dir.join("plan.svg"),
        &plan_figure(&title, &problem, &outcome).to_svg(),
    )?;
    write(
        &dir.join("profiles.svg"),
        &profiles_figure(&format!("{name}: state profiles"), &problem, &outcome).to_svg(),
    )?;
    if !args.quiet {
        println!(
            "{name}: {} ({}), N = {}, ds = {} m",
            problem.objective.name(),
            problem.objective.alias(),
            problem.n,
            problem.ds
        );
        println!(
            "status {}{}, {} SQP iterations, solve time {:.3} s",
            outcome.status,
            if outcome.verified {
                ", verified"
            } else {
                ", NOT verified"
            },
            outcome.solution.iterations,
            outcome.solution.solve_time_s
        );
        let m = &outcome.metrics;
        println!(
            "max left {:.2} m, max right {:.2} m, a_L - a_R {:.1} m^2, min clearance {:.2} m",
            m.max_left, m.max_right, m.area_left_minus_right, m.min_clearance
        );
        for d in &outcome.diagnosis {
            println!(
                "  {} ({}) violated over s = {:.1} .. {:.1} m by {:.3}",
                d.constraint, d.body, d.s_start, d.s_end, d.violation
            );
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
        println!(
            "wrote {}/{{path.csv, report.json, plan.svg, profiles.svg}}",
            dir.display()
        );
    }
    Ok(if outcome.status == "optimal" && outcome.verified {
        0
    } else {
        EXIT_NOT_OPTIMAL
    })
}
