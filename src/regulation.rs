//! Regulation checks on a vehicle's geometry (DESIGN "Regulation check: the EU turning
//! circle"). One check today: the turning circle of Directive 96/53/EC (Annex I, 1.5) and
//! Regulation (EU) No 1230/2012 — turn through 360 degrees inside a ring of outer radius
//! 12.50 m and inner radius 5.30 m with the outermost front point on the outer circle, and
//! swing out by at most 0.80 m beyond the straight line the vehicle entered on.
//!
//! The procedure (docs/VEHICLES.md states it with the regulation's text):
//! - the vehicle drives straight along the entry line, its outer (right) side on the line;
//!   the circle is tangent to the path of its outermost front point (unit 1's front right
//!   corner) and lies to the left;
//! - from the tangent point on, unit 1 is steered so that this corner follows the outer
//!   circle exactly (the steering law below); the towed units follow passively;
//! - the check runs the 360 degrees of the corner's travel and then further laps until the
//!   joint angles are steady (at most [`MAX_LAPS`] laps);
//! - every unit's rectangle is measured at every step: its nearest point to the centre
//!   (corners and edges: the exact point-to-rectangle distance), its farthest point (a
//!   corner) and how far a corner lies outside the entry line (the swing-out).
//!
//! The motion is this module's own Cartesian simulation of the chain (DESIGN "Vehicles of
//! more units"), integrated in the arc length `sigma` of the front corner on the circle,
//! so the corner never leaves the circle: with `delta = psi - theta_1` (`psi` the circle's
//! tangent direction at the corner, `(a, b)` the corner in unit 1's frame) the corner's
//! velocity points along the circle when unit 1's curvature is
//! `kappa = sin(delta) / (a cos(delta) + b sin(delta))`; then per metre driven by unit 1's
//! axle `v_1 = 1`, `w_1 = kappa`, `v_{j+1} = v_j cos(beta_j) - M_j w_j sin(beta_j)`,
//! `w_{j+1} = (v_j sin(beta_j) + M_j w_j cos(beta_j)) / L_{j+1}`, and every heading turns at
//! `d theta_j / d sigma = w_j / |d corner / d l|`.

use crate::error::{short, Error, Result};
use crate::scenario::{Scenario, VehicleSpec};
use crate::vehicle::{body_corners, Body, Pose, Vehicle};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use tractrix_svgplot::{palette, Anchor, Color, MapFigure, Style, TextStyle};

/// Most laps of the ring the check runs while waiting for the joint angles to settle.
pub const MAX_LAPS: usize = 8;

/// Arc length of the front corner per integration step, m.
const STEP: f64 = 0.01;

/// Joint angles that change by less than this over a lap are steady, rad.
const STEADY: f64 = 1e-7;

/// Tolerance on the limits, m (the front corner sits on the outer circle by construction).
const TOLERANCE: f64 = 1e-6;

/// The ring of the test and the swing-out limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ring {
    /// Radius of the outer circle, m: the outermost front point follows it.
    pub outer_radius: f64,
    /// Radius of the inner circle, m: no body point may come closer to the centre.
    pub inner_radius: f64,
    /// Largest swing-out beyond the entry line, m.
    pub swing_out_limit: f64,
}

impl Ring {
    /// Directive 96/53/EC Annex I 1.5 and Regulation (EU) No 1230/2012: 12.50 m and 5.30 m,
    /// swing-out at most 0.80 m.
    pub const EU: Ring = Ring {
        outer_radius: 12.5,
        inner_radius: 5.3,
        swing_out_limit: 0.8,
    };

    /// Checks that the radii and the limit are positive and ordered; the error names the
    /// field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("outer_radius", self.outer_radius),
            ("inner_radius", self.inner_radius),
            ("swing_out_limit", self.swing_out_limit),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(Error::invalid(
                    format!("ring.{field}"),
                    format!("must be a finite number >= 0, got {}", short(v)),
                ));
            }
        }
        if self.inner_radius >= self.outer_radius {
            return Err(Error::invalid(
                "ring.inner_radius",
                format!(
                    "must be smaller than the outer radius {}, got {}",
                    short(self.outer_radius),
                    short(self.inner_radius)
                ),
            ));
        }
        Ok(())
    }
}

/// Where an extreme value was reached: which unit, which point of its rectangle, where.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Extreme {
    /// Name of the unit.
    pub unit: String,
    /// Index of the unit, 0 for unit 1.
    pub unit_index: usize,
    /// The point of the rectangle: a corner (`front right corner`), a side (`left side`) or
    /// an end (`rear end`).
    pub point: String,
    /// The value (radius or swing-out), m.
    pub value: f64,
    /// The point in the plane (circle centre at the origin, entry along +x), m.
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// Arc length of the front corner on the circle when it was reached, m.
    pub sigma: f64,
}

