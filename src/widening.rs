//! Least widening (DESIGN "Least widening: `tractrix widen`"): outward moves of the road
//! edges, as small as this method finds them, after which the road plans `optimal` and
//! verified with the margin.
//!
//! The method uses only the public planner:
//! 1. Plan on the road as it is. On a road the vehicle cannot use, the elastic SQP ends
//!    with its least-violation plan: a stationary point of the L1 sum of the corridor
//!    violations over all body points (margin included), i.e. of the area by which the
//!    swept region leaves the road, with the objective as a small tie-breaker.
//! 2. Widen each edge to where that plan's swept region (plus the margin and a pad that
//!    covers the motion between samples) crosses it: at stations every `station_step`
//!    metres, each the largest need within one step either side, so that the piecewise-
//!    linear widths cover the need everywhere between stations; never inwards.
//! 3. Plan on the widened road. If it is still infeasible (the planner chose another
//!    path), widen by that plan too and repeat.
//! 4. Once it plans optimal and verified, shrink: set the widths to the original widths
//!    joined with what the new plan's swept region needs and plan again; keep every
//!    shrink that still plans optimal and verified and reduces the area.
//!
//! What is proven: every widening returned plans `optimal` and passes the independent
//! check (the test suite re-plans `widened.toml`). What is not: that no smaller widening
//! exists. The first plan minimises the violation only locally (the SQP is a local method
//! on a non-convex problem) and the shrinking stops at a fixed point of "plan, then fit
//! the road to the plan"; neither is a global minimum of the widened area.

use crate::error::{short, Error, Result};
use crate::metrics::ProfileColumn;
use crate::ocp::Problem;
use crate::pipeline::{self, Outcome};
use crate::road::Road;
use crate::scenario::{Scenario, WidthSpec};
use crate::sqp::Settings;

/// Largest `|kappa| * width` of a widened inner edge: near the centre of curvature the
/// road-aligned frame degenerates and body points there cannot be located on the road (the
/// OpenDRIVE routes clip at 0.9 for the same reason).
pub const INNER_LIMIT: f64 = 0.8;

/// Options of [`widen`].
#[derive(Debug, Clone, PartialEq)]
pub struct WidenSettings {
    /// Spacing of the width stations of the widened road, m.
    pub station_step: f64,
    /// Added to the swept region beyond the planner's margin, m: the swept region is
    /// measured on the body rectangles at the samples, and a body bulges a little further
    /// between them.
    pub pad: f64,
    /// Rounds of widening while the widened road is still infeasible.
    pub max_grow: usize,
    /// Rounds of shrinking once it plans.
    pub max_shrink: usize,
}

impl Default for WidenSettings {
    fn default() -> Self {
        WidenSettings {
            station_step: 0.5,
            pad: 0.02,
            max_grow: 4,
            max_shrink: 3,
        }
    }
}

/// One plan of the search.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Round {
    /// `initial`, `grow` or `shrink`.
    pub kind: &'static str,
    /// Status of the plan on this round's road.
    pub status: crate::pipeline::PlanStatus,
    /// True when verified.
    pub verified: bool,
    /// Widened area on the left of this round's road, m^2 (s-e plane).
    pub area_left: f64,
    /// The same on the right.
    pub area_right: f64,
}

/// The result of [`widen`].
#[derive(Debug, Clone)]
pub struct Widening {
    /// The widened scenario in the plain schema (s-dependent widths).
    pub scenario: Scenario,
    /// Its problem.
    pub problem: Problem,
    /// The plan on it.
    pub outcome: Outcome,
    /// The plan on the original road.
    pub original: Outcome,
    /// The original road's problem.
    pub original_problem: Problem,
    /// Widening every `ds` over the stations' range: `(s, left, right)`, m, >= 0.
    pub profile: Vec<(f64, f64, f64)>,
    /// Widened area left of the reference line, m^2, in the `(s, e)` plane.
    pub area_left: f64,
    /// The same on the right.
    pub area_right: f64,
    /// The plans of the search, in order.
    pub rounds: Vec<Round>,
}

impl Widening {
    /// True when the widened road plans optimal and verified.
    pub fn feasible(&self) -> bool {
        self.outcome.is_verified_optimum()
    }
}

