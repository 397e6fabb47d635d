//! The lateral corridor: for every arc length, the interval of lateral offsets that body points
//! may occupy, after the road edges, the obstacles (each passed on one side) and the safety
//! margin are taken into account.
//!
//! Obstacles are mapped into the road-aligned `(s, e)` plane by local projection of their
//! densified outline. Each obstacle then raises the lower bound (passed on its left) or lowers
//! the upper bound (passed on its right) over its `s` extent; how much room it takes depends
//! on the [`ObstacleModel`]: with the margin and widened in `s` by the spacing of the body
//! points (`Dilated`), or up to the obstacle itself (`Exact`, where the exact rows of
//! [`super::clearance`] keep the margin, and the corridor keeps each obstacle's polygon and
//! vertices for them). Each polygon is first cut to the box around the corridor's stretch of
//! road ([`super::reach`]), so that an obstacle's size costs nothing beyond that box.

use super::reach::{self, Rect, CORRIDOR_CLEARANCE};
use super::{Obstacle, Problem};
use crate::road::Road;
use crate::vehicle::Vehicle;

/// Side of an obstacle on which the vehicle passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The vehicle passes to the LEFT of the obstacle (the obstacle is on its right).
    Left,
    /// The vehicle passes to the RIGHT of the obstacle.
    Right,
}

impl Side {
    /// `+1` or `-1`: the sign that turns a point's offset to the left of a body's axis into
    /// its offset towards the side of the body that faces an obstacle on this side of the
    /// path (the vehicle's right side for an obstacle passed on its left).
    pub(crate) fn facing_sign(self) -> f64 {
        match self {
            Side::Left => -1.0,
            Side::Right => 1.0,
        }
    }

    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// What the corridor made of one obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleInfo {
    /// Index of the obstacle in the problem.
    pub index: usize,
    /// Arc-length extent of the obstacle.
    pub s_min: f64,
    /// Arc-length extent of the obstacle.
    pub s_max: f64,
    /// Smallest and largest lateral offset of the obstacle.
    pub e_min: f64,
    /// Largest lateral offset.
    pub e_max: f64,
    /// Side it is passed on.
    pub side: Side,
    /// Narrowest free gap between the obstacle and the road edge on that side, m.
    pub gap: f64,
}

/// How the planner keeps its margin from obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObstacleModel {
    /// Lateral bounds at each body point's foot, the margin added laterally, widened in `s`
    /// by the spacing of the body points (so that a body side cannot slip past an obstacle
    /// corner between two of its points) and ramped in at a slope of 2. Conservative: where
    /// a body side passes an obstacle corner at an angle it keeps up to `spacing tan(angle)`
    /// more than the margin, and against a slanted obstacle side only `margin cos(slant)`.
    #[default]
    Dilated,
    /// The exact clearance rows of `src/ocp/clearance.rs` keep the margin in the plane; the
    /// corridor's obstacle bounds, with no margin and no widening, only fix the passing side
    /// and lead an iterate out of an obstacle. Opt-in: see docs/PERFORMANCE.md ("Exact
    /// obstacle rows") for what it gains and where its SQP still converges slowly.
    Exact,
}

impl ObstacleModel {
    /// Both models, the default first.
    pub const ALL: [ObstacleModel; 2] = [ObstacleModel::Dilated, ObstacleModel::Exact];

    /// The model named `name` (see [`ObstacleModel::name`]).
    pub fn parse(name: &str) -> Option<ObstacleModel> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// `dilated` or `exact`.
    pub fn name(self) -> &'static str {
        match self {
            ObstacleModel::Dilated => "dilated",
            ObstacleModel::Exact => "exact",
        }
    }

    /// The least factor by which the SQP raises its penalty weight when a multiplier comes
    /// close to it. The exact rows concentrate an obstacle's force on the one sample where a
    /// vertex touches a turning side, and their multipliers are large while the start leads
    /// the vehicle out of the obstacles: raised by 4 each time, the weight ended 16 times the
    /// largest multiplier at the solution on paper-obstacles, and the SQP crawled to its
    /// iteration limit (every trial step's second-order violation of the curved rows cost as
    /// much as it gained). By 2 it converges there (docs/PERFORMANCE.md). The dilated model
    /// keeps the 4 its plans were tuned with.
    pub fn penalty_growth(self) -> f64 {
        match self {
            ObstacleModel::Dilated => 4.0,
            ObstacleModel::Exact => 2.0,
        }
    }
}

