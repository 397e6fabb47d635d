//! Command-line interface: argument parsing and dispatch.

mod bench;
mod check;
mod commonroad;
mod compare;
mod drive;
mod plan;
mod regulation;
mod report;
mod scenarios;
mod tune_k;
mod widen;
mod xodr;

use anyhow::{anyhow, Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use tractrix::scenario::{
    builtin, builtin_names, PlannerOverrides, PlannerSpec, RoadSpec, Scenario, VehicleSpec,
};

/// Exit code for a plan that is not a verified optimum (infeasible, iteration limit, ...).
pub const EXIT_NOT_OPTIMAL: i32 = 2;
/// Exit code for bad input (files, values, arguments).
pub const EXIT_ERROR: i32 = 1;

#[derive(Parser)]
#[command(
    name = "tractrix",
    version,
    about = "Optimisation-based on-road path planning for articulated vehicles",
    long_about = "Plans paths for a tractor-semitrailer on a road so that the area swept by both bodies stays centred, on the road and clear of obstacles (Oliveira et al., IFAC 2020).\n\nWith no command, plans the built-in scenario paper-uturn into ./out."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a scenario: writes DIR/path.csv, DIR/report.json, DIR/plan.svg, DIR/profiles.svg.
    Plan(PlanArgs),
    /// Drive a scenario in closed loop: plan a window ahead, drive a step of it on a truth
    /// model (optionally with measurement noise, parameter mismatch, obstacles revealed
    /// late), repeat to the road's end: DIR/driven.csv, DIR/cycles.csv, DIR/report.json,
    /// DIR/plan.svg, DIR/cycles.svg.
    Drive(drive::DriveArgs),
    /// Check a plan (path.csv) against a scenario with an independent Cartesian model and
    /// exact geometry; exits 1 when anything fails.
    Check(check::CheckArgs),
    /// Benchmark solve times (median and worst of several runs after a warm-up), the time
    /// split, and the scaling with the horizon.
    Bench(bench::BenchArgs),
    /// Run all five objectives on a scenario in parallel: DIR/j1 .. DIR/j5 (plan outputs),
    /// DIR/table.md, DIR/table.csv, DIR/comparison.svg.
    Compare(compare::CompareArgs),
    /// The paper's discrete search for the K of weighted-centering over a set of roads
    /// (default: the built-in uturn-family).
    #[command(name = "tune-k")]
    TuneK(tune_k::TuneKArgs),
    /// Regenerate docs/RESULTS.md and its figures (comparison, K search, roundabout,
    /// obstacles).
    Report(report::ReportArgs),
    /// List or export the built-in scenarios.
    Scenarios {
        #[command(subcommand)]
        action: scenarios::Action,
    },
    /// The least outward moves of the road edges this method finds that make the road
    /// plan optimal and verified: DIR/widening.csv, DIR/widened.toml, DIR/widening.svg,
    /// the plan on the widened road and DIR/report.json.
    Widen(widen::WidenArgs),
    /// Inspect OpenDRIVE (.xodr) files: `info`, `svg`, `route`.
    Xodr {
        #[command(subcommand)]
        action: xodr::Action,
    },
    /// Inspect CommonRoad (.xml) files: `info`, `svg`, `route`.
    Commonroad {
        #[command(subcommand)]
        action: commonroad::Action,
    },
    /// Regulation checks of a vehicle: `eu-turning-circle`.
    Regulation {
        #[command(subcommand)]
        action: regulation::Action,
    },
}