/// The least widening this method finds for `scenario` (see the module documentation).
pub fn widen(scenario: &Scenario, settings: &Settings, opts: &WidenSettings) -> Result<Widening> {
    if !(opts.station_step.is_finite() && opts.station_step > 0.0) {
        return Err(Error::invalid(
            "station_step",
            format!(
                "must be a positive distance, got {}",
                short(opts.station_step)
            ),
        ));
    }
    let base = if scenario.is_map_source() {
        scenario.resolved()?
    } else {
        scenario.clone()
    };
    let original_problem = base.problem()?;
    let original = pipeline::run(&original_problem, settings);
    let road0 = original_problem.road.clone();
    let mut rounds = Vec::new();
    let ok = |o: &Outcome| o.is_verified_optimum();
    rounds.push(Round {
        kind: "initial",
        status: original.checked.status,
        verified: original.checked.verified,
        area_left: 0.0,
        area_right: 0.0,
    });
    let grid = Grid::new(&road0, &original_problem, opts.station_step);
    // The widths the current road has at the grid stations.
    let mut widths = grid.original(&road0);
    let mut current = (
        base.clone(),
        original_problem.clone(),
        original.clone(),
        widths.clone(),
    );
    if !ok(&original) {
        let mut last = original.clone();
        for round in 0..opts.max_grow.max(1) {
            // Each round adds the last plan's need with a pad that grows fourfold: a plan that
            // violates the widened road by a few centimetres moves elsewhere on the next, and
            // growing by its violations alone can creep towards a road that never plans. The
            // shrink rounds below fit the road back to the plan that succeeds.
            let grown = WidenSettings {
                pad: opts.pad * 4f64.powi(round as i32),
                ..opts.clone()
            };
            widths = grid.join(
                &widths,
                &grid.need(&road0, &original_problem, &last, &grown),
            );
            let (sc, pb) = grid.scenario(&base, &widths)?;
            let o = pipeline::run(&pb, settings);
            let (al, ar) = grid.areas(&road0, &widths);
            rounds.push(Round {
                kind: "grow",
                status: o.checked.status,
                verified: o.checked.verified,
                area_left: al,
                area_right: ar,
            });
            let done = ok(&o);
            current = (sc, pb, o.clone(), widths.clone());
            last = o;
            if done {
                break;
            }
        }
    }
    if ok(&current.2) && !ok(&original) {
        for _ in 0..opts.max_shrink {
            let need = grid.need(&road0, &original_problem, &current.2, opts);
            let fitted = grid.join(&grid.original(&road0), &need);
            let (al, ar) = grid.areas(&road0, &fitted);
            let (cl, cr) = grid.areas(&road0, &current.3);
            if al + ar >= (cl + cr) * (1.0 - 1e-3) {
                break;
            }
            let (sc, pb) = grid.scenario(&base, &fitted)?;
            let o = pipeline::run(&pb, settings);
            rounds.push(Round {
                kind: "shrink",
                status: o.checked.status,
                verified: o.checked.verified,
                area_left: al,
                area_right: ar,
            });
            if !ok(&o) {
                break;
            }
            current = (sc, pb, o, fitted);
        }
    }
    let (scenario, problem, outcome, widths) = current;
    let (area_left, area_right) = grid.areas(&road0, &widths);
    let profile = widening_profile(&road0, &problem.road, &grid, original_problem.ds);
    Ok(Widening {
        scenario,
        problem,
        outcome,
        original,
        original_problem,
        profile,
        area_left,
        area_right,
        rounds,
    })
}

/// The widening `(s, left, right)` every `ds` over the stations' range (the road and the
/// tangent extensions the vehicle sweeps at its ends), the range's end included.
fn widening_profile(old: &Road, new: &Road, grid: &Grid, ds: f64) -> Vec<(f64, f64, f64)> {
    let (lo, hi) = (grid.s[0], grid.s[grid.s.len() - 1]);
    let n = ((hi - lo) / ds).ceil() as usize;
    (0..=n)
        .map(|j| {
            let s = (lo + j as f64 * ds).min(hi);
            (
                s,
                (new.left_width(s) - old.left_width(s)).max(0.0),
                (new.right_width(s) - old.right_width(s)).max(0.0),
            )
        })
        .collect()
}

/// The width stations of the widened road: a uniform grid over everything the vehicle
/// sweeps (the tangent extensions included) joined with the original road's stations, so
/// that the original widths are represented exactly.
struct Grid {
    s: Vec<f64>,
    step: f64,
}

impl Grid {
    fn new(road: &Road, pb: &Problem, step: f64) -> Grid {
        let v = &pb.vehicle;
        let lo = pb.s(0) - v.overall_length() - step;
        let hi = pb.s(pb.n) + v.wheelbase + v.front_overhang + step;
        let n = ((hi - lo) / step).ceil() as usize;
        let mut s: Vec<f64> = (0..=n).map(|j| lo + j as f64 * step).collect();
        if let crate::road::Widths::Table { s: st, .. } = &road.widths {
            s.extend(st.iter().copied().filter(|x| *x > lo && *x < hi));
        }
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        Grid { s, step }
    }

    fn original(&self, road: &Road) -> Vec<(f64, f64)> {
        self.s
            .iter()
            .map(|&s| (road.left_width(s), road.right_width(s)))
            .collect()
    }