/// An obstacle as the exact clearance rows see it: its polygon (cut to the corridor's
/// reach), bounding box, and the side it is passed on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ObstacleShape {
    /// Its outline, m (global frame).
    pub(crate) polygon: Vec<[f64; 2]>,
    /// The box around the outline.
    pub(crate) bbox: Rect,
}

/// A vertex of an obstacle's outline with the side the obstacle is passed on: the body side
/// facing it must keep the margin from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ObstacleVertex {
    /// Position, m (global frame).
    pub(crate) xy: [f64; 2],
    /// Arc length of its foot point on the reference line.
    pub(crate) s: f64,
    /// The side the vehicle passes its obstacle on.
    pub(crate) side: Side,
}

/// Bounds on a fine arc-length grid.
#[derive(Debug, Clone)]
pub struct Corridor {
    s_lo: f64,
    h: f64,
    upper: Vec<f64>,
    lower: Vec<f64>,
    /// Which constraint sets each bound: `None` for the road edge, `Some(j)` for obstacle j.
    upper_src: Vec<Option<usize>>,
    lower_src: Vec<Option<usize>>,
    /// Per-obstacle summary, for the obstacles with a part within the corridor's reach (the
    /// others set no bound).
    pub obstacles: Vec<ObstacleInfo>,
    /// Those obstacles' outlines, for the exact clearance rows ([`ObstacleModel::Exact`]
    /// only: empty otherwise).
    pub(crate) shapes: Vec<ObstacleShape>,
    /// Their vertices, in order of `s` (also [`ObstacleModel::Exact`] only).
    pub(crate) vertices: Vec<ObstacleVertex>,
    margin: f64,
    /// Range-query tables of the bounds: the smallest upper and the largest lower bound.
    upper_table: RangeTable<Least>,
    lower_table: RangeTable<Greatest>,
}

/// Grid step of the corridor, m.
const GRID: f64 = 0.05;

/// Steepest slope `de/ds` of a corridor bound: widths and (dilated) obstacles ramp in over at
/// least (depth / MAX_SLOPE) metres.
const MAX_SLOPE: f64 = 2.0;

/// Steepest slope `de/ds` of an obstacle's bound in the exact model: it still ramps in, so
/// that a point's constraint is continuous in its position, but steeply, because the ramp is
/// room the obstacle does not take.
const EXACT_OBSTACLE_SLOPE: f64 = 20.0;

/// Corridor bounds at one arc length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lowest allowed lateral offset, m.
    pub lower: f64,
    /// Highest allowed lateral offset, m.
    pub upper: f64,
    /// `d lower / ds`.
    pub lower_slope: f64,
    /// `d upper / ds`.
    pub upper_slope: f64,
}

impl Corridor {
    /// Builds the corridor of a problem over the arc lengths its body points can reach.
    pub fn new(problem: &Problem) -> Corridor {
        let (behind, ahead) = reach_along(&problem.vehicle);
        let s_lo = problem.s0 - behind;
        let s_hi = problem.s(problem.n) + ahead;
        Self::build(
            &problem.road,
            &problem.obstacles,
            (s_lo, s_hi),
            problem.margin,
            problem.point_spacing(),
            problem.obstacle_model,
        )
    }

