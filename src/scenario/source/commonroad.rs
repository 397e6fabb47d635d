//! Roads from CommonRoad files: `[road] commonroad = "FILE", lanelets = [...]`.
//!
//! ```toml
//! [road]
//! commonroad = "../shared/data/roads/cr_smoke_straight_static_obstacle.xml"
//! lanelets = [2]         # successive lanelets; one id follows unique successors
//! edges = "road"         # "lane" (default): the route's bounds; "road": with the adjacent
//!                        # lanelets of both directions
//! obstacles = "static"   # "static" (default): the file's static obstacles; "none"
//! ```
//!
//! The route's centre line (midpoints of the lanelet bounds) becomes the reference line,
//! fitted by the clothoid fit shared with OpenDRIVE (`road::source::commonroad`). Static obstacles
//! that reach into the drivable area become obstacles after those of `[[obstacles]]` (one
//! per outline of a shape group); one wholly on one side of the centre line is passed on the
//! other side. The others (beside the route) and all dynamic obstacles are listed in the
//! notes and ignored.

use super::xodr::resolve;
use super::{RoadSource, RoadSpec, SourceRoad};
use crate::error::{Error, Result};
use crate::ocp::on_road;
use crate::road::fit::FitOptions;
use crate::road::source::commonroad::{road_from_lanelets, LaneletEdges, LaneletRoad};
use crate::road::Road;
use crate::scenario::{ObstacleSpec, Scenario};
use std::path::{Path, PathBuf};
use tractrix_commonroad::{build_route, parse_file, CommonRoad, Route};

/// A static obstacle of the file as it entered the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct FileObstacle {
    /// Id of the `staticObstacle`.
    pub id: i64,
    /// Its type (`parkedVehicle`, ...).
    pub kind: String,
    /// One outline of its shape (a shape group gives several).
    pub obstacle: ObstacleSpec,
}

/// A road loaded from a CommonRoad route, with the obstacles and what was done to build it.
#[derive(Debug, Clone)]
pub struct CommonRoadRoad {
    /// The planner road.
    pub road: Road,
    /// The file read.
    pub file: PathBuf,
    /// The file's contents.
    pub map: CommonRoad,
    /// The lanelet route.
    pub route: Route,
    /// The fit of its centre line.
    pub lanelet_road: LaneletRoad,
    /// The drivable area used.
    pub edges: LaneletEdges,
    /// Static obstacles on the road (empty with `obstacles = "none"`).
    pub obstacles: Vec<FileObstacle>,
    /// Static obstacles left out because no part of them is on the road.
    pub off_road: Vec<i64>,
    /// Whether the file's static obstacles were used at all.
    pub static_obstacles: bool,
}

