//! Roads from OpenDRIVE files: `[road] xodr = "FILE", route = [...]`.
//!
//! ```toml
//! [road]
//! xodr = "../shared/data/roads/odr_uturn_culdesac.xodr"   # relative to this file
//! route = ["1:-1", "3:-1", "1:1"]   # ROAD:LANE at the end where the route enters the road
//! edges = "carriageway"             # "lane" | "carriageway" (default) | "road"
//! # start_s = 40.0                  # road s on the first road where the route starts
//! # length = 120.0                  # stop after this much lane-centre arc length
//! ```
//!
//! `route` forms (the lane's side of the road and the file's traffic rule give the driving
//! direction):
//! - one element `["ROAD:LANE"]`: start there and follow successors and junction connecting
//!   roads as long as the way is unique (up to `length`);
//! - `["ROAD:LANE", "ROAD", ...]`: start there and drive through the listed roads in order,
//!   the lanes chosen by the lane links;
//! - `["ROAD:LANE", "ROAD:LANE", ...]`: exactly these lanes.
//!
//! The route's lane centre becomes the reference line and the chosen drivable area the
//! s-dependent widths (`road::source::opendrive`). `start`, `heading`, `left_width`, `right_width`
//! and `segments` must not be given with `xodr`.

use super::{RoadSource, RoadSpec, SourceRoad};
use crate::error::{short, Error, Result};
use crate::road::fit::{FitOptions, FittedRoad};
use crate::road::source::opendrive::road_from_route;
use crate::road::Road;
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};
use tractrix_opendrive::{
    build_route, parse_file, Edges, LaneRef, RouteLine, RouteOptions, RouteSpec,
};

/// Sample step of the route's lane centre, m.
pub const ROUTE_STEP: f64 = 0.25;

/// A road loaded from an OpenDRIVE route, with what was done to build it.
#[derive(Debug, Clone)]
pub struct XodrRoad {
    /// The planner road.
    pub road: Road,
    /// The file read.
    pub file: PathBuf,
    /// The route's lane-centre samples.
    pub route: RouteLine,
    /// The clothoid fit (pieces, smoothed joints, clipped inner widths).
    pub fit: FittedRoad,
}

