//! Tractor-trailer parameters, the presets of the paper's Tables 1 and 2, and body geometry.

use crate::error::{Error, Result};

/// Geometry and steering limits of a tractor with one semitrailer on an off-axle hitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Tractor wheelbase L1, m.
    pub wheelbase: f64,
    /// Front overhang of the tractor ahead of its front axle, L1f, m.
    pub front_overhang: f64,
    /// Rear overhang of the tractor behind its rear axle, L1r, m.
    pub rear_overhang: f64,
    /// Signed hitch offset M1, m: NEGATIVE when the hitch is behind the tractor's rear axle.
    pub hitch_offset: f64,
    /// Width of both bodies, m.
    pub width: f64,
    /// Hitch to trailer axle, L2, m.
    pub trailer_length: f64,
    /// Trailer overhang behind its axle, L2r, m.
    pub trailer_rear_overhang: f64,
    /// Largest |tractor curvature|, 1/m.
    pub max_curvature: f64,
    /// Largest |d kappa / ds| per metre of reference arc length, 1/m^2.
    pub max_curvature_rate: f64,
}

/// The two bodies of a tractor-trailer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Body {
    /// The towing unit.
    Tractor,
    /// The semitrailer.
    Trailer,
}

impl Body {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Body::Tractor => "tractor",
            Body::Trailer => "trailer",
        }
    }
}

/// Names of the built-in vehicle presets.
pub const PRESETS: [&str; 2] = ["scania-24m", "cebon-17m"];

impl Vehicle {
    /// The 24 m Scania combination of the paper's Table 1.
    pub fn scania_24m() -> Vehicle {
        Vehicle {
            wheelbase: 3.78,
            front_overhang: 1.46,
            rear_overhang: 1.64,
            hitch_offset: -0.30,
            width: 2.54,
            trailer_length: 13.97,
            trailer_rear_overhang: 4.50,
            max_curvature: 0.1,
            max_curvature_rate: 0.1,
        }
    }

    /// The 17 m combination of the paper's Table 2 (after Jujnovich and Cebon).
    pub fn cebon_17m() -> Vehicle {
        Vehicle {
            wheelbase: 3.47,
            front_overhang: 1.16,
            rear_overhang: 1.34,
            hitch_offset: -0.30,
            width: 2.54,
            trailer_length: 9.40,
            trailer_rear_overhang: 3.03,
            max_curvature: 0.1,
            max_curvature_rate: 0.1,
        }
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Option<Vehicle> {
        match name {
            "scania-24m" => Some(Self::scania_24m()),
            "cebon-17m" => Some(Self::cebon_17m()),
            _ => None,
        }
    }

    /// Checks every parameter; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("wheelbase", self.wheelbase),
            ("width", self.width),
            ("trailer_length", self.trailer_length),
            ("max_curvature", self.max_curvature),
            ("max_curvature_rate", self.max_curvature_rate),
        ];
        for (field, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return Err(Error::invalid(
                    format!("vehicle.{field}"),
                    format!("must be a positive finite number, got {v}"),
                ));
            }
        }
        let non_negative = [
            ("front_overhang", self.front_overhang),
            ("rear_overhang", self.rear_overhang),
            ("trailer_rear_overhang", self.trailer_rear_overhang),
        ];
        for (field, v) in non_negative {
            if !v.is_finite() || v < 0.0 {
                return Err(Error::invalid(
                    format!("vehicle.{field}"),
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        if !self.hitch_offset.is_finite() || self.hitch_offset.abs() >= self.trailer_length {
            return Err(Error::invalid(
                "vehicle.hitch_offset",
                format!(
                    "must be finite and shorter than trailer_length ({}), got {}",
                    self.trailer_length, self.hitch_offset
                ),
            ));
        }
        if self.max_curvature * self.wheelbase >= 10.0 {
            return Err(Error::invalid(
                "vehicle.max_curvature",
                format!(
                    "{} 1/m means a steering angle above 84 degrees for wheelbase {} m",
                    self.max_curvature, self.wheelbase
                ),
            ));
        }
        Ok(())
    }

    /// Longitudinal extent of a body along its own axis, from its reference point
    /// (rear axle for the tractor, trailer axle for the trailer): `(rear, front)`, rear <= 0.
    pub fn body_extent(&self, body: Body) -> (f64, f64) {
        match body {
            Body::Tractor => (-self.rear_overhang, self.wheelbase + self.front_overhang),
            Body::Trailer => (-self.trailer_rear_overhang, self.trailer_length),
        }
    }

    /// Overall length of the combination from the trailer's rear to the tractor's front when
    /// straight.
    pub fn overall_length(&self) -> f64 {
        let front = self.wheelbase + self.front_overhang;
        let rear = -self.hitch_offset + self.trailer_length + self.trailer_rear_overhang;
        front + rear.max(self.rear_overhang)
    }
}

/// Pose of a body's reference point: position and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

impl Pose {
    /// The point `a` ahead along the axis and `b` to the left of it.
    pub fn point(&self, a: f64, b: f64) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [self.x + a * c - b * s, self.y + a * s + b * c]
    }
}

/// Trailer-axle pose from the tractor's rear-axle pose and the joint angle
/// `beta = theta1 - theta2`.
pub fn trailer_pose(v: &Vehicle, tractor: Pose, beta: f64) -> Pose {
    let theta2 = tractor.theta - beta;
    let hx = tractor.x + v.hitch_offset * tractor.theta.cos();
    let hy = tractor.y + v.hitch_offset * tractor.theta.sin();
    Pose {
        x: hx - v.trailer_length * theta2.cos(),
        y: hy - v.trailer_length * theta2.sin(),
        theta: theta2,
    }
}

/// The four corners of a body's rectangle, counter-clockwise from rear right.
pub fn body_corners(v: &Vehicle, body: Body, pose: Pose) -> [[f64; 2]; 4] {
    let (r, f) = v.body_extent(body);
    let h = 0.5 * v.width;
    [
        pose.point(r, -h),
        pose.point(f, -h),
        pose.point(f, h),
        pose.point(r, h),
    ]
}
