//! `tractrix plan`.

use super::{write, PlanArgs, ScenarioArgs, EXIT_NOT_OPTIMAL};
use anyhow::{Context, Result};
use std::io::Write as _;
use std::path::Path;
use tractrix::error::short;
use tractrix::figures::{plan_figure_with, profiles_figure, PlanFigureOptions};
use tractrix::ocp::ObstacleModel;
use tractrix::output::{path_csv, Provenance, Report, RoadSource, RunSettings};
use tractrix::pipeline;
use tractrix::qp::QpChoice;
use tractrix::scenario::Scenario;
use tractrix::viewer::{viewer_html, ViewerPlan};

/// The plan of a verified run.
pub const PLAN_FILE: &str = "path.csv";
/// The least-violation plan of a run that found no valid plan (`--allow-violation`).
pub const VIOLATING_PLAN_FILE: &str = "violating_path.csv";
/// The scenario exactly as planned (file paths absolute).
pub const SCENARIO_FILE: &str = "scenario.toml";
/// For a map source: the same scenario in the plain schema (segments, width stations).
pub const RESOLVED_SCENARIO_FILE: &str = "scenario.resolved.toml";

/// `--dimensions`, checked: finite arc lengths on the road.
fn dimension_stations(s: &[f64], length: f64) -> Result<Vec<f64>> {
    for &x in s {
        if !x.is_finite() || x < 0.0 || x > length {
            anyhow::bail!(
                "--dimensions: {} m is not on the road (0 .. {} m)",
                short(x),
                short(length)
            );
        }
    }
    Ok(s.to_vec())
}

/// What produced a plan, for `report.json`.
pub fn provenance(
    args: &ScenarioArgs,
    sc: &Scenario,
    qp: QpChoice,
    obstacle_model: ObstacleModel,
) -> Result<Provenance> {
    let absolute = |p: &Path| {
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.to_path_buf())
            .display()
            .to_string()
    };
    let road_source = match (
        &sc.with_absolute_paths().road,
        &args.builtin,
        &args.scenario,
    ) {
        (r, _, file) if r.xodr.is_some() => RoadSource::Opendrive {
            file: r.xodr.clone().unwrap_or_default(),
            route: r.route.clone().unwrap_or_default(),
            edges: r.edges.clone().unwrap_or_else(|| "carriageway".into()),
            start_s: r.start_s,
            length: r.length,
            scenario_file: file.as_deref().map(absolute),
        },
        (_, Some(name), _) => RoadSource::Builtin { name: name.clone() },
        (_, None, Some(file)) => RoadSource::Segments {
            scenario_file: absolute(file),
        },
        (_, None, None) => RoadSource::Builtin {
            name: "paper-uturn".into(),
        },
    };
    Ok(Provenance {
        tractrix_version: env!("CARGO_PKG_VERSION").to_string(),
        vehicle: (&sc.vehicle()?).into(),
        road_source,
        settings: RunSettings {
            planner: sc.planner.clone(),
            qp_backend: qp.name().to_string(),
            sqp: "default".into(),
            obstacle_model: obstacle_model.name().into(),
        },
    })
}

/// Writes `scenario.toml` and, for a map source, `scenario.resolved.toml` into `dir`
/// (removing a stale resolved file otherwise).
pub fn write_scenarios(dir: &Path, name: &str, sc: &Scenario) -> Result<()> {
    let mut plain = sc.with_absolute_paths();
    plain.name.get_or_insert_with(|| name.to_string());
    write(&dir.join(SCENARIO_FILE), &plain.to_toml())?;
    let resolved_path = dir.join(RESOLVED_SCENARIO_FILE);
    if sc.is_map_source() {
        let mut resolved = sc.resolved()?;
        resolved.name.get_or_insert_with(|| name.to_string());
        let text = format!(
            "# {name}: the road of\n#   {}\n# in the plain schema (reference line as segments, widths as stations);\n# `tractrix check` re-checks the plan against it without reading the map.\n{}",
            plain.road.xodr.as_deref().unwrap_or("a map file"),
            resolved.to_toml()
        );
        write(&resolved_path, &text)?;
    } else if resolved_path.exists() {
        std::fs::remove_file(&resolved_path)
            .with_context(|| format!("cannot remove the stale {}", resolved_path.display()))?;
    }
    Ok(())
}

