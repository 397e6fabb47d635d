//! Random scenarios for property tests and robustness figures, reproducible from a seed.
//!
//! - [`feasible`]: a road of line, arc and clothoid pieces with curvatures the vehicle can
//!   follow, widths and obstacles chosen around the swept envelope of a known plan, so that
//!   the scenario has a plan with a proved clearance of at least [`CERTIFIED_CLEARANCE`]
//!   (checked with [`crate::verify`] before the scenario is returned). The known plan is the
//!   planner's first iterate — the reference line's curvature, rate limited, open loop —
//!   which is a plan in its own right.
//! - [`obstructed`]: a [`feasible`] road without obstacles, then boxes placed where its
//!   optimal plan sweeps but its known plan keeps clear: the known plan still proves the
//!   scenario feasible, and the optimum of the obstructed scenario has to give way to the
//!   boxes, so they bind. For tests and benchmarks of the obstacle constraints.
//! - [`arbitrary`]: the same kind of road with random widths and obstacles anywhere on it;
//!   such a scenario may well have no plan.

use super::{InitialSpec, ObstacleSpec, PlannerSpec, RoadSpec, Scenario, SegmentFile, VehicleSpec};
use crate::metrics::ProfileColumn;
use crate::ocp::{Evaluation, Evaluator, Objective};
use crate::plan::Plan;
use crate::road::Road;
use crate::{metrics, pipeline, sqp, verify};

/// Clearance a [`feasible`] scenario's known plan keeps from every edge and obstacle, m.
pub const CERTIFIED_CLEARANCE: f64 = 0.3;

/// A small, fast, seedable generator (SplitMix64): no dependency, identical on every platform.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[a, b)`.
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Uniform index in `0..n` (`n > 0`).
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// Options of the generators.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Longest road, m (the shortest is about a third of it).
    pub max_length: f64,
    /// Sampling distances to choose from.
    pub ds: Vec<f64>,
    /// Objectives to choose from (names or aliases).
    pub objectives: Vec<String>,
    /// Largest number of obstacles.
    pub max_obstacles: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_length: 120.0,
            ds: vec![0.25, 0.5],
            objectives: Objective::ALL
                .iter()
                .map(|o| o.alias().to_string())
                .collect(),
            max_obstacles: 3,
        }
    }
}

/// Largest |curvature| of a generated road as a share of the vehicle's `max_curvature`.
const CURVATURE_SHARE: f64 = 0.6;
/// Largest curvature change per metre of a clothoid as a share of `max_curvature_rate`.
const RATE_SHARE: f64 = 0.5;

/// A reference line of a line, then pieces of arcs, clothoids and lines, then a line.
fn random_segments(rng: &mut Rng, kmax: f64, rate: f64, max_length: f64) -> Vec<SegmentFile> {
    let target = rng.range(max_length / 3.0, max_length);
    let mut segs = vec![SegmentFile::Line {
        length: rng.range(5.0, 15.0),
    }];
    let mut total = match segs[0] {
        SegmentFile::Line { length } => length,
        _ => 0.0,
    };
    let mut k = 0.0f64;
    while total < target - 15.0 {
        // A new curvature, reached by a clothoid or (small changes only) a jump.
        let k_new = if rng.chance(0.25) {
            0.0
        } else {
            rng.range(-CURVATURE_SHARE, CURVATURE_SHARE) * kmax
        };
        if (k_new - k).abs() > 0.3 * kmax || rng.chance(0.6) {
            let r = rng.range(0.2, RATE_SHARE) * rate;
            let len = ((k_new - k).abs() / r).max(1.0);
            segs.push(SegmentFile::Clothoid {
                length: len,
                curvature_start: k,
                curvature_end: k_new,
            });
            total += len;
        }
        k = k_new;
        // Turn at most ~100 degrees on one piece.
        let mut len = rng.range(3.0, 25.0);
        if k.abs() > 1e-9 {
            len = len.min(1.75 / k.abs());
            segs.push(SegmentFile::Arc {
                length: len,
                curvature: k,
            });
        } else {
            segs.push(SegmentFile::Line { length: len });
        }
        total += len;
    }
    if k.abs() > 1e-9 {
        let len = (k.abs() / (RATE_SHARE * rate)).max(1.0);
        segs.push(SegmentFile::Clothoid {
            length: len,
            curvature_start: k,
            curvature_end: 0.0,
        });
    }
    segs.push(SegmentFile::Line {
        length: rng.range(5.0, 15.0),
    });
    segs
}

