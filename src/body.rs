//! Cartesian poses of every unit from the road-aligned state, points on the body rectangles,
//! and the signed lateral offset of any such point with its exact gradient with respect to
//! the state (the paper's function f and its partial derivatives).
//!
//! The gradient chains two facts: the derivative of a point's signed lateral offset with
//! respect to the point itself is the unit left normal at its foot point (the foot point is
//! stationary), and the derivative of the point with respect to the state follows from the
//! rigid-body geometry of the chain below.

use crate::model::{State, MAX_NZ};
use crate::road::{Projection, ReferenceLine};
use crate::vehicle::{Body, Links, Pose, Vehicle, MAX_UNITS};

/// How far a local projection may wander from its hint, m. Larger than any error of the hint
/// (the distance along a body to its reference point differs from the distance along the road
/// by much less than this), smaller than the gap between passes of a self-overlapping road.
pub const PROJECTION_TRAVEL: f64 = 25.0;

/// Gradient with respect to the state (entries past the state dimension zero).
pub type Gradient = [f64; MAX_NZ];

/// A point fixed to one body: `a` metres ahead of the body's axle along its axis and `b`
/// metres to its left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoint {
    /// The body the point belongs to.
    pub body: Body,
    /// Along the body axis from the body's axle (unit 1: its rear axle), m.
    pub a: f64,
    /// Left of the body axis, m.
    pub b: f64,
}

impl BodyPoint {
    /// The axle centre of a unit.
    pub fn axle(body: Body) -> BodyPoint {
        BodyPoint {
            body,
            a: 0.0,
            b: 0.0,
        }
    }
}

/// Points on the outline of every body: all four corners of each rectangle, points along
/// both long sides no more than `spacing` apart, and the mid-points of the short sides.
pub fn outline_points(v: &Vehicle, spacing: f64) -> Vec<BodyPoint> {
    let mut pts = Vec::new();
    for body in v.bodies() {
        let h = 0.5 * v.body_width(body);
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

/// Cartesian poses of every unit and the derivatives needed for gradients, for the state `z`
/// at reference arc length `s`.
#[derive(Debug, Clone, Copy)]
pub struct VehicleFrame {
    /// Reference arc length of the sample.
    pub s: f64,
    /// Axle pose of each unit (entries past the last unit repeat it).
    pub poses: [Pose; MAX_UNITS],
    /// Unit left normal of the reference line at `s` (direction of `dp1/de_y`).
    pub road_normal: [f64; 2],
    /// Curvature of the reference line at `s`.
    pub road_kappa: f64,
    /// `(sin, cos)` of each unit's heading: every body point of the sample needs them.
    trig: [(f64, f64); MAX_UNITS],
    /// The vehicle's links.
    links: Links,
    /// Number of units.
    units: usize,
}

impl VehicleFrame {
    /// Poses from the road-aligned state.
    pub fn new(line: &ReferenceLine, v: &Vehicle, s: f64, z: &State) -> VehicleFrame {
        let f = line.frame(s);
        let road_normal = f.normal();
        let lead = Pose {
            x: f.x + z[0] * road_normal[0],
            y: f.y + z[0] * road_normal[1],
            theta: f.theta + z[1],
        };
        let (poses, trig) = v.poses_trig(lead, &z[2..]);
        VehicleFrame {
            s,
            trig,
            poses,
            road_normal,
            road_kappa: f.kappa,
            links: v.links(),
            units: v.units(),
        }
    }

    /// Unit 1's axle pose.
    pub fn lead(&self) -> Pose {
        self.poses[0]
    }

    /// The last unit's axle pose.
    pub fn last(&self) -> Pose {
        self.poses[self.units - 1]
    }

    /// Cartesian position of a body point.
    pub fn point(&self, p: &BodyPoint) -> [f64; 2] {
        let pose = &self.poses[p.body.0];
        let (s, c) = self.trig[p.body.0];
        [pose.x + p.a * c - p.b * s, pose.y + p.a * s + p.b * c]
    }

    /// Derivative of a body point's position with respect to the state: one column (a 2-vector)
    /// per state component.
    pub fn point_jacobian(&self, p: &BodyPoint) -> [[f64; 2]; MAX_NZ] {
        // P = p1 + sum over the links ahead of M_i t_i - L_{i+1} t_{i+1}, + a t_j + b n_j with
        // theta_i = theta_1 - (beta_1 + .. + beta_{i-1}). Each unit's term turns with its own
        // heading: r_i is its derivative with respect to theta_i.
        let j = p.body.0;
        let links = self.links.as_slice();
        let mut r = [[0.0; 2]; MAX_UNITS];
        for (i, ri) in r.iter_mut().enumerate().take(j + 1) {
            let (si, ci) = self.trig[i];
            // Along-axis distance of this unit's term from its axle, and across.
            let behind = if i == 0 { 0.0 } else { links[i - 1].1 };
            let (along, across) = if i == j {
                (p.a - behind, p.b)
            } else {
                (links[i].0 - behind, 0.0)
            };
            *ri = [-along * si - across * ci, along * ci - across * si];
        }
        let mut out = [[0.0; 2]; MAX_NZ];
        out[0] = self.road_normal;
        // d/de_psi: every heading turns; d/dbeta_k: the headings behind joint k turn back.
        let mut tail = [0.0; 2];
        for i in (0..=j).rev() {
            tail = [tail[0] + r[i][0], tail[1] + r[i][1]];
            if i >= 1 {
                out[1 + i] = [-tail[0], -tail[1]];
            }
        }
        out[1] = r[1..=j]
            .iter()
            .fold(r[0], |acc, ri| [acc[0] + ri[0], acc[1] + ri[1]]);
        out
    }

    /// Arc-length hint for projecting a body point: the sample's `s` plus the point's
    /// station along the (unfolded) vehicle.
    pub fn hint(&self, p: &BodyPoint) -> f64 {
        self.links.station_from(self.s, p.body) + p.a
    }

    /// Signed lateral offset of a body point at its own foot point, and its gradient with
    /// respect to `(e_y, e_psi, beta)`. `hint` overrides [`VehicleFrame::hint`] (e.g. the foot
    /// point found at the previous iterate).
    pub fn lateral(
        &self,
        line: &ReferenceLine,
        p: &BodyPoint,
        hint: Option<f64>,
    ) -> Option<(Projection, Gradient)> {
        self.lateral_full(line, p, hint).map(|(pr, g, _)| (pr, g))
    }

    /// Like [`VehicleFrame::lateral`], also returning the gradient of the foot point's arc
    /// length: `ds/dP = t / (1 - e kappa)` chained with the pose derivatives.
    pub fn lateral_full(
        &self,
        line: &ReferenceLine,
        p: &BodyPoint,
        hint: Option<f64>,
    ) -> Option<(Projection, Gradient, Gradient)> {
        let q = self.point(p);
        let pr = line.project_local(q, hint.unwrap_or_else(|| self.hint(p)), PROJECTION_TRAVEL)?;
        let t = pr.tangent;
        let n = [-t[1], t[0]];
        let inv = 1.0 / (1.0 - pr.e * pr.frame.kappa);
        let j = self.point_jacobian(p);
        let mut ge = [0.0; MAX_NZ];
        let mut gs = [0.0; MAX_NZ];
        for c in 0..MAX_NZ {
            ge[c] = n[0] * j[c][0] + n[1] * j[c][1];
            gs[c] = (t[0] * j[c][0] + t[1] * j[c][1]) * inv;
        }
        Some((pr, ge, gs))
    }
}
