//! Vehicles as chains of units (DESIGN "Vehicles of more units"): the steered unit 1 (a
//! tractor, a rigid truck, a bus's front section) and up to [`MAX_UNITS`]` - 1` towed units,
//! each hanging on the unit ahead by an off-axle hitch. This module is the one place that
//! knows the layout: how many units there are, where each body's rectangle lies relative to
//! its axle, and how the poses of the units follow from the first one's and the joint angles.

mod presets;

pub use presets::{Preset, PRESETS};

use crate::error::{short, Error, Result};

/// Most units a vehicle may have (the state dimension is `units + 1`).
pub const MAX_UNITS: usize = 4;

/// A towed unit: a semitrailer, a dolly, a drawbar trailer, a bus's rear section.
#[derive(Debug, Clone, PartialEq)]
pub struct Trailer {
    /// Name used in reports (`semitrailer`, `dolly`, ...).
    pub name: String,
    /// Signed offset of the hitch this unit hangs on from the axle of the unit AHEAD, m:
    /// NEGATIVE when the hitch is behind that axle.
    pub hitch_offset: f64,
    /// Hitch to this unit's axle, L, m.
    pub length: f64,
    /// Overhang behind this unit's axle, m.
    pub rear_overhang: f64,
    /// Extent of the body ahead of this unit's axle, m (the hitch it hangs on: `length`).
    pub front: f64,
    /// Body width, m.
    pub width: f64,
}

/// Geometry and steering limits of a vehicle: unit 1's fields, then its towed units front to
/// back.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Name of unit 1 in reports (`tractor`, `truck`, `bus`).
    pub name: String,
    /// Unit 1's wheelbase L1, m.
    pub wheelbase: f64,
    /// Front overhang of unit 1 ahead of its front axle, L1f, m.
    pub front_overhang: f64,
    /// Rear overhang of unit 1 behind its rear axle, L1r, m.
    pub rear_overhang: f64,
    /// Width of unit 1, m (and of the towed units unless they say otherwise).
    pub width: f64,
    /// Largest |unit-1 curvature|, 1/m.
    pub max_curvature: f64,
    /// Largest |d kappa / ds| per metre of reference arc length, 1/m^2.
    pub max_curvature_rate: f64,
    /// The towed units, front to back.
    pub trailers: Vec<Trailer>,
}

/// The links of a chain: per joint `j` (`0` joins units 1 and 2), the hitch offset on unit
/// `j + 1`'s axle and the hitch-to-axle length of the unit hanging on it ([`Vehicle::link`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Links {
    table: [(f64, f64); MAX_UNITS - 1],
    count: usize,
}

impl Links {
    /// The links front to back.
    pub fn as_slice(&self) -> &[(f64, f64)] {
        &self.table[..self.count]
    }

    /// `start` plus the signed distance from unit 1's axle to `body`'s along the straightened
    /// vehicle, added link by link (the arithmetic of every projection hint, kept in one
    /// place).
    pub fn station_from(&self, start: f64, body: Body) -> f64 {
        let mut s = start;
        for &(m, l) in &self.table[..body.0] {
            s = s + m - l;
        }
        s
    }
}

/// One unit of a vehicle, by its position in the chain: `Body(0)` is unit 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Body(pub usize);

impl Body {
    /// Unit 1, the steered one.
    pub const LEAD: Body = Body(0);
}

impl Vehicle {
    /// The 24 m Scania combination of the paper's Table 1.
    pub fn scania_24m() -> Vehicle {
        presets::vehicle("scania-24m").expect("built-in preset")
    }

