//! Independent check of a plan. Shares no code with the optimiser's constraint rows:
//!
//! - **Kinematics**: the `kappa` column is re-integrated with a Cartesian model
//!   `(x, y, theta1, theta2)`: the rear axle moves on an exact circular arc per interval, the
//!   interval ends where it crosses the road normal at the next sample, and `theta2` follows
//!   from the no-slip condition of the trailer axle (RK4 in the distance driven). Every row's
//!   poses must agree.
//! - **Bodies**: the exact rectangles at every sample and at sub-samples between samples (the
//!   Cartesian model gives the motion in between) must lie between the road edges (every edge
//!   of each rectangle searched for its extreme lateral offset) and must not intersect any
//!   obstacle polygon (`geo` polygon intersection).
//! - **Inputs**: `|kappa| <= max_curvature` and `|kappa_i - kappa_{i-1}| <= rate * ds`.

use crate::metrics::rect_extremes;
use crate::ocp::Obstacle;
use crate::plan::{Plan, PlanSample};
use crate::road::Road;
use crate::vehicle::{body_corners, trailer_pose, Body, Pose, Vehicle};
use geo::{Intersects, LineString, Polygon};
use serde::Serialize;

/// Tolerance on positions re-integrated by the Cartesian model, m.
pub const POSE_TOLERANCE: f64 = 1e-6;
/// Tolerance on headings, rad.
pub const HEADING_TOLERANCE: f64 = 1e-6;
/// Tolerance on the input limits (round-off only).
pub const INPUT_TOLERANCE: f64 = 1e-12;
/// Sub-samples checked inside every sampling interval.
pub const SUBSAMPLES: usize = 4;

/// One failed check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// `kinematics`, `road_left`, `road_right`, `obstacle:<j>`, `curvature`,
    /// `curvature_rate`, `initial_state`.
    pub constraint: String,
    /// `tractor`, `trailer` or `vehicle`.
    pub body: String,
    /// Arc length of the sample (or sub-sample).
    pub s: f64,
    /// By how much it fails (m, rad or 1/m).
    pub amount: f64,
}

/// Result of [`check`].
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct CheckReport {
    /// True when nothing failed.
    pub ok: bool,
    /// Largest position difference between the rows and the Cartesian re-integration, m.
    pub max_position_error: f64,
    /// Largest heading difference, rad.
    pub max_heading_error: f64,
    /// Every failure, in order of `s`.
    pub failures: Vec<Failure>,
}

impl CheckReport {
    /// Failures merged into stretches: one line per (constraint, body) and run of samples.
    pub fn summary(&self) -> Vec<String> {
        let mut lines: Vec<String> = Vec::new();
        let mut runs: Vec<(String, String, f64, f64, f64)> = Vec::new();
        for f in &self.failures {
            match runs
                .iter_mut()
                .find(|r| r.0 == f.constraint && r.1 == f.body && f.s - r.3 <= 1.0)
            {
                Some(r) => {
                    r.3 = f.s;
                    r.4 = r.4.max(f.amount);
                }
                None => runs.push((f.constraint.clone(), f.body.clone(), f.s, f.s, f.amount)),
            }
        }
        for (c, b, s0, s1, a) in runs {
            lines.push(format!(
                "{c} ({b}) fails over s = {s0:.2} .. {s1:.2} m by up to {a:.4}"
            ));
        }
        lines
    }
}

/// Cartesian state of the vehicle.
#[derive(Debug, Clone, Copy)]
struct Cart {
    x: f64,
    y: f64,
    th1: f64,
    th2: f64,
}

impl Cart {
    fn p1_after(&self, k: f64, l: f64) -> (f64, f64, f64) {
        let th = self.th1 + k * l;
        if (k * l).abs() < 1e-9 {
            let mid = self.th1 + 0.5 * k * l;
            (self.x + l * mid.cos(), self.y + l * mid.sin(), th)
        } else {
            (
                self.x + (th.sin() - self.th1.sin()) / k,
                self.y - (th.cos() - self.th1.cos()) / k,
                th,
            )
        }
    }

