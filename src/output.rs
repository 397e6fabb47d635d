//! The plan outputs of DESIGN: `path.csv` (write and read back) and `report.json`.

use crate::error::{Error, Result};
use crate::metrics::{BodyMetrics, UnitMetrics};
use crate::model::MAX_NZ;
use crate::ocp::Problem;
use crate::pipeline::{Diagnosis, Outcome};
use crate::plan::{Plan, PlanSample};
use crate::scenario::{PlannerSpec, VehicleSpec};
use crate::sqp::IterationLog;
use crate::vehicle::{Pose, MAX_UNITS};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The header of `path.csv` for one and two units (DESIGN "Output files"); vehicles of more
/// units add the columns of [`path_header`].
pub const PATH_HEADER: &str =
    "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y";

/// The exact header of `path.csv` for a vehicle of `units` units: [`PATH_HEADER`], then for
/// three units or more `beta_2 .. beta_{m-1}` and `unit{j}_x,unit{j}_y,unit{j}_heading,
/// unit{j}_e_y` for every towed unit `j = 2..m` (DESIGN "Vehicles of more units").
pub fn path_header(units: usize) -> String {
    let mut h = PATH_HEADER.to_string();
    if units >= 3 {
        for j in 2..units {
            let _ = write!(h, ",beta_{j}");
        }
        for j in 2..=units {
            let _ = write!(h, ",unit{j}_x,unit{j}_y,unit{j}_heading,unit{j}_e_y");
        }
    }
    h
}

/// `path.csv` text of a plan (full precision: round-trips exactly).
pub fn path_csv(plan: &Plan) -> String {
    let units = plan.samples.first().map_or(2, |p| p.units);
    let mut out = String::with_capacity(plan.samples.len() * 200);
    out.push_str(&path_header(units));
    out.push('\n');
    for p in &plan.samples {
        for (c, v) in p.csv_values().iter().enumerate() {
            if c > 0 {
                out.push(',');
            }
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    out
}

/// Reads `path.csv` text written for a vehicle of `units` units (its columns first; extra
/// columns are ignored).
pub fn read_path_csv(text: &str, origin: &str, units: usize) -> Result<Plan> {
    let parse_error = |message: String| Error::Parse {
        file: origin.into(),
        message,
    };
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| parse_error("empty file".into()))?;
    let expected = path_header(units);
    if !header.trim_end().starts_with(&expected) {
        return Err(parse_error(format!(
            "line 1: the header of a {units}-unit vehicle must start with `{expected}`"
        )));
    }
    let names: Vec<&str> = expected.split(',').collect();
    let mut samples = Vec::new();
    let mut v = vec![0.0f64; names.len()];
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut fields = line.split(',');
        for (c, slot) in v.iter_mut().enumerate() {
            let f = fields.next().ok_or_else(|| {
                parse_error(format!(
                    "line {}: expected {} columns, found {c}",
                    k + 2,
                    names.len()
                ))
            })?;
            *slot = f.trim().parse().map_err(|_| {
                parse_error(format!(
                    "line {}, column {}: `{}` is not a number",
                    k + 2,
                    names[c],
                    f.trim()
                ))
            })?;
        }
        samples.push(sample_from_row(&v, units));
    }
    if samples.len() < 2 {
        return Err(parse_error("a plan needs at least two rows".into()));
    }
    let ds = samples[1].s - samples[0].s;
    Ok(Plan { ds, samples })
}

/// A sample from the values of one row in [`path_header`]'s order.
fn sample_from_row(v: &[f64], units: usize) -> PlanSample {
    let pose = |c: usize| Pose {
        x: v[c],
        y: v[c + 1],
        theta: v[c + 2],
    };
    let tractor = pose(1);
    let mut z = [0.0; MAX_NZ];
    z[0] = v[5];
    z[1] = v[6];
    let mut poses = [tractor; MAX_UNITS];
    let mut axle_e_y = [v[5]; MAX_UNITS];
    if units >= 2 {
        // The trailer columns are the last unit's; those of the units between follow the
        // joint angles beta_2 .. beta_{m-1}.
        let last = units - 1;
        z[2] = v[7];
        poses[last] = pose(8);
        axle_e_y[last] = v[11];
        z[3..units + 1].copy_from_slice(&v[12..12 + units - 2]);
        let first = 12 + units - 2;
        for j in 1..last {
            let c = first + 4 * (j - 1);
            poses[j] = pose(c);
            axle_e_y[j] = v[c + 3];
        }
    }
    for j in units..MAX_UNITS {
        poses[j] = poses[units - 1];
        axle_e_y[j] = axle_e_y[units - 1];
    }
    PlanSample {
        s: v[0],
        kappa: v[4],
        z,
        poses,
        axle_e_y,
        units,
    }
}

