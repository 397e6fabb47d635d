//! # tractrix
//!
//! Optimisation-based on-road path planning for articulated vehicles, after Oliveira,
//! Ljungqvist, Lima and Wahlberg, "Optimization-Based On-Road Path Planning for Articulated
//! Vehicles" (IFAC 2020). The conventions and file formats are those of `DESIGN.md`.
//!
//! Data flows one way through the modules:
//! [`road`] (reference line, edges, projection) and [`vehicle`] (parameters, bodies) feed
//! [`model`] (spatial kinematics and their Jacobians) and [`body`] (body points and their
//! lateral offsets with gradients); [`ocp`] states the optimal-control problem on top of them;
//! [`qp`] solves one convex QP behind the [`qp::QpBackend`] trait; [`sqp`] iterates those QPs
//! to a plan; [`metrics`] and [`verify`] evaluate the returned plan independently;
//! [`scenario`] reads and writes the TOML inputs, [`output`] the `path.csv` / `report.json`
//! outputs and [`figures`] the SVG figures.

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
pub mod qp;
pub mod regulation;
pub mod scenario;
pub mod sqp;
pub mod verify;
pub mod viewer;
pub mod widening;
