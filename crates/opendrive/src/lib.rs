//! # tractrix-opendrive
//!
//! A reader for ASAM OpenDRIVE (`.xodr`, versions 1.1 to 1.8) road networks
//! and a builder of lane-centre lines along routes, for the tractrix
//! articulated-vehicle path planner. It has no dependency on the rest of
//! tractrix.
//!
//! * [`parse_str`] / [`parse_file`] read a file into a [`Network`]: header,
//!   roads (links, plan view, lane offset, lane sections with lane widths or
//!   borders and lane links) and junctions. Elevation, superelevation, shape,
//!   objects and signals are ignored.
//! * All positions are shifted to a local origin ([`Network::origin`], by
//!   default the first geometry's start point) so that numbers stay small even
//!   for UTM-sized coordinates.
//! * [`Road::reference`], [`Road::lane_offset`], [`Road::lane_borders`],
//!   [`Road::lane_type_at`] and [`Road::point_at`] evaluate a road. See
//!   [`geometry`] for how each geometry kind is evaluated.
//! * [`build_route`] samples the centre of a lane along a [`RouteSpec`] into a
//!   [`RouteLine`] with position, heading, curvature and drivable widths. See
//!   [`route`] for the driving-direction and linking rules, and [`routes`]
//!   for routes in the project's test files.
//! * [`network_info`] summarises a network (for `xodr info`), and
//!   [`network_svg`] draws it.
//!
//! Sign conventions: t is positive to the left of the reference line, left
//! lanes have positive ids, curvature is positive when turning left.
//!
//! ```
//! use tractrix_opendrive::{build_route, parse_str, LaneRef, RouteOptions, RouteSpec};
//!
//! let xodr = r#"<OpenDRIVE><header revMajor="1" revMinor="6"/>
//!   <road id="1" length="100" junction="-1">
//!     <planView><geometry s="0" x="0" y="0" hdg="0" length="100"><arc curvature="0.01"/></geometry></planView>
//!     <lanes><laneSection s="0">
//!       <center><lane id="0" type="none"/></center>
//!       <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></right>
//!     </laneSection></lanes>
//!   </road></OpenDRIVE>"#;
//! let net = parse_str(xodr).unwrap();
//! let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("1", -1)), &RouteOptions::default()).unwrap();
//! // lane centre 1.75 m outside a 100 m radius: radius 101.75 m
//! assert!((line.samples[10].curvature - 1.0 / 101.75).abs() < 1e-9);
//! ```

#![warn(missing_docs)]

mod error;
pub mod geometry;
mod info;
mod network;
mod parse;
mod road;
pub mod route;
mod svg;

#[doc = include_str!("../ROUTES.md")]
pub mod routes {}

pub use error::{Error, Location, Result};
pub use geometry::{Cubic, Geometry, GeometryKind, PRange, RefPose, DEGENERATE_LENGTH};
pub use info::{
    network_info, GeometryCounts, JunctionInfo, LaneInfo, NetworkInfo, RoadInfo, SectionInfo,
};
pub use network::{
    Connection, ContactPoint, ElementType, Header, Junction, Lane, LaneLink, LaneSection, LaneType,
    Network, PolyRecord, Road, RoadLink, TrafficRule,
};
pub use parse::{parse_file, parse_str, parse_str_with, ParseOptions};
pub use road::{offset_curve_curvature, offset_curve_speed, LaneBorders, LaneSpan, Lateral};
pub use route::{
    build_route, Edges, LaneRef, RouteEnd, RouteJoint, RouteLeg, RouteLine, RouteOptions,
    RouteSample, RouteSpec,
};
pub use svg::network_svg;