/// Vehicle, road (with provisional widths) and planner of a random scenario.
fn random_base(rng: &mut Rng, opts: &Options, widths: (f64, f64)) -> Scenario {
    let preset = if rng.chance(0.5) {
        "scania-24m"
    } else {
        "cebon-17m"
    };
    let v =
        crate::vehicle::Vehicle::preset(preset).unwrap_or_else(crate::vehicle::Vehicle::scania_24m);
    let segments = random_segments(rng, v.max_curvature, v.max_curvature_rate, opts.max_length);
    let ds = if opts.ds.is_empty() {
        0.5
    } else {
        opts.ds[rng.index(opts.ds.len())]
    };
    let objective = if opts.objectives.is_empty() {
        "j3".to_string()
    } else {
        opts.objectives[rng.index(opts.objectives.len())].clone()
    };
    Scenario {
        base_dir: None,
        name: None,
        vehicle: VehicleSpec {
            preset: Some(preset.to_string()),
            ..VehicleSpec::default()
        },
        road: RoadSpec {
            start: [rng.range(-100.0, 100.0), rng.range(-100.0, 100.0)],
            heading: rng.range(-std::f64::consts::PI, std::f64::consts::PI),
            left_width: Some(widths.0.into()),
            right_width: Some(widths.1.into()),
            segments,
            ..RoadSpec::default()
        },
        obstacles: vec![],
        planner: PlannerSpec {
            objective,
            k: (rng.range(0.0, 1.0) * 100.0).round() / 100.0,
            ds,
            horizon: None,
            initial: InitialSpec::default(),
            margin: None,
            max_time: None,
        },
    }
}

/// The planner's first iterate as a plan: the reference line's curvature, rate limited.
fn known_plan(sc: &Scenario) -> Option<Plan> {
    let pb = sc.problem().ok()?;
    let kappas = sqp::initial_guess(&pb);
    let ev = {
        let evaluator = Evaluator::new(&pb);
        let mut ev = Evaluation::default();
        evaluator.evaluate(&kappas, false, &mut ev);
        ev
    };
    if !ev.valid {
        return None;
    }
    Some(Plan::new(
        &pb.road.line,
        &pb.vehicle,
        pb.s0,
        pb.ds,
        &kappas,
        &ev.states,
    ))
}

/// An (s, e) box on the road as a Cartesian polygon.
fn box_polygon(road: &Road, s0: f64, s1: f64, e0: f64, e1: f64) -> Vec<[f64; 2]> {
    let a = road.frame(s0);
    let b = road.frame(s1);
    vec![a.offset(e0), b.offset(e0), b.offset(e1), a.offset(e1)]
}

/// A polygon turned by `angle` (rad, counter-clockwise) about the mean of its vertices.
fn turned(polygon: Vec<[f64; 2]>, angle: f64) -> Vec<[f64; 2]> {
    let n = polygon.len().max(1) as f64;
    let (cx, cy) = polygon
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p[0] / n, y + p[1] / n));
    let (sa, ca) = angle.sin_cos();
    polygon
        .into_iter()
        .map(|[x, y]| {
            let (dx, dy) = (x - cx, y - cy);
            [cx + ca * dx - sa * dy, cy + sa * dx + ca * dy]
        })
        .collect()
}

/// Attempts a generator makes before it gives up.
const ATTEMPTS: usize = 200;

/// A scenario with a plan that keeps [`CERTIFIED_CLEARANCE`] from everything (see the module
/// documentation). Deterministic in `seed`; `None` only if all `ATTEMPTS` draws fail.
pub fn feasible(seed: u64, opts: &Options) -> Option<Scenario> {
    let mut rng = Rng::new(seed);
    (0..ATTEMPTS).find_map(|_| try_feasible(&mut rng, opts))
}