/// `report.json` content.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// Objective (DESIGN name).
    pub objective: String,
    /// Objective alias.
    pub objective_alias: String,
    /// K of weighted-centering.
    pub k: f64,
    /// Status.
    pub status: crate::pipeline::PlanStatus,
    /// True only when every constraint was re-checked on the returned plan and holds.
    pub verified: bool,
    /// The returned plan violates a constraint (`!verified`): `tractrix plan` then writes
    /// it only on request, as `violating_path.csv`.
    pub violating: bool,
    /// The result comes from the capped-penalty elastic re-solve (`pipeline::run_with`).
    pub elastic_resolve: bool,
    /// SQP iterations.
    pub sqp_iterations: usize,
    /// Interior-point iterations over all QPs.
    pub qp_iterations: u64,
    /// Planning time, s (no I/O).
    pub solve_time_s: f64,
    /// QPs the default backend handed to the reference backend (DESIGN "Bounded time"). The
    /// stage-wise interior-point method has no fallback path, so this is 0 by construction;
    /// the field stays for the readers of the contract.
    pub qp_fallbacks: u64,
    /// Where the time went, s.
    pub solve_time_split: SolveTimeSplit,
    /// `J_e + J_kappa`.
    pub cost: f64,
    /// `J_e`.
    pub cost_e: f64,
    /// `J_kappa`.
    pub cost_kappa: f64,
    /// Metrics.
    pub max_left: f64,
    /// Metrics.
    pub max_right: f64,
    /// Metrics.
    pub area_left: f64,
    /// Metrics.
    pub area_right: f64,
    /// Metrics.
    pub area_left_minus_right: f64,
    /// Metrics.
    pub area_left_ground: f64,
    /// Metrics.
    pub area_right_ground: f64,
    /// Smallest distance from a body to a road edge (along the road normal) or an obstacle
    /// over the motion, m (the check's attained minimum, see `verify::CheckReport`).
    pub min_clearance: f64,
    /// Smallest distance to a road edge.
    pub min_clearance_road: f64,
    /// Smallest distance to an obstacle (null without obstacles).
    pub min_clearance_obstacle: Option<f64>,
    /// Largest swept width, m.
    pub max_swept_width: f64,
    /// Samples `N + 1`.
    pub n_samples: usize,
    /// Sampling distance.
    pub ds: f64,
    /// Planner safety margin, m.
    pub margin: f64,
    /// Spacing of constraint points along the body sides, m.
    pub point_spacing: f64,
    /// Unit 1's metrics.
    pub tractor: BodyMetrics,
    /// The last unit's metrics.
    pub trailer: BodyMetrics,
    /// Every unit's metrics, front to back, named (DESIGN "Vehicles of more units").
    pub units: Vec<UnitMetrics>,
    /// Obstacles within the vehicle's reach: extent and side passed.
    pub obstacles: Vec<ObstacleReport>,
    /// Indices of the obstacles no part of which lies within the vehicle's reach over the
    /// plan (between a vehicle length behind its start and past its end, near the road):
    /// they were ignored.
    pub obstacles_beyond_reach: Vec<usize>,
    /// Independent check.
    pub check: CheckSummary,
    /// Present when the status is not `optimal`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub diagnosis: Vec<Diagnosis>,
    /// SQP log.
    pub iterations: Vec<IterationLog>,
    /// What produced the plan (`tractrix_version`, `vehicle`, `road_source`, `settings`);
    /// set by [`Report::with_provenance`].
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
}

/// `solve_time_split` of `report.json`, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveTimeSplit {
    /// Rollouts, Jacobians, body-point projections and the objective.
    pub evaluate: f64,
    /// Writing the stage QPs.
    pub assemble: f64,
    /// Inside the QP backend.
    pub qp: f64,
    /// The independent check of the returned plan.
    pub verify: f64,
}

/// Where a plan came from: enough to reproduce it.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The tractrix version that planned it.
    pub tractrix_version: String,
    /// Every vehicle parameter (the scenario schema's `[vehicle]` table, no preset).
    pub vehicle: VehicleSpec,
    /// The road's source.
    pub road_source: RoadSource,
    /// The planner settings.
    pub settings: RunSettings,
}

/// The source of a plan's road.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RoadSource {
    /// A built-in scenario (`tractrix scenarios list`).
    Builtin {
        /// Its name.
        name: String,
    },
    /// A reference line of segments in a scenario file.
    Segments {
        /// The scenario file.
        scenario_file: String,
    },
    /// A route through an OpenDRIVE file.
    Opendrive {
        /// The `.xodr` file (absolute).
        file: String,
        /// The route, as in `road.route`.
        route: Vec<String>,
        /// The drivable area (`lane`, `carriageway`, `road`).
        edges: String,
        /// Road s where the route starts, m.
        #[serde(skip_serializing_if = "Option::is_none")]
        start_s: Option<f64>,
        /// Route length, m.
        #[serde(skip_serializing_if = "Option::is_none")]
        length: Option<f64>,
        /// The scenario file naming the route (none for `--xodr`).
        #[serde(skip_serializing_if = "Option::is_none")]
        scenario_file: Option<String>,
    },
}

