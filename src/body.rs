//! Cartesian poses of both bodies from the road-aligned state, points on the body rectangles,
//! and the signed lateral offset of any such point with its exact gradient with respect to
//! `(e_y, e_psi, beta)` (the paper's function f and its partial derivatives).
//!
//! The gradient chains two facts: the derivative of a point's signed lateral offset with
//! respect to the point itself is the unit left normal at its foot point (the foot point is
//! stationary), and the derivative of the point with respect to the state follows from the
//! rigid-body geometry below.

use crate::model::State;
use crate::road::{Projection, ReferenceLine};
use crate::vehicle::{trailer_pose, Body, Pose, Vehicle};

/// How far a local projection may wander from its hint, m. Larger than any error of the hint
/// (the distance along a body to its reference point differs from the distance along the road
/// by much less than this), smaller than the gap between passes of a self-overlapping road.
pub const PROJECTION_TRAVEL: f64 = 25.0;

/// A point fixed to one body: `a` metres ahead of the body's reference point along its axis
/// and `b` metres to its left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoint {
    /// The body the point belongs to.
    pub body: Body,
    /// Along the body axis from the rear axle (tractor) or trailer axle (trailer), m.
    pub a: f64,
    /// Left of the body axis, m.
    pub b: f64,
}

/// Points on the outline of both bodies: all four corners of each rectangle, points along
/// both long sides no more than `spacing` apart, and the mid-points of the short sides.
pub fn outline_points(v: &Vehicle, spacing: f64) -> Vec<BodyPoint> {
    let mut pts = Vec::new();
    let h = 0.5 * v.width;
    for body in [Body::Tractor, Body::Trailer] {
        let (r, f) = v.body_extent(body);
        let n = ((f - r) / spacing).ceil().max(1.0) as usize;
        for side in [-h, h] {
            for j in 0..=n {
                pts.push(BodyPoint {
                    body,
                    a: r + (f - r) * j as f64 / n as f64,
                    b: side,
                });
            }
        }
        pts.push(BodyPoint { body, a: r, b: 0.0 });
        pts.push(BodyPoint { body, a: f, b: 0.0 });
    }
    pts
}

/// Cartesian poses of both bodies and the derivatives needed for gradients, for the state `z`
/// at reference arc length `s`.
#[derive(Debug, Clone, Copy)]
pub struct VehicleFrame {
    /// Reference arc length of the sample.
    pub s: f64,
    /// Tractor rear-axle pose.
    pub tractor: Pose,
    /// Trailer-axle pose.
    pub trailer: Pose,
    /// Unit left normal of the reference line at `s` (direction of `dp1/de_y`).
    pub road_normal: [f64; 2],
    hitch_offset: f64,
    trailer_length: f64,
}

impl VehicleFrame {
    /// Poses from the road-aligned state.
    pub fn new(line: &ReferenceLine, v: &Vehicle, s: f64, z: &State) -> VehicleFrame {
        let f = line.frame(s);
        let p = f.offset(z[0]);
        let tractor = Pose {
            x: p[0],
            y: p[1],
            theta: f.theta + z[1],
        };
        VehicleFrame {
            s,
            tractor,
            trailer: trailer_pose(v, tractor, z[2]),
            road_normal: f.normal(),
            hitch_offset: v.hitch_offset,
            trailer_length: v.trailer_length,
        }
    }

    /// Cartesian position of a body point.
    pub fn point(&self, p: &BodyPoint) -> [f64; 2] {
        match p.body {
            Body::Tractor => self.tractor.point(p.a, p.b),
            Body::Trailer => self.trailer.point(p.a, p.b),
        }
    }

    /// Derivative of a body point's position with respect to `(e_y, e_psi, beta)`:
    /// columns of a 2x3 matrix.
    pub fn point_jacobian(&self, p: &BodyPoint) -> [[f64; 2]; 3] {
        let ng = self.road_normal;
        match p.body {
            Body::Tractor => {
                let (s1, c1) = self.tractor.theta.sin_cos();
                // d/dtheta1 of a t1 + b n1 = a n1 - b t1.
                let dth = [-p.a * s1 - p.b * c1, p.a * c1 - p.b * s1];
                [ng, dth, [0.0, 0.0]]
            }
            Body::Trailer => {
                let (s1, c1) = self.tractor.theta.sin_cos();
                let (s2, c2) = self.trailer.theta.sin_cos();
                let m = self.hitch_offset;
                let a = p.a - self.trailer_length;
                // P = p1 + M1 t1 + (a - L2) t2 + b n2 with theta2 = theta1 - beta.
                let d2 = [-a * s2 - p.b * c2, a * c2 - p.b * s2];
                let dth1 = [-m * s1 + d2[0], m * c1 + d2[1]];
                [ng, dth1, [-d2[0], -d2[1]]]
            }
        }
    }

    /// Arc-length hint for projecting a body point: the sample's `s` minus the point's
    /// distance behind the tractor's rear axle along the (unfolded) vehicle.
    pub fn hint(&self, p: &BodyPoint) -> f64 {
        match p.body {
            Body::Tractor => self.s + p.a,
            Body::Trailer => self.s + self.hitch_offset - self.trailer_length + p.a,
        }
    }

    /// Signed lateral offset of a body point at its own foot point, and its gradient with
    /// respect to `(e_y, e_psi, beta)`. `hint` overrides [`VehicleFrame::hint`] (e.g. the foot
    /// point found at the previous iterate).
    pub fn lateral(
        &self,
        line: &ReferenceLine,
        p: &BodyPoint,
        hint: Option<f64>,
    ) -> Option<(Projection, [f64; 3])> {
        self.lateral_full(line, p, hint).map(|(pr, g, _)| (pr, g))
    }

    /// Like [`VehicleFrame::lateral`], also returning the gradient of the foot point's arc
    /// length: `ds/dP = t / (1 - e kappa)` chained with the pose derivatives.
    pub fn lateral_full(
        &self,
        line: &ReferenceLine,
        p: &BodyPoint,
        hint: Option<f64>,
    ) -> Option<(Projection, [f64; 3], [f64; 3])> {
        let q = self.point(p);
        let pr = line.project_local(q, hint.unwrap_or_else(|| self.hint(p)), PROJECTION_TRAVEL)?;
        let n = pr.frame.normal();
        let t = pr.frame.tangent();
        let inv = 1.0 / (1.0 - pr.e * pr.frame.kappa);
        let j = self.point_jacobian(p);
        let mut ge = [0.0; 3];
        let mut gs = [0.0; 3];
        for c in 0..3 {
            ge[c] = n[0] * j[c][0] + n[1] * j[c][1];
            gs[c] = (t[0] * j[c][0] + t[1] * j[c][1]) * inv;
        }
        Some((pr, ge, gs))
    }
}

/// The trailer axle as a body point.
pub const TRAILER_AXLE: BodyPoint = BodyPoint {
    body: Body::Trailer,
    a: 0.0,
    b: 0.0,
};

/// The tractor rear axle as a body point.
pub const TRACTOR_AXLE: BodyPoint = BodyPoint {
    body: Body::Tractor,
    a: 0.0,
    b: 0.0,
};