    /// Builds a corridor over `[s_lo, s_hi]`; `dilation` is the spacing of the body points.
    pub fn build(
        road: &Road,
        obstacles: &[Obstacle],
        (s_lo, s_hi): (f64, f64),
        margin: f64,
        dilation: f64,
        model: ObstacleModel,
    ) -> Corridor {
        let n = ((s_hi - s_lo) / GRID).ceil() as usize + 1;
        let mut upper = Vec::with_capacity(n);
        let mut lower = Vec::with_capacity(n);
        for j in 0..n {
            let s = s_lo + j as f64 * GRID;
            upper.push(road.left_width(s));
            lower.push(-road.right_width(s));
        }
        let w = (dilation / GRID).ceil() as usize;
        if w > 0 {
            // A width that varies can bend towards the vehicle between two body points (at
            // the foot of a ramp it has a corner): bound each point by the narrowest width
            // within one point spacing, so that the side between two points stays inside too
            // (constant widths are unchanged by this).
            upper = window_extreme::<Least>(&upper, w);
            lower = window_extreme::<Greatest>(&lower, w);
        }
        let mut upper_src = vec![None; n];
        let mut lower_src = vec![None; n];
        let (wl, wr) = road.widths.max();
        let reach = Rect::around_line(road, s_lo, s_hi, wl.max(wr) + CORRIDOR_CLEARANCE);
        let mut infos = Vec::with_capacity(obstacles.len());
        let mut shapes = Vec::new();
        let mut vertices = Vec::new();
        // The obstacles' own bounds, apart from the road's until both are slope-limited.
        let mut ob = ObstacleBounds::new(n);
        // Dilated: the bound at j is the extreme over the window [j - w, j + w].
        let ob_window = match model {
            ObstacleModel::Dilated => w,
            ObstacleModel::Exact => 0,
        };
        for (idx, obstacle) in obstacles.iter().enumerate() {
            let polygon = reach::clip(&obstacle.polygon, &reach);
            let cols = obstacle_columns(road, &polygon, s_lo, n);
            let Some(info) = obstacle_info(idx, obstacle.pass, &cols, (&upper, &lower), s_lo)
            else {
                continue;
            };
            ob.hold_off(&cols, &info, s_lo, ob_window);
            if model == ObstacleModel::Exact {
                let side = info.side;
                vertices.extend(vertex_feet(road, &polygon).map(|(xy, s)| ObstacleVertex {
                    xy,
                    s,
                    side,
                }));
                shapes.push(ObstacleShape {
                    bbox: Rect::around_points(&polygon),
                    polygon,
                });
            }
            infos.push(info);
        }
        // Limit the slope of the bounds in s: a bound then ramps in and out instead of
        // stepping, so a point's constraint is continuous in its position (the ramp only ever
        // tightens the corridor).
        let (slope, ob_margin) = match model {
            ObstacleModel::Dilated => (MAX_SLOPE, margin),
            ObstacleModel::Exact => (EXACT_OBSTACLE_SLOPE, 0.0),
        };
        slope_limit(&mut upper, &mut upper_src, MAX_SLOPE * GRID, true);
        slope_limit(&mut lower, &mut lower_src, MAX_SLOPE * GRID, false);
        if infos.is_empty() {
            // No obstacle bounds anything (most drive cycles' windows): the margin only.
            upper.iter_mut().for_each(|v| *v -= margin);
            lower.iter_mut().for_each(|v| *v += margin);
        } else {
            ob.tighten(
                (&mut upper, &mut upper_src),
                (&mut lower, &mut lower_src),
                slope * GRID,
                (margin, ob_margin),
            );
        }
        vertices.sort_by(|a, b| a.s.total_cmp(&b.s));
        Corridor {
            upper_table: RangeTable::new(&upper),
            lower_table: RangeTable::new(&lower),
            s_lo,
            h: GRID,
            upper,
            lower,
            upper_src,
            lower_src,
            obstacles: infos,
            shapes,
            vertices,
            margin,
        }
    }

    /// Bounds for a point at arc length `s`, margin included, linear between grid points,
    /// with their slopes in `s`.
    #[inline]
    pub fn bounds(&self, s: f64) -> Bounds {
        let last = self.upper.len() - 1;
        let x = ((s - self.s_lo) / self.h).clamp(0.0, last as f64);
        let j = (x.floor() as usize).min(last.saturating_sub(1));
        let j1 = (j + 1).min(last);
        let t = x - j as f64;
        let lerp = |v: &[f64]| v[j] + t * (v[j1] - v[j]);
        let slope = |v: &[f64]| if j1 > j { (v[j1] - v[j]) / self.h } else { 0.0 };
        Bounds {
            lower: lerp(&self.lower),
            upper: lerp(&self.upper),
            lower_slope: slope(&self.lower),
            upper_slope: slope(&self.upper),
        }
    }

    /// The largest lower bound and the smallest upper bound over `[s_a, s_b]` (`s_a <= s_b`):
    /// every point whose foot point lies in that range has at least this much room.
    pub fn range(&self, s_a: f64, s_b: f64) -> (f64, f64) {
        let last = self.upper.len() - 1;
        let cell = |s: f64, up: bool| {
            let x = ((s - self.s_lo) / self.h).clamp(0.0, last as f64);
            if up {
                (x.ceil() as usize).min(last)
            } else {
                x.floor() as usize
            }
        };
        let (a, b) = (cell(s_a, false), cell(s_b, true));
        (self.lower_table.query(a, b), self.upper_table.query(a, b))
    }

