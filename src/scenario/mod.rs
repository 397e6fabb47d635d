//! Scenario files (DESIGN "Scenario file"): the TOML schema, its validation into a
//! [`Problem`], and the built-in scenarios of the paper.
//!
//! Unknown fields are errors. Every validation error names the dotted field path and the
//! offending value; TOML syntax and type errors carry the parser's line and column.

mod builtin;
mod overrides;
pub mod random;
mod resolved;
pub mod source;
mod vehicle_spec;
mod widths;

pub use builtin::{builtin, builtin_names, BUILTINS};
pub use overrides::{check_plan_text, PlannerOverrides};
pub use source::commonroad::{
    parse_lanelet_edges, parse_obstacles, CommonRoadRoad, CommonRoadSource, FileObstacle,
};
pub use source::xodr::{parse_edges, parse_route, XodrRoad, XodrSource};
pub use source::{RoadSource, SourceRoad};
pub use widths::{road_widths, WidthSpec};

use crate::error::{short, Error, Result};
use crate::ocp::{Objective, Obstacle, Problem, Side, DEFAULT_MARGIN};
use crate::road::{Road, SegmentSpec};
use crate::sqp::Settings;
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use crate::ocp::MAX_SAMPLES;

/// A scenario as written in TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Optional name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The vehicle.
    pub vehicle: VehicleSpec,
    /// The road.
    pub road: RoadSpec,
    /// Obstacles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Planner options.
    #[serde(default)]
    pub planner: PlannerSpec,
    /// Directory of the scenario file (set by [`Scenario::from_file`]); relative paths in
    /// the scenario (`road.xodr`) are resolved against it, else against the working
    /// directory.
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// `[vehicle]`: a preset and optional overrides.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct VehicleSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_overhang: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_overhang: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hitch_offset: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trailer_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trailer_rear_overhang: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_curvature: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_curvature_rate: Option<f64>,
    /// Name of unit 1 in reports (`tractor`, `truck`, `bus`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `[[vehicle.trailers]]`: the towed units front to back (instead of the single-trailer
    /// fields `hitch_offset`, `trailer_length`, `trailer_rear_overhang`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trailers: Option<Vec<TrailerTable>>,
}

/// One `[[vehicle.trailers]]` table: a towed unit, or overrides of a preset's unit.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct TrailerTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hitch_offset: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_overhang: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// `[road]` as written: one flat table (DESIGN "Scenario file") holding the fields of
/// whichever source it describes: a reference line of `segments` with widths (numbers or
/// `[s, width]` stations, see [`WidthSpec`]), a route through an OpenDRIVE file (`xodr`,
/// `route`, ...) or through a CommonRoad file (`commonroad`, `lanelets`, ...).
/// [`RoadSpec::source`] validates it into the [`RoadSource`] it describes; nothing else
/// looks at which fields are set.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Cartesian start of the reference line.
    #[serde(default)]
    pub start: [f64; 2],
    /// Start heading, rad.
    #[serde(default)]
    pub heading: f64,
    /// Reference line to left edge, m (segment roads): a number or `[s, width]` stations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_width: Option<WidthSpec>,
    /// Reference line to right edge, m (segment roads): a number or `[s, width]` stations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right_width: Option<WidthSpec>,
    /// The reference line's pieces (segment roads).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub segments: Vec<SegmentFile>,
    /// OpenDRIVE file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xodr: Option<String>,
    /// Route through the OpenDRIVE file: `"ROAD:LANE"` strings (see [`source::xodr`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<Vec<String>>,
    /// Drivable area around the route's lane: `lane`, `carriageway` (default) or `road`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<String>,
    /// Road s on the route's first road where the route starts, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_s: Option<f64>,
    /// Length of the route, m (lane-centre arc length; default: as far as it goes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// CommonRoad file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commonroad: Option<String>,
    /// The CommonRoad route's lanelet ids (one id: follow unique successors).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lanelets: Option<Vec<i64>>,
    /// Whether the CommonRoad file's static obstacles are used: `static` (default) or `none`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<String>,
}

/// One entry of `road.segments`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
#[allow(missing_docs)]
pub enum SegmentFile {
    Line {
        length: f64,
    },
    Arc {
        length: f64,
        curvature: f64,
    },
    Clothoid {
        length: f64,
        curvature_start: f64,
        curvature_end: f64,
    },
}