impl Extreme {
    /// A new extreme of the same unit: `value` at `point` (named `label`) when the front
    /// corner was at `sigma`.
    fn reached(&mut self, label: String, value: f64, point: [f64; 2], sigma: f64) {
        self.point = label;
        self.value = value;
        self.x = point[0];
        self.y = point[1];
        self.sigma = sigma;
    }
}

/// One unit's extremes over the manoeuvre.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnitExtremes {
    /// Name of the unit.
    pub name: String,
    /// Smallest distance of any point of its rectangle from the centre, m.
    pub min_radius: f64,
    /// Largest distance of any point of its rectangle from the centre, m, once the unit has
    /// turned 90 degrees (before, its rear is still on the approach).
    pub max_radius: f64,
    /// Largest distance of a corner outside the entry line, m (0 when none crosses it).
    pub swing_out: f64,
}

/// One recorded state of the manoeuvre (for figures).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Arc length of the front corner on the circle, m (negative on the approach).
    pub sigma: f64,
    /// Pose of every unit's axle, front to back.
    pub poses: Vec<Pose>,
}

/// Outcome of the EU turning-circle check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurningCircle {
    /// The vehicle's name (preset name or file).
    pub vehicle: String,
    /// The regulation checked.
    pub regulation: &'static str,
    /// True when every limit holds.
    pub pass: bool,
    /// The ring and limits checked.
    pub ring: Ring,
    /// Smallest distance of any body point from the centre, m (limit: >= inner radius).
    pub min_radius: f64,
    /// Largest distance of any body point from the centre, m, each unit counted once it has
    /// turned 90 degrees (limit: <= outer radius; the front corner is on it by
    /// construction).
    pub max_radius: f64,
    /// Largest swing-out of any body point beyond the entry line, m.
    pub swing_out: f64,
    /// The unit that comes closest to the centre.
    pub worst_unit: String,
    /// Where the smallest radius is reached.
    pub min_point: Extreme,
    /// Where the largest radius is reached.
    pub max_point: Extreme,
    /// Where the largest swing-out is reached.
    pub swing_out_point: Extreme,
    /// Number of units.
    pub n_units: usize,
    /// Per unit, front to back.
    pub units: Vec<UnitExtremes>,
    /// Largest |curvature| of unit 1 the steering law needs, 1/m.
    pub curvature_needed: f64,
    /// The vehicle's `max_curvature`, 1/m.
    pub max_curvature: f64,
    /// Largest |d curvature / d l| per metre driven by unit 1, 1/m^2 (reported only).
    pub curvature_rate_needed: f64,
    /// Complete laps of the ring run (0 when the run stopped in the first).
    pub laps: usize,
    /// True when the joint angles were steady at the end.
    pub steady: bool,
    /// Why the vehicle fails, one sentence each (empty when it passes).
    pub reasons: Vec<String>,
    /// Remarks that are not failures (no steady state reached, ...).
    pub notes: Vec<String>,
    /// The manoeuvre, every 0.25 m of the corner's travel (for figures).
    #[serde(skip)]
    pub frames: Vec<Frame>,
}

/// The EU turning-circle check of `vehicle` (named `name` in the report) with the limits of
/// [`Ring::EU`].
pub fn eu_turning_circle(name: &str, vehicle: &Vehicle) -> Result<TurningCircle> {
    turning_circle(name, vehicle, &Ring::EU)
}

/// The turning-circle check of `vehicle` in `ring`. Errors only on invalid input (the
/// vehicle or the ring); a vehicle that cannot hold the circle fails with a reason.
pub fn turning_circle(name: &str, vehicle: &Vehicle, ring: &Ring) -> Result<TurningCircle> {
    vehicle.validate()?;
    ring.validate()?;
    Ok(Simulation::new(vehicle, ring).run(name))
}

/// The unit-1 corner that follows the outer circle and the chain behind it.
struct Simulation<'a> {
    v: &'a Vehicle,
    ring: &'a Ring,
    /// The front right corner of unit 1 in its frame: `a` ahead of the axle, `b` to the left.
    a: f64,
    b: f64,
    /// The entry line `y = y_line` (the outer side of the widest unit when straight).
    y_line: f64,
}

/// Running extremes.
struct Tally {
    min: Vec<Extreme>,
    max: Vec<Extreme>,
    swing: Vec<Extreme>,
    curvature: f64,
    rate: f64,
}

