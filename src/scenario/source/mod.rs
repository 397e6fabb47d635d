//! Where a scenario's road comes from. The `[road]` table of the file is one flat TOML table
//! (DESIGN "Scenario file"), read as [`RoadSpec`]; [`RoadSpec::source`] is the one place that
//! decides which source it describes and turns it into a [`RoadSource`]: each variant is the
//! validated input of one source, in its own module, and builds its [`SourceRoad`]:
//!
//! - [`segments`]: line, arc and clothoid pieces with widths;
//! - [`xodr`]: a lane route through an OpenDRIVE file (`xodr`, `route`, `edges`, `start_s`,
//!   `length`);
//! - [`commonroad`]: a lanelet route through a CommonRoad file (`commonroad`, `lanelets`,
//!   `edges`, `obstacles`), with its static obstacles.
//!
//! A field of another source is an error naming it.

pub mod commonroad;
pub mod segments;
pub mod xodr;

use std::path::Path;

use super::{ObstacleSpec, RoadSpec};
use crate::error::{Error, Result};
use crate::road::Road;

/// What a source builds: the road, the obstacles it brings and notes on how it was made.
#[derive(Debug, Clone)]
pub struct SourceRoad {
    /// The planner road.
    pub road: Road,
    /// Obstacles of the source (a CommonRoad file's static obstacles), each with the name
    /// its errors give it; they follow the scenario's `[[obstacles]]`.
    pub obstacles: Vec<(String, ObstacleSpec)>,
    /// Human-readable notes (one line each; empty for a road written as pieces).
    pub notes: Vec<String>,
    /// True when the widths were written by the user: a road narrower than the vehicle is
    /// then an input error. A map's widths are the file's, and a route too narrow for the
    /// vehicle ends infeasible with a diagnosis.
    pub user_widths: bool,
}

/// The road of a scenario, validated, by source.
#[derive(Debug, Clone)]
pub enum RoadSource {
    /// Line, arc and clothoid pieces.
    Segments(segments::Segments),
    /// A lane route through an OpenDRIVE file.
    OpenDrive(xodr::XodrSource),
    /// A lanelet route through a CommonRoad file.
    CommonRoad(commonroad::CommonRoadSource),
}

impl RoadSource {
    /// Builds the road; relative file names are resolved against `base_dir` (the scenario
    /// file's directory), else the working directory.
    pub fn build(&self, base_dir: Option<&Path>) -> Result<SourceRoad> {
        match self {
            RoadSource::Segments(s) => Ok(s.build()),
            RoadSource::OpenDrive(x) => x.build(base_dir),
            RoadSource::CommonRoad(c) => c.build(base_dir),
        }
    }
}

/// The sources, for the field table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Segments,
    OpenDrive,
    CommonRoad,
}

impl Kind {
    /// The field that selects the source.
    fn key(self) -> &'static str {
        match self {
            Kind::Segments => "road.segments",
            Kind::OpenDrive => "road.xodr",
            Kind::CommonRoad => "road.commonroad",
        }
    }
}

impl RoadSpec {
    /// The source this table describes, its fields validated: `commonroad` selects a
    /// CommonRoad route, else `xodr` an OpenDRIVE route, else the table is a road of pieces.
    pub fn source(&self) -> Result<RoadSource> {
        let kind = if self.commonroad.is_some() {
            Kind::CommonRoad
        } else if self.xodr.is_some() {
            Kind::OpenDrive
        } else {
            Kind::Segments
        };
        self.check_fields(kind)?;
        Ok(match kind {
            Kind::Segments => RoadSource::Segments(segments::Segments::from_spec(self)?),
            Kind::OpenDrive => RoadSource::OpenDrive(xodr::XodrSource::from_spec(self)?),
            Kind::CommonRoad => {
                RoadSource::CommonRoad(commonroad::CommonRoadSource::from_spec(self)?)
            }
        })
    }

    /// The fields given, each with the sources it belongs to.
    fn given(&self) -> Vec<(&'static str, &'static [Kind])> {
        use Kind::*;
        [
            ("road.start", self.start != [0.0, 0.0], &[Segments][..]),
            ("road.heading", self.heading != 0.0, &[Segments]),
            ("road.left_width", self.left_width.is_some(), &[Segments]),
            ("road.right_width", self.right_width.is_some(), &[Segments]),
            ("road.segments", !self.segments.is_empty(), &[Segments]),
            ("road.xodr", self.xodr.is_some(), &[OpenDrive]),
            ("road.route", self.route.is_some(), &[OpenDrive]),
            ("road.edges", self.edges.is_some(), &[OpenDrive, CommonRoad]),
            ("road.start_s", self.start_s.is_some(), &[OpenDrive]),
            ("road.length", self.length.is_some(), &[OpenDrive]),
            ("road.commonroad", self.commonroad.is_some(), &[CommonRoad]),
            ("road.lanelets", self.lanelets.is_some(), &[CommonRoad]),
            ("road.obstacles", self.obstacles.is_some(), &[CommonRoad]),
        ]
        .into_iter()
        .filter(|(_, g, _)| *g)
        .map(|(f, _, k)| (f, k))
        .collect()
    }

    /// Errors for a field of another source. Without a map, a map's field is "only used
    /// with" that map; with OpenDRIVE, so is a CommonRoad field; every other foreign field
    /// "cannot be combined" with the map, which gives the reference line and the widths.
    fn check_fields(&self, kind: Kind) -> Result<()> {
        let foreign: Vec<(&str, &[Kind])> = self
            .given()
            .into_iter()
            .filter(|(_, k)| !k.contains(&kind))
            .collect();
        let only_used = match kind {
            Kind::Segments => foreign.first(),
            Kind::OpenDrive => foreign.iter().find(|(_, k)| k.contains(&Kind::CommonRoad)),
            Kind::CommonRoad => None,
        };
        if let Some((field, k)) = only_used {
            return Err(Error::invalid(
                *field,
                format!("is only used with {}", k[0].key()),
            ));
        }
        let (what, gives) = match kind {
            Kind::OpenDrive => ("road.xodr", "an OpenDRIVE route"),
            Kind::CommonRoad => ("road.commonroad", "a CommonRoad route"),
            Kind::Segments => return Ok(()),
        };
        if foreign.is_empty() {
            return Ok(());
        }
        let list: Vec<&str> = foreign.iter().map(|(f, _)| *f).collect();
        Err(Error::invalid(
            what,
            format!(
                "cannot be combined with {}: {gives} gives the reference line and the widths",
                list.join(", ")
            ),
        ))
    }
}