impl SegmentFile {
    fn spec(self) -> SegmentSpec {
        match self {
            SegmentFile::Line { length } => SegmentSpec::Line { length },
            SegmentFile::Arc { length, curvature } => SegmentSpec::Arc { length, curvature },
            SegmentFile::Clothoid {
                length,
                curvature_start,
                curvature_end,
            } => SegmentSpec::Clothoid {
                length,
                curvature_start,
                curvature_end,
            },
        }
    }
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Cartesian polygon.
    pub polygon: Vec<[f64; 2]>,
    /// `"left"` or `"right"`: the side the vehicle passes it on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pass: Option<String>,
}

/// `[planner]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Objective name or alias.
    #[serde(default = "default_objective")]
    pub objective: String,
    /// `K` of weighted-centering.
    #[serde(default = "default_k")]
    pub k: f64,
    /// Sampling distance, m.
    #[serde(default = "default_ds")]
    pub ds: f64,
    /// Planning horizon, m (default: the whole road).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<f64>,
    /// Initial state and input.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Safety margin, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Wall-clock budget of a plan, s (DESIGN "Bounded time"; default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_time: Option<f64>,
}

fn default_objective() -> String {
    "j3".into()
}
fn default_k() -> f64 {
    0.45
}
fn default_ds() -> f64 {
    0.1
}

impl Default for PlannerSpec {
    fn default() -> Self {
        PlannerSpec {
            objective: default_objective(),
            k: default_k(),
            ds: default_ds(),
            horizon: None,
            initial: InitialSpec::default(),
            margin: None,
            max_time: None,
        }
    }
}

/// `planner.initial`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct InitialSpec {
    #[serde(default)]
    pub e_y: f64,
    #[serde(default)]
    pub e_psi: f64,
    #[serde(default)]
    pub beta: f64,
    #[serde(default)]
    pub kappa: f64,
}

