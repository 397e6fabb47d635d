//! The truth model of `tractrix drive`: a Cartesian simulation of the vehicle chain with code
//! of its own (it shares nothing with [`crate::model`] or [`crate::verify`]).
//!
//! State: unit 1's rear-axle position `(x, y)` and every unit's heading `theta_1 ..
//! theta_m`; independent variable the distance `l` driven by unit 1's axle; input the
//! curvature `kappa` of unit 1's path. The towed units follow from the hitch geometry of
//! DESIGN "Vehicles of more units" and no slip at every axle:
//!
//! - unit `j`'s axle moves with velocity `v_j` (per metre of `l`), `v_1 = (cos, sin)(theta_1)`,
//!   and turns at `w_j = dtheta_j / dl`, `w_1 = kappa`;
//! - the hitch `h_j = p_j + M_j (cos, sin)(theta_j)` moves with
//!   `dh_j = v_j + M_j w_j (-sin, cos)(theta_j)`;
//! - unit `j + 1`'s axle `p_{j+1} = h_j - L_{j+1} (cos, sin)(theta_{j+1})` may not slip
//!   sideways, so the hitch velocity's component along `n_{j+1} = (-sin, cos)(theta_{j+1})`
//!   is all rotation: `w_{j+1} = (dh_j . n_{j+1}) / L_{j+1}`, and the axle moves with the
//!   component along its heading, `v_{j+1} = (dh_j . t_{j+1}) t_{j+1}`.
//!
//! The integration is classical RK4 in `l` in sub-steps of at most [`SUBSTEP`]. The planner
//! holds `kappa_i` on `[s_i, s_{i+1}]` of REFERENCE arc length (DESIGN "Discretisation"), so
//! [`Truth::drive_to`] switches the input exactly where unit 1's axle's foot point on the
//! reference line reaches the next station: the last sub-step's length is found by a
//! safeguarded Newton iteration on the station of its end point.

use crate::body::PROJECTION_TRAVEL;
use crate::error::{Error, Result};
use crate::model::{State, MAX_NZ};
use crate::plan::PlanSample;
use crate::road::{wrap_angle, Projection, ReferenceLine};
use crate::vehicle::{Body, Pose, Vehicle, MAX_UNITS};

/// Longest RK4 sub-step in the distance driven by unit 1's axle, m.
pub const SUBSTEP: f64 = 0.025;

/// How close the station of the end of an interval must come to its target, m.
const STATION_TOLERANCE: f64 = 1e-13;

/// Largest distance of unit 1's foot point from the previous one in one projection, m.
const STEP_TRAVEL: f64 = 5.0;

/// The Cartesian state: unit 1's axle position and every unit's heading (entries past the
/// last unit unused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthState {
    /// Unit 1's axle position.
    pub x: f64,
    /// Unit 1's axle position.
    pub y: f64,
    /// Headings `theta_1 .. theta_m`, rad.
    pub theta: [f64; MAX_UNITS],
}

/// The truth vehicle driving on a reference line.
#[derive(Debug, Clone)]
pub struct Truth {
    vehicle: Vehicle,
    /// Per joint: the hitch offset `M_j` on unit `j` and the length `L_{j+1}`.
    links: Vec<(f64, f64)>,
    state: TruthState,
    /// Foot point of unit 1's axle on the reference line.
    foot: Projection,
    /// Distance driven by unit 1's axle, m.
    driven: f64,
}

impl Truth {
    /// The truth vehicle placed at station `s` in the road-aligned state `z` (`e_y`,
    /// `e_psi`, `beta_1 ..`), by its own geometry.
    pub fn at_station(line: &ReferenceLine, vehicle: &Vehicle, s: f64, z: &State) -> Result<Truth> {
        let f = line.frame(s);
        let p = f.offset(z[0]);
        let mut theta = [0.0; MAX_UNITS];
        theta[0] = f.theta + z[1];
        for j in 1..vehicle.units() {
            theta[j] = theta[j - 1] - z[1 + j];
        }
        let state = TruthState {
            x: p[0],
            y: p[1],
            theta,
        };
        let links = (0..vehicle.trailers.len())
            .map(|j| vehicle.link(j))
            .collect();
        let foot = project(line, [p[0], p[1]], s)?;
        Ok(Truth {
            vehicle: vehicle.clone(),
            links,
            state,
            foot,
            driven: 0.0,
        })
    }