    /// The 17 m combination of the paper's Table 2 (after Jujnovich and Cebon).
    pub fn cebon_17m() -> Vehicle {
        presets::vehicle("cebon-17m").expect("built-in preset")
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Option<Vehicle> {
        presets::vehicle(name)
    }

    /// Number of units `m` (1 for a rigid vehicle).
    pub fn units(&self) -> usize {
        1 + self.trailers.len()
    }

    /// Dimension of the road-aligned state `(e_y, e_psi, beta_1 .. beta_{m-1})`.
    pub fn state_dim(&self) -> usize {
        1 + self.units()
    }

    /// The units front to back.
    pub fn bodies(&self) -> impl Iterator<Item = Body> + Clone {
        (0..self.units()).map(Body)
    }

    /// The last unit: the one that cuts corners most ("trailer" in the objectives and in
    /// `path.csv`'s `trailer_*` columns; unit 1 itself for a rigid vehicle).
    pub fn last(&self) -> Body {
        Body(self.trailers.len())
    }

    /// Name of a unit in reports.
    pub fn unit_name(&self, body: Body) -> &str {
        match body.0 {
            0 => &self.name,
            j => &self.trailers[j - 1].name,
        }
    }

    /// Width of a unit's body.
    pub fn body_width(&self, body: Body) -> f64 {
        match body.0 {
            0 => self.width,
            j => self.trailers[j - 1].width,
        }
    }

    /// Widest body.
    pub fn max_width(&self) -> f64 {
        self.bodies()
            .map(|b| self.body_width(b))
            .fold(0.0, f64::max)
    }

    /// Longitudinal extent of a body along its own axis from its axle (unit 1: its rear
    /// axle): `(rear, front)`, rear <= 0.
    pub fn body_extent(&self, body: Body) -> (f64, f64) {
        match body.0 {
            0 => (-self.rear_overhang, self.wheelbase + self.front_overhang),
            j => {
                let t = &self.trailers[j - 1];
                (-t.rear_overhang, t.front)
            }
        }
    }

    /// The link between unit `j` and unit `j + 1` (`link(0)` joins units 1 and 2): the hitch
    /// offset on unit `j`'s axle and the hitch-to-axle length of unit `j + 1`.
    pub fn link(&self, j: usize) -> (f64, f64) {
        let t = &self.trailers[j];
        (t.hitch_offset, t.length)
    }

    /// Every link of the chain, as a small copyable table for the hot loops (the model's
    /// right-hand side, the body-point geometry).
    pub fn links(&self) -> Links {
        let mut table = [(0.0, 0.0); MAX_UNITS - 1];
        for (j, l) in table.iter_mut().enumerate().take(self.trailers.len()) {
            *l = self.link(j);
        }
        Links {
            table,
            count: self.trailers.len(),
        }
    }

    /// Signed distance from unit 1's axle to `body`'s axle along the straightened vehicle
    /// (negative behind), accumulated link by link.
    pub fn axle_station(&self, body: Body) -> f64 {
        self.axle_station_from(0.0, body)
    }

    /// `start` plus [`Vehicle::axle_station`] (see [`Links::station_from`]).
    pub fn axle_station_from(&self, start: f64, body: Body) -> f64 {
        self.links().station_from(start, body)
    }

    /// Overall length when straight, from the rearmost to the foremost body point.
    pub fn overall_length(&self) -> f64 {
        let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
        for b in self.bodies() {
            let (r, f) = self.body_extent(b);
            let st = self.axle_station(b);
            lo = lo.min(st + r);
            hi = hi.max(st + f);
        }
        hi - lo
    }

    /// Radius of the last unit's axle path in a steady turn with unit 1's axle on radius `r`
    /// (DESIGN: `R_{j+1}^2 = R_j^2 + M_j^2 - L_{j+1}^2`, floored at 0 where a unit would
    /// fold in beyond the centre).
    pub fn steady_last_radius(&self, r: f64) -> f64 {
        let mut sq = r * r;
        for t in &self.trailers {
            sq = (sq + t.hitch_offset * t.hitch_offset - t.length * t.length).max(0.0);
        }
        sq.sqrt()
    }

    /// Poses of every unit's axle from unit 1's pose and the joint angles
    /// `betas[j] = theta_{j+1} - theta_{j+2}`. Entries past [`Vehicle::units`] repeat the
    /// last unit.
    pub fn poses(&self, lead: Pose, betas: &[f64]) -> [Pose; MAX_UNITS] {
        self.poses_trig(lead, betas).0
    }

    /// [`Vehicle::poses`] with `(sin, cos)` of each pose's heading, computed once each (the
    /// poses need them too; entries past the last unit repeat it).
    pub fn poses_trig(
        &self,
        lead: Pose,
        betas: &[f64],
    ) -> ([Pose; MAX_UNITS], [(f64, f64); MAX_UNITS]) {
        let mut out = [lead; MAX_UNITS];
        let mut trig = [lead.theta.sin_cos(); MAX_UNITS];
        for (j, t) in self.trailers.iter().enumerate() {
            let ahead = out[j];
            let (sa, ca) = trig[j];
            let theta = ahead.theta - betas[j];
            let (st, ct) = theta.sin_cos();
            let hx = ahead.x + t.hitch_offset * ca;
            let hy = ahead.y + t.hitch_offset * sa;
            out[j + 1] = Pose {
                x: hx - t.length * ct,
                y: hy - t.length * st,
                theta,
            };
            trig[j + 1] = (st, ct);
        }
        for j in self.units()..MAX_UNITS {
            out[j] = out[self.units() - 1];
            trig[j] = trig[self.units() - 1];
        }
        (out, trig)
    }

    /// Checks every parameter; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [("wheelbase", self.wheelbase), ("width", self.width)] {
            require_positive(&format!("vehicle.{field}"), v)?;
            require_dimension(&format!("vehicle.{field}"), v)?;
        }
        for (field, v) in [
            ("max_curvature", self.max_curvature),
            ("max_curvature_rate", self.max_curvature_rate),
        ] {
            require_positive(&format!("vehicle.{field}"), v)?;
        }
        for (field, v) in [
            ("front_overhang", self.front_overhang),
            ("rear_overhang", self.rear_overhang),
        ] {
            require_non_negative(&format!("vehicle.{field}"), v)?;
            require_dimension(&format!("vehicle.{field}"), v)?;
        }
        if self.trailers.len() >= MAX_UNITS {
            return Err(Error::invalid(
                "vehicle.trailers",
                format!(
                    "at most {} towed units are supported, got {}",
                    MAX_UNITS - 1,
                    self.trailers.len()
                ),
            ));
        }
        let single = self.trailers.len() == 1;
        for (k, t) in self.trailers.iter().enumerate() {
            // A one-trailer vehicle reports its fields by their single-trailer names.
            let field = |name: &str, single_name: &str| {
                if single {
                    format!("vehicle.{single_name}")
                } else {
                    format!("vehicle.trailers[{k}].{name}")
                }
            };
            let (length, rear) = (
                field("length", "trailer_length"),
                field("rear_overhang", "trailer_rear_overhang"),
            );
            let (front, width) = (
                format!("vehicle.trailers[{k}].front"),
                format!("vehicle.trailers[{k}].width"),
            );
            require_positive(&length, t.length)?;
            require_non_negative(&rear, t.rear_overhang)?;
            require_positive(&front, t.front)?;
            require_positive(&width, t.width)?;
            for (f, v) in [
                (&length, t.length),
                (&rear, t.rear_overhang),
                (&front, t.front),
                (&width, t.width),
            ] {
                require_dimension(f, v)?;
            }
            // The hitch sits on the unit ahead: within its body, or a coupling's reach
            // behind its rear end.
            let (rear, front) = self.body_extent(Body(k));
            let lowest = rear - COUPLING_REACH;
            if !(t.hitch_offset >= lowest && t.hitch_offset <= front) {
                return Err(Error::invalid(
                    field("hitch_offset", "hitch_offset"),
                    format!(
                        "must lie on the {} (between {} and {} m of its axle), got {}",
                        self.unit_name(Body(k)),
                        short(lowest),
                        short(front),
                        short(t.hitch_offset)
                    ),
                ));
            }
        }
        if self.max_curvature * self.wheelbase >= 10.0 {
            return Err(Error::invalid(
                "vehicle.max_curvature",
                format!(
                    "{} 1/m means a steering angle above 84 degrees for wheelbase {} m",
                    short(self.max_curvature),
                    short(self.wheelbase)
                ),
            ));
        }
        Ok(())
    }
}

