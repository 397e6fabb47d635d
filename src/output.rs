//! The plan outputs of DESIGN: `path.csv` (write and read back) and `report.json`.

use crate::error::{Error, Result};
use crate::metrics::BodyMetrics;
use crate::ocp::Problem;
use crate::pipeline::{Diagnosis, Outcome};
use crate::plan::{Plan, PlanSample};
use crate::scenario::{PlannerSpec, VehicleSpec};
use crate::sqp::IterationLog;
use crate::vehicle::Pose;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The exact header of `path.csv`.
pub const PATH_HEADER: &str =
    "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y";

/// `path.csv` text of a plan (full precision: round-trips exactly).
pub fn path_csv(plan: &Plan) -> String {
    let mut out = String::with_capacity(plan.samples.len() * 200);
    out.push_str(PATH_HEADER);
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

/// Reads `path.csv` text (the DESIGN columns first; extra columns are ignored).
pub fn read_path_csv(text: &str, origin: &str) -> Result<Plan> {
    let mut lines = text.lines();
    let header = lines.next().ok_or_else(|| Error::Parse {
        file: origin.into(),
        message: "empty file".into(),
    })?;
    if !header.trim_end().starts_with(PATH_HEADER) {
        return Err(Error::Parse {
            file: origin.into(),
            message: format!("line 1: the header must start with `{PATH_HEADER}`"),
        });
    }
    let mut samples = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut v = [0.0f64; 12];
        let mut fields = line.split(',');
        for (c, slot) in v.iter_mut().enumerate() {
            let f = fields.next().ok_or_else(|| Error::Parse {
                file: origin.into(),
                message: format!("line {}: expected 12 columns, found {c}", k + 2),
            })?;
            *slot = f.trim().parse().map_err(|_| Error::Parse {
                file: origin.into(),
                message: format!(
                    "line {}, column {}: `{}` is not a number",
                    k + 2,
                    PATH_HEADER.split(',').nth(c).unwrap_or("?"),
                    f.trim()
                ),
            })?;
        }
        samples.push(PlanSample {
            s: v[0],
            tractor: Pose {
                x: v[1],
                y: v[2],
                theta: v[3],
            },
            kappa: v[4],
            z: [v[5], v[6], v[7]],
            trailer: Pose {
                x: v[8],
                y: v[9],
                theta: v[10],
            },
            trailer_e_y: v[11],
        });
    }
    if samples.len() < 2 {
        return Err(Error::Parse {
            file: origin.into(),
            message: "a plan needs at least two rows".into(),
        });
    }
    let ds = samples[1].s - samples[0].s;
    Ok(Plan { ds, samples })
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
    pub status: String,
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
    /// Per-body metrics.
    pub tractor: BodyMetrics,
    /// Per-body metrics.
    pub trailer: BodyMetrics,
    /// Obstacles: extent and side passed.
    pub obstacles: Vec<ObstacleReport>,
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
            status: o.status.into(),
            verified: o.verified,
            violating: !o.verified,
            elastic_resolve: o.elastic_resolve,
            sqp_iterations: o.solution.iterations,
            qp_iterations: o.solution.qp_iterations,
            solve_time_s: o.solution.solve_time_s,
            qp_fallbacks: 0,
            solve_time_split: SolveTimeSplit {
                evaluate: o.solution.timing.evaluate_s,
                assemble: o.solution.timing.assemble_s,
                qp: o.solution.timing.qp_s,
                verify: o.verify_time_s,
            },
            cost: o.solution.cost,
            cost_e: o.solution.j_e,
            cost_kappa: o.solution.j_kappa,
            max_left: m.max_left,
            max_right: m.max_right,
            area_left: m.area_left,
            area_right: m.area_right,
            area_left_minus_right: m.area_left_minus_right,
            area_left_ground: m.area_left_ground,
            area_right_ground: m.area_right_ground,
            // Over the motion, from the check (the metrics measure at the samples only).
            min_clearance: o.check.min_clearance,
            min_clearance_road: o.check.min_clearance_road,
            min_clearance_obstacle: o
                .check
                .min_clearance_obstacle
                .is_finite()
                .then_some(o.check.min_clearance_obstacle),
            max_swept_width: m.max_swept_width,
            n_samples: o.plan.samples.len(),
            ds: problem.ds,
            margin: problem.margin,
            point_spacing: o.point_spacing,
            tractor: m.tractor,
            trailer: m.trailer,
            obstacles: o
                .obstacles
                .iter()
                .enumerate()
                .map(|(index, ob)| ObstacleReport {
                    index,
                    pass: ob.side.name().into(),
                    s_min: ob.s_min,
                    s_max: ob.s_max,
                    e_min: ob.e_min,
                    e_max: ob.e_max,
                    gap: ob.gap,
                })
                .collect(),
            check: CheckSummary {
                ok: o.check.ok,
                max_position_error: o.check.max_position_error,
                max_heading_error: o.check.max_heading_error,
                min_clearance_proved: o.check.min_clearance_proved,
                failures: o.check.summary(),
            },
            diagnosis: o.diagnosis.clone(),
            iterations: o.solution.history.clone(),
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
