//! `tractrix bench`: solve-time statistics of the built-in scenarios and the horizon scaling.

use super::ScenarioArgs;
use anyhow::{bail, Result};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use tractrix::drive::{drive, DriveSettings};
use tractrix::ocp::Objective;
use tractrix::pipeline::PlanStatus;
use tractrix::qp::QpChoice;
use tractrix::scenario::{builtin, builtin_names, Scenario, SegmentFile};
use tractrix::sqp::{self, Settings};

#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// Timed runs per case (after one warm-up run).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Scenarios: built-ins, the map cases odr-clothoid-road, odr-smoke-lane and
    /// odr-smoke-road (read from --data; skipped with a note when it is absent), or the
    /// closed-loop cases drive-paper-uturn, drive-paper-obstacles (obstacles revealed at 60
    /// m) and drive-paper-roundabout (`tractrix drive`, window 60 m, step 2 m, ds 0.2 m, j3:
    /// cycle times). Default: paper-uturn, paper-roundabout, paper-obstacles,
    /// junction-right90 and the three drive cases.
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Vec<String>,
    /// Where the map cases' road files are.
    #[arg(long, default_value = "../shared/data/roads")]
    pub data: PathBuf,
    /// Objectives (default: j1..j5; paper-obstacles runs j3 only unless given).
    #[arg(long, value_delimiter = ',')]
    pub objectives: Vec<String>,
    /// Also run the U-turn extended with straights to these horizons, m (j3, ds 0.1).
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub scaling: Option<Vec<f64>>,
    /// Print JSON instead of a table: the plan rows as an array, or with drive cases an
    /// object `{ "plans": [...], "drives": [...] }`.
    #[arg(long)]
    pub json: bool,
    /// QP backend of the SQP: `clarabel` or `riccati`.
    #[arg(long, default_value = QpChoice::default().name(), value_parser = ["clarabel", "riccati"])]
    pub qp: String,
}

/// One benchmark case.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    pub case: String,
    pub qp: String,
    pub n: usize,
    pub status: String,
    pub median_s: f64,
    pub worst_s: f64,
    pub sqp_iterations: usize,
    pub qp_iterations: u64,
    pub evaluate_share: f64,
    pub assemble_share: f64,
    pub qp_share: f64,
    /// Peak resident memory of the process after the case, MB (Linux; cases run in order,
    /// so run a case alone to read its own peak).
    pub peak_rss_mb: Option<f64>,
}

/// The map cases: name, file in the data directory, route, edges. The smoke-curve lane is too
/// narrow for the scania-24m (infeasible); its road twin is the feasible reference.
const MAP_CASES: [(&str, &str, &str, &str); 3] = [
    (
        "odr-clothoid-road",
        "odr_clothoid_curves_r100_r200.xodr",
        "1:-1",
        "road",
    ),
    (
        "odr-smoke-lane",
        "odr_smoke_curve_r100.xodr",
        "0:-1",
        "lane",
    ),
    (
        "odr-smoke-road",
        "odr_smoke_curve_r100.xodr",
        "0:-1",
        "road",
    ),
];

/// The closed-loop cases: name, built-in scenario, obstacles revealed at (m).
const DRIVE_CASES: [(&str, &str, Option<f64>); 3] = [
    ("drive-paper-uturn", "paper-uturn", None),
    ("drive-paper-obstacles", "paper-obstacles", Some(60.0)),
    ("drive-paper-roundabout", "paper-roundabout", None),
];

/// One closed-loop case.
#[derive(Debug, Clone, Serialize)]
pub struct DriveRow {
    pub case: String,
    pub cycles: usize,
    pub start_s: f64,
    pub median_s: f64,
    pub p99_s: f64,
    pub max_s: f64,
    pub deadline_misses: usize,
    pub sqp_iterations_median: usize,
    pub completed: bool,
}

