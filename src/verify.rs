//! Independent check of a plan. It shares no code with the optimiser's constraint rows (no
//! body points, no corridor, no spatial model, no `project_local`); it reads the road only
//! through its definition (`frame(s)`, the widths and the segment curvatures) and the vehicle
//! only through its parameters.
//!
//! - **Kinematics**: the `kappa` column is re-integrated with a Cartesian model
//!   `(x, y, theta1, theta2)`: the rear axle moves on an exact circular arc per interval, the
//!   interval ends where it crosses the road normal at the next sample (event location by
//!   bisection), and `theta2` follows from the no-slip condition of the trailer axle (RK4 in
//!   the distance driven). Every row's poses must agree with the re-integration, and its
//!   road-aligned columns (`e_y`, `e_psi`, `beta`, `trailer_e_y`) with its poses.
//! - **Bodies at an instant**: the exact rectangles. Road edges: every rectangle edge is
//!   sampled at most [`EDGE_SPACING`] apart and each sample projected onto the reference line
//!   (own Newton iteration); between two samples the lateral clearance is bounded from below
//!   with the curvature of the level sets of `e` (`|d^2 e / dt^2| <= |kappa| / (1 - e kappa)`
//!   along a straight edge), and an interval whose bound is not conclusive is subdivided. So a
//!   side bulging over an edge between its corners is found, and a pass is a proof (up to
//!   round-off), not a sampling. Obstacles: exact polygon intersection (`geo`), penetration
//!   depth by separating axes, clearance by polygon distance.
//! - **Bodies between instants**: per metre driven by the rear axle, no point of the tractor
//!   moves faster than `max |(1 - kappa b, kappa a)|` over its corners and no point of the
//!   trailer faster than `|v_hitch| (1 + rho_max / L2)`. Over a stretch of driven length `l`
//!   every point therefore stays within `D = speed * l` of where it was at either end, so the
//!   stretch is safe for a constraint when the clearances at its two ends add up to at least
//!   `D`. Otherwise the stretch is bisected (the pose in the middle comes from the Cartesian
//!   model) up to [`MAX_BISECTIONS`] times, within a work budget of
//!   [`BISECTION_BUDGET_PER_INTERVAL`] poses per interval; what is still not proved safe is
//!   reported, with the shortfall as its amount. A plan whose clearance is below the motion
//!   bound is therefore rejected even if it may touch nothing: the check is conservative.
//! - **Smallest clearance** (`min_clearance`, the value `report.json` gives too): the
//!   attained minimum over the motion — at the rows, refined along the rectangle edges by
//!   golden-section search, and between the rows around every sampled local minimum near
//!   the smallest (golden section over the distance driven). The proof above only needs a
//!   lower bound, which is reported apart as `min_clearance_proved`.
//! - **Inputs**: `|kappa| <= max_curvature` and `|kappa_i - kappa_{i-1}| <= rate * ds`, and
//!   evenly spaced rows.

// Comparisons are written `!(x <= limit)` on purpose: a NaN must fail a check, not pass it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// The (left, right) pairs are parallel arrays indexed by side.
#![allow(clippy::needless_range_loop)]

use crate::ocp::{Obstacle, Problem};
use crate::plan::{Plan, PlanSample};
use crate::road::{wrap_angle, Road, Widths};
use crate::vehicle::{Body, Pose, Vehicle, MAX_UNITS};
use geo::{Distance, Euclidean, Intersects, LineString, Polygon};
use serde::Serialize;

/// Tolerance on positions re-integrated by the Cartesian model, m.
pub const POSE_TOLERANCE: f64 = 1e-6;
/// Tolerance on headings, rad.
pub const HEADING_TOLERANCE: f64 = 1e-6;
/// Tolerance on the input limits (round-off only).
pub const INPUT_TOLERANCE: f64 = 1e-12;
/// Largest step of the RK4 integration of the towed units' headings, as a fraction of the
/// shortest towed link: the error, about `(h / L)^4` per metre on a link of length `L`, is
/// then some 1e-10 m (5 mm steps on a 1.6 m dolly, 2.3 cm on a 7.8 m semitrailer), four
/// orders below [`POSE_TOLERANCE`]. Relative to the link rather than a fixed 5 mm, because
/// this integration was a third of the check's time on a semitrailer.
pub const RK4_STEP_PER_LINK: f64 = 0.003;
/// Width to which the crossing of the next sample's road normal is located, m.
const CROSSING_TOLERANCE: f64 = 1e-12;

/// RK4 steps over a drive of length `l`: at most [`RK4_STEP_PER_LINK`] of the vehicle's
/// shortest towed link each, at least 4.
fn rk4_steps(v: &Vehicle, l: f64) -> usize {
    let link = v
        .trailers
        .iter()
        .map(|t| t.length)
        .fold(f64::INFINITY, f64::min);
    let h = RK4_STEP_PER_LINK * link;
    ((l.abs() / h).ceil() as usize).clamp(4, 100_000)
}

/// Largest spacing of the samples along a rectangle edge for the road-edge test, m.
pub const EDGE_SPACING: f64 = 3.0;
/// How often a stretch between two instants may be halved before a constraint that could
/// not be proved to hold over it is reported.
pub const MAX_BISECTIONS: u32 = 10;
/// Poses between samples the check may add, per sampling interval on average: ample for any
/// plan that keeps a clearance (a tight planner plan needs well under one per interval), and
/// a bound on the work for absurd rows. What is still open when it runs out is reported.
pub const BISECTION_BUDGET_PER_INTERVAL: usize = 64;
/// How often an interval along a rectangle edge may be halved.
const MAX_EDGE_DEPTH: u32 = 12;
/// Largest distance of a foot point from its arc-length hint, m: larger than the error of
/// any hint (distance along the body vs. along the road), smaller than the gap between the
/// passes of a self-overlapping road.
const MAX_TRAVEL: f64 = 15.0;
/// Sampled local minima of a clearance within this much of the smallest refined value are
/// refined between the rows for `CheckReport::min_clearance`, m: more than the dip between
/// two rows of a drivable plan (of order `ds^2 / 8` times the clearance's curvature along
/// the distance driven, well under a centimetre at `ds <= 0.5` m).
pub const REFINE_WINDOW: f64 = 0.01;
/// Golden-section steps between two rows (the bracket shrinks to 1e-4 of the interval).
const TIME_ITERATIONS: usize = 20;
/// The branch and bound of obstacle distances between the rows ([`DipSearch`]) leaves a
/// stretch alone once its motion bound is within this much of the smallest distance found, m.
const DIP_TOLERANCE: f64 = 1e-4;
/// ... and halves a stretch no shorter than this (distance driven), m; a golden-section
/// search then refines the smallest value found within this much of it.
const DIP_WIDTH: f64 = 0.01;
/// Golden-section steps along a rectangle edge around its sampled minimum.
const EDGE_ITERATIONS: usize = 20;
/// Samples either side of the nearest point searched between two rows.
const FOCUS_SAMPLES: f64 = 4.0;
/// Beyond this bounding-box distance an obstacle is not measured exactly, m (the box distance
/// is a lower bound of the true one).
const FAR: f64 = 5.0;

/// One failed check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// `kinematics`, `sampling`, `initial_state`, `road_left`, `road_right`,
    /// `obstacle:<j>`, `curvature`, `curvature_rate`.
    pub constraint: String,
    /// `tractor`, `trailer` or `vehicle`.
    pub body: String,
    /// Arc length of the sample (or of the pose between samples).
    pub s: f64,
    /// By how much it fails (m, rad or 1/m). Between samples: by how much the clearances fall
    /// short of the motion bound (an upper bound of the possible overlap).
    pub amount: f64,
    /// True when found between samples.
    pub between_samples: bool,
    /// What exactly differs (kinematics and sampling checks), else empty.
    pub detail: String,
}

/// The body point of the smallest clearance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClearancePoint {
    /// Arc length of the rear axle's station at that moment.
    pub s: f64,
    /// The body point, Cartesian.
    pub x: f64,
    /// The body point, Cartesian.
    pub y: f64,
    /// `tractor` or `trailer`.
    pub body: String,
    /// `road_left`, `road_right` or `obstacle:<j>`.
    pub constraint: String,
    /// The clearance there, m.
    pub clearance: f64,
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
    /// Smallest clearance of a body to a road edge or obstacle over the motion, m
    /// (negative: overlap): the attained minimum at the rows and between them (road edges
    /// around every sampled local minimum near the smallest, see [`REFINE_WINDOW`];
    /// obstacles everywhere, by branch and bound on the motion). Road edges are
    /// measured along the road normal (`width(s) - e`), obstacles by polygon distance.
    pub min_clearance: f64,
    /// The same over road edges only, m.
    pub min_clearance_road: f64,
    /// The same over obstacles only, m (infinite without obstacles).
    pub min_clearance_obstacle: f64,
    /// Smallest clearance the check proved (a lower bound of `min_clearance` from the
    /// interval bounds along the edges and between instants), m.
    pub min_clearance_proved: f64,
    /// Where `min_clearance` is attained (none when nothing was measured).
    pub min_clearance_at: Option<ClearancePoint>,
    /// Vehicle poses tested (samples and poses between them).
    pub instants: usize,
    /// Every failure, in order of `s`.
    pub failures: Vec<Failure>,
    /// The check reached its deadline before the end of the plan: what lies beyond the
    /// failure `deadline` is unchecked, and `ok` is false.
    pub unfinished: bool,
    /// The check covered the plan only up to this station, m (its scope's
    /// [`CheckScope::until`]: an on-board replan proves the stretch driven before the next
    /// one); `None`: the whole plan.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checked_until: Option<f64>,
}