    /// The truth vehicle's parameters.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The current Cartesian state.
    pub fn state(&self) -> &TruthState {
        &self.state
    }

    /// Reference station of unit 1's axle (its foot point).
    pub fn station(&self) -> f64 {
        self.foot.s
    }

    /// Distance driven by unit 1's axle since the start, m.
    pub fn driven(&self) -> f64 {
        self.driven
    }

    /// Every unit's headings `theta_1 .. theta_m`.
    pub fn headings(&self) -> &[f64] {
        &self.state.theta[..self.vehicle.units()]
    }

    /// Axle pose of every unit, from unit 1's and the hitch geometry (entries past the last
    /// unit repeat it).
    pub fn poses(&self) -> [Pose; MAX_UNITS] {
        let st = &self.state;
        let mut out = [Pose {
            x: st.x,
            y: st.y,
            theta: st.theta[0],
        }; MAX_UNITS];
        for (j, &(m, l)) in self.links.iter().enumerate() {
            let ahead = out[j];
            let th = st.theta[j + 1];
            let hx = ahead.x + m * ahead.theta.cos();
            let hy = ahead.y + m * ahead.theta.sin();
            out[j + 1] = Pose {
                x: hx - l * th.cos(),
                y: hy - l * th.sin(),
                theta: th,
            };
        }
        for j in self.vehicle.units()..MAX_UNITS {
            out[j] = out[self.vehicle.units() - 1];
        }
        out
    }

    /// Drives with `kappa` held until unit 1's axle's station reaches `target` (which must
    /// lie ahead of the current station).
    pub fn drive_to(&mut self, line: &ReferenceLine, kappa: f64, target: f64) -> Result<()> {
        if !kappa.is_finite() || !target.is_finite() {
            return Err(self.off_frame(&format!("input {kappa} to station {target}")));
        }
        // A limit on the work: the sub-steps of a station rate of 1e-3 (below it the drive
        // stops anyway).
        let budget = 16 + (1e3 * (target - self.foot.s).abs() / SUBSTEP).min(1e8) as usize;
        for _ in 0..budget {
            let gap = target - self.foot.s;
            if gap <= STATION_TOLERANCE {
                return Ok(());
            }
            let rate = station_rate(&self.foot, self.state.theta[0]);
            // (A NaN rate stops too.)
            if rate.is_nan() || rate <= 1e-3 {
                return Err(self.off_frame("unit 1 no longer moves along the road"));
            }
            let predicted = gap / rate;
            if predicted > 1.5 * SUBSTEP {
                let next = self.rk4(&self.state, kappa, SUBSTEP);
                self.advance(line, next, SUBSTEP)?;
            } else {
                let (h, next) = self.last_step(line, kappa, target, predicted)?;
                self.advance(line, next, h)?;
                return Ok(());
            }
        }
        Err(self.off_frame("the station did not reach its target"))
    }