impl<'a> Simulation<'a> {
    fn new(v: &'a Vehicle, ring: &'a Ring) -> Simulation<'a> {
        let (_, front) = v.body_extent(Body::LEAD);
        Simulation {
            v,
            ring,
            a: front,
            b: -0.5 * v.width,
            y_line: -ring.outer_radius - 0.5 * (v.max_width() - v.width),
        }
    }

    /// The corner on the circle after `sigma` metres, and the circle's tangent direction.
    fn corner(&self, sigma: f64) -> ([f64; 2], f64) {
        let r = self.ring.outer_radius;
        let psi = sigma / r;
        ([r * psi.sin(), -r * psi.cos()], psi)
    }

    /// Unit 1's curvature that keeps the corner on the circle, or `None` when no curvature
    /// can (the corner would have to move sideways).
    fn steering(&self, theta1: f64, psi: f64) -> Option<f64> {
        let d = psi - theta1;
        let den = self.a * d.cos() + self.b * d.sin();
        (den > 1e-9 * self.a).then(|| d.sin() / den)
    }

    /// `d theta_j / d sigma` for every unit, and unit 1's curvature.
    fn rates(&self, thetas: &[f64], sigma: f64, out: &mut [f64]) -> Option<f64> {
        let (_, psi) = self.corner(sigma);
        let kappa = self.steering(thetas[0], psi)?;
        // |d corner / d l| for v_1 = 1, w_1 = kappa.
        let speed = (1.0 - kappa * self.b).hypot(kappa * self.a);
        let (mut vj, mut wj) = (1.0, kappa);
        out[0] = wj / speed;
        for j in 0..self.v.trailers.len() {
            let (m, l) = self.v.link(j);
            let (s, c) = (thetas[j] - thetas[j + 1]).sin_cos();
            let v_next = vj * c - m * wj * s;
            let w_next = (vj * s + m * wj * c) / l;
            out[j + 1] = w_next / speed;
            vj = v_next;
            wj = w_next;
        }
        Some(kappa)
    }

    /// One classical Runge-Kutta step of `h` in `sigma`; returns unit 1's curvature at the
    /// start of the step, or `None` when the corner cannot be kept on the circle.
    fn rk4(
        &self,
        thetas: &mut [f64],
        sigma: f64,
        h: f64,
        ks: &mut [Vec<f64>; 4],
        tmp: &mut [f64],
    ) -> Option<f64> {
        let kappa = self.rates(thetas, sigma, &mut ks[0])?;
        for stage in 1..4 {
            let f = if stage == 3 { 1.0 } else { 0.5 };
            for (j, t) in tmp.iter_mut().enumerate() {
                *t = thetas[j] + f * h * ks[stage - 1][j];
            }
            self.rates(tmp, sigma + f * h, &mut ks[stage])?;
        }
        for (j, t) in thetas.iter_mut().enumerate() {
            *t += h / 6.0 * (ks[0][j] + 2.0 * ks[1][j] + 2.0 * ks[2][j] + ks[3][j]);
        }
        Some(kappa)
    }

    /// Poses of every unit from the corner's arc length and the headings.
    fn poses(&self, sigma: f64, thetas: &[f64]) -> Vec<Pose> {
        let (f, _) = self.corner(sigma);
        let (s, c) = thetas[0].sin_cos();
        let lead = Pose {
            x: f[0] - self.a * c + self.b * s,
            y: f[1] - self.a * s - self.b * c,
            theta: thetas[0],
        };
        let betas: Vec<f64> = thetas.windows(2).map(|w| w[0] - w[1]).collect();
        self.v.poses(lead, &betas)[..self.v.units()].to_vec()
    }

    fn run(&self, name: &str) -> TurningCircle {
        let m = self.v.units();
        let lap = 2.0 * PI * self.ring.outer_radius;
        let steps_per_lap = (lap / STEP).ceil() as usize;
        let h = lap / steps_per_lap as f64;
        let record_every = (0.25 / h).round().max(1.0) as usize;
        let mut tally = Tally::new(self.v);
        let mut frames = self.approach_frames();
        let mut reasons = Vec::new();
        let mut thetas = vec![0.0; m];
        let mut ks = [vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        let mut tmp = vec![0.0; m];
        let mut sigma = 0.0;
        let mut laps = 0;
        let mut steady = false;
        let mut last_kappa: Option<f64> = None;
        let mut previous = relative(&thetas, 0.0);
        'laps: while laps < MAX_LAPS {
            for step in 0..steps_per_lap {
                let poses = self.poses(sigma, &thetas);
                tally.measure(self, &poses, sigma);
                if step % record_every == 0 {
                    frames.push(Frame {
                        sigma,
                        poses: poses.clone(),
                    });
                }
                let Some(kappa) = self.rk4(&mut thetas, sigma, h, &mut ks, &mut tmp) else {
                    reasons.push(self.cannot_hold(sigma));
                    break 'laps;
                };
                // Curvature rate per metre driven by unit 1's axle.
                let dl = h / (1.0 - kappa * self.b).hypot(kappa * self.a);
                if let Some(k0) = last_kappa {
                    tally.rate = tally.rate.max((kappa - k0).abs() / dl);
                }
                tally.curvature = tally.curvature.max(kappa.abs());
                last_kappa = Some(kappa);
                sigma += h;
                if let Some(j) = jackknifed(&thetas) {
                    reasons.push(self.jackknife(j, sigma));
                    break 'laps;
                }
            }
            laps += 1;
            let now = relative(&thetas, sigma / self.ring.outer_radius);
            let change = now
                .iter()
                .zip(&previous)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            previous = now;
            if change < STEADY {
                steady = true;
                break;
            }
        }
        let poses = self.poses(sigma, &thetas);
        tally.measure(self, &poses, sigma);
        frames.push(Frame { sigma, poses });
        self.report(name, tally, frames, reasons, laps, steady)
    }

    /// The straight approach, every 0.25 m of the last vehicle length before the circle.
    fn approach_frames(&self) -> Vec<Frame> {
        let length = self.v.overall_length();
        let n = (length / 0.25).ceil() as usize;
        (0..n)
            .map(|i| {
                let sigma = -length + i as f64 * 0.25;
                let lead = Pose {
                    x: sigma - self.a,
                    y: -self.ring.outer_radius - self.b,
                    theta: 0.0,
                };
                let betas = vec![0.0; self.v.trailers.len()];
                Frame {
                    sigma,
                    poses: self.v.poses(lead, &betas)[..self.v.units()].to_vec(),
                }
            })
            .collect()
    }

    fn jackknife(&self, j: usize, sigma: f64) -> String {
        let (_, l) = self.v.link(j);
        format!(
            "{} jackknifes behind {} after {:.1} m on the circle (joint angle past {JACKKNIFE_DEG} degrees): the hitch it hangs on circles at a radius smaller than its length L = {:.2} m, so it has no steady turn",
            self.v.unit_name(Body(j + 1)),
            self.v.unit_name(Body(j)),
            sigma,
            l,
        )
    }

    fn cannot_hold(&self, sigma: f64) -> String {
        format!(
            "unit 1 ({}) cannot keep its outer front corner on the {:.2} m circle (after {:.1} m on it): the corner is {:.2} m ahead of its axle",
            self.v.name, self.ring.outer_radius, sigma, self.a
        )
    }

    fn report(
        &self,
        name: &str,
        tally: Tally,
        frames: Vec<Frame>,
        mut reasons: Vec<String>,
        laps: usize,
        steady: bool,
    ) -> TurningCircle {
        let ring = self.ring;
        let pick = |list: &[Extreme], better: fn(f64, f64) -> bool| -> Extreme {
            let mut best = list[0].clone();
            for e in &list[1..] {
                if better(e.value, best.value) {
                    best = e.clone();
                }
            }
            best
        };
        let min_point = pick(&tally.min, |a, b| a < b);
        let max_point = pick(&tally.max, |a, b| a > b);
        let swing_out_point = pick(&tally.swing, |a, b| a > b);
        let (min_radius, max_radius, swing_out) = (
            min_point.value,
            max_point.value,
            swing_out_point.value.max(0.0),
        );
        if tally.curvature > self.v.max_curvature {
            reasons.push(format!(
                "unit 1 ({}) needs curvature {:.4} 1/m (radius {:.2} m at its axle) to keep its outer front corner on the {:.2} m circle; its max_curvature is {} 1/m",
                self.v.name,
                tally.curvature,
                1.0 / tally.curvature,
                ring.outer_radius,
                self.v.max_curvature
            ));
        }
        if min_radius < ring.inner_radius - TOLERANCE {
            reasons.push(format!(
                "{} ({}) reaches radius {:.3} m, inside the {:.2} m circle",
                min_point.unit, min_point.point, min_radius, ring.inner_radius
            ));
        }
        if max_radius > ring.outer_radius + TOLERANCE {
            reasons.push(format!(
                "{} ({}) reaches radius {:.3} m, outside the {:.2} m circle",
                max_point.unit, max_point.point, max_radius, ring.outer_radius
            ));
        }
        if swing_out > ring.swing_out_limit + TOLERANCE {
            reasons.push(format!(
                "{} ({}) swings out {:.3} m beyond the entry line (limit {:.2} m)",
                swing_out_point.unit, swing_out_point.point, swing_out, ring.swing_out_limit
            ));
        }
        let mut notes = Vec::new();
        if !steady && laps == MAX_LAPS {
            notes.push(format!(
                "the joint angles were still changing after {laps} laps (a towed unit longer than the radius of the point it hangs on has no steady state); the radii are those of the laps run"
            ));
        }
        let units = (0..self.v.units())
            .map(|j| UnitExtremes {
                name: self.v.unit_name(Body(j)).to_string(),
                min_radius: tally.min[j].value,
                max_radius: tally.max[j].value,
                swing_out: tally.swing[j].value.max(0.0),
            })
            .collect();
        let pass = reasons.is_empty();
        TurningCircle {
            vehicle: name.to_string(),
            regulation: "EU turning circle: Directive 96/53/EC Annex I 1.5, Regulation (EU) No 1230/2012 Annex I",
            pass,
            ring: *ring,
            min_radius,
            max_radius,
            swing_out,
            worst_unit: min_point.unit.clone(),
            min_point,
            max_point,
            swing_out_point,
            n_units: self.v.units(),
            units,
            curvature_needed: tally.curvature,
            max_curvature: self.v.max_curvature,
            curvature_rate_needed: tally.rate,
            laps,
            steady,
            reasons,
            notes,
            frames,
        }
    }
}

