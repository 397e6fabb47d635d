//! What a CommonRoad file holds, as read: lanelets, obstacles and planning problems.

use std::collections::HashMap;

use crate::shape::Shape;

/// A point `[x, y]`, m.
pub type Point = [f64; 2];

/// A CommonRoad scenario: the road network (lanelets), the obstacles and the planning
/// problems. Traffic signs, traffic lights and intersections are not read.
#[derive(Debug, Clone, PartialEq)]
pub struct CommonRoad {
    /// `commonRoadVersion` of the root element (`2020a`).
    pub version: String,
    /// `benchmarkID` of the root element.
    pub benchmark_id: String,
    /// Lanelets in file order.
    pub lanelets: Vec<Lanelet>,
    /// Static obstacles in file order.
    pub static_obstacles: Vec<StaticObstacle>,
    /// Dynamic obstacles in file order (the planner ignores them).
    pub dynamic_obstacles: Vec<DynamicObstacle>,
    /// Planning problems in file order.
    pub planning_problems: Vec<PlanningProblem>,
    /// Index into `lanelets` by id.
    pub(crate) lanelet_index: HashMap<i64, usize>,
}

impl CommonRoad {
    /// The lanelet with this id.
    pub fn lanelet(&self, id: i64) -> Option<&Lanelet> {
        self.lanelet_index.get(&id).map(|&i| &self.lanelets[i])
    }
}

/// Driving direction of an adjacent lanelet relative to the lanelet it is adjacent to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Both are driven the same way.
    Same,
    /// The neighbour is driven the other way (its bounds run backwards).
    Opposite,
}

impl Direction {
    /// `same` or `opposite`, as in the file.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Same => "same",
            Direction::Opposite => "opposite",
        }
    }
}

/// A lanelet beside another one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Adjacent {
    /// Id of the neighbour.
    pub lanelet: i64,
    /// Its driving direction relative to this lanelet.
    pub direction: Direction,
}

/// A lanelet: a lane piece between a left and a right bound, both given as polylines in the
/// driving direction with the same number of vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Lanelet {
    /// Id.
    pub id: i64,
    /// Left bound, in the driving direction.
    pub left: Vec<Point>,
    /// Right bound, in the driving direction.
    pub right: Vec<Point>,
    /// Lanelets this one continues.
    pub predecessors: Vec<i64>,
    /// Lanelets that continue this one.
    pub successors: Vec<i64>,
    /// Neighbour on the left.
    pub adjacent_left: Option<Adjacent>,
    /// Neighbour on the right.
    pub adjacent_right: Option<Adjacent>,
    /// `laneletType` values (`urban`, `highway`, ...).
    pub types: Vec<String>,
    /// Line of the `<lanelet>` start tag.
    pub line: u32,
}

impl Lanelet {
    /// Centre vertices: the midpoints of the left and right bounds' vertices (as
    /// commonroad-io's `center_vertices`).
    pub fn centre(&self) -> Vec<Point> {
        self.left
            .iter()
            .zip(&self.right)
            .map(|(l, r)| [0.5 * (l[0] + r[0]), 0.5 * (l[1] + r[1])])
            .collect()
    }

    /// Length of the centre polyline, m.
    pub fn length(&self) -> f64 {
        polyline_length(&self.centre())
    }

    /// Distances between the left and right vertices: smallest, mean and largest, m.
    pub fn widths(&self) -> (f64, f64, f64) {
        let w: Vec<f64> = self
            .left
            .iter()
            .zip(&self.right)
            .map(|(l, r)| (l[0] - r[0]).hypot(l[1] - r[1]))
            .collect();
        let min = w.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = w.iter().cloned().fold(0.0, f64::max);
        (min, w.iter().sum::<f64>() / w.len().max(1) as f64, max)
    }

    /// The neighbour on `side`.
    pub fn adjacent(&self, side: Side) -> Option<Adjacent> {
        match side {
            Side::Left => self.adjacent_left,
            Side::Right => self.adjacent_right,
        }
    }

    /// The bound on `side`.
    pub fn bound(&self, side: Side) -> &[Point] {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}

/// Left or right, seen in a lanelet's driving direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
}

impl Side {
    /// The other side.
    pub fn flip(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// A position and orientation (an obstacle's or the ego vehicle's initial state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, m.
    pub position: Point,
    /// Orientation, rad.
    pub orientation: f64,
}

/// A static obstacle: a shape at its initial pose.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticObstacle {
    /// Id.
    pub id: i64,
    /// `type` (`parkedVehicle`, `roadBoundary`, ...).
    pub kind: String,
    /// The shape in the obstacle's own frame.
    pub shape: Shape,
    /// The initial pose, which places the shape.
    pub initial: Pose,
}

impl StaticObstacle {
    /// The area it occupies: its shape rotated by the initial orientation about the origin
    /// of its frame and moved to the initial position (as commonroad-io's
    /// `occupancy_at_time(0)`).
    pub fn occupancy(&self) -> Shape {
        self.shape.placed(&self.initial)
    }
}

/// A dynamic obstacle: listed, not planned around.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicObstacle {
    /// Id.
    pub id: i64,
    /// `type` (`car`, `truck`, ...).
    pub kind: String,
    /// Initial position, when it is an exact point.
    pub position: Option<Point>,
}

/// A planning problem: where the ego vehicle starts.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanningProblem {
    /// Id.
    pub id: i64,
    /// The initial state.
    pub initial: InitialState,
    /// Number of goal states.
    pub goals: usize,
}

/// The ego vehicle's initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Position and orientation.
    pub pose: Pose,
    /// Speed, m/s (when given).
    pub velocity: Option<f64>,
    /// Time step (when given).
    pub time: Option<f64>,
}

/// Length of a polyline, m.
pub fn polyline_length(p: &[Point]) -> f64 {
    p.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}