fn try_feasible(rng: &mut Rng, opts: &Options) -> Option<Scenario> {
    // Provisional widths only need to hold the known plan's frame.
    let mut sc = random_base(rng, opts, (5.0, 5.0));
    let plan = known_plan(&sc)?;
    let road = sc.road().ok()?;
    let m = metrics::compute_with(&road, &sc.vehicle().ok()?, &[], &plan, 0.25);
    if !(m.max_left.is_finite() && m.max_right.is_finite()) {
        return None;
    }
    let left = m.max_left + rng.range(0.5, 2.5);
    let right = m.max_right + rng.range(0.5, 2.5);
    // The inner edge must stay well inside the centre of curvature.
    let kmax = sc
        .road
        .segments
        .iter()
        .map(|s| match *s {
            SegmentFile::Line { .. } => 0.0,
            SegmentFile::Arc { curvature, .. } => curvature.abs(),
            SegmentFile::Clothoid {
                curvature_start,
                curvature_end,
                ..
            } => curvature_start.abs().max(curvature_end.abs()),
        })
        .fold(0.0, f64::max);
    if kmax * left.max(right) >= 0.8 {
        return None;
    }
    sc.road.left_width = Some(((left * 100.0).round() / 100.0).into());
    sc.road.right_width = Some(((right * 100.0).round() / 100.0).into());
    let road = sc.road().ok()?;
    let length = road.length();
    // Obstacles in the room the known plan leaves beside it.
    let n_obs = rng.index(opts.max_obstacles + 1);
    for _ in 0..n_obs {
        let half = rng.range(0.5, 3.0);
        let sc_s = rng.range(half + 2.0, (length - half - 2.0).max(half + 2.0));
        let (s0, s1) = (sc_s - half, sc_s + half);
        let cols = m
            .profile
            .iter()
            .filter(|c| c.s >= s0 - 1.0 && c.s <= s1 + 1.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in cols {
            lo = lo.min(c.e_min);
            hi = hi.max(c.e_max);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let gap = rng.range(0.6, 1.2);
        let (e0, e1) = if rng.chance(0.5) {
            (hi + gap, road.left_width(0.0) - 0.05)
        } else {
            (-road.right_width(0.0) + 0.05, lo - gap)
        };
        if e1 - e0 < 0.3 {
            continue;
        }
        let candidate = ObstacleSpec {
            polygon: box_polygon(&road, s0, s1, e0, e1),
            pass: None,
        };
        sc.obstacles.push(candidate);
        if !certified(&sc, &plan) {
            sc.obstacles.pop();
        }
    }
    certified(&sc, &plan).then_some(sc)
}

/// True when `plan` passes the independent check on `sc` with the certified clearance.
fn certified(sc: &Scenario, plan: &Plan) -> bool {
    let Ok(pb) = sc.problem() else {
        return false;
    };
    let rep = verify::check_problem(&pb, plan);
    rep.ok && rep.min_clearance_proved >= CERTIFIED_CLEARANCE
}

/// A [`feasible`] scenario without obstacles (`opts.max_obstacles` ignored there), then 1 to
/// `opts.max_obstacles` boxes from a road edge into the room its optimal plan sweeps, each
/// [`CERTIFIED_CLEARANCE`] clear of the known plan's sweep and at least [`MIN_INTRUSION`]
/// into the optimum's before it is turned by up to 0.6 rad about its centre (see the module
/// documentation; a turned box that the known plan does not clear is dropped). Deterministic in `seed`; `None` only
/// if no draw within `ATTEMPTS` has room for a box (or `opts.max_obstacles` is 0).
pub fn obstructed(seed: u64, opts: &Options) -> Option<Scenario> {
    if opts.max_obstacles == 0 {
        return None;
    }
    let mut rng = Rng::new(seed);
    let clear = Options {
        max_obstacles: 0,
        ..opts.clone()
    };
    (0..ATTEMPTS).find_map(|_| try_obstructed(&mut rng, &clear, opts.max_obstacles))
}

/// How far a box of [`obstructed`] reaches into the sweep of the unobstructed optimum, m.
pub const MIN_INTRUSION: f64 = 0.1;

fn try_obstructed(rng: &mut Rng, opts: &Options, max_obstacles: usize) -> Option<Scenario> {
    let mut sc = try_feasible(rng, opts)?;
    let known = known_plan(&sc)?;
    let pb = sc.problem().ok()?;
    let out = pipeline::run(&pb, &sqp::Settings::default());
    if !out.checked.is_verified_optimum() {
        return None;
    }
    let plan = &out.checked.plan;
    let profile = |p: &Plan| metrics::compute_with(&pb.road, &pb.vehicle, &[], p, 0.25).profile;
    let (known_sweep, optimal_sweep) = (profile(&known), profile(plan));
    let length = pb.road.length();
    let wanted = 1 + rng.index(max_obstacles);
    for _ in 0..40 {
        if sc.obstacles.len() == wanted {
            break;
        }
        let half = rng.range(0.5, 3.0);
        let centre = rng.range(half + 2.0, (length - half - 2.0).max(half + 2.0));
        let (s0, s1) = (centre - half, centre + half);
        let left = rng.chance(0.5);
        // The known plan's sweep a metre either side (the box's straight sides cut chords of
        // a curved road), the optimum's within the box.
        let reach = |sweep: &[ProfileColumn], a: f64, b: f64| {
            let cols = sweep.iter().filter(|c| c.s >= a && c.s <= b);
            cols.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.e_min), hi.max(c.e_max))
            })
        };
        let (k_lo, k_hi) = reach(&known_sweep, s0 - 1.0, s1 + 1.0);
        let (o_lo, o_hi) = reach(&optimal_sweep, s0, s1);
        let (e0, e1) = if left {
            (
                k_hi + CERTIFIED_CLEARANCE,
                pb.road.left_width(centre) - 0.05,
            )
        } else {
            (
                -pb.road.right_width(centre) + 0.05,
                k_lo - CERTIFIED_CLEARANCE,
            )
        };
        let intrusion = if left { o_hi - e0 } else { e1 - o_lo };
        if !(intrusion >= MIN_INTRUSION && e1 - e0 >= 0.3) {
            continue;
        }
        // Turned about its centre, so that a corner rather than a side faces the vehicle.
        sc.obstacles.push(ObstacleSpec {
            polygon: turned(box_polygon(&pb.road, s0, s1, e0, e1), rng.range(-0.6, 0.6)),
            pass: None,
        });
        if !certified(&sc, &known) {
            sc.obstacles.pop();
        }
    }
    (!sc.obstacles.is_empty()).then_some(sc)
}