/// Prints a line; a closed stdout (`| head`) is not an error worth a panic.
fn say(line: &str) {
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// A diagnosis amount as printed (always finite): never `0.000`.
fn amount(v: f64, unit: &str) -> String {
    if v < 0.0005 {
        format!("less than 0.001 {unit}")
    } else {
        format!("{v:.3} {unit}")
    }
}

/// What a `curvature` entry means: the road curves tighter than the vehicle can turn over
/// its stretch; the road's curvature there against the vehicle's limit.
fn too_tight(problem: &tractrix::ocp::Problem, d: &pipeline::Diagnosis) -> String {
    let m = 200;
    let road = (0..=m)
        .map(|j| {
            let s = d.s_start + (d.s_end - d.s_start) * j as f64 / m as f64;
            problem.road.line.kappa(s).abs()
        })
        .fold(0.0, f64::max);
    let limit = problem.vehicle.max_curvature;
    let raise = if d.violation >= 0.0005 {
        format!(
            "with these widths the limit would have to rise by {:.3} 1/m",
            d.violation
        )
    } else {
        "a steady turn at the limit would fit: the way into the curve (vehicle.max_curvature_rate) binds".into()
    };
    format!(
        "  the road curves tighter than the vehicle can turn over s = {:.1} .. {:.1} m: road curvature up to {road:.3} 1/m (radius {:.2} m) against vehicle.max_curvature {limit:.3} 1/m (radius {:.2} m); {raise}",
        d.s_start,
        d.s_end,
        1.0 / road,
        1.0 / limit
    )
}

pub fn run(args: &PlanArgs) -> Result<i32> {
    let (name, scenario, mut problem) = args.scenario.problem()?;
    problem.obstacle_model = ObstacleModel::parse(&args.obstacle_model).ok_or_else(|| {
        anyhow::anyhow!(
            "--obstacle-model: unknown model \"{}\"",
            args.obstacle_model
        )
    })?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    if !args.quiet {
        for line in scenario.road_notes()? {
            say(&line);
        }
    }
    let qp = QpChoice::parse(&args.qp)
        .ok_or_else(|| anyhow::anyhow!("--qp: unknown backend \"{}\"", args.qp))?;
    let outcome = pipeline::run_qp(&problem, &scenario.settings()?, qp);
    for j in outcome.obstacles_beyond_reach(&problem) {
        eprintln!(
            "warning: obstacle {j} is beyond the vehicle's reach over the plan (s = {:.1} .. {:.1} m): ignored",
            problem.s(0),
            problem.s(problem.n)
        );
    }
    let report = Report::new(&name, &problem, &outcome).with_provenance(provenance(
        &args.scenario,
        &scenario,
        qp,
        problem.obstacle_model,
    )?);
    let dir = &args.out;
    write_scenarios(dir, &name, &scenario)?;
    // Only a plan that passed the independent check is written as path.csv. A plan that
    // violates a constraint is written only on request, under a name that cannot be mistaken
    // for a valid plan, and the report says so.
    let violating = !outcome.checked.verified;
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
        write(&dir.join(file), &path_csv(&outcome.checked.plan))?;
    }
    let mut json = serde_json::to_value(&report).context("cannot serialise the report")?;
    if let Some(obj) = json.as_object_mut() {
        obj.insert("plan_file".into(), plan_file.into());
    }
    let text = serde_json::to_string_pretty(&json).context("cannot serialise the report")?;
    write(&dir.join("report.json"), &text)?;
    let mark = if violating {
        " — VIOLATES CONSTRAINTS, not a valid plan"
    } else {
        ""
    };
    let title = format!("{name}: planned swept path{mark}");
    let figure = PlanFigureOptions {
        dimensions: dimension_stations(&args.dimensions, problem.road.length())?,
        ..Default::default()
    };
    write(
        &dir.join("plan.svg"),
        &plan_figure_with(&title, &problem, &outcome, &figure).to_svg(),
    )?;
    write(
        &dir.join("profiles.svg"),
        &profiles_figure(&format!("{name}: state profiles{mark}"), &problem, &outcome).to_svg(),
    )?;
    let [what, result] = tractrix::figures::plan_subtitles(&problem, &outcome);
    write(
        &dir.join("plan.html"),
        &viewer_html(
            &title,
            &format!("{what}; {result}"),
            &problem,
            &[ViewerPlan::from_outcome(
                problem.objective.alias(),
                &outcome,
            )],
        ),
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
            outcome.checked.status,
            if outcome.checked.verified {
                ", verified"
            } else {
                ", NOT verified"
            },
            outcome.checked.solution.iterations,
            outcome.checked.solution.solve_time_s
        ));
        let m = &outcome.metrics;
        say(&format!(
            "max left {:.2} m, max right {:.2} m, a_L - a_R {:.1} m^2, min clearance {:.3} m",
            m.max_left, m.max_right, m.area_left_minus_right, outcome.checked.check.min_clearance
        ));
        for d in &outcome.checked.diagnosis {
            let unit = if d.constraint.starts_with("curvature") {
                "1/m"
            } else {
                "m"
            };
            say(&format!(
                "  {} ({}) violated over s = {:.1} .. {:.1} m by {}",
                d.constraint,
                d.body,
                d.s_start,
                d.s_end,
                if d.measured {
                    amount(d.violation, unit)
                } else {
                    "an amount the check could not measure (a body leaves the road's frame)".into()
                }
            ));
        }
        match plan_file {
            Some(PLAN_FILE) => say(&format!(
                "wrote {}/{{path.csv, report.json, plan.svg, profiles.svg, plan.html, {SCENARIO_FILE}{}}}",
                dir.display(),
                if scenario.is_map_source() {
                    format!(", {RESOLVED_SCENARIO_FILE}")
                } else {
                    String::new()
                }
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
        for d in outcome
            .checked
            .diagnosis
            .iter()
            .filter(|d| d.constraint == "curvature")
        {
            say(&too_tight(&problem, d));
        }
        for (side, c) in [("left", "road_left"), ("right", "road_right")] {
            let need = outcome
                .checked
                .diagnosis
                .iter()
                .filter(|d| d.constraint == c)
                .map(|d| d.violation)
                .fold(0.0, f64::max);
            if need >= 0.0005 {
                say(&format!("  the drivable area would have to be {need:.3} m wider on the {side} (margin included; sufficient, not least: see `tractrix widen`)"));
            }
        }
    }
    Ok(if outcome.is_verified_optimum() {
        0
    } else {
        EXIT_NOT_OPTIMAL
    })
}