    /// The obstacle (index) that sets the (lower, upper) bound at `s`, if any.
    pub fn sources(&self, s: f64) -> (Option<usize>, Option<usize>) {
        let x = ((s - self.s_lo) / self.h).max(0.0);
        let j = (x.round() as usize).min(self.upper.len() - 1);
        (self.lower_src[j], self.upper_src[j])
    }

    /// The safety margin built into the bounds.
    pub fn margin(&self) -> f64 {
        self.margin
    }
}

/// How far behind sample 0 and ahead of the last sample the body points of a plan reach
/// along the road, m (the overall length behind unit 1's axle, its front ahead, 10 m more).
pub(crate) fn reach_along(v: &Vehicle) -> (f64, f64) {
    (
        v.overall_length() + 10.0,
        v.wheelbase + v.front_overhang + 10.0,
    )
}

/// The obstacles' bounds on the corridor's grid, before they meet the road's: the lowest
/// upper and highest lower bound any obstacle sets, and which obstacle sets it.
struct ObstacleBounds {
    upper: Vec<f64>,
    lower: Vec<f64>,
    upper_src: Vec<Option<usize>>,
    lower_src: Vec<Option<usize>>,
}

impl ObstacleBounds {
    fn new(n: usize) -> ObstacleBounds {
        ObstacleBounds {
            upper: vec![f64::INFINITY; n],
            lower: vec![f64::NEG_INFINITY; n],
            upper_src: vec![None; n],
            lower_src: vec![None; n],
        }
    }

    /// Slope-limits the obstacles' bounds to `dv` per grid step and tightens the road's
    /// (`upper`, `lower` with their sources) to them: each bound is the road's less `margin`
    /// or the obstacles' less `ob_margin`, whichever is tighter.
    fn tighten(
        &mut self,
        (upper, upper_src): (&mut [f64], &mut [Option<usize>]),
        (lower, lower_src): (&mut [f64], &mut [Option<usize>]),
        dv: f64,
        (margin, ob_margin): (f64, f64),
    ) {
        slope_limit(&mut self.upper, &mut self.upper_src, dv, true);
        slope_limit(&mut self.lower, &mut self.lower_src, dv, false);
        for j in 0..upper.len() {
            if self.upper[j] - ob_margin < upper[j] - margin {
                upper[j] = self.upper[j] - ob_margin;
                upper_src[j] = self.upper_src[j];
            } else {
                upper[j] -= margin;
            }
            if self.lower[j] + ob_margin > lower[j] + margin {
                lower[j] = self.lower[j] + ob_margin;
                lower_src[j] = self.lower_src[j];
            } else {
                lower[j] += margin;
            }
        }
    }

    /// Holds the corridor off the obstacle with columns `cols` on its passing side, at each
    /// grid point by its extreme over the `w` grid points either side.
    fn hold_off(&mut self, cols: &[Option<(f64, f64)>], info: &ObstacleInfo, s_lo: f64, w: usize) {
        let n = cols.len();
        let j_min = ((info.s_min - s_lo) / GRID).round() as usize;
        let j_max = ((info.s_max - s_lo) / GRID).round() as usize;
        for j in j_min.saturating_sub(w)..=(j_max + w).min(n - 1) {
            let window = &cols[j.saturating_sub(w).max(j_min)..=(j + w).min(j_max)];
            let (a, b) = window
                .iter()
                .flatten()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                    (a.min(c.0), b.max(c.1))
                });
            match info.side {
                Side::Left if b > self.lower[j] => {
                    self.lower[j] = b;
                    self.lower_src[j] = Some(info.index);
                }
                Side::Right if a < self.upper[j] => {
                    self.upper[j] = a;
                    self.upper_src[j] = Some(info.index);
                }
                _ => {}
            }
        }
    }
}