/// A scenario with random widths and obstacles anywhere on the road; it may have no plan.
/// Deterministic in `seed`; passes validation; `None` only if all `ATTEMPTS` draws fail.
pub fn arbitrary(seed: u64, opts: &Options) -> Option<Scenario> {
    let mut rng = Rng::new(seed);
    for _ in 0..ATTEMPTS {
        let w = (rng.range(1.6, 6.0), rng.range(1.6, 6.0));
        let mut sc = random_base(
            &mut rng,
            opts,
            (
                (w.0 * 100.0f64).round() / 100.0,
                (w.1 * 100.0f64).round() / 100.0,
            ),
        );
        let Ok(road) = sc.road() else {
            continue;
        };
        let length = road.length();
        for _ in 0..rng.index(opts.max_obstacles + 1) {
            let half = rng.range(0.3, 3.0);
            let s = rng.range(half, (length - half).max(half));
            let e0 = rng.range(-road.right_width(0.0), road.left_width(0.0));
            let e1 = (e0 + rng.range(0.3, 4.0)).min(road.left_width(0.0) + 1.0);
            sc.obstacles.push(ObstacleSpec {
                polygon: box_polygon(&road, s - half, s + half, e0, e1),
                pass: None,
            });
        }
        if sc.problem().is_ok() {
            return Some(sc);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generators_are_deterministic_and_valid() {
        let opts = Options {
            max_length: 60.0,
            ..Options::default()
        };
        for seed in 0..3 {
            let a = feasible(seed, &opts).expect("a feasible scenario");
            assert_eq!(Some(&a), feasible(seed, &opts).as_ref());
            assert!(a.problem().is_ok());
            let b = arbitrary(seed, &opts).expect("an arbitrary scenario");
            assert_eq!(Some(&b), arbitrary(seed, &opts).as_ref());
            assert!(b.problem().is_ok());
            let c = obstructed(seed, &opts).expect("an obstructed scenario");
            assert_eq!(Some(&c), obstructed(seed, &opts).as_ref());
            assert!(c.problem().is_ok() && !c.obstacles.is_empty());
        }
    }
}