/// Runs a closed-loop case: window 60 m, step 2 m, ds 0.2 m, j3, after a warm-up drive. The
/// cycle times are those of the cycles on the move (the start, cycle 0, apart).
fn run_drive_case(name: &str, base: &str, reveal: Option<f64>) -> Result<DriveRow> {
    let mut sc = builtin(base).expect("built in");
    sc.planner.ds = 0.2;
    sc.planner.objective = "j3".into();
    let problem = sc.problem()?;
    let settings = DriveSettings {
        reveal,
        ..DriveSettings::default()
    };
    drive(&problem, &settings)?;
    let d = drive(&problem, &settings)?;
    let mut iterations: Vec<usize> = d.cycles.iter().map(|c| c.sqp_iterations).collect();
    iterations.sort_unstable();
    Ok(DriveRow {
        case: name.to_string(),
        cycles: d.cycles.len(),
        start_s: d.start_time(),
        median_s: d.cycle_time_median(),
        p99_s: d.cycle_time_p99(),
        max_s: d.cycle_time_max(),
        deadline_misses: d.deadline_misses(),
        sqp_iterations_median: iterations.get(iterations.len() / 2).copied().unwrap_or(0),
        completed: d.stopped.is_none(),
    })
}

/// The scenario of a case name: a built-in, or a map case (`None` when its file is absent).
fn case_scenario(name: &str, data: &Path) -> Result<Option<Scenario>> {
    if let Some(sc) = builtin(name) {
        return Ok(Some(sc));
    }
    let Some((_, file, route, edges)) = MAP_CASES.iter().find(|c| c.0 == name) else {
        let mut known = builtin_names();
        known.extend(MAP_CASES.iter().map(|c| c.0));
        known.extend(DRIVE_CASES.iter().map(|c| c.0));
        bail!(
            "--scenarios: unknown case \"{name}\" (known: {})",
            known.join(", ")
        );
    };
    let path = data.join(file);
    if !path.exists() {
        eprintln!("  {name} skipped: {} is absent", path.display());
        return Ok(None);
    }
    let args = ScenarioArgs {
        xodr: Some(path),
        route: Some(route.to_string()),
        edges: Some(edges.to_string()),
        ..Default::default()
    };
    Ok(Some(args.load()?.1))
}

/// Peak resident memory of this process, MB (`VmHWM`; Linux only).
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// The paper's U-turn with its straights lengthened so that the whole road is `horizon` m.
pub fn extended_uturn(horizon: f64) -> Result<Scenario> {
    let mut sc = builtin("paper-uturn").expect("built in");
    let arc = match sc.road.segments[1] {
        SegmentFile::Arc { length, .. } => length,
        _ => unreachable!("the U-turn's middle piece is its arc"),
    };
    if horizon <= arc + 1.0 {
        bail!("--scaling: a horizon of {horizon} m is shorter than the U-turn's arc ({arc:.1} m)");
    }
    let straight = 0.5 * (horizon - arc);
    sc.road.segments[0] = SegmentFile::Line { length: straight };
    sc.road.segments[2] = SegmentFile::Line { length: straight };
    sc.name = Some(format!("uturn-{horizon:.0}m"));
    Ok(sc)
}

fn run_case(
    label: String,
    sc: &Scenario,
    objective: Objective,
    repeat: usize,
    qp: QpChoice,
) -> Result<BenchRow> {
    let mut problem = sc.problem()?;
    problem.objective = objective;
    let settings = Settings::default();
    let mut backend = qp.backend();
    let backend = backend.as_mut();
    // Warm-up: page faults and first-touch of the buffers are not part of the timing.
    sqp::solve(&problem, &settings, backend);
    let mut times = Vec::with_capacity(repeat);
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let sol = sqp::solve(&problem, &settings, backend);
        times.push(sol.solve_time_s);
        last = Some(sol);
    }
    let sol = last.expect("at least one run");
    times.sort_by(f64::total_cmp);
    let median = if times.len() % 2 == 1 {
        times[times.len() / 2]
    } else {
        0.5 * (times[times.len() / 2 - 1] + times[times.len() / 2])
    };
    let total = sol.solve_time_s.max(1e-12);
    Ok(BenchRow {
        case: label,
        qp: qp.name().into(),
        n: problem.n,
        status: PlanStatus::from(sol.status).name().into(),
        median_s: median,
        worst_s: *times.last().expect("non-empty"),
        sqp_iterations: sol.iterations,
        qp_iterations: sol.qp_iterations,
        evaluate_share: sol.timing.evaluate_s / total,
        assemble_share: sol.timing.assemble_s / total,
        qp_share: sol.timing.qp_s / total,
        peak_rss_mb: peak_rss_mb(),
    })
}