impl CommonRoadRoad {
    /// Human-readable notes on the route, its fit and the obstacles (one line each).
    pub fn notes(&self) -> Vec<String> {
        let r = &self.route;
        let f = &self.lanelet_road.fit;
        let mut out = vec![format!(
            "route {}: lanelets {} ({:.2} m, ends: {}), edges {}",
            self.file.display(),
            r.lanelets()
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" > "),
            r.length(),
            r.end,
            self.edges.name()
        )];
        out.push(format!(
            "reference line: spline through {} of {} centre vertices, {} clothoid pieces, {} width stations, min radius {}; off the file's centre vertices by at most {:.4} m",
            self.lanelet_road.kept,
            self.lanelet_road.vertices,
            f.pieces,
            f.stations,
            radius(f.road.line.max_abs_kappa()),
            self.lanelet_road.max_vertex_offset
        ));
        if r.max_joint_gap > 1e-6 {
            out.push(format!(
                "lanelet centres do not join exactly: largest gap {:.3} m",
                r.max_joint_gap
            ));
        }
        if !f.ramped.is_empty() {
            out.push(format!(
                "{} step(s) of the drivable area made ramps of slope 1 (largest cut {:.2} m)",
                f.ramped.len(),
                f.ramped.iter().map(|c| c.max_cut).fold(0.0, f64::max)
            ));
        }
        for c in &f.clipped {
            out.push(format!(
                "clipped the {} width (inside of a curve) over s = {:.1} .. {:.1} m by up to {:.2} m (|curvature| * width <= 0.9)",
                c.side.name(),
                c.s_start,
                c.s_end,
                c.max_cut
            ));
        }
        if self.static_obstacles {
            out.push(format!(
                "static obstacles: {} on the road{}{}",
                self.obstacles.len(),
                if self.obstacles.is_empty() {
                    String::new()
                } else {
                    format!(
                        " ({})",
                        self.obstacles
                            .iter()
                            .map(|o| format!("{} {}", o.id, o.kind))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                if self.off_road.is_empty() {
                    String::new()
                } else {
                    format!(", {} beside it ignored", self.off_road.len())
                }
            ));
        } else {
            out.push(format!(
                "static obstacles: {} in the file, not used (obstacles = \"none\")",
                self.map.static_obstacles.len()
            ));
        }
        if !self.map.dynamic_obstacles.is_empty() {
            out.push(format!(
                "dynamic obstacles: {} ignored (the planner plans around static obstacles only): {}",
                self.map.dynamic_obstacles.len(),
                self.map
                    .dynamic_obstacles
                    .iter()
                    .map(|o| format!("{} {}", o.id, o.kind))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        for p in &self.map.planning_problems {
            let pos = p.initial.pose.position;
            let on = self.road.line.project_global(pos).filter(|pr| {
                pr.e <= self.road.left_width(pr.s) && pr.e >= -self.road.right_width(pr.s)
            });
            out.push(match on {
                Some(pr) => format!(
                    "planning problem {}: initial state at s = {:.2} m, e_y = {:.2} m, e_psi = {:.3} rad of this route",
                    p.id,
                    pr.s,
                    pr.e,
                    crate::road::wrap_angle(p.initial.pose.orientation - pr.frame.theta)
                ),
                None => format!("planning problem {}: initial state not on this route", p.id),
            });
        }
        out
    }
}

/// Parses `edges` of a CommonRoad road; `field` names the source in errors.
pub fn parse_lanelet_edges(s: &str, field: &str) -> Result<LaneletEdges> {
    match s {
        "lane" => Ok(LaneletEdges::Lane),
        "road" => Ok(LaneletEdges::Road),
        other => Err(Error::invalid(
            field,
            format!("unknown edges \"{other}\" for a CommonRoad road (known: lane, road)"),
        )),
    }
}

/// Parses `obstacles`: whether the file's static obstacles are used.
pub fn parse_obstacles(s: &str, field: &str) -> Result<bool> {
    match s {
        "static" => Ok(true),
        "none" => Ok(false),
        other => Err(Error::invalid(
            field,
            format!("unknown obstacles \"{other}\" (known: static, none)"),
        )),
    }
}

/// A CommonRoad lanelet route, validated: the file and how to build the route through it.
#[derive(Debug, Clone, PartialEq)]
pub struct CommonRoadSource {
    /// The file as written (resolved against the scenario's directory when built).
    pub file: String,
    /// The route's lanelet ids.
    pub lanelets: Vec<i64>,
    /// The drivable area.
    pub edges: LaneletEdges,
    /// Whether the file's static obstacles are used.
    pub use_static: bool,
}

impl CommonRoadSource {
    /// Validates the CommonRoad fields of `[road]`; errors name the field.
    pub fn from_spec(r: &RoadSpec) -> Result<CommonRoadSource> {
        let Some(file) = &r.commonroad else {
            return Err(Error::invalid("road.commonroad", "missing"));
        };
        let Some(lanelets) = &r.lanelets else {
            return Err(Error::invalid(
                "road.lanelets",
                "missing: road.commonroad needs the route's lanelets, e.g. lanelets = [1]",
            ));
        };
        let edges = match &r.edges {
            Some(e) => parse_lanelet_edges(e, "road.edges")?,
            None => LaneletEdges::Lane,
        };
        let use_static = match &r.obstacles {
            Some(o) => parse_obstacles(o, "road.obstacles")?,
            None => true,
        };
        Ok(CommonRoadSource {
            file: file.clone(),
            lanelets: lanelets.clone(),
            edges,
            use_static,
        })
    }

    /// Reads the file, builds the route, fits the road and collects the obstacles on it.
    pub fn load(&self, base_dir: Option<&Path>) -> Result<CommonRoadRoad> {
        let path = resolve(&self.file, base_dir);
        let map = parse_file(&path)
            .map_err(|e| Error::invalid("road.commonroad", format!("{}: {e}", path.display())))?;
        let route = build_route(&map, &self.lanelets)
            .map_err(|e| Error::invalid("road.lanelets", format!("{}: {e}", path.display())))?;
        let lanelet_road = road_from_lanelets(&route, self.edges, &FitOptions::default())?;
        let road = lanelet_road.fit.road.clone();
        let mut obstacles = Vec::new();
        let mut off_road = Vec::new();
        if self.use_static {
            for o in &map.static_obstacles {
                let mut any = false;
                for polygon in o.occupancy().outlines() {
                    if on_road(&polygon, &road) {
                        any = true;
                        obstacles.push(FileObstacle {
                            id: o.id,
                            kind: o.kind.clone(),
                            obstacle: ObstacleSpec {
                                pass: pass_side(&polygon, &road).map(str::to_string),
                                polygon,
                            },
                        });
                    }
                }
                if !any {
                    off_road.push(o.id);
                }
            }
        }
        Ok(CommonRoadRoad {
            road,
            file: path,
            map,
            route,
            lanelet_road,
            edges: self.edges,
            obstacles,
            off_road,
            static_obstacles: self.use_static,
        })
    }

    /// The road, its static obstacles (named `road.commonroad staticObstacle ID` in errors)
    /// and the notes.
    pub fn build(&self, base_dir: Option<&Path>) -> Result<SourceRoad> {
        let c = self.load(base_dir)?;
        Ok(SourceRoad {
            notes: c.notes(),
            obstacles: c
                .obstacles
                .iter()
                .map(|o| {
                    (
                        format!("road.commonroad staticObstacle {}", o.id),
                        o.obstacle.clone(),
                    )
                })
                .collect(),
            road: c.road,
            user_widths: false,
        })
    }
}

impl Scenario {
    /// The road of a CommonRoad scenario with its route, fit and obstacles; an error naming
    /// the field when the scenario has no `road.commonroad` or its fields are wrong.
    pub fn commonroad_road(&self) -> Result<CommonRoadRoad> {
        match self.road.source()? {
            RoadSource::CommonRoad(c) => c.load(self.base_dir.as_deref()),
            _ => Err(Error::invalid("road.commonroad", "missing")),
        }
    }
}

/// The side to pass an obstacle that lies wholly on one side of the route's centre line: the
/// other one (a car parked in the next lane is passed on the route's own side, not by
/// crossing in front of it). `None` when it straddles the line; the planner then takes the
/// wider gap.
fn pass_side(polygon: &[[f64; 2]], road: &Road) -> Option<&'static str> {
    let es: Vec<f64> = polygon
        .iter()
        .filter_map(|p| road.line.project_global(*p).map(|pr| pr.e))
        .collect();
    if es.len() < polygon.len() {
        return None;
    }
    if es.iter().all(|&e| e > 0.0) {
        Some("right")
    } else if es.iter().all(|&e| e < 0.0) {
        Some("left")
    } else {
        None
    }
}

/// `R m` for a curvature, `straight` for none.
fn radius(kappa: f64) -> String {
    if kappa > 0.0 {
        format!("{:.2} m", 1.0 / kappa)
    } else {
        "straight".into()
    }
}