/// How much of a plan a check covers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CheckScope {
    /// Check the motion only from the first row to the first row at or past this station,
    /// m (the rows' input limits are checked on every row); `None`: to the plan's end.
    pub until: Option<f64>,
    /// Stop at this instant: the rest of the plan is reported unchecked
    /// ([`CheckReport::unfinished`]).
    pub deadline: Option<std::time::Instant>,
}

impl CheckScope {
    /// The whole plan, without a deadline.
    pub fn whole() -> CheckScope {
        CheckScope::default()
    }

    /// The whole plan, until `deadline`.
    pub fn until_deadline(deadline: Option<std::time::Instant>) -> CheckScope {
        CheckScope {
            until: None,
            deadline,
        }
    }
}

impl CheckReport {
    /// Failures merged into stretches: one line per (constraint, body) and run of samples.
    pub fn summary(&self) -> Vec<String> {
        let mut runs: Vec<(String, String, f64, f64, f64, bool, String)> = Vec::new();
        for f in &self.failures {
            match runs
                .iter_mut()
                .find(|r| r.0 == f.constraint && r.1 == f.body && f.s - r.3 <= 1.0)
            {
                Some(r) => {
                    r.3 = f.s;
                    // NaN amounts (unreadable rows) must survive the merge.
                    r.4 = if f.amount.is_nan() {
                        f.amount
                    } else {
                        r.4.max(f.amount)
                    };
                    r.5 &= f.between_samples;
                    if r.6.is_empty() {
                        r.6 = f.detail.clone();
                    }
                }
                None => runs.push((
                    f.constraint.clone(),
                    f.body.clone(),
                    f.s,
                    f.s,
                    f.amount,
                    f.between_samples,
                    f.detail.clone(),
                )),
            }
        }
        runs.into_iter()
            .map(|(c, b, s0, s1, a, between, detail)| {
                let unit = match c.as_str() {
                    "curvature" | "curvature_rate" => " 1/m",
                    "road_left" | "road_right" => " m",
                    c if c.starts_with("obstacle") => " m",
                    _ => "",
                };
                let mut line =
                    format!("{c} ({b}) fails over s = {s0:.2} .. {s1:.2} m by up to {a:.4}{unit}");
                if between {
                    line.push_str(" (between samples: clearance below the motion bound)");
                }
                if !detail.is_empty() {
                    line.push_str(&format!(" [{detail}]"));
                }
                line
            })
            .collect()
    }

    fn fail(&mut self, constraint: &str, body: &str, s: f64, amount: f64) {
        self.failures.push(Failure {
            constraint: constraint.to_string(),
            body: body.to_string(),
            s,
            amount,
            between_samples: false,
            detail: String::new(),
        });
    }

    fn fail_detail(&mut self, constraint: &str, body: &str, s: f64, amount: f64, detail: String) {
        self.fail(constraint, body, s, amount);
        if let Some(f) = self.failures.last_mut() {
            f.detail = detail;
        }
    }
}

/// Checks a plan against everything its problem demands: [`check`], plus the sampling
/// (`s_0`, `ds`, `N`), the initial state and the fixed first input of the problem.
pub fn check_problem(problem: &Problem, plan: &Plan) -> CheckReport {
    check_problem_in(problem, plan, CheckScope::whole())
}

/// [`check_problem`] over `scope`: up to a station (the rest of the motion is not checked,
/// [`CheckReport::checked_until`]) and until a deadline (the planner's `max_time`; the rest
/// of the plan is then reported unchecked, [`CheckReport::unfinished`]). The sampling and
/// the initial state are checked in every scope.
pub fn check_problem_in(problem: &Problem, plan: &Plan, scope: CheckScope) -> CheckReport {
    let mut rep = check_in(
        &problem.road,
        &problem.vehicle,
        &problem.obstacles,
        plan,
        scope,
    );
    let rows = plan.samples.len();
    if rows != problem.n + 1 {
        rep.fail_detail(
            "sampling",
            "vehicle",
            problem.s0,
            (rows as f64 - (problem.n + 1) as f64).abs(),
            format!("{rows} rows, the scenario has N + 1 = {}", problem.n + 1),
        );
    }
    if !((plan.ds - problem.ds).abs() <= 1e-9 * problem.ds.max(1.0)) {
        rep.fail_detail(
            "sampling",
            "vehicle",
            problem.s0,
            (plan.ds - problem.ds).abs(),
            format!(
                "row spacing {} m, the scenario's ds is {} m",
                plan.ds, problem.ds
            ),
        );
    }
    if let Some(first) = plan.samples.first() {
        if !((first.s - problem.s0).abs() <= POSE_TOLERANCE) {
            rep.fail_detail(
                "sampling",
                "vehicle",
                first.s,
                (first.s - problem.s0).abs(),
                format!(
                    "first row at s = {}, the scenario starts at {}",
                    first.s, problem.s0
                ),
            );
        }
        let names = ["e_y", "e_psi", "beta"];
        for (c, name) in names.iter().enumerate() {
            let d = (first.z[c] - problem.z0[c]).abs();
            if !(d <= POSE_TOLERANCE) {
                rep.fail_detail(
                    "initial_state",
                    "vehicle",
                    first.s,
                    d,
                    format!(
                        "{name} = {}, the scenario's initial {name} is {}",
                        first.z[c], problem.z0[c]
                    ),
                );
            }
        }
        let d = (first.kappa - problem.kappa0).abs();
        if !(d <= INPUT_TOLERANCE) {
            rep.fail_detail(
                "initial_state",
                "vehicle",
                first.s,
                d,
                format!(
                    "kappa_0 = {}, the scenario's initial kappa is {}",
                    first.kappa, problem.kappa0
                ),
            );
        }
    }
    rep.failures.sort_by(|a, b| a.s.total_cmp(&b.s));
    rep.ok = rep.failures.is_empty();
    rep
}

/// Checks a plan against the road, obstacles and vehicle limits.
pub fn check(road: &Road, vehicle: &Vehicle, obstacles: &[Obstacle], plan: &Plan) -> CheckReport {
    check_in(road, vehicle, obstacles, plan, CheckScope::whole())
}

