//! Measured Cartesian poses in road-aligned coordinates: what an on-board planner needs each
//! cycle to turn the vehicle's pose estimate into the state it plans from.

use super::{wrap_angle, ReferenceLine};
use crate::error::{short, Error, Result};
use crate::model::{State, MAX_NZ};
use crate::vehicle::MAX_UNITS;

/// How far along the line from its hint a pose is looked for, m: a vehicle measured every
/// cycle has moved far less; a pose further away is a lost estimate, not a move.
const MAX_TRAVEL: f64 = 100.0;

/// A pose in road-aligned coordinates: the reference station of the tractor's rear axle and
/// the state `(e_y, e_psi, beta_1, ..)` the planner takes there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadState {
    /// Station of the foot point of `p1`, m.
    pub s: f64,
    /// `(e_y, e_psi, beta_1 .. beta_{m-1})`, zero-padded.
    pub state: State,
}

/// The road-aligned frame of a reference line, with a projection hint kept from pose to pose.
///
/// Projections are local (DESIGN "Frames"): a line may overlap itself (a 450-degree
/// roundabout), so a pose is projected near the station of the last one, or near a station
/// given with [`RoadFrame::with_hint`]; only the first pose without a hint is searched for
/// along the whole line.
#[derive(Debug, Clone)]
pub struct RoadFrame<'a> {
    line: &'a ReferenceLine,
    hint: Option<f64>,
}

impl<'a> RoadFrame<'a> {
    /// The frame of `line`, no hint yet.
    pub fn new(line: &'a ReferenceLine) -> RoadFrame<'a> {
        RoadFrame { line, hint: None }
    }

    /// The frame of `line`, the next pose looked for near station `s`.
    pub fn with_hint(line: &'a ReferenceLine, s: f64) -> RoadFrame<'a> {
        RoadFrame {
            line,
            hint: Some(s),
        }
    }

    /// The station of the last pose (the next one's hint).
    pub fn hint(&self) -> Option<f64> {
        self.hint
    }

    /// The road-aligned state of a pose: unit 1's rear-axle centre `(x, y)` and the headings
    /// `theta_1, theta_2, ..` of every unit (one per unit, DESIGN "Frames"). `e_psi =
    /// theta_1 - theta_g(s)` and `beta_j = theta_j - theta_{j+1}`, wrapped to `(-pi, pi]`.
    /// Errors name the value: non-finite numbers, more headings than units, a point not
    /// near the line (beyond the centre of a curve, or farther from the hint than
    /// 100 m along the line).
    pub fn state_from_pose(&mut self, x: f64, y: f64, headings: &[f64]) -> Result<RoadState> {
        if !x.is_finite() || !y.is_finite() {
            return Err(Error::invalid(
                "pose.position",
                format!("must be finite, got ({}, {})", short(x), short(y)),
            ));
        }
        if headings.is_empty() || headings.len() > MAX_UNITS {
            return Err(Error::invalid(
                "pose.headings",
                format!(
                    "one heading per unit, 1 to {MAX_UNITS}, got {}",
                    headings.len()
                ),
            ));
        }
        if let Some(j) = headings.iter().position(|t| !t.is_finite()) {
            return Err(Error::invalid(
                format!("pose.headings[{j}]"),
                format!("must be finite, got {}", short(headings[j])),
            ));
        }
        let p = [x, y];
        let found = match self.hint {
            Some(hint) => self.line.project_local(p, hint, MAX_TRAVEL),
            None => self.line.project_global(p),
        };
        let pr = found.ok_or_else(|| {
            let near = self.hint.map_or(String::new(), |h| {
                format!(" within {MAX_TRAVEL} m of s = {}", short(h))
            });
            Error::invalid(
                "pose.position",
                format!(
                    "({}, {}) has no foot point on the reference line{near}",
                    short(x),
                    short(y)
                ),
            )
        })?;
        let mut state = [0.0; MAX_NZ];
        state[0] = pr.e;
        state[1] = wrap_angle(headings[0] - pr.frame.theta);
        for j in 1..headings.len() {
            state[j + 1] = wrap_angle(headings[j - 1] - headings[j]);
        }
        self.hint = Some(pr.s);
        Ok(RoadState { s: pr.s, state })
    }
}