/// Where a scenario comes from, with command-line overrides.
#[derive(Args, Clone, Debug, Default)]
pub struct ScenarioArgs {
    /// Scenario TOML file.
    pub scenario: Option<PathBuf>,
    /// A built-in scenario instead of a file (see `tractrix scenarios list`).
    #[arg(long, conflicts_with = "scenario")]
    pub builtin: Option<String>,
    /// Plan on a route through an OpenDRIVE file instead of a scenario (needs --route).
    #[arg(long, conflicts_with_all = ["scenario", "builtin"], requires = "route")]
    pub xodr: Option<PathBuf>,
    /// Plan on a lanelet route through a CommonRoad file instead of a scenario (needs
    /// --lanelets).
    #[arg(long, conflicts_with_all = ["scenario", "builtin", "xodr"], requires = "lanelets")]
    pub commonroad: Option<PathBuf>,
    /// CommonRoad route: lanelet ids, comma-separated (one id follows unique successors).
    #[arg(long)]
    pub lanelets: Option<String>,
    /// Whether a CommonRoad file's static obstacles are used: static or none.
    #[arg(long)]
    pub obstacles: Option<String>,
    /// OpenDRIVE route: ROAD:LANE to follow, or ROAD:LANE,ROAD,... / ROAD:LANE,ROAD:LANE,...
    #[arg(long)]
    pub route: Option<String>,
    /// Drivable area around a route: lane, carriageway or road (OpenDRIVE); lane or road
    /// (CommonRoad).
    #[arg(long)]
    pub edges: Option<String>,
    /// Road s on the route's first road where it starts, m.
    #[arg(long)]
    pub start_s: Option<f64>,
    /// Route length, m.
    #[arg(long)]
    pub length: Option<f64>,
    /// Vehicle preset (scania-24m, cebon-17m).
    #[arg(long)]
    pub preset: Option<String>,
    /// Objective: a name or alias (j1 .. j5).
    #[arg(long)]
    pub objective: Option<String>,
    /// K of weighted-centering, in [0, 1].
    #[arg(long)]
    pub k: Option<f64>,
    /// Sampling distance, m.
    #[arg(long)]
    pub ds: Option<f64>,
    /// Wall-clock budget of the plan, s: stop by then with status time_limit and the best
    /// verified iterate (planner.max_time).
    #[arg(long)]
    pub max_time: Option<f64>,
}

#[derive(Args, Clone, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Print only errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// When no plan satisfies every constraint, write the least-violation plan anyway, as
    /// DIR/violating_path.csv (the status stays non-optimal and the exit code non-zero).
    #[arg(long)]
    pub allow_violation: bool,
    /// QP backend of the SQP: `clarabel` (general sparse reference) or `riccati`
    /// (stage-wise interior point).
    #[arg(long, default_value = tractrix::qp::QpChoice::default().name(), value_parser = ["clarabel", "riccati"])]
    pub qp: String,
    /// How the planner keeps its margin from obstacles: `dilated` (lateral bounds widened by
    /// the body-point spacing; conservative) or `exact` (exact clearance rows between the
    /// body rectangles and the obstacle polygons; opt-in, docs/PERFORMANCE.md "Exact obstacle
    /// rows").
    #[arg(long = "obstacle-model", default_value = "dilated", value_parser = ["dilated", "exact"])]
    pub obstacle_model: String,
    /// Draw the road width as a dimension line in plan.svg at these arc lengths, m
    /// (comma-separated, e.g. `--dimensions 20,60`).
    #[arg(long, value_delimiter = ',')]
    pub dimensions: Vec<f64>,
}

impl ScenarioArgs {
    /// Loads the scenario, applies the overrides and builds the problem; validation errors
    /// are prefixed with the scenario's origin (file path or `--builtin NAME`).
    pub fn problem(&self) -> Result<(String, Scenario, tractrix::ocp::Problem)> {
        let (name, sc) = self.load()?;
        let origin = match (&self.scenario, &self.builtin, &self.xodr, &self.commonroad) {
            (Some(p), ..) => p.display().to_string(),
            (None, Some(b), ..) => format!("--builtin {b}"),
            (None, None, Some(x), _) => format!("--xodr {}", x.display()),
            (None, None, None, Some(c)) => format!("--commonroad {}", c.display()),
            (None, None, None, None) => "--builtin paper-uturn".to_string(),
        };
        let problem = sc.problem().with_context(|| origin)?;
        Ok((name, sc, problem))
    }