    fn drive(&self, v: &Vehicle, k: f64, l: f64, steps: usize) -> Cart {
        let h = l / steps as f64;
        let rate = |th1: f64, th2: f64| {
            let b: f64 = th1 - th2;
            (b.sin() + v.hitch_offset * k * b.cos()) / v.trailer_length
        };
        let mut th2 = self.th2;
        for j in 0..steps {
            let t0 = self.th1 + k * (j as f64 * h);
            let tm = t0 + 0.5 * k * h;
            let t1 = t0 + k * h;
            let k1 = rate(t0, th2);
            let k2 = rate(tm, th2 + 0.5 * h * k1);
            let k3 = rate(tm, th2 + 0.5 * h * k2);
            let k4 = rate(t1, th2 + h * k3);
            th2 += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        let (x, y, th1) = self.p1_after(k, l);
        Cart { x, y, th1, th2 }
    }

    fn poses(&self, v: &Vehicle) -> (Pose, Pose) {
        let tractor = Pose {
            x: self.x,
            y: self.y,
            theta: self.th1,
        };
        (tractor, trailer_pose(v, tractor, self.th1 - self.th2))
    }
}

/// Checks a plan against the road, obstacles and vehicle limits.
pub fn check(road: &Road, vehicle: &Vehicle, obstacles: &[Obstacle], plan: &Plan) -> CheckReport {
    let mut rep = CheckReport::default();
    let samples = &plan.samples;
    if samples.is_empty() {
        rep.failures.push(Failure {
            constraint: "kinematics".into(),
            body: "vehicle".into(),
            s: 0.0,
            amount: f64::INFINITY,
        });
        return rep;
    }
    let polys: Vec<Polygon<f64>> = obstacles
        .iter()
        .map(|o| {
            Polygon::new(
                LineString::from(o.polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            )
        })
        .collect();
    let check_bodies = |rep: &mut CheckReport, s: f64, tractor: Pose, trailer: Pose| {
        for (body, pose, hint) in [
            (Body::Tractor, tractor, s),
            (
                Body::Trailer,
                trailer,
                s + vehicle.hitch_offset - vehicle.trailer_length,
            ),
        ] {
            // Only clearances within 5 cm of zero need the refined search.
            let floors = [f64::INFINITY, f64::INFINITY, -0.05, -0.05];
            let (_, _, cl, cr) = rect_extremes(road, vehicle, body, pose, hint, floors);
            if cl < 0.0 {
                rep.failures.push(Failure {
                    constraint: "road_left".into(),
                    body: body.name().into(),
                    s,
                    amount: -cl,
                });
            }
            if cr < 0.0 {
                rep.failures.push(Failure {
                    constraint: "road_right".into(),
                    body: body.name().into(),
                    s,
                    amount: -cr,
                });
            }
            let c = body_corners(vehicle, body, pose);
            let rect = Polygon::new(
                LineString::from(c.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            );
            for (j, poly) in polys.iter().enumerate() {
                if rect.intersects(poly) {
                    rep.failures.push(Failure {
                        constraint: format!("obstacle:{j}"),
                        body: body.name().into(),
                        s,
                        amount: penetration(&c, &obstacles[j].polygon),
                    });
                }
            }
        }
    };

    let first = &samples[0];
    let mut car = Cart {
        x: first.tractor.x,
        y: first.tractor.y,
        th1: first.tractor.theta,
        th2: first.trailer.theta,
    };
    compare_row(&mut rep, vehicle, &car, first);
    check_bodies(&mut rep, first.s, first.tractor, first.trailer);
    let rate = vehicle.max_curvature_rate * plan.ds;
    for i in 0..samples.len() - 1 {
        let k = samples[i].kappa;
        if k.abs() > vehicle.max_curvature + INPUT_TOLERANCE {
            rep.failures.push(Failure {
                constraint: "curvature".into(),
                body: "vehicle".into(),
                s: samples[i].s,
                amount: k.abs() - vehicle.max_curvature,
            });
        }
        if i >= 1 {
            let d = (k - samples[i - 1].kappa).abs();
            if d > rate + INPUT_TOLERANCE {
                rep.failures.push(Failure {
                    constraint: "curvature_rate".into(),
                    body: "vehicle".into(),
                    s: samples[i].s,
                    amount: d - rate,
                });
            }
        }
        // Distance to drive until the rear axle crosses the road normal at s_{i+1}.
        let target = road.frame(samples[i + 1].s);
        let t = target.tangent();
        let g = |l: f64| {
            let (x, y, _) = car.p1_after(k, l);
            (x - target.x) * t[0] + (y - target.y) * t[1]
        };
        let ds = samples[i + 1].s - samples[i].s;
        let (mut lo, mut hi) = (0.0, 4.0 * ds.abs().max(1e-6));
        while g(hi) < 0.0 && hi < 1e3 {
            hi *= 2.0;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if g(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let l = 0.5 * (lo + hi);
        // Bodies between the samples.
        for sub in 1..SUBSAMPLES {
            let f = sub as f64 / SUBSAMPLES as f64;
            let c = car.drive(vehicle, k, f * l, 50);
            let (tp, rp) = c.poses(vehicle);
            check_bodies(&mut rep, samples[i].s + f * ds, tp, rp);
        }
        car = car.drive(vehicle, k, l, 200);
        compare_row(&mut rep, vehicle, &car, &samples[i + 1]);
        check_bodies(
            &mut rep,
            samples[i + 1].s,
            samples[i + 1].tractor,
            samples[i + 1].trailer,
        );
    }
    rep.failures.sort_by(|a, b| a.s.total_cmp(&b.s));
    rep.ok = rep.failures.is_empty();
    rep
}

fn compare_row(rep: &mut CheckReport, v: &Vehicle, car: &Cart, row: &PlanSample) {
    let (tp, rp) = car.poses(v);
    let dp = (tp.x - row.tractor.x)
        .hypot(tp.y - row.tractor.y)
        .max((rp.x - row.trailer.x).hypot(rp.y - row.trailer.y));
    let dh = angle_diff(tp.theta, row.tractor.theta).max(angle_diff(rp.theta, row.trailer.theta));
    rep.max_position_error = rep.max_position_error.max(dp);
    rep.max_heading_error = rep.max_heading_error.max(dh);
    if dp > POSE_TOLERANCE || dh > HEADING_TOLERANCE || !dp.is_finite() || !dh.is_finite() {
        rep.failures.push(Failure {
            constraint: "kinematics".into(),
            body: "vehicle".into(),
            s: row.s,
            amount: dp.max(dh),
        });
    }
}

fn angle_diff(a: f64, b: f64) -> f64 {
    crate::road::wrap_angle(a - b).abs()
}

/// How deep a rectangle and a polygon overlap: the smallest translation distance estimated
/// as the largest depth of a vertex of either inside the other.
fn penetration(rect: &[[f64; 2]; 4], poly: &[[f64; 2]]) -> f64 {
    let depth_in = |p: [f64; 2], shape: &[[f64; 2]]| -> f64 {
        let pt = geo::Point::new(p[0], p[1]);
        let pg = Polygon::new(
            LineString::from(shape.iter().map(|q| (q[0], q[1])).collect::<Vec<_>>()),
            vec![],
        );
        if !pg.intersects(&pt) {
            return 0.0;
        }
        use geo::{Distance, Euclidean};
        Euclidean.distance(&pt, pg.exterior())
    };
    let a = rect.iter().map(|p| depth_in(*p, poly)).fold(0.0, f64::max);
    let b = poly.iter().map(|p| depth_in(*p, rect)).fold(0.0, f64::max);
    a.max(b).max(1e-9)
}