/// A joint angle beyond which the check stops: the combination has folded.
const JACKKNIFE_DEG: f64 = 90.0;

/// The first joint (0 between units 1 and 2) whose angle exceeds [`JACKKNIFE_DEG`].
fn jackknifed(thetas: &[f64]) -> Option<usize> {
    let limit = JACKKNIFE_DEG.to_radians();
    thetas.windows(2).position(|w| (w[0] - w[1]).abs() > limit)
}

/// Headings relative to the circle's tangent direction at the corner.
fn relative(thetas: &[f64], psi: f64) -> Vec<f64> {
    thetas.iter().map(|t| t - psi).collect()
}

impl Tally {
    fn new(v: &Vehicle) -> Tally {
        let blank = |j: usize, value: f64| Extreme {
            unit: v.unit_name(Body(j)).to_string(),
            unit_index: j,
            point: String::new(),
            value,
            x: 0.0,
            y: 0.0,
            sigma: 0.0,
        };
        let m = v.units();
        Tally {
            min: (0..m).map(|j| blank(j, f64::INFINITY)).collect(),
            max: (0..m).map(|j| blank(j, 0.0)).collect(),
            swing: (0..m).map(|j| blank(j, f64::NEG_INFINITY)).collect(),
            curvature: 0.0,
            rate: 0.0,
        }
    }