/// What the corridor makes of obstacle `index` with columns `cols` between the road's
/// `(upper, lower)` widths: its extent, the side it is passed on (`pass`, or the side with
/// the wider gap to the road edge) and that gap; `None` when it covers no column.
fn obstacle_info(
    index: usize,
    pass: Option<Side>,
    cols: &[Option<(f64, f64)>],
    (upper, lower): (&[f64], &[f64]),
    s_lo: f64,
) -> Option<ObstacleInfo> {
    let j_min = cols.iter().position(Option::is_some)?;
    let j_max = cols.iter().rposition(Option::is_some).unwrap_or(j_min);
    let mut gap_left = f64::INFINITY;
    let mut gap_right = f64::INFINITY;
    let (mut e_lo, mut e_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (j, col) in cols.iter().enumerate().take(j_max + 1).skip(j_min) {
        if let Some((a, b)) = *col {
            gap_left = gap_left.min(upper[j] - b);
            gap_right = gap_right.min(a - lower[j]);
            e_lo = e_lo.min(a);
            e_hi = e_hi.max(b);
        }
    }
    let side = pass.unwrap_or(if gap_left >= gap_right {
        Side::Left
    } else {
        Side::Right
    });
    Some(ObstacleInfo {
        index,
        s_min: s_lo + j_min as f64 * GRID,
        s_max: s_lo + j_max as f64 * GRID,
        e_min: e_lo,
        e_max: e_hi,
        side,
        gap: match side {
            Side::Left => gap_left,
            Side::Right => gap_right,
        },
    })
}

/// Limits the slopes of a bound to `dv` per grid step, both ways (`up`: an upper bound, which
/// may only come down); `src` follows the value to where it ramps.
fn slope_limit(v: &mut [f64], src: &mut [Option<usize>], dv: f64, up: bool) {
    let n = v.len();
    let mut relax = |j: usize, k: usize| {
        let ramped = if up { v[k] + dv } else { v[k] - dv };
        if (up && ramped < v[j]) || (!up && ramped > v[j]) {
            v[j] = ramped;
            src[j] = src[k];
        }
    };
    for j in 1..n {
        relax(j, j - 1);
    }
    for j in (0..n.saturating_sub(1)).rev() {
        relax(j, j + 1);
    }
}

/// The vertices of `polygon` with the arc lengths of their foot points, each projected from
/// the last one's foot (as the outline is), so that on a road that passes the same place
/// twice they are found on the pass the obstacle's outline is mapped to.
fn vertex_feet<'p>(
    road: &'p Road,
    polygon: &'p [[f64; 2]],
) -> impl Iterator<Item = ([f64; 2], f64)> + 'p {
    let mut prev = polygon
        .first()
        .and_then(|&p| road.line.project_global(p))
        .map(|pr| (polygon[0], pr.s));
    polygon.iter().filter_map(move |&xy| {
        let (q, hint) = prev?;
        let travel = (xy[0] - q[0]).hypot(xy[1] - q[1]) + 1.0;
        let pr = road.line.project_local(xy, hint, travel)?;
        prev = Some((xy, pr.s));
        Some((xy, pr.s))
    })
}

/// For each grid column `s_lo + j GRID`, the interval of lateral offsets that the obstacle
/// covers there, from its outline mapped to `(s, e)`.
fn obstacle_columns(
    road: &Road,
    polygon: &[[f64; 2]],
    s_lo: f64,
    n: usize,
) -> Vec<Option<(f64, f64)>> {
    let mut cols = vec![None; n];
    if polygon.len() < 3 {
        return cols;
    }
    // Densify the outline so that the curved image of each edge is followed.
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for k in 0..polygon.len() {
        let a = polygon[k];
        let b = polygon[(k + 1) % polygon.len()];
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let m = (len / 0.1).ceil().max(1.0) as usize;
        for t in 0..m {
            let u = t as f64 / m as f64;
            pts.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
        }
    }
    let Some(first) = road.line.project_global(pts[0]) else {
        return cols;
    };
    let mut se = Vec::with_capacity(pts.len());
    let mut hint = first.s;
    for p in &pts {
        match road.line.project_local(*p, hint, 5.0) {
            Some(pr) => {
                hint = pr.s;
                se.push((pr.s, pr.e));
            }
            None => return cols,
        }
    }
    let m = se.len();
    for k in 0..m {
        let (sa, ea) = se[k];
        let (sb, eb) = se[(k + 1) % m];
        let (s0, s1) = if sa <= sb { (sa, sb) } else { (sb, sa) };
        let j0 = ((s0 - s_lo) / GRID).ceil().max(0.0) as usize;
        let j1 = (((s1 - s_lo) / GRID).floor().max(-1.0) + 1.0) as usize;
        for (j, col) in cols.iter_mut().enumerate().take(j1.min(n)).skip(j0) {
            let s = s_lo + j as f64 * GRID;
            let t = if (sb - sa).abs() < 1e-12 {
                0.5
            } else {
                (s - sa) / (sb - sa)
            };
            let e = ea + t * (eb - ea);
            let (lo, hi) = col.unwrap_or((e, e));
            *col = Some((lo.min(e), hi.max(e)));
        }
    }
    // Columns strictly inside but crossed by no edge sample (thin slivers) keep None; the
    // dilation covers them.
    cols
}