fn check_in(
    road: &Road,
    vehicle: &Vehicle,
    obstacles: &[Obstacle],
    plan: &Plan,
    scope: CheckScope,
) -> CheckReport {
    let mut rep = CheckReport {
        min_clearance: f64::INFINITY,
        min_clearance_road: f64::INFINITY,
        min_clearance_obstacle: f64::INFINITY,
        min_clearance_proved: f64::INFINITY,
        ..CheckReport::default()
    };
    let samples = &plan.samples;
    if samples.len() < 2 {
        rep.fail_detail(
            "sampling",
            "vehicle",
            samples.first().map_or(0.0, |p| p.s),
            f64::INFINITY,
            "a plan needs at least two rows".into(),
        );
        rep.ok = false;
        return rep;
    }
    // Rows must be evenly spaced and ahead of each other: the rate limit is per ds and the
    // event location drives forwards.
    let ds = samples[1].s - samples[0].s;
    if !(ds.is_finite() && ds > 0.0 && samples[0].s.is_finite()) {
        rep.fail_detail(
            "sampling",
            "vehicle",
            samples[0].s,
            f64::INFINITY,
            format!(
                "the first two rows are at s = {} and {}",
                samples[0].s, samples[1].s
            ),
        );
        rep.ok = false;
        return rep;
    }
    for (i, smp) in samples.iter().enumerate() {
        let want = samples[0].s + i as f64 * ds;
        let d = (smp.s - want).abs();
        if !(d <= 1e-6 * (1.0 + want.abs())) {
            rep.fail_detail(
                "sampling",
                "vehicle",
                smp.s,
                d,
                format!(
                    "row {i} is at s = {}, even spacing puts it at {want}",
                    smp.s
                ),
            );
            rep.ok = false;
            return rep;
        }
    }
    let ctx = Ctx::new(road, vehicle, obstacles, samples.len() - 1);

    let first = &samples[0];
    let mut car = Cart::from_row(first);
    compare_row(&mut rep, &ctx, &car, first);
    let mut inst_a = ctx.instant(&mut rep, first.s, &first.poses, false);
    let mut stretches = Vec::with_capacity(samples.len() - 1);
    let mut attained = Vec::with_capacity(samples.len());
    let rate = vehicle.max_curvature_rate * ds;
    for (i, smp) in samples.iter().enumerate() {
        let k = smp.kappa;
        if !(k.abs() <= vehicle.max_curvature + INPUT_TOLERANCE) {
            rep.fail(
                "curvature",
                "vehicle",
                smp.s,
                k.abs() - vehicle.max_curvature,
            );
        }
        // The last row repeats the last input; the rate limit applies to applied inputs.
        if i >= 1 && i + 1 < samples.len() {
            let d = (k - samples[i - 1].kappa).abs();
            if !(d <= rate + INPUT_TOLERANCE) {
                rep.fail("curvature_rate", "vehicle", smp.s, d - rate);
            }
        }
    }
    for i in 0..samples.len() - 1 {
        if scope.until.is_some_and(|u| samples[i].s >= u) {
            rep.checked_until = Some(samples[i].s);
            break;
        }
        if scope
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
        {
            rep.fail_detail(
                "deadline",
                "vehicle",
                samples[i].s,
                f64::NAN,
                format!(
                    "the check stopped at the deadline: s >= {} is unchecked",
                    samples[i].s
                ),
            );
            rep.unfinished = true;
            break;
        }
        let k = samples[i].kappa;
        let l = ctx.drive_to_normal(&car, k, samples[i + 1].s, ds);
        let next = car.drive(vehicle, k, l, rk4_steps(vehicle, l));
        let row = &samples[i + 1];
        compare_row(&mut rep, &ctx, &next, row);
        let inst_b = ctx.instant(&mut rep, row.s, &row.poses, false);
        let seg = Stretch {
            car,
            kappa: k,
            s0: samples[i].s,
            ds,
            l_total: l,
        };
        ctx.certify(&mut rep, &seg, (0.0, &inst_a), (l, &inst_b), 0, None);
        attained.push(std::mem::replace(&mut inst_a, inst_b).attained);
        stretches.push(seg);
        car = next;
    }
    attained.push(inst_a.attained);
    if !rep.unfinished {
        ctx.min_clearance(&mut rep, &stretches, &attained);
    }
    rep.failures.sort_by(|a, b| a.s.total_cmp(&b.s));
    rep.ok = rep.failures.is_empty();
    rep
}

/// Cartesian state of the vehicle: unit 1's axle and every unit's heading.
#[derive(Debug, Clone, Copy)]
struct Cart {
    x: f64,
    y: f64,
    th: [f64; MAX_UNITS],
}

impl Cart {
    /// The state of a row as its columns give it.
    fn from_row(row: &PlanSample) -> Cart {
        let mut th = [0.0; MAX_UNITS];
        for (t, p) in th.iter_mut().zip(&row.poses) {
            *t = p.theta;
        }
        Cart {
            x: row.poses[0].x,
            y: row.poses[0].y,
            th,
        }
    }

    /// Unit 1's axle after driving `l` on the circle of curvature `k`.
    fn p1_after(&self, k: f64, l: f64) -> (f64, f64, f64) {
        let th1 = self.th[0];
        let th = th1 + k * l;
        if (k * l).abs() < 1e-9 {
            let mid = th1 + 0.5 * k * l;
            (self.x + l * mid.cos(), self.y + l * mid.sin(), th)
        } else {
            (
                self.x + (th.sin() - th1.sin()) / k,
                self.y - (th.cos() - th1.cos()) / k,
                th,
            )
        }
    }

    /// Heading rates of the towed units per metre driven by unit 1 with curvature `k`, from
    /// the no-slip condition at each axle: the hitch on unit `j` moves with the axle's speed
    /// `v_j` along its heading plus `M_j w_j` across it, and unit `j + 1` turns so that its
    /// axle moves along its own heading.
    fn rates(v: &Vehicle, k: f64, th: &[f64; MAX_UNITS]) -> [f64; MAX_UNITS] {
        let mut out = [0.0; MAX_UNITS];
        out[0] = k;
        let (mut speed, mut w) = (1.0, k);
        for (j, t) in v.trailers.iter().enumerate() {
            let b = th[j] - th[j + 1];
            let (sb, cb) = b.sin_cos();
            let w_next = (speed * sb + t.hitch_offset * w * cb) / t.length;
            speed = speed * cb - t.hitch_offset * w * sb;
            w = w_next;
            out[j + 1] = w;
        }
        out
    }