impl Scenario {
    /// Parses TOML; `origin` names the source in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario> {
        toml::from_str(text).map_err(|e| Error::Parse {
            file: origin.to_string(),
            message: describe_toml_error(text, &e),
        })
    }

    /// Reads and parses a file.
    pub fn from_file(path: &Path) -> Result<Scenario> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::io(path.display().to_string(), e))?;
        let mut sc = Self::from_toml(&text, &path.display().to_string())?;
        sc.base_dir = path.parent().map(Path::to_path_buf);
        Ok(sc)
    }

    /// TOML text of the scenario: arrays inline, long ones one element per line.
    pub fn to_toml(&self) -> String {
        match toml::to_string(self) {
            Ok(text) => text.lines().map(|l| break_long_array(l) + "\n").collect(),
            Err(e) => format!("# could not serialise: {e}\n"),
        }
    }

    /// The vehicle after preset and overrides, validated.
    pub fn vehicle(&self) -> Result<Vehicle> {
        let v = self.vehicle.build()?;
        v.validate().map_err(|e| self.vehicle.in_its_own_terms(e))?;
        Ok(v)
    }

    /// The road, validated.
    pub fn road(&self) -> Result<Road> {
        self.built_road().map(|b| b.road)
    }

    /// The road as its source builds it, with the source's obstacles and notes.
    pub fn built_road(&self) -> Result<SourceRoad> {
        self.road.source()?.build(self.base_dir.as_deref())
    }

    /// Notes on how the road was built (for a map: the route, its fit, the obstacles on it).
    pub fn road_notes(&self) -> Result<Vec<String>> {
        self.built_road().map(|b| b.notes)
    }

    /// Values that are valid but likely mistakes, one sentence each (printed as warnings).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.planner.ds > 1.0 {
            out.push(format!(
                "planner.ds = {} m is coarse (above 1 m): body points are constrained only at the samples; was it meant in centimetres ({} m)?",
                short(self.planner.ds),
                short(self.planner.ds / 100.0)
            ));
        }
        out
    }

    /// The SQP settings of this scenario: the defaults with `planner.max_time`.
    pub fn settings(&self) -> Result<Settings> {
        Ok(Settings {
            max_time: self.max_time()?,
            ..Settings::default()
        })
    }

    /// `planner.max_time`, checked.
    fn max_time(&self) -> Result<Option<f64>> {
        match self.planner.max_time {
            Some(t) if !t.is_finite() || t <= 0.0 => Err(Error::invalid(
                "planner.max_time",
                format!(
                    "must be a positive finite time in seconds, got {}",
                    short(t)
                ),
            )),
            t => Ok(t),
        }
    }

    /// The optimal-control problem, with command-line overrides applied by the caller
    /// through `planner`.
    pub fn problem(&self) -> Result<Problem> {
        // Validated by the builder, the one validation path (its errors in the file's terms).
        let vehicle = self.vehicle.build()?;
        let SourceRoad {
            road,
            obstacles: source_obstacles,
            user_widths,
            ..
        } = self.built_road()?;
        let pl = &self.planner;
        let objective = Objective::parse(&pl.objective).ok_or_else(|| {
            Error::invalid(
                "planner.objective",
                format!(
                    "unknown objective \"{}\" (known: {})",
                    pl.objective,
                    Objective::ALL
                        .iter()
                        .map(|o| format!("{} / {}", o.name(), o.alias()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        self.max_time()?;
        let init = pl.initial;
        // A rigid vehicle's state has no joint angle; a non-zero one is an error the builder
        // names.
        let initial = if vehicle.units() > 1 || init.beta != 0.0 {
            vec![init.e_y, init.e_psi, init.beta]
        } else {
            vec![init.e_y, init.e_psi]
        };
        let mut builder = Problem::builder(road, vehicle)
            .objective(objective)
            .k(pl.k)
            .ds(pl.ds)
            .initial_state(&initial)
            .initial_kappa(init.kappa)
            .margin(pl.margin.unwrap_or(DEFAULT_MARGIN))
            // Map routes may narrow where a lane ends; their widths are the file's, and such
            // a route ends infeasible with a diagnosis.
            .require_fit(user_widths);
        if let Some(h) = pl.horizon {
            builder = builder.horizon(h);
        }
        for (j, ob) in self.obstacles.iter().enumerate() {
            let name = format!("obstacles[{j}]");
            let obstacle = obstacle_of(&name, ob)?;
            builder = builder.named_obstacle(name, obstacle);
        }
        for (name, ob) in &source_obstacles {
            builder = builder.named_obstacle(name.clone(), obstacle_of(name, ob)?);
        }
        builder
            .build()
            .map_err(|e| self.vehicle.in_its_own_terms(e))
    }
}

/// The obstacle of a TOML table (its polygon is checked with the problem).
fn obstacle_of(name: &str, ob: &ObstacleSpec) -> Result<Obstacle> {
    let pass = match ob.pass.as_deref() {
        None => None,
        Some("left") => Some(Side::Left),
        Some("right") => Some(Side::Right),
        Some(other) => {
            return Err(Error::invalid(
                format!("{name}.pass"),
                format!("must be \"left\" or \"right\", got \"{other}\""),
            ))
        }
    };
    Ok(Obstacle {
        polygon: ob.polygon.clone(),
        pass,
    })
}

/// `key = [a, b, ...]` longer than a line: one top-level element per line.
fn break_long_array(line: &str) -> String {
    const WIDTH: usize = 100;
    let Some((key, value)) = line.split_once(" = [") else {
        return line.to_string();
    };
    if line.len() <= WIDTH || !value.ends_with(']') || key.contains('"') {
        return line.to_string();
    }
    let inner = &value[..value.len() - 1];
    let mut items = Vec::new();
    let (mut depth, mut quoted, mut start) = (0i32, false, 0);
    for (k, ch) in inner.char_indices() {
        match ch {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                items.push(inner[start..k].trim());
                start = k + 1;
            }
            _ => {}
        }
    }
    items.push(inner[start..].trim());
    let mut out = format!("{key} = [\n");
    for item in items.iter().filter(|s| !s.is_empty()) {
        out.push_str(&format!("    {item},\n"));
    }
    out.push(']');
    out
}

pub(crate) fn finite(field: &str, x: f64) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be finite, got {x}")))
    }
}

/// The TOML error with its line and column, and the offending line quoted.
fn describe_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
            let src = text.lines().nth(line - 1).unwrap_or("").trim();
            format!("line {line}, column {col}: {msg} (in `{src}`)")
        }
        None => msg,
    }
}