/// Levels of a [`RangeTable`] beyond the grid itself: runs of up to `2^RANGE_LEVELS` grid
/// points (12.8 m) are answered with two lookups, which covers every query of the evaluator
/// (a group of body points and its foot-point spread); longer ones take one pair per run.
const RANGE_LEVELS: usize = 8;

/// A sparse table for the extreme of a bound over a range of grid points: the evaluator asks
/// it once per group of body points and sample, where a scan of the grid points was a third
/// of the evaluation's own time.
#[derive(Debug, Clone)]
struct RangeTable<E> {
    /// `levels[l][j]`: the extreme over `v[j .. j + 2^l]` (clipped to the end); level 0 is
    /// `v`.
    levels: Vec<Vec<f64>>,
    extreme: std::marker::PhantomData<E>,
}

/// The extreme a [`RangeTable`] or [`window_extreme`] keeps, as a type, so that the
/// comparisons inline: the evaluator queries the tables for every group of body points and
/// sample, and a drive cycle builds them for every window.
trait Extreme {
    fn of(a: f64, b: f64) -> f64;
}

/// The smaller of two values (`f64::min`).
#[derive(Debug, Clone)]
struct Least;

/// The larger of two values (`f64::max`).
#[derive(Debug, Clone)]
struct Greatest;

impl Extreme for Least {
    #[inline]
    fn of(a: f64, b: f64) -> f64 {
        a.min(b)
    }
}

impl Extreme for Greatest {
    #[inline]
    fn of(a: f64, b: f64) -> f64 {
        a.max(b)
    }
}

impl<E: Extreme> RangeTable<E> {
    fn new(v: &[f64]) -> RangeTable<E> {
        let mut levels = vec![v.to_vec()];
        for l in 1..=RANGE_LEVELS {
            let half = 1 << (l - 1);
            if half >= v.len() {
                break;
            }
            let prev = &levels[l - 1];
            let next = (0..v.len())
                .map(|j| match prev.get(j + half) {
                    Some(&x) => E::of(prev[j], x),
                    None => prev[j],
                })
                .collect();
            levels.push(next);
        }
        RangeTable {
            levels,
            extreme: std::marker::PhantomData,
        }
    }

    /// The extreme over `v[a ..= b]` (`a <= b < v.len()`).
    fn query(&self, a: usize, b: usize) -> f64 {
        let top = self.levels.len() - 1;
        let run = 1usize << top;
        let mut acc = self.levels[0][a];
        let mut a = a;
        // Whole runs of the top level first, then the rest as two overlapping lookups.
        while b + 1 - a > run {
            acc = E::of(acc, self.levels[top][a]);
            a += run;
        }
        let l = (usize::BITS - 1 - (b + 1 - a).leading_zeros()) as usize;
        let x = E::of(self.levels[l][a], self.levels[l][b + 1 - (1 << l)]);
        E::of(acc, x)
    }
}