    /// The state after driving `l` with curvature `k`; the towed units' headings by RK4 in
    /// `steps` steps of [`Cart::rates`] (unit 1's heading is exact).
    fn drive(&self, v: &Vehicle, k: f64, l: f64, steps: usize) -> Cart {
        let steps = steps.max(1);
        let h = l / steps as f64;
        let m = v.units();
        let mut th = self.th;
        let shifted = |base: &[f64; MAX_UNITS], d: &[f64; MAX_UNITS], f: f64, t1: f64| {
            let mut out = *base;
            out[0] = t1;
            for i in 1..m {
                out[i] += f * d[i];
            }
            out
        };
        for j in 0..steps {
            let t0 = self.th[0] + k * (j as f64 * h);
            let tm = t0 + 0.5 * k * h;
            let t1 = t0 + k * h;
            th[0] = t0;
            let k1 = Self::rates(v, k, &th);
            let k2 = Self::rates(v, k, &shifted(&th, &k1, 0.5 * h, tm));
            let k3 = Self::rates(v, k, &shifted(&th, &k2, 0.5 * h, tm));
            let k4 = Self::rates(v, k, &shifted(&th, &k3, h, t1));
            for i in 1..m {
                th[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        let (x, y, th1) = self.p1_after(k, l);
        th[0] = th1;
        Cart { x, y, th }
    }

    /// Every unit's axle pose (DESIGN geometry, computed here rather than borrowed from the
    /// planner); entries past the last unit repeat it.
    fn poses(&self, v: &Vehicle) -> [Pose; MAX_UNITS] {
        let mut out = [Pose {
            x: self.x,
            y: self.y,
            theta: self.th[0],
        }; MAX_UNITS];
        for (j, t) in v.trailers.iter().enumerate() {
            let a = out[j];
            let hx = a.x + t.hitch_offset * a.theta.cos();
            let hy = a.y + t.hitch_offset * a.theta.sin();
            let th = self.th[j + 1];
            out[j + 1] = Pose {
                x: hx - t.length * th.cos(),
                y: hy - t.length * th.sin(),
                theta: th,
            };
        }
        for j in v.units()..MAX_UNITS {
            out[j] = out[v.units() - 1];
        }
        out
    }
}

/// One sampling interval: the state at its start and its input.
struct Stretch {
    car: Cart,
    kappa: f64,
    s0: f64,
    ds: f64,
    l_total: f64,
}

/// Clearances of every body at one instant: `[body][constraint]`, constraint 0 = left road
/// edge, 1 = right road edge, 2 + j = obstacle j (negative: violated).
struct Instant {
    /// Proved lower bounds.
    clear: Vec<Vec<f64>>,
    /// Attained values (the smallest sampled clearance along the edges; obstacle distances).
    attained: Vec<Vec<f64>>,
}

/// Road and vehicle data the checks need, computed once.
struct Ctx<'a> {
    road: &'a Road,
    vehicle: &'a Vehicle,
    polys: Vec<Polygon<f64>>,
    convex: Vec<bool>,
    boxes: Vec<[f64; 4]>,
    /// Bound of `|d^2 e / dt^2|` along a straight line near the road.
    k_bound: f64,
    /// Lipschitz constant of the widths along a straight line (0 for constant widths).
    w_lip: f64,
    /// `1 / min(1 - e kappa)` near the road: the most the foot point moves per metre.
    inv_d_min: f64,
    /// Largest distance of a body point from unit 1's axle (for the heading tolerance).
    reach: f64,
    /// Per unit: the largest distance of its body points from the hitch it hangs on, m.
    hitch_reach: Vec<f64>,
    /// Poses between samples that may still be added.
    budget: std::cell::Cell<usize>,
}

impl<'a> Ctx<'a> {
    fn new(
        road: &'a Road,
        vehicle: &'a Vehicle,
        obstacles: &[Obstacle],
        intervals: usize,
    ) -> Ctx<'a> {
        let polys: Vec<Polygon<f64>> = obstacles
            .iter()
            .map(|o| {
                Polygon::new(
                    LineString::from(o.polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                    vec![],
                )
            })
            .collect();
        let convex = obstacles.iter().map(|o| is_convex(&o.polygon)).collect();
        let boxes = obstacles.iter().map(|o| bbox(&o.polygon)).collect();
        let (wl, wr) = road.widths.max();
        let mut k_bound: f64 = 0.0;
        let mut d_min: f64 = 1.0;
        for seg in road.line.segments() {
            // A clothoid's curvature is linear in s: its extremes are at its ends.
            for k in [seg.k0, seg.k1] {
                if k.abs() > 0.0 {
                    let inner = if k > 0.0 { wl } else { wr };
                    let d = (1.0 - k.abs() * (inner + EDGE_SPACING)).max(0.02);
                    d_min = d_min.min(d);
                    k_bound = k_bound.max(k.abs() / d);
                }
            }
        }
        let inv_d_min = 1.0 / d_min;
        let w_lip = match &road.widths {
            Widths::Constant { .. } => 0.0,
            Widths::Table { s, left, right } => {
                let mut m: f64 = 0.0;
                for j in 1..s.len() {
                    let h = s[j] - s[j - 1];
                    if h > 0.0 {
                        m = m.max(((left[j] - left[j - 1]) / h).abs());
                        m = m.max(((right[j] - right[j - 1]) / h).abs());
                    }
                }
                // ds/dt <= 1 / (1 - e kappa) along a unit-speed line.
                m / d_min
            }
        };
        let v = vehicle;
        let mut along: f64 = 0.0;
        let mut hitch_reach = vec![0.0];
        for b in v.bodies() {
            let (r, f) = v.body_extent(b);
            let st = v.axle_station(b);
            along = along.max((st + f).abs()).max((st + r).abs());
            if b != Body::LEAD {
                let (l, h) = (v.trailers[b.0 - 1].length, 0.5 * v.body_width(b));
                hitch_reach.push((l - r).hypot(h).max((f - l).abs().hypot(h)));
            }
        }
        let reach = along.hypot(0.5 * v.max_width());
        Ctx {
            road,
            vehicle,
            polys,
            convex,
            boxes,
            k_bound,
            w_lip,
            inv_d_min,
            reach,
            hitch_reach,
            budget: std::cell::Cell::new(
                BISECTION_BUDGET_PER_INTERVAL.saturating_mul(intervals.max(1)),
            ),
        }
    }

    fn n_constraints(&self) -> usize {
        2 + self.polys.len()
    }

    fn constraint_name(&self, c: usize) -> String {
        match c {
            0 => "road_left".into(),
            1 => "road_right".into(),
            j => format!("obstacle:{}", j - 2),
        }
    }

    /// Rear-axle distance to drive with curvature `k` until the rear axle crosses the road
    /// normal at `s_next`.
    fn drive_to_normal(&self, car: &Cart, k: f64, s_next: f64, ds: f64) -> f64 {
        let (target, t) = self.road.frame_tangent(s_next);
        let g = |l: f64| {
            let (x, y, th) = car.p1_after(k, l);
            // The crossing distance and its derivative, the cosine between the axle's
            // heading and the normal's line.
            let (sn, cs) = th.sin_cos();
            (
                (x - target.x) * t[0] + (y - target.y) * t[1],
                cs * t[0] + sn * t[1],
            )
        };
        let (mut lo, mut hi) = (0.0, 4.0 * ds.abs().max(1e-6));
        while g(hi).0 < 0.0 && hi < 1e3 {
            hi *= 2.0;
        }
        // Newton's method inside the bracket, halving where a step would leave it: to a
        // picometre (far below POSE_TOLERANCE) in a few steps instead of 40-odd halvings.
        let mut l = 0.5 * (lo + hi);
        for _ in 0..200 {
            if hi - lo <= CROSSING_TOLERANCE {
                break;
            }
            let (v, dv) = g(l);
            if v < 0.0 {
                lo = l;
            } else {
                hi = l;
            }
            let newton = l - v / dv;
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if next == l || v == 0.0 {
                break;
            }
            l = next;
        }
        l
    }

    /// Largest speed of any point of `body` per metre driven by unit 1's axle with
    /// curvature `k`.
    fn speed(&self, body: Body, k: f64) -> f64 {
        let v = self.vehicle;
        if body == Body::LEAD {
            // Velocity of the point (a, b) in unit 1's frame: (1 - k b, k a); its norm is
            // convex in (a, b), so the corners give the maximum.
            let h = 0.5 * v.width;
            let (r, f) = v.body_extent(body);
            return [(r, -h), (r, h), (f, -h), (f, h)]
                .iter()
                .map(|&(a, b)| (1.0 - k * b).hypot(k * a))
                .fold(0.0, f64::max);
        }
        // The hitch on unit 1 moves at |(1, k M_1)|. A towed unit turns at most at
        // |v_hitch| / L, so its points move at most |v_hitch| (1 + rho / L) (rho: their
        // distance from the hitch), and the hitch on it at M from its axle at most
        // |v_hitch| hypot(1, M / L).
        let mut vh = 1.0f64.hypot(k * v.trailers[0].hitch_offset);
        for j in 1..body.0 {
            let next = &v.trailers[j];
            vh *= 1.0f64.hypot(next.hitch_offset / v.trailers[j - 1].length);
        }
        vh * (1.0 + self.hitch_reach[body.0] / v.trailers[body.0 - 1].length)
    }

    /// A body's pose, projection hint, extent `(rear, front)` and half width at an instant.
    fn body_at(
        &self,
        body: Body,
        poses: &[Pose; MAX_UNITS],
        s: f64,
    ) -> (Pose, f64, (f64, f64), f64) {
        let v = self.vehicle;
        (
            poses[body.0],
            v.axle_station_from(s, body),
            v.body_extent(body),
            0.5 * v.body_width(body),
        )
    }

    /// Tests every body at one pose; records failures; returns the proved clearances.
    fn instant(
        &self,
        rep: &mut CheckReport,
        s: f64,
        poses: &[Pose; MAX_UNITS],
        between: bool,
    ) -> Instant {
        rep.instants += 1;
        let v = self.vehicle;
        let nc = self.n_constraints();
        let mut clear = vec![vec![f64::INFINITY; nc]; v.units()];
        let mut attained = clear.clone();
        for body in v.bodies() {
            let bi = body.0;
            let name = v.unit_name(body);
            let (pose, hint, (r, f), h) = self.body_at(body, poses, s);
            let along = [r, f, f, r];
            let corners = [
                pose_point(&pose, r, -h),
                pose_point(&pose, f, -h),
                pose_point(&pose, f, h),
                pose_point(&pose, r, h),
            ];
            // Road edges.
            let mut acc = EdgeAcc::default();
            for e in 0..4 {
                self.edge(
                    corners[e],
                    corners[(e + 1) % 4],
                    hint + along[e],
                    hint + along[(e + 1) % 4],
                    &mut acc,
                );
            }
            for side in 0..2 {
                let edge = if side == 0 { "road_left" } else { "road_right" };
                let worst = acc.worst[side];
                if worst < 0.0 || worst.is_nan() {
                    push_failure(rep, edge, name, s, -worst, between);
                } else if acc.lb[side] < 0.0 {
                    // Not proved to hold even after subdivision: touching within round-off.
                    push_failure(rep, edge, name, s, -acc.lb[side], between);
                }
                clear[bi][side] = acc.lb[side].min(worst);
                attained[bi][side] = worst;
            }
            // Obstacles; the body's polygon only for those near enough to measure exactly.
            let rb = bbox(&corners);
            let mut rect = None;
            for (j, poly) in self.polys.iter().enumerate() {
                let bd = box_distance(&rb, &self.boxes[j]);
                if bd > FAR {
                    clear[bi][2 + j] = bd;
                    attained[bi][2 + j] = bd;
                    continue;
                }
                let rect = rect.get_or_insert_with(|| {
                    Polygon::new(
                        LineString::from(corners.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                        vec![],
                    )
                });
                let c = if rect.intersects(poly) {
                    let depth = if self.convex[j] {
                        sat_depth(&corners, poly)
                    } else {
                        vertex_depth(&corners, poly)
                    };
                    let depth = depth.max(1e-12);
                    push_failure(rep, &format!("obstacle:{j}"), name, s, depth, between);
                    -depth
                } else {
                    Euclidean.distance(&*rect, poly)
                };
                clear[bi][2 + j] = c;
                attained[bi][2 + j] = c;
            }
        }
        for c in clear.iter().flatten() {
            rep.min_clearance_proved = rep.min_clearance_proved.min(*c);
        }
        Instant { clear, attained }
    }

    /// Bounds the motion between two instants of one interval (rear-axle distances `la`,
    /// `lb` from its start) and bisects until every constraint is proved or cannot be proved
    /// within [`MAX_BISECTIONS`] halvings. `pending` marks the (body, constraint) pairs still
    /// to prove, `None` for all.
    fn certify(
        &self,
        rep: &mut CheckReport,
        seg: &Stretch,
        (la, a): (f64, &Instant),
        (lb, b): (f64, &Instant),
        depth: u32,
        pending: Option<&[bool]>,
    ) {
        let nc = self.n_constraints();
        let slack = POSE_TOLERANCE + HEADING_TOLERANCE * self.reach;
        let s_at = |l: f64| {
            if seg.l_total > 0.0 {
                seg.s0 + seg.ds * l / seg.l_total
            } else {
                seg.s0
            }
        };
        let left = MAX_BISECTIONS.saturating_sub(depth);
        let v = self.vehicle;
        let mut open = vec![false; v.units() * nc];
        let mut any = false;
        for body in v.bodies() {
            let bi = body.0;
            let reach = self.speed(body, seg.kappa) * (lb - la).abs() + slack;
            for c in 0..nc {
                let idx = bi * nc + c;
                if pending.is_some_and(|p| !p[idx]) {
                    continue;
                }
                let (ca, cb) = (a.clear[bi][c], b.clear[bi][c]);
                // A failure at either end is already reported there.
                if !(ca >= 0.0 && cb >= 0.0) || ca + cb >= reach {
                    continue;
                }
                // Halving `left` more times shrinks the reach to reach / 2^left (plus the
                // slack); if the clearances at hand cannot cover even that, and the pose in
                // the middle is no further away than these ends, bisection cannot prove it.
                let finest = (reach - slack) / f64::powi(2.0, left as i32) + slack;
                if left == 0 || ca + cb < 0.5 * finest || self.budget.get() == 0 {
                    let name = self.constraint_name(c);
                    let short = 0.5 * (reach - ca - cb);
                    let at = s_at(0.5 * (la + lb));
                    push_failure(rep, &name, v.unit_name(body), at, short, true);
                    if self.budget.get() == 0 {
                        if let Some(f) = rep.failures.last_mut() {
                            f.detail = "not proved: the check's bisection budget ran out".into();
                        }
                    }
                } else {
                    open[idx] = true;
                    any = true;
                }
            }
        }
        if !any {
            return;
        }
        self.budget.set(self.budget.get().saturating_sub(1));
        let lm = 0.5 * (la + lb);
        let mid = seg
            .car
            .drive(self.vehicle, seg.kappa, lm, rk4_steps(self.vehicle, lm));
        let m = self.instant(rep, s_at(lm), &mid.poses(self.vehicle), true);
        self.certify(rep, seg, (la, a), (lm, &m), depth + 1, Some(&open));
        self.certify(rep, seg, (lm, &m), (lb, b), depth + 1, Some(&open));
    }

    /// Lateral clearances along one rectangle edge from `p` to `q` (hints `hp`, `hq`).
    fn edge(&self, p: [f64; 2], q: [f64; 2], hp: f64, hq: f64, acc: &mut EdgeAcc) {
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let m = if len.is_finite() {
            ((len / EDGE_SPACING).ceil() as usize).clamp(1, 100_000)
        } else {
            1
        };
        let at = |t: f64| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        let mut hint = hp;
        let mut prev: Option<EdgeSample> = None;
        for j in 0..=m {
            let t = j as f64 / m as f64;
            let guess = if j == 0 {
                hp
            } else {
                hint + (hq - hp) / m as f64
            };
            let smp = self.edge_sample(at(t), t, guess);
            acc.take(&smp);
            if let Some(pr) = prev {
                self.edge_interval(&at, &pr, &smp, len, 0, acc);
            }
            if smp.s.is_finite() {
                hint = smp.s;
            }
            prev = Some(smp);
        }
        // Refine the amount of a violation around the worst sample found on this edge.
        for side in 0..2 {
            if acc.worst[side] < 0.0 && acc.worst_edge_new[side] {
                let t0 = acc.worst_t[side];
                let h = 1.0 / m as f64;
                let hs = acc.worst_s[side];
                let f = |t: f64| self.edge_sample(at(t), t, hs).f[side];
                let v = golden_min(&f, (t0 - h).max(0.0), (t0 + h).min(1.0));
                acc.worst[side] = acc.worst[side].min(v);
            }
            acc.worst_edge_new[side] = false;
        }
    }

    /// Lower bound of the clearances on the interval between two edge samples; halves the
    /// interval while the bound cannot decide.
    #[allow(clippy::too_many_arguments)]
    fn edge_interval(
        &self,
        at: &dyn Fn(f64) -> [f64; 2],
        a: &EdgeSample,
        b: &EdgeSample,
        len: f64,
        depth: u32,
        acc: &mut EdgeAcc,
    ) {
        let h = (b.t - a.t) * len;
        let mut undecided = false;
        let mut lbs = [0.0; 2];
        let w_lip = self.local_width_lipschitz(a.s, b.s, h);
        for side in 0..2 {
            let (fa, fb) = (a.f[side], b.f[side]);
            if !(fa.is_finite() && fb.is_finite()) {
                lbs[side] = f64::NEG_INFINITY;
                continue;
            }
            let lb = interval_lower_bound(fa, fb, h, self.k_bound) - 0.5 * w_lip * h;
            lbs[side] = lb;
            // Refine until the bound holds, and also while it gives away more than half the
            // sampled clearance: a loose positive bound here forces the motion check between
            // samples to bisect far deeper (it needs clearance to cover the motion).
            if fa >= 0.0 && fb >= 0.0 && (lb < 0.0 || lb < 0.5 * fa.min(fb)) {
                undecided = true;
            }
        }
        if undecided && depth < MAX_EDGE_DEPTH {
            let tm = 0.5 * (a.t + b.t);
            let m = self.edge_sample(at(tm), tm, 0.5 * (a.s + b.s));
            acc.take(&m);
            self.edge_interval(at, a, &m, len, depth + 1, acc);
            self.edge_interval(at, &m, b, len, depth + 1, acc);
            return;
        }
        for side in 0..2 {
            acc.lb[side] = acc.lb[side].min(lbs[side]);
        }
    }

    /// The attained minimum clearance over the motion (`CheckReport::min_clearance`): the
    /// rows' values, refined at and between the rows around every sampled local minimum of a
    /// (body, constraint) pair that lies within [`REFINE_WINDOW`] of the smallest row value.
    /// Between two rows the clearance of a pair from a road edge is a smooth function of the
    /// distance driven (its dip below the rows' values is of order `ds^2`), so a
    /// golden-section search on each neighbouring interval finds it; along a rectangle edge
    /// the same search refines the sampled minimum. Obstacles are then searched between
    /// every two rows ([`DipSearch`]), whatever their rows' values.
    fn min_clearance(&self, rep: &mut CheckReport, stretches: &[Stretch], rows: &[Vec<Vec<f64>>]) {
        let nc = self.n_constraints();
        let mut low = Lowest {
            best: vec![f64::INFINITY; nc],
            overall: f64::INFINITY,
            at: None,
        };
        for r in rows {
            for bi in 0..self.vehicle.units() {
                for c in 0..nc {
                    low.best[c] = low.best[c].min(r[bi][c]);
                }
            }
        }
        self.refine_near_rows(stretches, rows, &mut low);
        self.search_obstacle_dips(stretches, rows, &mut low);
        rep.min_clearance_at = low.at.and_then(|w| self.clearance_point(stretches, w));
        let best = &low.best;
        rep.min_clearance_road = best[0].min(best[1]);
        rep.min_clearance_obstacle = best[2..].iter().cloned().fold(f64::INFINITY, f64::min);
        rep.min_clearance = rep.min_clearance_road.min(rep.min_clearance_obstacle);
    }

    /// The sampled local minima of each (body, constraint) pair within [`REFINE_WINDOW`] of
    /// the smallest row value, refined from the lowest up while they can still beat the
    /// refined minimum.
    fn refine_near_rows(&self, stretches: &[Stretch], rows: &[Vec<Vec<f64>>], low: &mut Lowest) {
        let units = self.vehicle.units();
        let nc = self.n_constraints();
        let smallest = rows
            .iter()
            .flat_map(|r| r.iter().flatten())
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let mut candidates: Vec<(f64, usize, usize, usize)> = Vec::new();
        for bi in 0..units {
            for c in 0..nc {
                for i in local_minima(rows.len(), |i| rows[i][bi][c]) {
                    let v = rows[i][bi][c];
                    if v <= smallest + REFINE_WINDOW {
                        candidates.push((v, bi, c, i));
                    }
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (v_row, bi, c, i) in candidates {
            if v_row > low.overall.min(smallest) + REFINE_WINDOW {
                break;
            }
            let body = Body(bi);
            let (v0, focus, _) = self.exact_clearance(stretches, i, 0.0, body, c, None);
            let mut here = (v0, i, 0.0);
            for j in [i.wrapping_sub(1), i] {
                if let Some(seg) = stretches.get(j) {
                    let f = |u: f64| {
                        self.exact_clearance(stretches, j, u * seg.l_total, body, c, focus)
                            .0
                    };
                    let (v, u) = golden_argmin(&f, 0.0, 1.0, TIME_ITERATIONS);
                    if v < here.0 {
                        here = (v, j, u * seg.l_total);
                    }
                }
            }
            low.note(
                here.0,
                Where {
                    stretch: here.1,
                    l: here.2,
                    body: bi,
                    constraint: c,
                    focus,
                },
            );
        }
    }

    /// Every stretch between two rows searched for obstacle dips ([`DipSearch`]).
    fn search_obstacle_dips(
        &self,
        stretches: &[Stretch],
        rows: &[Vec<Vec<f64>>],
        low: &mut Lowest,
    ) {
        for (j, seg) in stretches.iter().enumerate() {
            for body in self.vehicle.bodies() {
                let speed = self.speed(body, seg.kappa);
                for c in 2..self.n_constraints() {
                    let search = DipSearch {
                        ctx: self,
                        stretches,
                        j,
                        body,
                        c,
                        speed,
                    };
                    if let Some((v, l)) = search.run(rows, low.best[c]) {
                        let w = Where {
                            stretch: j,
                            l,
                            body: body.0,
                            constraint: c,
                            focus: None,
                        };
                        low.note(v, w);
                    }
                }
            }
        }
    }

    /// The point of the smallest clearance `w`, for the report.
    fn clearance_point(&self, stretches: &[Stretch], w: Where) -> Option<ClearancePoint> {
        let (j, l, bi, c, focus) = (w.stretch, w.l, w.body, w.constraint, w.focus);
        let (value, _, point) = self.exact_clearance(stretches, j, l, Body(bi), c, focus);
        let s = stretches
            .get(j)
            .map_or(f64::NAN, |g| g.s0 + g.ds * l / g.l_total.max(1e-12));
        let s = if s.is_nan() {
            stretches.last().map_or(0.0, |g| g.s0 + g.ds)
        } else {
            s
        };
        point.map(|p| ClearancePoint {
            s,
            x: p[0],
            y: p[1],
            body: self.vehicle.unit_name(Body(bi)).into(),
            constraint: self.constraint_name(c),
            clearance: value,
        })
    }

    /// Clearance of `body` to constraint `c` after driving `l` into stretch `j` (the last
    /// row when `j` is past the end), refined along the rectangle's edges, with where on the
    /// outline it is attained (road edges: rectangle edge and parameter). With a `focus` only
    /// the corners of that rectangle edge and a few samples either side of the parameter are
    /// searched: between two rows the nearest point moves little along the outline.
    fn exact_clearance(
        &self,
        stretches: &[Stretch],
        j: usize,
        l: f64,
        body: Body,
        c: usize,
        focus: Option<(usize, f64)>,
    ) -> (f64, Option<(usize, f64)>, Option<[f64; 2]>) {
        let v = self.vehicle;
        let (car, s) = match stretches.get(j) {
            Some(seg) => {
                let s = seg.s0 + seg.ds * l / seg.l_total.max(1e-12);
                (seg.car.drive(v, seg.kappa, l, rk4_steps(v, l)), s)
            }
            None => {
                let Some(seg) = stretches.last() else {
                    return (f64::INFINITY, None, None);
                };
                (
                    seg.car
                        .drive(v, seg.kappa, seg.l_total, rk4_steps(v, seg.l_total)),
                    seg.s0 + seg.ds,
                )
            }
        };
        let (pose, hint, (r, f), h) = self.body_at(body, &car.poses(v), s);
        let along = [r, f, f, r];
        let corners = [
            pose_point(&pose, r, -h),
            pose_point(&pose, f, -h),
            pose_point(&pose, f, h),
            pose_point(&pose, r, h),
        ];
        if c >= 2 {
            let poly = &self.polys[c - 2];
            let rect = Polygon::new(
                LineString::from(corners.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            );
            let d = if rect.intersects(poly) {
                -if self.convex[c - 2] {
                    sat_depth(&corners, poly)
                } else {
                    vertex_depth(&corners, poly)
                }
            } else {
                Euclidean.distance(&rect, poly)
            };
            return (d, None, Some(nearest_corner(&corners, poly)));
        }
        // The sampled minimum over the outline, then a golden-section search around it on
        // its edge.
        let at = |e: usize, t: f64| {
            let (p, q) = (corners[e], corners[(e + 1) % 4]);
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        };
        // (value, edge, t, foot-point hint, sample step)
        let mut low = (f64::INFINITY, 0, 0.0, hint, 1.0);
        for e in 0..4 {
            if focus.is_some_and(|(fe, _)| fe != e) {
                continue;
            }
            let (p, q) = (corners[e], corners[(e + 1) % 4]);
            let (hp, hq) = (hint + along[e], hint + along[(e + 1) % 4]);
            let len = (q[0] - p[0]).hypot(q[1] - p[1]);
            let m = if len.is_finite() {
                ((len / EDGE_SPACING).ceil() as usize).clamp(1, 100_000)
            } else {
                1
            };
            let near = |jj: usize| match focus {
                None => true,
                Some((_, t0)) => {
                    jj == 0 || jj == m || (jj as f64 - t0 * m as f64).abs() <= FOCUS_SAMPLES
                }
            };
            for jj in (0..=m).filter(|&jj| near(jj)) {
                let t = jj as f64 / m as f64;
                let guess = hp + (hq - hp) * t;
                let smp = self.edge_sample(at(e, t), t, guess);
                let f = smp.f[c];
                let foot = if smp.s.is_finite() { smp.s } else { guess };
                if f < low.0 || f.is_nan() {
                    low = (f, e, t, foot, 1.0 / m as f64);
                }
            }
        }
        let (v, e, t0, hs, step) = low;
        if !v.is_finite() {
            return (v, None, None);
        }
        let g = |t: f64| self.edge_sample(at(e, t), t, hs).f[c];
        let (refined, t1) = golden_argmin(
            &g,
            (t0 - step).max(0.0),
            (t0 + step).min(1.0),
            EDGE_ITERATIONS,
        );
        if refined < v {
            (refined, Some((e, t0)), Some(at(e, t1)))
        } else {
            (v, Some((e, t0)), Some(at(e, t0)))
        }
    }

    /// Lipschitz constant of the widths along the straight piece of length `h` between two
    /// edge samples with foot points `sa` and `sb`: the foot points of the piece stay within
    /// `h / d_min` of both, so only the width-table pieces over that range count (a ramp of
    /// the drivable area far away does not loosen the bound here).
    fn local_width_lipschitz(&self, sa: f64, sb: f64, h: f64) -> f64 {
        let Widths::Table { s, left, right } = &self.road.widths else {
            return 0.0;
        };
        if !(sa.is_finite() && sb.is_finite()) || s.len() < 2 {
            return self.w_lip;
        }
        let reach = h * self.inv_d_min;
        let (lo, hi) = (sa.max(sb) - reach, sa.min(sb) + reach);
        // Pieces [s[j-1], s[j]] that overlap [lo, hi]; beyond the table the widths are constant.
        let start = s.partition_point(|&x| x < lo).max(1);
        let mut m: f64 = 0.0;
        for j in start..s.len() {
            if s[j - 1] > hi {
                break;
            }
            let d = s[j] - s[j - 1];
            if d > 0.0 {
                m = m.max(((left[j] - left[j - 1]) / d).abs());
                m = m.max(((right[j] - right[j - 1]) / d).abs());
            }
        }
        m * self.inv_d_min
    }

    /// Projects one edge point and measures its clearances to both edges.
    fn edge_sample(&self, p: [f64; 2], t: f64, hint: f64) -> EdgeSample {
        match project(self.road, p, hint) {
            Some((s, e)) => EdgeSample {
                t,
                s,
                f: [self.road.left_width(s) - e, self.road.right_width(s) + e],
            },
            None => {
                // No foot point near the hint: the point is far off the road's frame. Measure
                // its offset from the hint's normal to tell the side.
                let fr = self.road.frame(hint);
                let n = fr.normal();
                let e = (p[0] - fr.x) * n[0] + (p[1] - fr.y) * n[1];
                let off = if e.is_finite() {
                    e.abs().max(1e-9)
                } else {
                    f64::INFINITY
                };
                let f = if e >= 0.0 {
                    [-(off - self.road.left_width(hint)).max(1e-9), f64::INFINITY]
                } else {
                    [
                        f64::INFINITY,
                        -(off - self.road.right_width(hint)).max(1e-9),
                    ]
                };
                let f = if e.is_nan() { [f64::NAN, f64::NAN] } else { f };
                EdgeSample { t, s: f64::NAN, f }
            }
        }
    }
}

/// One sample on a rectangle edge: its parameter, foot point and clearances (left, right).
#[derive(Debug, Clone, Copy)]
struct EdgeSample {
    t: f64,
    s: f64,
    f: [f64; 2],
}

/// Running results over the edges of one rectangle.
#[derive(Debug, Clone, Copy)]
struct EdgeAcc {
    /// Smallest sampled clearance (left, right).
    worst: [f64; 2],
    /// Where on the current edge it was found.
    worst_t: [f64; 2],
    worst_s: [f64; 2],
    worst_edge_new: [bool; 2],
    /// Proved lower bound.
    lb: [f64; 2],
}

impl Default for EdgeAcc {
    fn default() -> Self {
        EdgeAcc {
            worst: [f64::INFINITY; 2],
            worst_t: [0.0; 2],
            worst_s: [0.0; 2],
            worst_edge_new: [false; 2],
            lb: [f64::INFINITY; 2],
        }
    }
}

impl EdgeAcc {
    fn take(&mut self, smp: &EdgeSample) {
        for side in 0..2 {
            let f = smp.f[side];
            if f < self.worst[side] || (f.is_nan() && !self.worst[side].is_nan()) {
                self.worst[side] = f;
                self.worst_t[side] = smp.t;
                self.worst_s[side] = if smp.s.is_finite() {
                    smp.s
                } else {
                    self.worst_s[side]
                };
                self.worst_edge_new[side] = true;
            }
            if f.is_nan() {
                self.lb[side] = f64::NAN;
            }
        }
    }
}

fn push_failure(
    rep: &mut CheckReport,
    constraint: &str,
    body: &str,
    s: f64,
    amount: f64,
    between: bool,
) {
    rep.failures.push(Failure {
        constraint: constraint.to_string(),
        body: body.to_string(),
        s,
        amount,
        between_samples: between,
        detail: String::new(),
    });
}

/// A moment and body point of the motion: stretch, distance driven into it, body index,
/// constraint index, and where on the outline (rectangle edge, parameter).
struct Where {
    stretch: usize,
    l: f64,
    body: usize,
    constraint: usize,
    focus: Option<(usize, f64)>,
}

/// The smallest clearances found so far: per constraint, and over all with where it is.
struct Lowest {
    best: Vec<f64>,
    overall: f64,
    at: Option<Where>,
}

impl Lowest {
    /// Records a refined clearance `v` at `w`.
    fn note(&mut self, v: f64, w: Where) {
        let c = w.constraint;
        self.best[c] = self.best[c].min(v);
        if v < self.overall {
            self.overall = v;
            self.at = Some(w);
        }
    }
}

/// The smallest distance of one body from one obstacle over one stretch between two rows,
/// where it is below what the rows and their refinement found, by branch and bound on the
/// motion: no point of the body moves faster than `speed` per metre driven, so over
/// `[la, lb]` with distances `fa`, `fb` at its ends the distance stays at least
/// `(fa + fb - speed (lb - la)) / 2`. A corner that passes an obstacle vertex dips like
/// `hypot(d, t)` in the distance driven `t`, far sharper than the dip [`REFINE_WINDOW`] is
/// made for (and on a plan whose smallest clearance is a road edge's, such a dip was not
/// refined at all: 7 mm was missed on one plan).
struct DipSearch<'a> {
    ctx: &'a Ctx<'a>,
    stretches: &'a [Stretch],
    j: usize,
    body: Body,
    c: usize,
    speed: f64,
}

impl DipSearch<'_> {
    /// `(distance, distance driven into the stretch)` of the smallest distance below
    /// `best`, if there is one.
    fn run(&self, rows: &[Vec<Vec<f64>>], best: f64) -> Option<(f64, f64)> {
        let (bi, c) = (self.body.0, self.c);
        let (fa, fb) = (rows[self.j][bi][c], rows[self.j + 1][bi][c]);
        if !(fa.is_finite() && fb.is_finite()) {
            return None;
        }
        let l_total = self.stretches[self.j].l_total;
        let mut low = (best, None);
        self.bisect((0.0, fa), (l_total, fb), &mut low);
        let l = low.1?;
        let f = |l: f64| self.at(l);
        let (v, l1) = golden_argmin(
            &f,
            (l - DIP_WIDTH).max(0.0),
            (l + DIP_WIDTH).min(l_total),
            TIME_ITERATIONS,
        );
        Some(if v < low.0 { (v, l1) } else { (low.0, l) })
    }

    fn at(&self, l: f64) -> f64 {
        self.ctx
            .exact_clearance(self.stretches, self.j, l, self.body, self.c, None)
            .0
    }

    fn bisect(&self, (la, fa): (f64, f64), (lb, fb): (f64, f64), low: &mut (f64, Option<f64>)) {
        let w = lb - la;
        if 0.5 * (fa + fb - self.speed * w) >= low.0 - DIP_TOLERANCE || w <= DIP_WIDTH {
            return;
        }
        let lm = la + 0.5 * w;
        let fm = self.at(lm);
        if fm < low.0 {
            *low = (fm, Some(lm));
        }
        self.bisect((la, fa), (lm, fm), low);
        self.bisect((lm, fm), (lb, fb), low);
    }
}

/// The corner of a rectangle nearest to a polygon (a body's point nearest an obstacle, for
/// figures; exact when the nearest pair of points includes a rectangle corner).
fn nearest_corner(corners: &[[f64; 2]; 4], poly: &Polygon<f64>) -> [f64; 2] {
    let d = |p: &[f64; 2]| Euclidean.distance(&geo::Point::new(p[0], p[1]), poly);
    *corners
        .iter()
        .min_by(|a, b| d(a).total_cmp(&d(b)))
        .unwrap_or(&corners[0])
}

/// Indices of the local minima of `f` over `0..n` (plateaus give each index).
fn local_minima(n: usize, f: impl Fn(usize) -> f64) -> Vec<usize> {
    (0..n)
        .filter(|&i| {
            let v = f(i);
            (i == 0 || v <= f(i - 1)) && (i + 1 == n || v <= f(i + 1))
        })
        .collect()
}

/// Smallest value on `[0, h]` of any function with end values `f0`, `f1` and
/// `|f''| <= k`: the minimum of `f0 + m u - k/2 u (h - u)` with `m = (f1 - f0) / h`.
fn interval_lower_bound(f0: f64, f1: f64, h: f64, k: f64) -> f64 {
    if !(h > 0.0) || k <= 0.0 {
        return f0.min(f1);
    }
    let m = (f1 - f0) / h;
    let u = (0.5 * h - m / k).clamp(0.0, h);
    let q = f0 + m * u - 0.5 * k * u * (h - u);
    q.min(f0).min(f1)
}

/// Golden-section minimum of `f` on `[lo, hi]`.
fn golden_min(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    golden_min_n(f, lo, hi, 40)
}

/// Golden-section minimum of `f` on `[lo, hi]` in `iterations` steps (the bracket shrinks
/// by 0.618 per step).
fn golden_min_n(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64, iterations: usize) -> f64 {
    golden_argmin(f, lo, hi, iterations).0
}

/// Golden-section minimum of `f` on `[lo, hi]` in `iterations` steps, with where it is.
fn golden_argmin(
    f: &dyn Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    iterations: usize,
) -> (f64, f64) {
    let g = 0.618_033_988_749_895;
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut best = if f1 <= f2 { (f1, x1) } else { (f2, x2) };
    for _ in 0..iterations {
        if f1 > f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        }
        for (fx, x) in [(f1, x1), (f2, x2)] {
            if fx < best.0 {
                best = (fx, x);
            }
        }
    }
    best
}

/// Foot point of `p` on the reference line near `hint`: `(s, e)`. Safeguarded Newton on
/// `g(s) = (p - c(s)) . t(s)`, which decreases with slope `-(1 - e kappa)` where the frame is
/// valid; falls back to bisection once a sign change is bracketed.
fn project(road: &Road, p: [f64; 2], hint: f64) -> Option<(f64, f64)> {
    if !(p[0].is_finite() && p[1].is_finite() && hint.is_finite()) {
        return None;
    }
    let eval = |s: f64| {
        let (f, t) = road.frame_tangent(s);
        let (dx, dy) = (p[0] - f.x, p[1] - f.y);
        (dx * t[0] + dy * t[1], -dx * t[1] + dy * t[0], f.kappa)
    };
    let mut s = hint;
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for _ in 0..80 {
        let (g, e, k) = eval(s);
        if !g.is_finite() {
            return None;
        }
        if g.abs() < 1e-11 {
            return (1.0 - e * k > 0.0).then_some((s, e));
        }
        if g > 0.0 {
            lo = lo.max(s);
        } else {
            hi = hi.min(s);
        }
        let d = 1.0 - e * k;
        let mut next = s + if d > 0.2 { g / d } else { g }.clamp(-2.0, 2.0);
        if lo.is_finite() && hi.is_finite() && !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - hint).abs() > MAX_TRAVEL {
            return None;
        }
        if (next - s).abs() < 1e-13 {
            let (_, e, k) = eval(next);
            return (1.0 - e * k > 0.0).then_some((next, e));
        }
        s = next;
    }
    None
}

fn pose_point(p: &Pose, a: f64, b: f64) -> [f64; 2] {
    let (s, c) = p.theta.sin_cos();
    [p.x + a * c - b * s, p.y + a * s + b * c]
}

fn compare_row(rep: &mut CheckReport, ctx: &Ctx<'_>, car: &Cart, row: &PlanSample) {
    let v = ctx.vehicle;
    let units = v.units();
    let poses = car.poses(v);
    let (mut dp, mut dh) = (0.0_f64, 0.0_f64);
    for (p, q) in poses.iter().zip(&row.poses).take(units) {
        dp = dp.max((p.x - q.x).hypot(p.y - q.y));
        dh = dh.max(angle_diff(p.theta, q.theta));
    }
    if dp.is_finite() {
        rep.max_position_error = rep.max_position_error.max(dp);
    }
    if dh.is_finite() {
        rep.max_heading_error = rep.max_heading_error.max(dh);
    }
    if !(dp <= POSE_TOLERANCE && dh <= HEADING_TOLERANCE) {
        rep.fail_detail(
            "kinematics",
            "vehicle",
            row.s,
            if dp.is_nan() || dh.is_nan() {
                f64::NAN
            } else {
                dp.max(dh)
            },
            format!(
                "row poses differ from the re-integrated kappa column by {dp:.3e} m, {dh:.3e} rad"
            ),
        );
    }
    // Each towed unit's pose in the row must be the hitch geometry applied to the row's
    // pose of the unit ahead.
    let own = Cart::from_row(row).poses(v);
    for b in v.bodies().skip(1) {
        let (p, q) = (own[b.0], row.poses[b.0]);
        let d = (p.x - q.x).hypot(p.y - q.y);
        if !(d <= POSE_TOLERANCE) {
            rep.fail_detail(
                "kinematics",
                v.unit_name(b),
                row.s,
                d,
                format!(
                    "the {} position is {d:.3e} m from the hitch geometry of the row",
                    v.unit_name(b)
                ),
            );
        }
    }
    // Road-aligned columns against the row's own poses.
    let fr = ctx.road.frame(row.s);
    let (t, n) = (fr.tangent(), fr.normal());
    let lead = row.poses[0];
    let (dx, dy) = (lead.x - fr.x, lead.y - fr.y);
    let along = dx * t[0] + dy * t[1];
    let e_y = dx * n[0] + dy * n[1];
    let e_psi = wrap_angle(lead.theta - fr.theta);
    let mut columns: Vec<(String, f64, f64)> = vec![
        ("rear axle off the normal at s".into(), along, 0.0),
        ("e_y".into(), row.z[0], e_y),
        ("e_psi".into(), wrap_angle(row.z[1] - e_psi), 0.0),
    ];
    for j in 1..units {
        let beta = wrap_angle(row.poses[j - 1].theta - row.poses[j].theta);
        let name = if j == 1 {
            "beta".into()
        } else {
            format!("beta_{j}")
        };
        columns.push((name, wrap_angle(row.z[1 + j] - beta), 0.0));
    }
    for b in v.bodies().skip(1) {
        let p = row.poses[b.0];
        let name = if b == v.last() {
            "trailer_e_y".to_string()
        } else {
            format!("unit{}_e_y", b.0 + 1)
        };
        match project(ctx.road, [p.x, p.y], v.axle_station_from(row.s, b)) {
            Some((_, e)) => columns.push((name, row.axle_e_y[b.0], e)),
            None => columns.push((
                format!(
                    "{name} (the {} axle is off the road's frame)",
                    v.unit_name(b)
                ),
                f64::NAN,
                0.0,
            )),
        }
    }
    for (name, have, want) in columns {
        let d = (have - want).abs();
        if !(d <= POSE_TOLERANCE) {
            rep.fail_detail(
                "kinematics",
                "vehicle",
                row.s,
                d,
                format!("{name}: column {have} vs {want} from the poses"),
            );
        }
    }
}

fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b).abs()
}

fn bbox(p: &[[f64; 2]]) -> [f64; 4] {
    p.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, q| {
            [
                b[0].min(q[0]),
                b[1].min(q[1]),
                b[2].max(q[0]),
                b[3].max(q[1]),
            ]
        },
    )
}