    fn join(&self, a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<(f64, f64)> {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x.0.max(y.0), x.1.max(y.1)))
            .collect()
    }

    /// At each station the width the plan's swept region needs (plus margin and pad)
    /// within one step and one point spacing either side, never below the original width; on the inside of a
    /// curve at most [`INNER_LIMIT`] `/ |kappa|` (the road-aligned frame ends at the centre).
    fn need(
        &self,
        road: &Road,
        pb: &Problem,
        o: &Outcome,
        opts: &WidenSettings,
    ) -> Vec<(f64, f64)> {
        let extra = pb.margin + opts.pad;
        let cols: &[ProfileColumn] = &o.metrics.profile;
        let mut out = self.original(road);
        // The planner bounds each body point by the narrowest width within one point
        // spacing of it, so the need reaches that much further along s.
        let reach = self.step + pb.point_spacing();
        let mut lo = 0;
        for (j, &s) in self.s.iter().enumerate() {
            while lo < cols.len() && cols[lo].s < s - reach {
                lo += 1;
            }
            for c in cols[lo..].iter().take_while(|c| c.s <= s + reach) {
                if c.e_max + extra > road.left_width(c.s) {
                    out[j].0 = out[j].0.max(c.e_max + extra);
                }
                if -c.e_min + extra > road.right_width(c.s) {
                    out[j].1 = out[j].1.max(-c.e_min + extra);
                }
            }
        }
        // The inner-edge limit over the pieces next to each station.
        for (j, &s) in self.s.iter().enumerate() {
            let k = [s - self.step, s, s + self.step]
                .iter()
                .map(|&x| road.line.kappa(x))
                .fold(0.0f64, |m, k| if k.abs() > m.abs() { k } else { m });
            if k.abs() > 0.0 {
                let cap = INNER_LIMIT / k.abs();
                let w0 = if k > 0.0 {
                    road.left_width(s)
                } else {
                    road.right_width(s)
                };
                let side = if k > 0.0 {
                    &mut out[j].0
                } else {
                    &mut out[j].1
                };
                *side = side.min(cap.max(w0));
            }
        }
        out
    }

    /// The widened scenario and its problem.
    fn scenario(&self, base: &Scenario, widths: &[(f64, f64)]) -> Result<(Scenario, Problem)> {
        let mut sc = base.clone();
        let thin = |side: usize| {
            let pts: Vec<(f64, f64)> = self
                .s
                .iter()
                .zip(widths)
                .map(|(&s, w)| (s, if side == 0 { w.0 } else { w.1 }))
                .collect();
            WidthSpec::stations(collinear_removed(&pts))
        };
        sc.road.left_width = Some(thin(0));
        sc.road.right_width = Some(thin(1));
        sc.name = Some(format!(
            "{} (widened)",
            base.name.as_deref().unwrap_or("scenario")
        ));
        let pb = sc.problem()?;
        Ok((sc, pb))
    }

    /// Widened areas `(left, right)`, m^2: the integral over `s` of the width increase
    /// (exact for the piecewise-linear widths over the grid).
    fn areas(&self, road: &Road, widths: &[(f64, f64)]) -> (f64, f64) {
        let orig = self.original(road);
        let mut a = (0.0, 0.0);
        for j in 1..self.s.len() {
            let h = self.s[j] - self.s[j - 1];
            let d = |k: usize| {
                (
                    (widths[k].0 - orig[k].0).max(0.0),
                    (widths[k].1 - orig[k].1).max(0.0),
                )
            };
            let (p, q) = (d(j - 1), d(j));
            a.0 += 0.5 * h * (p.0 + q.0);
            a.1 += 0.5 * h * (p.1 + q.1);
        }
        a
    }
}

/// Stations with the interior points that lie on the line through their neighbours
/// removed (the widths are the same function with fewer stations).
fn collinear_removed(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    for (k, &p) in pts.iter().enumerate() {
        if let (Some(&a), Some(&b)) = (out.last(), pts.get(k + 1)) {
            let t = (p.0 - a.0) / (b.0 - a.0);
            if (a.1 + t * (b.1 - a.1) - p.1).abs() < 1e-12 {
                continue;
            }
        }
        out.push(p);
    }
    out
}

/// The widening the diagnosis of the original plan implies: each side widened everywhere
/// by the largest road violation the diagnosis names for it (what `tractrix plan` prints as
/// "would have to be X m wider"), as areas `(left, right)` over the road's length, m^2.
pub fn diagnosis_areas(o: &Outcome, road: &Road) -> (f64, f64) {
    let need = |c: &str| {
        o.checked
            .diagnosis
            .iter()
            .filter(|d| d.constraint == c && d.violation.is_finite())
            .map(|d| d.violation)
            .fold(0.0, f64::max)
    };
    (
        need("road_left") * road.length(),
        need("road_right") * road.length(),
    )
}