pub fn run(args: &BenchArgs) -> Result<i32> {
    let qp = QpChoice::parse(&args.qp)
        .ok_or_else(|| anyhow::anyhow!("--qp: unknown backend \"{}\"", args.qp))?;
    let scenarios: Vec<String> = if args.scenarios.is_empty() {
        [
            "paper-uturn",
            "paper-roundabout",
            "paper-obstacles",
            "junction-right90",
            "drive-paper-uturn",
            "drive-paper-obstacles",
            "drive-paper-roundabout",
        ]
        .map(String::from)
        .to_vec()
    } else {
        args.scenarios.clone()
    };
    let mut objectives = Vec::new();
    for o in &args.objectives {
        objectives.push(
            Objective::parse(o)
                .ok_or_else(|| anyhow::anyhow!("--objectives: unknown objective \"{o}\""))?,
        );
    }
    let mut rows = Vec::new();
    let mut drive_rows = Vec::new();
    for name in &scenarios {
        if let Some((case, base, reveal)) = DRIVE_CASES.iter().find(|c| c.0 == name) {
            let row = run_drive_case(case, base, *reveal)?;
            if !args.json {
                eprintln!("  {} done: cycle median {:.4} s", row.case, row.median_s);
            }
            drive_rows.push(row);
            continue;
        }
        let Some(sc) = case_scenario(name, &args.data)? else {
            continue;
        };
        let objs: Vec<Objective> = if !objectives.is_empty() {
            objectives.clone()
        } else if name == "paper-obstacles" || name.starts_with("odr-") {
            vec![Objective::WeightedCentering]
        } else {
            Objective::ALL.to_vec()
        };
        for o in objs {
            let row = run_case(format!("{name} {}", o.alias()), &sc, o, args.repeat, qp)?;
            if !args.json {
                eprintln!("  {} done: median {:.4} s", row.case, row.median_s);
            }
            rows.push(row);
        }
    }
    if let Some(horizons) = &args.scaling {
        let hs: Vec<f64> = if horizons.is_empty() {
            vec![100.0, 250.0, 500.0, 1000.0]
        } else {
            horizons.clone()
        };
        for h in hs {
            let sc = extended_uturn(h)?;
            let row = run_case(
                format!("uturn {h:.0} m j3"),
                &sc,
                Objective::WeightedCentering,
                args.repeat,
                qp,
            )?;
            if !args.json {
                eprintln!("  {} done: median {:.4} s", row.case, row.median_s);
            }
            rows.push(row);
        }
    }
    if args.json {
        // The plan rows as an array, as before; with drive cases an object of both.
        let text = if drive_rows.is_empty() {
            serde_json::to_string_pretty(&rows)?
        } else {
            serde_json::to_string_pretty(
                &serde_json::json!({ "plans": rows, "drives": drive_rows }),
            )?
        };
        println!("{text}");
    } else if !rows.is_empty() {
        println!(
            "| case | QP | N | status | median solve [s] | worst [s] | SQP it | QP it | evaluate | assemble | QP solve | peak RSS [MB] |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            println!(
                "| {} | {} | {} | {} | {:.4} | {:.4} | {} | {} | {:.0} % | {:.0} % | {:.0} % | {} |",
                r.case,
                r.qp,
                r.n,
                r.status,
                r.median_s,
                r.worst_s,
                r.sqp_iterations,
                r.qp_iterations,
                100.0 * r.evaluate_share,
                100.0 * r.assemble_share,
                100.0 * r.qp_share,
                r.peak_rss_mb.map_or("-".into(), |m| format!("{m:.0}"))
            );
        }
    }
    if !args.json && !drive_rows.is_empty() {
        if !rows.is_empty() {
            println!();
        }
        println!("| drive case (window 60 m, step 2 m, ds 0.2 m, j3) | cycles | start [ms] | cycle median [ms] | p99 [ms] | max [ms] | deadline misses | SQP it (median) | completed |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for r in &drive_rows {
            println!(
                "| {} | {} | {:.1} | {:.2} | {:.2} | {:.2} | {} | {} | {} |",
                r.case,
                r.cycles,
                1e3 * r.start_s,
                1e3 * r.median_s,
                1e3 * r.p99_s,
                1e3 * r.max_s,
                r.deadline_misses,
                r.sqp_iterations_median,
                r.completed
            );
        }
    }
    Ok(0)
}