fn box_distance(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let dx = (b[0] - a[2]).max(a[0] - b[2]).max(0.0);
    let dy = (b[1] - a[3]).max(a[1] - b[3]).max(0.0);
    dx.hypot(dy)
}

fn is_convex(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    let mut sign = 0.0;
    for k in 0..n {
        let a = p[k];
        let b = p[(k + 1) % n];
        let c = p[(k + 2) % n];
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if cross.abs() < 1e-12 {
            continue;
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
    }
    true
}

/// Penetration depth of two overlapping convex polygons: the smallest overlap of their
/// projections over the edge normals of both (separating-axis theorem) — the shortest
/// translation that separates them.
fn sat_depth(rect: &[[f64; 2]; 4], poly: &Polygon<f64>) -> f64 {
    let q: Vec<[f64; 2]> = poly.exterior().points().map(|p| [p.x(), p.y()]).collect();
    let mut best = f64::INFINITY;
    for shape in [&rect[..], &q[..]] {
        let n = shape.len();
        for k in 0..n {
            let a = shape[k];
            let b = shape[(k + 1) % n];
            let (nx, ny) = (-(b[1] - a[1]), b[0] - a[0]);
            let len = nx.hypot(ny);
            if len < 1e-12 {
                continue;
            }
            let (nx, ny) = (nx / len, ny / len);
            let proj = |pts: &[[f64; 2]]| {
                pts.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let d = p[0] * nx + p[1] * ny;
                        (lo.min(d), hi.max(d))
                    })
            };
            let (a0, a1) = proj(&rect[..]);
            let (b0, b1) = proj(&q);
            best = best.min((a1 - b0).min(b1 - a0));
        }
    }
    best
}

