//! Obstacle shapes and their outlines.

use std::f64::consts::PI;

use crate::map::{Point, Pose};

/// Number of sides of the polygon that stands for a circle ([`Shape::outlines`]).
pub const CIRCLE_SIDES: usize = 32;

/// A CommonRoad shape. Several shapes in one `<shape>` element form a group.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A rectangle of `length` along its orientation and `width` across it.
    Rectangle {
        /// Extent along the orientation, m.
        length: f64,
        /// Extent across it, m.
        width: f64,
        /// Centre.
        center: Point,
        /// Orientation of the length axis, rad.
        orientation: f64,
    },
    /// A circle.
    Circle {
        /// Radius, m.
        radius: f64,
        /// Centre.
        center: Point,
    },
    /// A polygon, vertices as in the file (a closing vertex equal to the first is kept).
    Polygon(Vec<Point>),
    /// Several shapes.
    Group(Vec<Shape>),
}

impl Shape {
    /// `rectangle`, `circle`, `polygon` or `shapeGroup`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Rectangle { .. } => "rectangle",
            Shape::Circle { .. } => "circle",
            Shape::Polygon(_) => "polygon",
            Shape::Group(_) => "shapeGroup",
        }
    }

    /// The shape rotated by `pose.orientation` about the origin and moved by
    /// `pose.position`.
    pub fn placed(&self, pose: &Pose) -> Shape {
        let (sn, cs) = pose.orientation.sin_cos();
        let map = |p: &Point| {
            [
                pose.position[0] + cs * p[0] - sn * p[1],
                pose.position[1] + sn * p[0] + cs * p[1],
            ]
        };
        match self {
            Shape::Rectangle {
                length,
                width,
                center,
                orientation,
            } => Shape::Rectangle {
                length: *length,
                width: *width,
                center: map(center),
                orientation: orientation + pose.orientation,
            },
            Shape::Circle { radius, center } => Shape::Circle {
                radius: *radius,
                center: map(center),
            },
            Shape::Polygon(v) => Shape::Polygon(v.iter().map(map).collect()),
            Shape::Group(g) => Shape::Group(g.iter().map(|s| s.placed(pose)).collect()),
        }
    }

    /// Outlines as simple polygons, counter-clockwise, without a closing vertex: one per
    /// shape of a group. A rectangle gives its four corners; a circle the regular
    /// [`CIRCLE_SIDES`]-gon around it (its sides touch the circle, so it covers it); a
    /// polygon its vertices, a closing vertex equal to the first dropped.
    pub fn outlines(&self) -> Vec<Vec<Point>> {
        match self {
            Shape::Rectangle {
                length,
                width,
                center,
                orientation,
            } => {
                let (sn, cs) = orientation.sin_cos();
                let (a, b) = (0.5 * length, 0.5 * width);
                let corner =
                    |u: f64, v: f64| [center[0] + cs * u - sn * v, center[1] + sn * u + cs * v];
                vec![vec![
                    corner(-a, -b),
                    corner(a, -b),
                    corner(a, b),
                    corner(-a, b),
                ]]
            }
            Shape::Circle { radius, center } => {
                let r = radius / (PI / CIRCLE_SIDES as f64).cos();
                vec![(0..CIRCLE_SIDES)
                    .map(|j| {
                        let t = 2.0 * PI * j as f64 / CIRCLE_SIDES as f64;
                        [center[0] + r * t.cos(), center[1] + r * t.sin()]
                    })
                    .collect()]
            }
            Shape::Polygon(v) => {
                let mut v = v.clone();
                if v.len() > 1 && v.first() == v.last() {
                    v.pop();
                }
                if signed_area(&v) < 0.0 {
                    v.reverse();
                }
                vec![v]
            }
            Shape::Group(g) => g.iter().flat_map(Shape::outlines).collect(),
        }
    }
}

/// Signed area of a polygon (positive counter-clockwise), m^2.
pub fn signed_area(v: &[Point]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}