    /// Measures every unit's rectangle at these poses. A unit's largest radius counts once
    /// it has turned a quarter of the way round (before, its rear is still on the
    /// approach, outside the ring by construction; the swing-out covers the entry).
    fn measure(&mut self, sim: &Simulation, poses: &[Pose], sigma: f64) {
        for (j, pose) in poses.iter().enumerate() {
            let in_ring = pose.theta >= 0.5 * PI;
            let body = Body(j);
            let (rear, front) = sim.v.body_extent(body);
            let half = 0.5 * sim.v.body_width(body);
            // The centre in the body's frame.
            let (s, c) = pose.theta.sin_cos();
            let (dx, dy) = (-pose.x, -pose.y);
            let u = dx * c + dy * s;
            let w = -dx * s + dy * c;
            let (cu, cw) = (u.clamp(rear, front), w.clamp(-half, half));
            let r = (u - cu).hypot(w - cw);
            if r < self.min[j].value {
                let label = nearest_label(cu, cw, rear, front, half);
                self.min[j].reached(label, r, pose.point(cu, cw), sigma);
            }
            for (k, p) in body_corners(sim.v, body, *pose).iter().enumerate() {
                let radius = p[0].hypot(p[1]);
                if in_ring && radius > self.max[j].value {
                    self.max[j].reached(CORNERS[k].to_string(), radius, *p, sigma);
                }
                let out = sim.y_line - p[1];
                if out > self.swing[j].value {
                    self.swing[j].reached(CORNERS[k].to_string(), out, *p, sigma);
                }
            }
        }
    }
}

/// Names of the corners in the order of [`body_corners`].
const CORNERS: [&str; 4] = [
    "rear right corner",
    "front right corner",
    "front left corner",
    "rear left corner",
];