/// Penetration estimate for a non-convex obstacle: the largest depth of a vertex of either
/// shape inside the other.
fn vertex_depth(rect: &[[f64; 2]; 4], poly: &Polygon<f64>) -> f64 {
    let rp = Polygon::new(
        LineString::from(rect.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
        vec![],
    );
    let depth_in = |p: geo::Point<f64>, shape: &Polygon<f64>| -> f64 {
        if !shape.intersects(&p) {
            return 0.0;
        }
        Euclidean.distance(&p, shape.exterior())
    };
    let a = rect
        .iter()
        .map(|p| depth_in(geo::Point::new(p[0], p[1]), poly))
        .fold(0.0, f64::max);
    let b = poly
        .exterior()
        .points()
        .map(|p| depth_in(p, &rp))
        .fold(0.0, f64::max);
    a.max(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_bound_is_tight_for_a_parabola() {
        // f(u) = (u - 0.5)^2 * k / 2 + c has |f''| = k; its minimum c at u = 0.5.
        let (k, c, h) = (0.4, -0.01, 1.0);
        let f = |u: f64| 0.5 * k * (u - 0.5).powi(2) + c;
        let lb = interval_lower_bound(f(0.0), f(h), h, k);
        assert!((lb - c).abs() < 1e-12, "{lb}");
        // Monotone data: the minimum is at an end.
        assert_eq!(interval_lower_bound(1.0, 2.0, 0.1, 0.01), 1.0);
    }

    /// The RK4 step relative to the shortest link keeps the towed units' headings within
    /// 1e-9 rad of an integration with 16 times the steps, on every preset, over a drive into
    /// a tight curve from a folded start.
    #[test]
    fn rk4_step_is_fine_enough_for_every_preset() {
        for preset in crate::vehicle::PRESETS {
            let (name, v) = (preset.name, preset.vehicle());
            let mut th = [0.0; MAX_UNITS];
            for (j, t) in th.iter_mut().enumerate().take(v.units()) {
                *t = 0.3 * j as f64;
            }
            let car = Cart { x: 0.0, y: 0.0, th };
            let (k, l) = (0.12, 30.0);
            let n = rk4_steps(&v, l);
            let coarse = car.drive(&v, k, l, n);
            let fine = car.drive(&v, k, l, 16 * n);
            for j in 1..v.units() {
                let d = (coarse.th[j] - fine.th[j]).abs();
                assert!(d < 1e-9, "{name}: unit {}: {d:e} rad in {n} steps", j + 1);
            }
        }
    }

    #[test]
    fn sat_depth_of_a_corner_inside_a_box() {
        let rect = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        let poly = Polygon::new(
            LineString::from(vec![(1.98, 0.5), (5.0, 0.5), (5.0, 3.0), (1.98, 3.0)]),
            vec![],
        );
        assert!((sat_depth(&rect, &poly) - 0.02).abs() < 1e-12);
    }
}