impl XodrRoad {
    /// Human-readable notes on the route and its fit (one line each).
    pub fn notes(&self) -> Vec<String> {
        let r = &self.route;
        let f = &self.fit;
        let mut out = vec![format!(
            "route {}: {:.2} m through roads {} (lanes {}), ends: {}; lane-centre min radius {:.2} m",
            self.file.display(),
            r.length(),
            r.road_ids().join(" > "),
            r.legs
                .iter()
                .map(|l| format!(
                    "{}{}",
                    l.lanes
                        .iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join("/"),
                    if l.forward { "" } else { " bwd" }
                ))
                .collect::<Vec<_>>()
                .join(", "),
            end_name(&r.end),
            r.min_radius()
        )];
        out.push(format!(
            "reference line: {} clothoid pieces, {} width stations; off the file's lane centre by at most {:.3} m (fit {:.1e} m)",
            f.pieces, f.stations, f.max_offset, f.max_fit_error
        ));
        let big: Vec<_> = f
            .smoothed
            .iter()
            .filter(|s| s.step.abs() >= 1e-3 || s.kink.abs() >= 1e-3)
            .collect();
        if !big.is_empty() {
            out.push(format!(
                "smoothed {} step(s)/kink(s) of the lane centre (largest step {:.3} m, kink {:.4} rad), e.g. at s = {}",
                big.len(),
                big.iter().map(|s| s.step.abs()).fold(0.0, f64::max),
                big.iter().map(|s| s.kink.abs()).fold(0.0, f64::max),
                big.iter()
                    .take(4)
                    .map(|s| format!("{:.1}", s.s))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !f.ramped.is_empty() {
            out.push(format!(
                "{} step(s) of the drivable area made ramps of slope 1 (largest cut {:.2} m), e.g. at s = {}",
                f.ramped.len(),
                f.ramped.iter().map(|c| c.max_cut).fold(0.0, f64::max),
                f.ramped
                    .iter()
                    .take(4)
                    .map(|c| format!("{:.1} {}", c.s_start, c.side.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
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
        out
    }
}

fn end_name(e: &tractrix_opendrive::RouteEnd) -> String {
    use tractrix_opendrive::RouteEnd as E;
    match e {
        E::Complete => "route complete".into(),
        E::DeadEnd => "dead end".into(),
        E::Fork(v) => format!("fork ({})", v.join(", ")),
        E::LoopClosed => "loop closed".into(),
        E::MaxLength => "length reached".into(),
        E::LaneEnds => "lane ends".into(),
    }
}

/// Parses `"carriageway"` etc.; `field` names the source in errors.
pub fn parse_edges(s: &str, field: &str) -> Result<Edges> {
    match s {
        "lane" => Ok(Edges::Lane),
        "carriageway" => Ok(Edges::Carriageway),
        "road" => Ok(Edges::Road),
        other => Err(Error::invalid(
            field,
            format!("unknown edges \"{other}\" (known: lane, carriageway, road)"),
        )),
    }
}

/// Parses route elements (`"ROAD:LANE"` or `"ROAD"`) into a route; `field` names the
/// source in errors (`road.route`).
pub fn parse_route(items: &[String], field: &str) -> Result<RouteSpec> {
    let Some(first) = items.first() else {
        return Err(Error::invalid(
            field,
            "is empty: give at least the start as \"ROAD:LANE\"",
        ));
    };
    let parse = |j: usize, item: &str| -> Result<(String, Option<i32>)> {
        let item = item.trim();
        let (road, lane) = match item.rsplit_once(':') {
            None => (item, None),
            Some((r, l)) => {
                let lane: i32 = l.trim().parse().map_err(|_| {
                    Error::invalid(
                        format!("{field}[{j}]"),
                        format!("\"{item}\": the lane after ':' must be an integer lane id"),
                    )
                })?;
                if lane == 0 {
                    return Err(Error::invalid(
                        format!("{field}[{j}]"),
                        format!("\"{item}\": lane 0 is the centre lane, which cannot be driven"),
                    ));
                }
                (r.trim(), Some(lane))
            }
        };
        if road.is_empty() {
            return Err(Error::invalid(
                format!("{field}[{j}]"),
                format!("\"{item}\": the road id is empty"),
            ));
        }
        Ok((road.to_string(), lane))
    };
    let (road, lane) = parse(0, first)?;
    let Some(lane) = lane else {
        return Err(Error::invalid(
            format!("{field}[0]"),
            format!("\"{first}\": the start needs a lane, \"ROAD:LANE\""),
        ));
    };
    let start = LaneRef::new(road, lane);
    let rest: Vec<(String, Option<i32>)> = items[1..]
        .iter()
        .enumerate()
        .map(|(j, s)| parse(j + 1, s))
        .collect::<Result<_>>()?;
    if rest.is_empty() {
        return Ok(RouteSpec::Follow(start));
    }
    if rest.iter().all(|(_, l)| l.is_some()) {
        let mut v = vec![start];
        v.extend(
            rest.into_iter()
                .map(|(r, l)| LaneRef::new(r, l.unwrap_or(0))),
        );
        return Ok(RouteSpec::Lanes(v));
    }
    if let Some(j) = rest.iter().position(|(_, l)| l.is_some()) {
        return Err(Error::invalid(
            format!("{field}[{}]", j + 1),
            "give a lane (\"ROAD:LANE\") for every element, or for the first only",
        ));
    }
    Ok(RouteSpec::Roads {
        start,
        roads: rest.into_iter().map(|(r, _)| r).collect(),
    })
}

/// An OpenDRIVE lane route, validated: the file and how to build the route through it.
#[derive(Debug, Clone)]
pub struct XodrSource {
    /// The file as written (resolved against the scenario's directory when built).
    pub file: String,
    /// The route.
    pub route: RouteSpec,
    /// The drivable area.
    pub edges: Edges,
    /// Road s on the first road where the route starts, m.
    pub start_s: Option<f64>,
    /// Route length, m.
    pub length: Option<f64>,
}

impl XodrSource {
    /// Validates the OpenDRIVE fields of `[road]`; errors name the field.
    pub fn from_spec(r: &RoadSpec) -> Result<XodrSource> {
        let Some(file) = &r.xodr else {
            return Err(Error::invalid("road.xodr", "missing"));
        };
        let Some(route) = &r.route else {
            return Err(Error::invalid(
                "road.route",
                "missing: road.xodr needs a route, e.g. route = [\"1:-1\"]",
            ));
        };
        let route = parse_route(route, "road.route")?;
        let edges = match &r.edges {
            Some(e) => parse_edges(e, "road.edges")?,
            None => Edges::Carriageway,
        };
        for (name, v) in [("road.start_s", r.start_s), ("road.length", r.length)] {
            if let Some(x) = v {
                if !x.is_finite() || x < 0.0 || (name == "road.length" && x <= 0.0) {
                    return Err(Error::invalid(
                        name,
                        format!("must be a finite distance > 0, got {}", short(x)),
                    ));
                }
            }
        }
        Ok(XodrSource {
            file: file.clone(),
            route,
            edges,
            start_s: r.start_s,
            length: r.length,
        })
    }

    /// Reads the file, builds the route and fits the road.
    pub fn load(&self, base_dir: Option<&Path>) -> Result<XodrRoad> {
        let path = resolve(&self.file, base_dir);
        let net = parse_file(&path)
            .map_err(|e| Error::invalid("road.xodr", format!("{}: {e}", path.display())))?;
        let opts = RouteOptions {
            step: ROUTE_STEP,
            edges: self.edges,
            start_s: self.start_s,
            max_length: self.length,
        };
        let line = build_route(&net, &self.route, &opts)
            .map_err(|e| Error::invalid("road.route", format!("{}: {e}", path.display())))?;
        let fit = road_from_route(&line, &FitOptions::default()).map_err(|e| match e {
            Error::Invalid { message, .. } => Error::invalid("road.route", message),
            other => other,
        })?;
        Ok(XodrRoad {
            road: fit.road.clone(),
            file: path,
            route: line,
            fit,
        })
    }

    /// The road and the notes on its route and fit.
    pub fn build(&self, base_dir: Option<&Path>) -> Result<SourceRoad> {
        let x = self.load(base_dir)?;
        Ok(SourceRoad {
            notes: x.notes(),
            road: x.road,
            obstacles: Vec::new(),
            user_widths: false,
        })
    }
}

impl Scenario {
    /// The road of an OpenDRIVE scenario with its route and fit; an error naming the field
    /// when the scenario has no `road.xodr` or its route fields are wrong.
    pub fn xodr_road(&self) -> Result<XodrRoad> {
        match self.road.source()? {
            RoadSource::OpenDrive(x) => x.load(self.base_dir.as_deref()),
            _ => Err(Error::invalid("road.xodr", "missing")),
        }
    }
}

/// `file` relative to `base` (when given and `file` is relative).
pub(crate) fn resolve(file: &str, base: Option<&Path>) -> PathBuf {
    let p = Path::new(file);
    match base {
        Some(b) if p.is_relative() => b.join(p),
        _ => p.to_path_buf(),
    }
}
