//! The optimal-control problem (DESIGN "Objectives", the paper's eq. (5)): the road, vehicle,
//! obstacles, objective, discretisation and initial condition, plus the lateral corridor that
//! the road edges and obstacles leave for the bodies.

mod builder;
mod clearance;
mod corridor;
mod evaluate;
mod reach;

pub(crate) use builder::on_road;
pub use builder::{
    ProblemBuilder, MAX_BODY_POINT_SAMPLES, MAX_HEADING_ERROR, MAX_JOINT_ANGLE, MAX_SAMPLES,
};
pub(crate) use clearance::find as find_clearance;
pub use clearance::{ClearanceRecord, CHORD_KEYS, CORNER_KEYS};
pub use corridor::{Bounds, Corridor, ObstacleInfo, ObstacleModel, Side};
pub use evaluate::{Evaluation, Evaluator, PointGradients, PointRecord, SideRange};
pub use reach::MAX_OBSTACLE_DISTANCE;

use crate::body::{outline_points, BodyPoint};
use crate::model::{Model, State};
use crate::road::Road;
use crate::vehicle::Vehicle;

/// The five candidate objectives of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Objective {
    /// `j1`: sum of squared tractor lateral errors.
    TractorCentering,
    /// `j2`: sum of squared trailer-axle lateral errors.
    TrailerCentering,
    /// `j3`: sum of squared `(1-K) e_y + K trailer_e_y`.
    WeightedCentering,
    /// `j4`: the largest |lateral error| of either axle.
    MaxAxleDeviation,
    /// `j5`: the largest |lateral offset| of any point along the long sides of either body.
    MaxSideDeviation,
}

impl Objective {
    /// All objectives in the paper's order.
    pub const ALL: [Objective; 5] = [
        Objective::TractorCentering,
        Objective::TrailerCentering,
        Objective::WeightedCentering,
        Objective::MaxAxleDeviation,
        Objective::MaxSideDeviation,
    ];

    /// Parses a name or alias.
    pub fn parse(name: &str) -> Option<Objective> {
        Self::ALL
            .into_iter()
            .find(|o| o.name() == name || o.alias() == name)
    }

    /// DESIGN name.
    pub fn name(self) -> &'static str {
        match self {
            Objective::TractorCentering => "tractor-centering",
            Objective::TrailerCentering => "trailer-centering",
            Objective::WeightedCentering => "weighted-centering",
            Objective::MaxAxleDeviation => "max-axle-deviation",
            Objective::MaxSideDeviation => "max-side-deviation",
        }
    }

    /// Short alias `j1` .. `j5`.
    pub fn alias(self) -> &'static str {
        match self {
            Objective::TractorCentering => "j1",
            Objective::TrailerCentering => "j2",
            Objective::WeightedCentering => "j3",
            Objective::MaxAxleDeviation => "j4",
            Objective::MaxSideDeviation => "j5",
        }
    }

    /// True for the L-infinity objectives, solved through an epigraph variable.
    pub fn is_epigraph(self) -> bool {
        matches!(
            self,
            Objective::MaxAxleDeviation | Objective::MaxSideDeviation
        )
    }
}

/// An obstacle: a simple polygon in Cartesian coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Vertices, in order (either orientation).
    pub polygon: Vec<[f64; 2]>,
    /// Side on which the vehicle must pass it; `None` lets the planner choose the side with
    /// the wider free gap.
    pub pass: Option<Side>,
}

/// Default lateral safety margin between the bodies and any edge or obstacle, m.
///
/// It covers the bulge of a body side between two of its constraint points on the tightest
/// curve (see [`point_spacing`]) and the motion between two samples; the verifier checks
/// the exact rectangles with no margin.
pub const DEFAULT_MARGIN: f64 = 0.05;

/// The optimal-control problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The road.
    pub road: Road,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// Obstacles; [`Problem::builder`] keeps of each polygon the part a vehicle on the road
    /// can reach (the rest cannot touch a body).
    pub obstacles: Vec<Obstacle>,
    /// Objective.
    pub objective: Objective,
    /// `K` of the weighted-centering objective.
    pub k: f64,
    /// Sampling distance, m.
    pub ds: f64,
    /// Arc length of sample 0.
    pub s0: f64,
    /// Number of intervals N (samples 0..=N).
    pub n: usize,
    /// Initial state.
    pub z0: State,
    /// Fixed first input.
    pub kappa0: f64,
    /// Safety margin, m.
    pub margin: f64,
    /// How the margin from obstacles is kept.
    pub obstacle_model: ObstacleModel,
}

impl Problem {
    /// The spatial model of the vehicle.
    pub fn model(&self) -> Model {
        Model::new(&self.vehicle)
    }

    /// Arc length of sample `i`.
    pub fn s(&self, i: usize) -> f64 {
        self.s0 + i as f64 * self.ds
    }

    /// Spacing of the constraint points along the long sides of the bodies.
    pub fn point_spacing(&self) -> f64 {
        point_spacing(&self.road, self.margin)
    }

    /// Constraint and objective points on both bodies.
    pub fn body_points(&self) -> Vec<BodyPoint> {
        outline_points(&self.vehicle, self.point_spacing())
    }
}

/// Largest spacing of constraint points along a body side such that the side's bulge over a
/// road edge between two points, `d^2 / (8 R)` on an edge of radius `R`, stays within half the
/// margin on the tightest inner edge of the road; at most 1 m (j5's sampling).
pub fn point_spacing(road: &Road, margin: f64) -> f64 {
    let mut r_min = f64::INFINITY;
    for seg in road.line.segments() {
        for k in [seg.k0, seg.k1] {
            if k.abs() > 1e-9 {
                // The edge on the inside of the curve is the tighter one.
                let inner = if k > 0.0 {
                    road.widths.max().0
                } else {
                    road.widths.max().1
                };
                r_min = r_min.min((1.0 / k.abs() - inner).max(0.5));
            }
        }
    }
    // Without a curve no side bulges, whatever the margin (and 0 * inf is no spacing).
    let d = if r_min.is_finite() {
        (4.0 * r_min * margin).sqrt()
    } else {
        f64::INFINITY
    };
    d.clamp(0.2, 1.0)
}