/// Name of the point `(u, w)` of a rectangle nearest to an outside point.
fn nearest_label(u: f64, w: f64, rear: f64, front: f64, half: f64) -> String {
    let end = if u <= rear {
        Some("rear")
    } else if u >= front {
        Some("front")
    } else {
        None
    };
    let side = if w <= -half {
        Some("right")
    } else if w >= half {
        Some("left")
    } else {
        None
    };
    match (end, side) {
        (Some(e), Some(s)) => format!("{e} {s} corner"),
        (None, Some(s)) => {
            // Rounded first, so that -0.001 reads as 0.00 and not -0.00.
            let u = (u * 100.0).round() / 100.0 + 0.0;
            format!("{s} side, {u:.2} m from the axle")
        }
        (Some(e), None) => format!("{e} end"),
        (None, None) => "body over the centre".to_string(),
    }
}

/// A vehicle from a TOML file holding a `[vehicle]` table of the scenario schema (a whole
/// scenario file does too: its other tables are ignored). The table is validated by
/// [`Scenario::vehicle`], so the errors are those of every scenario; `origin` names the file
/// in parse errors.
pub fn vehicle_from_toml(text: &str, origin: &str) -> Result<Vehicle> {
    #[derive(Deserialize)]
    struct VehicleFile {
        vehicle: VehicleSpec,
        #[serde(flatten)]
        _rest: toml::Table,
    }
    let file: VehicleFile = toml::from_str(text).map_err(|e| Error::Parse {
        file: origin.to_string(),
        message: e.to_string(),
    })?;
    let mut table = toml::Table::new();
    let spec = toml::Value::try_from(&file.vehicle).map_err(|e| Error::Parse {
        file: origin.to_string(),
        message: e.to_string(),
    })?;
    table.insert("vehicle".into(), spec);
    table.insert("road".into(), toml::Value::Table(toml::Table::new()));
    let scenario: Scenario =
        Scenario::deserialize(toml::Value::Table(table)).map_err(|e| Error::Parse {
            file: origin.to_string(),
            message: e.to_string(),
        })?;
    scenario.vehicle()
}

/// The colour of every unit, as the plan figures draw them.
fn unit_colors(v: &Vehicle) -> Vec<Color> {
    crate::figures::units(v)
        .into_iter()
        .map(|(_, _, c)| c)
        .collect()
}