/// `out[j]`: the extreme over `v[j - w ..= j + w]` (clipped to the ends), in linear time
/// (van Herk and Gil-Werman): in blocks of `2w + 1` entries, the running extremes from each
/// block's start and from its end; a window spans at most two blocks and is the extreme of
/// the first one's tail and the second one's head. (A scan of every window was the largest cost
/// of building a drive cycle's corridor.)
fn window_extreme<E: Extreme>(v: &[f64], w: usize) -> Vec<f64> {
    let n = v.len();
    let k = 2 * w + 1;
    let mut head = v.to_vec();
    for j in 1..n {
        if j % k != 0 {
            head[j] = E::of(head[j - 1], v[j]);
        }
    }
    let mut tail = v.to_vec();
    for j in (0..n.saturating_sub(1)).rev() {
        if (j + 1) % k != 0 {
            tail[j] = E::of(tail[j + 1], v[j]);
        }
    }
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(w), (j + w).min(n - 1));
            if a / k != b / k {
                E::of(tail[a], head[b])
            } else if a % k == 0 {
                // A window within one block starts at the block's start (the first block's
                // windows clipped at 0) or ends at the end of the vector.
                head[b]
            } else {
                tail[a]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::Obstacle;
    use crate::road::{ReferenceLine, SegmentSpec, Widths};

    /// The sparse table against a scan, over ranges shorter and longer than its top level.
    #[test]
    fn range_table_matches_scan() {
        let v: Vec<f64> = (0..1000)
            .map(|j| ((j * 7919) % 613) as f64 - 300.0)
            .collect();
        let t_min = RangeTable::<Least>::new(&v);
        let t_max = RangeTable::<Greatest>::new(&v);
        for (a, b) in [
            (0, 0),
            (3, 4),
            (10, 265),
            (0, 999),
            (500, 767),
            (998, 999),
            (17, 530),
        ] {
            let scan = &v[a..=b];
            assert_eq!(
                t_min.query(a, b),
                scan.iter().copied().fold(f64::INFINITY, f64::min)
            );
            assert_eq!(
                t_max.query(a, b),
                scan.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            );
        }
        let short = RangeTable::<Least>::new(&[2.0]);
        assert_eq!(short.query(0, 0), 2.0);
    }

    /// The windowed extremes against a scan of every window, for windows narrower and wider
    /// than the vector and values that repeat.
    #[test]
    fn window_extreme_matches_scan() {
        for n in [1usize, 2, 5, 40, 41, 97] {
            let v: Vec<f64> = (0..n).map(|j| ((j * 37) % 11) as f64 - 5.0).collect();
            for w in [0usize, 1, 3, 20, 50] {
                let scan = |op: fn(f64, f64) -> f64| -> Vec<f64> {
                    (0..n)
                        .map(|j| {
                            v[j.saturating_sub(w)..=(j + w).min(n - 1)]
                                .iter()
                                .copied()
                                .fold(v[j], op)
                        })
                        .collect()
                };
                assert_eq!(
                    window_extreme::<Least>(&v, w),
                    scan(f64::min),
                    "n {n}, w {w}"
                );
                assert_eq!(
                    window_extreme::<Greatest>(&v, w),
                    scan(f64::max),
                    "n {n}, w {w}"
                );
            }
        }
    }

    /// `range` against a brute-force scan of `bounds` on a fine grid, on a corridor with a
    /// tabulated width and an obstacle (so both bounds vary).
    #[test]
    fn range_query_matches_brute_force() {
        let line = ReferenceLine::new((0.0, 0.0), 0.0, &[SegmentSpec::Line { length: 80.0 }]);
        let widths = Widths::Table {
            s: vec![0.0, 20.0, 20.5, 50.0, 80.0],
            left: vec![3.0, 3.0, 4.0, 4.5, 2.0],
            right: vec![3.0, 2.5, 2.5, 3.5, 3.5],
        };
        let road = Road::new(line, widths);
        let ob = Obstacle {
            polygon: vec![[30.0, 1.0], [34.0, 1.0], [34.0, 3.0], [30.0, 3.0]],
            pass: None,
        };
        let c = Corridor::build(
            &road,
            &[ob],
            (-10.0, 90.0),
            0.05,
            0.5,
            ObstacleModel::Dilated,
        );
        for (a, b) in [
            (0.0, 1.0),
            (19.0, 22.0),
            (-12.0, 5.0),
            (28.0, 37.3),
            (5.0, 85.0),
            (40.0, 40.0),
        ] {
            let (lo, up) = c.range(a, b);
            let (mut blo, mut bup) = (f64::NEG_INFINITY, f64::INFINITY);
            let n = 20_000;
            for j in 0..=n {
                let x = a + (b - a) * j as f64 / n as f64;
                let bd = c.bounds(x);
                blo = blo.max(bd.lower);
                bup = bup.min(bd.upper);
            }
            // `range` covers the grid cells around the ends, so it may only be tighter.
            assert!(
                lo >= blo - 1e-12 && up <= bup + 1e-12,
                "[{a}, {b}]: {lo} {up} vs {blo} {bup}"
            );
            assert!(
                lo - blo <= 0.2 && bup - up <= 0.2,
                "[{a}, {b}]: {lo} {up} vs {blo} {bup}"
            );
        }
    }
}