    /// The length of the sub-step that ends on station `target`, and its end state: Newton's
    /// method on `sigma(h) - target` (`sigma` the station of the end point, its derivative
    /// the station rate there), kept inside a bracket and bisected when a step leaves it.
    fn last_step(
        &self,
        line: &ReferenceLine,
        kappa: f64,
        target: f64,
        guess: f64,
    ) -> Result<(f64, TruthState)> {
        let (mut lo, mut hi) = (0.0, 2.0 * SUBSTEP.max(guess));
        let mut h = guess.clamp(0.0, hi);
        for _ in 0..60 {
            let next = self.rk4(&self.state, kappa, h);
            let foot = project(line, [next.x, next.y], self.foot.s)?;
            let g = foot.s - target;
            if g.abs() <= STATION_TOLERANCE {
                return Ok((h, next));
            }
            if g < 0.0 {
                lo = h;
            } else {
                hi = h;
            }
            let rate = station_rate(&foot, next.theta[0]);
            let newton = h - g / rate;
            h = if rate > 1e-3 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        Err(self.off_frame("the crossing of the next station was not found"))
    }

    fn advance(&mut self, line: &ReferenceLine, next: TruthState, h: f64) -> Result<()> {
        let foot = project(line, [next.x, next.y], self.foot.s)?;
        self.state = next;
        self.foot = foot;
        self.driven += h;
        Ok(())
    }

    fn off_frame(&self, why: &str) -> Error {
        Error::invalid(
            "drive.truth",
            format!(
                "at s = {:.3} m (after {:.3} m driven): {why}",
                self.foot.s, self.driven
            ),
        )
    }

    /// `d(state) / dl` with `kappa` held.
    fn rates(&self, st: &TruthState, kappa: f64) -> TruthState {
        let mut d = TruthState {
            x: st.theta[0].cos(),
            y: st.theta[0].sin(),
            theta: [0.0; MAX_UNITS],
        };
        d.theta[0] = kappa;
        let (mut v, mut w) = ([d.x, d.y], kappa);
        for (j, &(m, l)) in self.links.iter().enumerate() {
            let (s, c) = st.theta[j].sin_cos();
            let dh = [v[0] - m * w * s, v[1] + m * w * c];
            let (sn, cn) = st.theta[j + 1].sin_cos();
            let along = dh[0] * cn + dh[1] * sn;
            let across = -dh[0] * sn + dh[1] * cn;
            w = across / l;
            v = [along * cn, along * sn];
            d.theta[j + 1] = w;
        }
        d
    }

    /// One classical RK4 step of length `h`.
    fn rk4(&self, st: &TruthState, kappa: f64, h: f64) -> TruthState {
        let k1 = self.rates(st, kappa);
        let k2 = self.rates(&axpy(st, &k1, 0.5 * h), kappa);
        let k3 = self.rates(&axpy(st, &k2, 0.5 * h), kappa);
        let k4 = self.rates(&axpy(st, &k3, h), kappa);
        let mut out = *st;
        let w = h / 6.0;
        out.x += w * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
        out.y += w * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y);
        for j in 0..self.vehicle.units() {
            out.theta[j] += w * (k1.theta[j] + 2.0 * k2.theta[j] + 2.0 * k3.theta[j] + k4.theta[j]);
        }
        out
    }

    /// The row of `driven.csv` at the current position: reference station `s` (the grid
    /// station just reached), the input `kappa` applied from here, the road-aligned state at
    /// unit 1's foot point, every unit's pose and its axle's lateral offset at its own foot
    /// point.
    pub fn sample(&self, line: &ReferenceLine, s: f64, kappa: f64) -> PlanSample {
        let units = self.vehicle.units();
        let poses = self.poses();
        let mut z = [0.0; MAX_NZ];
        z[0] = self.foot.e;
        z[1] = wrap_angle(self.state.theta[0] - self.foot.frame.theta);
        for j in 1..units {
            z[1 + j] = self.state.theta[j - 1] - self.state.theta[j];
        }
        let mut axle_e_y = [z[0]; MAX_UNITS];
        for j in 1..units {
            let hint = self.vehicle.axle_station_from(self.foot.s, Body(j));
            let p = poses[j];
            axle_e_y[j] = line
                .project_local([p.x, p.y], hint, PROJECTION_TRAVEL)
                .map_or(f64::NAN, |pr| pr.e);
        }
        for j in units..MAX_UNITS {
            axle_e_y[j] = axle_e_y[units - 1];
        }
        PlanSample {
            s,
            kappa,
            z,
            poses,
            axle_e_y,
            units,
        }
    }
}

/// `st + h d`.
fn axpy(st: &TruthState, d: &TruthState, h: f64) -> TruthState {
    let mut out = *st;
    out.x += h * d.x;
    out.y += h * d.y;
    for (o, r) in out.theta.iter_mut().zip(&d.theta) {
        *o += h * r;
    }
    out
}

/// Unit 1's foot point, searched near `hint`.
fn project(line: &ReferenceLine, p: [f64; 2], hint: f64) -> Result<Projection> {
    line.project_local(p, hint, STEP_TRAVEL).ok_or_else(|| {
        Error::invalid(
            "drive.truth",
            format!(
                "unit 1's axle at ({:.3}, {:.3}) has no foot point on the reference line near s = {hint:.3} m",
                p[0], p[1]
            ),
        )
    })
}

/// `d s / d l` of the foot point of a point moving along heading `theta` at unit speed:
/// `cos(theta - theta_g) / (1 - e kappa_g)`.
fn station_rate(foot: &Projection, theta: f64) -> f64 {
    (theta - foot.frame.theta).cos() / (1.0 - foot.e * foot.frame.kappa)
}