    /// Loads the scenario and applies the overrides (validated like file values).
    pub fn load(&self) -> Result<(String, Scenario)> {
        let (name, mut sc) = match (&self.scenario, &self.builtin) {
            (Some(path), _) => {
                let sc = Scenario::from_file(path)?;
                let name = sc.name.clone().unwrap_or_else(|| {
                    path.file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "scenario".into())
                });
                (name, sc)
            }
            (None, Some(b)) => {
                let sc = builtin(b).ok_or_else(|| {
                    anyhow!(
                        "--builtin: unknown scenario \"{b}\" (known: {})",
                        builtin_names().join(", ")
                    )
                })?;
                (b.clone(), sc)
            }
            (None, None) => match (&self.xodr, &self.commonroad) {
                (Some(file), _) => map_scenario(file, self.preset.as_deref(), |r, f| r.xodr = f),
                (None, Some(file)) => {
                    map_scenario(file, self.preset.as_deref(), |r, f| r.commonroad = f)
                }
                (None, None) => (
                    "paper-uturn".to_string(),
                    builtin("paper-uturn").expect("built in"),
                ),
            },
        };
        if let Some(p) = &self.preset {
            sc.vehicle.preset = Some(p.clone());
        }
        let route_args = self.route.is_some() || self.start_s.is_some() || self.length.is_some();
        if route_args && sc.road.xodr.is_none() {
            return Err(anyhow!(
                "--route, --start-s and --length apply to OpenDRIVE roads only (--xodr FILE, or a scenario with road.xodr)"
            ));
        }
        if self.edges.is_some() && sc.road.xodr.is_none() && sc.road.commonroad.is_none() {
            return Err(anyhow!(
                "--edges applies to OpenDRIVE and CommonRoad roads only (--xodr / --commonroad FILE, or a scenario with road.xodr / road.commonroad)"
            ));
        }
        if let Some(r) = &self.route {
            sc.road.route = Some(r.split(',').map(|s| s.trim().to_string()).collect());
        }
        let lanelet_args = self.lanelets.is_some() || self.obstacles.is_some();
        if lanelet_args && sc.road.commonroad.is_none() {
            return Err(anyhow!(
                "--lanelets and --obstacles apply to CommonRoad roads only (--commonroad FILE, or a scenario with road.commonroad)"
            ));
        }
        if let Some(l) = &self.lanelets {
            let ids = l
                .split(',')
                .map(|s| {
                    s.trim().parse::<i64>().map_err(|_| {
                        anyhow!(
                            "--lanelets: \"{}\" is not a lanelet id (integers, comma-separated)",
                            s.trim()
                        )
                    })
                })
                .collect::<Result<Vec<i64>>>()?;
            sc.road.lanelets = Some(ids);
        }
        if let Some(o) = &self.obstacles {
            sc.road.obstacles = Some(o.clone());
        }
        if let Some(e) = &self.edges {
            sc.road.edges = Some(e.clone());
        }
        if self.start_s.is_some() {
            sc.road.start_s = self.start_s;
        }
        if self.length.is_some() {
            sc.road.length = self.length;
        }
        sc.apply(
            &PlannerOverrides {
                objective: self.objective.clone(),
                k: self.k,
                ds: self.ds,
                max_time: self.max_time,
            },
            "--",
        )?;
        Ok((name, sc))
    }
}

/// A scenario planning on a route through the map `file` (`set` puts it into the road; the
/// route itself is set by the caller): the preset's vehicle (default scania-24m) and
/// objective j3 with K 0.45 (scania-24m) or 0.40 (cebon-17m).
fn map_scenario(
    file: &std::path::Path,
    preset: Option<&str>,
    set: impl FnOnce(&mut RoadSpec, Option<String>),
) -> (String, Scenario) {
    let preset = preset.unwrap_or("scania-24m");
    let sc = Scenario {
        name: None,
        vehicle: VehicleSpec {
            preset: Some(preset.to_string()),
            ..Default::default()
        },
        road: {
            let mut road = RoadSpec::default();
            set(&mut road, Some(file.display().to_string()));
            road
        },
        obstacles: Vec::new(),
        planner: PlannerSpec {
            k: if preset == "cebon-17m" { 0.40 } else { 0.45 },
            ..Default::default()
        },
        base_dir: None,
    };
    let name = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map".into());
    (name, sc)
}

/// Runs the CLI and returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { EXIT_ERROR } else { 0 };
        }
    };
    let command = cli.command.unwrap_or(Command::Plan(PlanArgs {
        scenario: ScenarioArgs::default(),
        out: PathBuf::from("out"),
        quiet: false,
        allow_violation: false,
        qp: tractrix::qp::QpChoice::default().name().to_string(),
        obstacle_model: tractrix::ocp::ObstacleModel::default().name().to_string(),
        dimensions: Vec::new(),
    }));
    let result = match command {
        Command::Plan(a) => plan::run(&a),
        Command::Drive(a) => drive::run(&a),
        Command::Check(a) => check::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Compare(a) => compare::run(&a),
        Command::TuneK(a) => tune_k::run(&a),
        Command::Report(a) => report::run(&a),
        Command::Widen(a) => widen::run(&a),
        Command::Scenarios { action } => scenarios::run(&action).map(|_| 0),
        Command::Xodr { action } => xodr::run(&action).map(|_| 0),
        Command::Commonroad { action } => commonroad::run(&action).map(|_| 0),
        Command::Regulation { action } => regulation::run(&action),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", format_error(&e));
            EXIT_ERROR
        }
    }
}

fn format_error(e: &anyhow::Error) -> String {
    let mut s = e.to_string();
    for cause in e.chain().skip(1) {
        // Some errors already quote their cause (the library's I/O errors do).
        let c = cause.to_string();
        if !s.contains(&c) {
            s.push_str(&format!(": {c}"));
        }
    }
    s
}

/// Writes a file, naming it in the error.
pub fn write(path: &std::path::Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create directory {}", dir.display()))?;
        }
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}
