//! # tractrix-commonroad
//!
//! A reader for CommonRoad scenario files (XML, version 2020a) and a builder of routes
//! through their lanelets, for the tractrix articulated-vehicle path planner. It has no
//! dependency on the rest of tractrix.
//!
//! * [`parse_str`] / [`parse_file`] read a file into a [`CommonRoad`]: lanelets (left and
//!   right bound polylines, predecessors, successors, adjacent lanelets with their driving
//!   direction, types), static obstacles (rectangle, circle, polygon or a group of them, at
//!   their initial pose), dynamic obstacles (listed: id, type, initial position) and the
//!   planning problems' initial states. Traffic signs, lights and intersections are skipped.
//!   Every error names the element, the lanelet or obstacle it belongs to, the attribute or
//!   value and the line.
//! * [`build_route`] chains lanelets into a [`Route`]: the centre polylines (midpoints of the
//!   bounds' vertices), the own bounds and the bounds of the whole road over adjacent
//!   lanelets of both directions. See [`route`].
//! * [`scenario_info`] summarises a file (for `tractrix commonroad info`), [`scenario_svg`]
//!   draws it.
//!
//! ```
//! use tractrix_commonroad::{build_route, parse_str};
//!
//! let xml = r#"<commonRoad commonRoadVersion="2020a" benchmarkID="X">
//!   <lanelet id="1">
//!     <leftBound><point><x>0</x><y>2</y></point><point><x>10</x><y>2</y></point></leftBound>
//!     <rightBound><point><x>0</x><y>-2</y></point><point><x>10</x><y>-2</y></point></rightBound>
//!     <successor ref="2"/>
//!   </lanelet>
//!   <lanelet id="2">
//!     <leftBound><point><x>10</x><y>2</y></point><point><x>20</x><y>2</y></point></leftBound>
//!     <rightBound><point><x>10</x><y>-2</y></point><point><x>20</x><y>-2</y></point></rightBound>
//!     <predecessor ref="1"/>
//!   </lanelet>
//! </commonRoad>"#;
//! let map = parse_str(xml).unwrap();
//! let route = build_route(&map, &[1]).unwrap();
//! assert_eq!(route.lanelets(), vec![1, 2]);
//! assert_eq!(route.centre(), vec![[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]]);
//! ```

#![warn(missing_docs)]

mod error;
mod info;
mod map;
mod parse;
pub mod route;
mod shape;
mod svg;

pub use error::{Error, Location, Result};
pub use info::{containing, min_radius, outline, scenario_info, Info, LaneletInfo, RADIUS_BASE};
pub use map::{
    polyline_length, Adjacent, CommonRoad, Direction, DynamicObstacle, InitialState, Lanelet,
    PlanningProblem, Point, Pose, Side, StaticObstacle,
};
pub use parse::{parse_file, parse_str, VERSIONS};
pub use route::{build_route, Route, RouteEnd, RouteLeg};
pub use shape::{signed_area, Shape, CIRCLE_SIDES};
pub use svg::scenario_svg;