/// The figure of a turning-circle check: the ring, the entry line and the swing-out limit,
/// the bodies every metre along the entry and the first lap (the swept area), the axle
/// paths, the bodies at the end, and the points of the smallest radius, the largest radius
/// and the largest swing-out.
pub fn turning_circle_figure(vehicle: &Vehicle, tc: &TurningCircle) -> MapFigure {
    let ring = &tc.ring;
    let colors = unit_colors(vehicle);
    let mut map = MapFigure::new();
    map.set_width(1100.0).set_max_height(1100.0);
    map.set_title(&format!(
        "{}: EU turning circle — {}",
        tc.vehicle,
        if tc.pass { "PASS" } else { "FAIL" }
    ));
    map.add_subtitle(&format!(
        "smallest radius {:.2} m (>= {:.2}), largest {:.2} m (<= {:.2}), swing-out {:.2} m (<= {:.2}); curvature needed {:.4} 1/m (max {})",
        tc.min_radius,
        ring.inner_radius,
        tc.max_radius,
        ring.outer_radius,
        tc.swing_out,
        ring.swing_out_limit,
        tc.curvature_needed,
        tc.max_curvature
    ));
    for r in tc.reasons.iter().take(3) {
        for line in wrap(r, 120) {
            map.add_subtitle(&line);
        }
    }
    let circle = |r: f64| -> Vec<(f64, f64)> {
        (0..=360)
            .map(|i| {
                let t = i as f64 * PI / 180.0;
                (r * t.cos(), r * t.sin())
            })
            .collect()
    };
    let outer = circle(ring.outer_radius);
    let inner = circle(ring.inner_radius);
    map.polygon_with_holes(
        &outer,
        std::slice::from_ref(&inner),
        Style::area(palette::PALE_GREY, 1.0),
    );
    let ring_line = Style::line(palette::DARK_GREY, 2.0);
    map.polyline(&outer, ring_line.clone())
        .polyline(&inner, ring_line.clone());
    let label = TextStyle::new(13.0)
        .with_color(palette::DARK_GREY)
        .with_halo(true);
    map.text(
        (0.0, ring.outer_radius + 0.6),
        &format!("R {:.2} m", ring.outer_radius),
        label.clone().centered(),
    );
    map.text(
        (0.0, ring.inner_radius - 0.8),
        &format!("R {:.2} m", ring.inner_radius),
        label.clone().centered(),
    );
    // The entry line and the swing-out limit.
    let y_line = -ring.outer_radius - 0.5 * (vehicle.max_width() - vehicle.width);
    let x0 = -vehicle.overall_length() - 2.0;
    let x1 = ring.outer_radius + 2.0;
    map.polyline(
        &[(x0, y_line), (x1, y_line)],
        Style::line(palette::DARK_GREY, 1.3).dashed(),
    );
    let limit = y_line - ring.swing_out_limit;
    map.polyline(
        &[(x0, limit), (x1, limit)],
        Style::line(palette::VERMILLION, 1.2).dotted(),
    );
    map.text(
        (x0, limit - 0.3),
        &format!(
            "entry line, and {:.2} m swing-out limit beyond it",
            ring.swing_out_limit
        ),
        label.clone().with_valign(tractrix_svgplot::VAlign::Top),
    );
    // The swept area: outlines every metre along the approach and the first lap.
    let lap = 2.0 * PI * ring.outer_radius;
    let swept: Vec<&Frame> = tc
        .frames
        .iter()
        .filter(|f| f.sigma <= lap)
        .step_by(4)
        .collect();
    for (j, _) in vehicle.bodies().enumerate() {
        let color = colors[j];
        let style = Style::area(color, 0.06).with_stroke(color, 0.5);
        for f in &swept {
            let pts = corners_of(vehicle, j, f.poses[j]);
            map.polygon(&pts, style.clone().with_stroke_opacity(0.35));
        }
    }
    // Axle paths and the final bodies.
    for (j, body) in vehicle.bodies().enumerate() {
        let color = colors[j];
        let path: Vec<(f64, f64)> = tc
            .frames
            .iter()
            .filter(|f| f.sigma <= lap)
            .map(|f| (f.poses[j].x, f.poses[j].y))
            .collect();
        map.polyline(&path, Style::line(color, 1.2));
        if let Some(last) = tc.frames.last() {
            let pts = corners_of(vehicle, j, last.poses[j]);
            map.polygon(
                &pts,
                Style::area(color, 0.35).with_stroke(color.mix(palette::BLACK, 0.3), 1.8),
            );
        }
        map.legend_patch(
            &format!("unit {}: {}", j + 1, vehicle.unit_name(body)),
            Style::area(color, 0.35).with_stroke(color, 1.5),
        );
    }
    // The worst points.
    let marks = [
        (&tc.min_point, "smallest radius", palette::VERMILLION),
        (&tc.max_point, "largest radius", palette::BLACK),
        (&tc.swing_out_point, "largest swing-out", palette::DARK_GREY),
    ];
    for (e, what, color) in marks {
        map.circle(
            (e.x, e.y),
            0.35,
            Style::line(color, 2.2).with_fill(color, 0.5),
        );
        let value = if what == "largest swing-out" {
            tc.swing_out
        } else {
            e.value
        };
        // Labels run to the left (over the approach, where the figure has room) unless the
        // point is far out on the approach itself.
        let (dx, anchor) = if e.x > -0.6 * ring.outer_radius {
            (-0.6, Anchor::End)
        } else {
            (0.6, Anchor::Start)
        };
        map.text(
            (e.x + dx, e.y + 0.4),
            &format!("{what} {value:.2} m ({}, {})", e.unit, e.point),
            TextStyle::new(12.0)
                .with_color(color)
                .with_halo(true)
                .with_anchor(anchor),
        );
        map.legend_marker(what, Style::line(color, 2.2).with_fill(color, 0.5));
    }
    map
}

/// `text` broken into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

fn corners_of(vehicle: &Vehicle, j: usize, pose: Pose) -> Vec<(f64, f64)> {
    body_corners(vehicle, Body(j), pose)
        .iter()
        .map(|p| (p[0], p[1]))
        .collect()
}