/// The planner settings of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSettings {
    /// The scenario's `[planner]` table after command-line overrides.
    pub planner: PlannerSpec,
    /// The QP backend (`riccati`, `clarabel`).
    pub qp_backend: String,
    /// The SQP settings: `default` (this version's defaults, the only ones the command line
    /// uses).
    pub sqp: String,
    /// How the margin from obstacles was kept: `dilated` (the default) or `exact`.
    pub obstacle_model: String,
}

/// One obstacle in the report.
#[derive(Debug, Clone, Serialize)]
pub struct ObstacleReport {
    /// Index in the scenario.
    pub index: usize,
    /// Side the vehicle passes on.
    pub pass: String,
    /// Arc-length extent.
    pub s_min: f64,
    /// Arc-length extent.
    pub s_max: f64,
    /// Lateral extent.
    pub e_min: f64,
    /// Lateral extent.
    pub e_max: f64,
    /// Narrowest free gap on the side passed, m.
    pub gap: f64,
}

/// The check in the report.
#[derive(Debug, Clone, Serialize)]
pub struct CheckSummary {
    /// True when everything held.
    pub ok: bool,
    /// Largest re-integration position error, m.
    pub max_position_error: f64,
    /// Largest re-integration heading error, rad.
    pub max_heading_error: f64,
    /// Smallest clearance the check proved (a lower bound of `min_clearance`), m.
    pub min_clearance_proved: f64,
    /// Failed stretches, human-readable.
    pub failures: Vec<String>,
}

impl Report {
    /// Builds the report of an outcome.
    pub fn new(scenario: &str, problem: &Problem, o: &Outcome) -> Report {
        let m = &o.metrics;
        Report {
            scenario: scenario.to_string(),
            objective: problem.objective.name().into(),
            objective_alias: problem.objective.alias().into(),
            k: problem.k,
            status: o.checked.status,
            verified: o.checked.verified,
            violating: !o.checked.verified,
            elastic_resolve: o.checked.elastic_resolve,
            sqp_iterations: o.checked.solution.iterations,
            qp_iterations: o.checked.solution.qp_iterations,
            solve_time_s: o.checked.solution.solve_time_s,
            qp_fallbacks: 0,
            solve_time_split: SolveTimeSplit {
                evaluate: o.checked.solution.timing.evaluate_s,
                assemble: o.checked.solution.timing.assemble_s,
                qp: o.checked.solution.timing.qp_s,
                verify: o.checked.verify_time_s,
            },
            cost: o.checked.solution.cost,
            cost_e: o.checked.solution.j_e,
            cost_kappa: o.checked.solution.j_kappa,
            max_left: m.max_left,
            max_right: m.max_right,
            area_left: m.area_left,
            area_right: m.area_right,
            area_left_minus_right: m.area_left_minus_right,
            area_left_ground: m.area_left_ground,
            area_right_ground: m.area_right_ground,
            // Over the motion, from the check (the metrics measure at the samples only).
            min_clearance: o.checked.check.min_clearance,
            min_clearance_road: o.checked.check.min_clearance_road,
            min_clearance_obstacle: o
                .checked
                .check
                .min_clearance_obstacle
                .is_finite()
                .then_some(o.checked.check.min_clearance_obstacle),
            max_swept_width: m.max_swept_width,
            n_samples: o.checked.plan.samples.len(),
            ds: problem.ds,
            margin: problem.margin,
            point_spacing: o.point_spacing,
            tractor: m.tractor,
            trailer: m.trailer,
            units: m.units.clone(),
            obstacles: o
                .obstacles
                .iter()
                .map(|ob| ObstacleReport {
                    index: ob.index,
                    pass: ob.side.name().into(),
                    s_min: ob.s_min,
                    s_max: ob.s_max,
                    e_min: ob.e_min,
                    e_max: ob.e_max,
                    gap: ob.gap,
                })
                .collect(),
            obstacles_beyond_reach: o.obstacles_beyond_reach(problem),
            check: CheckSummary {
                ok: o.checked.check.ok,
                max_position_error: o.checked.check.max_position_error,
                max_heading_error: o.checked.check.max_heading_error,
                min_clearance_proved: o.checked.check.min_clearance_proved,
                failures: o.checked.check.summary(),
            },
            diagnosis: o.checked.diagnosis.clone(),
            iterations: o.checked.solution.history.clone(),
            provenance: None,
        }
    }

    /// The report with what produced the plan.
    pub fn with_provenance(mut self, provenance: Provenance) -> Report {
        self.provenance = Some(provenance);
        self
    }

    /// Pretty JSON (non-finite numbers become null, as JSON has no infinity).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// Writes `text` to `dir/name`, creating `dir`.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir.display().to_string(), e))?;
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| Error::io(path.display().to_string(), e))
}
