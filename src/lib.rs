//! # tractrix
//!
//! Optimisation-based on-road path planning for articulated vehicles, after Oliveira,
//! Ljungqvist, Lima and Wahlberg, "Optimization-Based On-Road Path Planning for Articulated
//! Vehicles" (IFAC 2020). The conventions and file formats are those of `DESIGN.md`.
//!
//! ## Quick start
//!
//! A road, a vehicle, a problem (validated when it is built) and a planner; the plan comes
//! back with its status, the independent check's verdict and its metrics.
//!
//! ```
//! use tractrix::ocp::{Objective, Problem};
//! use tractrix::pipeline::PlanStatus;
//! use tractrix::planner::{Planner, PlannerSettings};
//! use tractrix::road::{ReferenceLine, Road, SegmentSpec, Widths};
//! use tractrix::vehicle::Preset;
//!
//! // 40 m straight, a quarter circle of radius 20 m to the left, 30 m straight; 5 m each side.
//! let pieces = [
//!     SegmentSpec::Line { length: 40.0 },
//!     SegmentSpec::Arc { length: 31.416, curvature: 0.05 },
//!     SegmentSpec::Line { length: 30.0 },
//! ];
//! let line = ReferenceLine::new((0.0, 0.0), 0.0, &pieces);
//! let road = Road::new(line, Widths::Constant { left: 5.0, right: 5.0 });
//! let vehicle = Preset::find("scania-24m").expect("a preset").vehicle();
//! let problem = Problem::builder(road, vehicle)
//!     .objective(Objective::WeightedCentering)
//!     .k(0.45)
//!     .ds(0.2)
//!     .build()?;
//! let mut planner = Planner::new(problem, PlannerSettings::default())?;
//! let outcome = planner.plan();
//! assert_eq!(outcome.checked.status, PlanStatus::Optimal);
//! assert!(outcome.checked.verified);
//! println!("swept {:.2} m left of the line", outcome.metrics.max_left);
//! # Ok::<(), tractrix::Error>(())
//! ```
//!
//! ## Replanning on board
//!
//! Each cycle: the measured pose in road coordinates ([`road::RoadFrame`]), a plan of the
//! window ahead warm-started from the last one ([`planner::Planner::replan`]), and a few
//! metres of it driven. Here the "measurement" is the plan's own pose 2 m on.
//!
//! ```
//! # use tractrix::ocp::Problem;
//! # use tractrix::planner::{Planner, PlannerSettings};
//! # use tractrix::road::{ReferenceLine, Road, RoadFrame, SegmentSpec, Widths};
//! # use tractrix::vehicle::Preset;
//! # let pieces = [
//! #     SegmentSpec::Line { length: 40.0 },
//! #     SegmentSpec::Arc { length: 31.416, curvature: 0.05 },
//! #     SegmentSpec::Line { length: 30.0 },
//! # ];
//! # let road = Road::new(ReferenceLine::new((0.0, 0.0), 0.0, &pieces),
//! #     Widths::Constant { left: 5.0, right: 5.0 });
//! # let vehicle = Preset::find("scania-24m").expect("a preset").vehicle();
//! let problem = Problem::builder(road.clone(), vehicle).ds(0.2).build()?;
//! let settings = PlannerSettings { window: 40.0, ..PlannerSettings::default() };
//! let mut planner = Planner::new(problem, settings)?;
//! let mut frame = RoadFrame::new(&road.line);
//! let (mut s, mut state, mut kappa) = (0.0, vec![0.0, 0.0, 0.0], 0.0);
//! while s < road.length() - 10.0 {
//!     let outcome = planner.replan(s, &state, kappa)?;
//!     assert!(outcome.verified);
//!     let (ahead, next) = (10, &outcome.plan.samples[10]); // 2 m at ds = 0.2
//!     let [tractor, trailer, ..] = next.poses;
//!     let measured = frame.state_from_pose(tractor.x, tractor.y, &[tractor.theta, trailer.theta])?;
//!     s = measured.s;
//!     state = measured.state[..3].to_vec();
//!     kappa = outcome.solution.kappas[ahead];
//! }
//! # Ok::<(), tractrix::Error>(())
//! ```
//!
//! ## Modules
//!
//! Data flows one way through the modules:
//! [`road`] (reference line, edges, projection) and [`vehicle`] (parameters, bodies) feed
//! [`model`] (spatial kinematics and their Jacobians) and [`body`] (body points and their
//! lateral offsets with gradients); [`ocp`] states the optimal-control problem on top of them;
//! [`qp`] solves one convex QP behind the [`qp::QpBackend`] trait; [`sqp`] iterates those QPs
//! to a plan; [`pipeline`] checks ([`verify`]) and measures ([`metrics`]) it; [`planner`]
//! keeps the workspace between plans for replanning, and [`drive`] closes that loop on a truth
//! model of the vehicle (`tractrix drive`); [`scenario`] reads and writes the TOML
//! inputs, [`output`] the `path.csv` / `report.json` outputs and [`figures`] the SVG figures.

#![warn(missing_docs)]
// Index loops over the 3-state / 4-column stage blocks mirror the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod body;
pub mod drive;
pub mod error;
pub mod evaluation;
pub mod model;
pub mod road;
pub mod vehicle;

pub use error::{Error, Result};
pub mod figures;
pub mod metrics;
pub mod ocp;
pub mod output;
pub mod pipeline;
pub mod plan;
pub mod planner;
pub mod qp;
pub mod regulation;
pub mod scenario;
pub mod sqp;
pub mod verify;
pub mod viewer;
pub mod widening;