/// Top view of a vehicle, straight: every unit's rectangle, its (equivalent) axle, the
/// hitches, and the link dimensions (hitch offset `M`, length `L`) of the DESIGN
/// conventions.
pub fn vehicle_figure(name: &str, description: &str, vehicle: &Vehicle) -> MapFigure {
    let colors = unit_colors(vehicle);
    let mut map = MapFigure::new();
    map.set_width(1100.0).set_max_height(560.0);
    map.set_legend_position(tractrix_svgplot::LegendPosition::Above);
    map.set_title(name);
    map.add_subtitle(description);
    map.add_subtitle(&format!(
        "overall length {:.2} m, {} unit{}; unit 1: wheelbase {:.2} m, front overhang {:.2} m, rear overhang {:.2} m, width {:.2} m",
        vehicle.overall_length(),
        vehicle.units(),
        if vehicle.units() == 1 { "" } else { "s" },
        vehicle.wheelbase,
        vehicle.front_overhang,
        vehicle.rear_overhang,
        vehicle.width
    ));
    map.add_subtitle(
        "black bars: axles (a group of axles is drawn as its equivalent axle, the group centre); circles: hitches; red lines: hitch to axle (L)",
    );
    for (j, body) in vehicle.bodies().enumerate() {
        let color = colors[j];
        map.legend_patch(
            &format!("unit {}: {}", j + 1, vehicle.unit_name(body)),
            Style::area(color, 0.22).with_stroke(color, 1.5),
        );
    }
    let betas = vec![0.0; vehicle.trailers.len()];
    let poses = vehicle.poses(
        Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        },
        &betas,
    );
    let small = TextStyle::new(12.0)
        .with_color(palette::DARK_GREY)
        .with_halo(true);
    // Towed units first so that unit 1 (often overlapping a semitrailer's front) is on top.
    for j in (0..vehicle.units()).rev() {
        let body = Body(j);
        let color = colors[j];
        let pose = poses[j];
        let pts = corners_of(vehicle, j, pose);
        map.polygon(
            &pts,
            Style::area(color, 0.22).with_stroke(color.mix(palette::BLACK, 0.25), 1.6),
        );
        let half = 0.5 * vehicle.body_width(body);
        let mut axles = vec![(pose.x, "axle")];
        if j == 0 {
            axles.push((pose.x + vehicle.wheelbase, "front axle"));
        }
        for (x, _) in &axles {
            map.polyline(
                &[(*x, -half - 0.15), (*x, half + 0.15)],
                Style::line(palette::BLACK, 3.0),
            );
            for side in [-1.0, 1.0] {
                let y = side * (half - 0.25);
                map.polygon(
                    &[
                        (x - 0.5, y - 0.2),
                        (x + 0.5, y - 0.2),
                        (x + 0.5, y + 0.2),
                        (x - 0.5, y + 0.2),
                    ],
                    Style::area(palette::DARK_GREY, 1.0),
                );
            }
        }
        let (rear, front) = vehicle.body_extent(body);
        let mid = pose.x + 0.5 * (rear + front);
        let lane = if j % 2 == 0 { 1.0 } else { -1.0 };
        map.text(
            (mid, lane * (half + 0.9)),
            &format!("{}: {}", j + 1, vehicle.unit_name(body)),
            TextStyle::new(13.0)
                .with_color(color.mix(palette::BLACK, 0.3))
                .with_halo(true)
                .bold()
                .centered(),
        );
    }
    for (j, t) in vehicle.trailers.iter().enumerate() {
        let ahead = poses[j];
        let hx = ahead.x + t.hitch_offset;
        // The link: hitch to the towed unit's axle (a drawbar where the body stops short).
        map.polyline(
            &[(hx, 0.0), (poses[j + 1].x, 0.0)],
            Style::line(palette::VERMILLION, 1.4),
        );
        map.circle(
            (hx, 0.0),
            0.22,
            Style::line(palette::VERMILLION, 2.0).with_fill(palette::WHITE, 1.0),
        );
        let y = -(0.5 * vehicle.max_width() + 1.7 + 0.9 * (j % 2) as f64);
        map.text(
            (hx, y),
            &format!(
                "M{} = {:.2}, L{} = {:.2}",
                j + 1,
                t.hitch_offset,
                j + 2,
                t.length
            ),
            small.clone().centered(),
        );
        map.polyline(
            &[(hx, y + 0.35), (hx, -0.2)],
            Style::line(palette::VERMILLION, 0.8).dotted(),
        );
    }
    map.legend_marker(
        "hitch (M: offset from the axle ahead, negative behind; L: hitch to own axle)",
        Style::line(palette::VERMILLION, 2.0).with_fill(palette::WHITE, 1.0),
    );
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_labels() {
        assert_eq!(nearest_label(-2.0, 1.0, -2.0, 5.0, 1.0), "rear left corner");
        assert_eq!(
            nearest_label(0.5, 1.0, -2.0, 5.0, 1.0),
            "left side, 0.50 m from the axle"
        );
        assert_eq!(nearest_label(5.0, 0.2, -2.0, 5.0, 1.0), "front end");
    }
}