/// How far behind the rear end of a unit's body a hitch may sit (a drawbar coupling on a
/// bracket), m.
pub const COUPLING_REACH: f64 = 1.5;

/// Longest dimension of one unit, m: far beyond any road vehicle's (the longest road trains
/// are about 53 m in all), and it keeps every derived distance of the plan and the
/// regulation check of a sane size.
pub const MAX_DIMENSION: f64 = 50.0;

fn require_positive(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() || v <= 0.0 {
        return Err(Error::invalid(
            field,
            format!("must be a positive finite number, got {}", short(v)),
        ));
    }
    Ok(())
}

fn require_non_negative(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() || v < 0.0 {
        return Err(Error::invalid(
            field,
            format!("must be a finite number >= 0, got {}", short(v)),
        ));
    }
    Ok(())
}

fn require_dimension(field: &str, v: f64) -> Result<()> {
    if v > MAX_DIMENSION {
        return Err(Error::invalid(
            field,
            format!(
                "{} m is longer than any unit of a road vehicle (at most {MAX_DIMENSION} m)",
                short(v)
            ),
        ));
    }
    Ok(())
}

/// Pose of a unit's axle: position and heading.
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

/// The four corners of a body's rectangle, counter-clockwise from rear right.
pub fn body_corners(v: &Vehicle, body: Body, pose: Pose) -> [[f64; 2]; 4] {
    let (r, f) = v.body_extent(body);
    let h = 0.5 * v.body_width(body);
    [
        pose.point(r, -h),
        pose.point(f, -h),
        pose.point(f, h),
        pose.point(r, h),
    ]
}
