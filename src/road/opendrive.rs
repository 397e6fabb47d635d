//! OpenDRIVE routes as planner roads: a [`RouteLine`] (lane-centre samples every <= 0.25 m
//! from the `tractrix-opendrive` reader) becomes the same [`Road`] the planner uses for
//! scenario-file roads, a chain of clothoid pieces with s-dependent widths.
//!
//! # Fit
//!
//! The pieces are **chained**: each starts exactly at the end pose of the previous one, so the
//! reference line is continuous in position and heading to round-off. The planner needs that:
//! the spatial model carries `(e_y, e_psi)` across a piece joint unchanged, so any jump of the
//! line there would move the vehicle, and the independent check re-integrates the whole plan
//! in Cartesian coordinates with a 1e-6 m tolerance. So that errors do not accumulate either,
//! every piece is solved (Newton on its start curvature, end curvature and length) to end
//! exactly on the pose of the sample it aims at: its position (along and across the sample's
//! tangent) and heading. On a lane centre whose curvature is linear between samples this gives
//! back the samples' curvatures; elsewhere it is the clothoid through both poses.
//!
//! Neighbouring pieces are merged greedily while one clothoid through the end poses passes
//! within [`FitOptions::tolerance`] (1 mm) of every sample in between, up to
//! [`FitOptions::max_piece`]; every piece end is a curvature joint for the model integrator,
//! so fewer pieces plan faster.
//!
//! # Kinks and steps
//!
//! Where the file's records do not join (the reader's [`RouteLine::joints`]), the lane centre
//! can step sideways (7.5 cm where the two-lane roundabout's lane width changes from 3.65 to
//! 3.5 m between roads) or kink (up to 0.07 rad where a tapering lane starts, 0.02 rad at the
//! piecewise-linear `<border>` records of Kopplerstrasse). A clothoid cannot follow either, so
//! the samples are first moved sideways along their normals by a smooth offset `delta(s)` that
//! cancels each step and kink locally, half on each side of it: `delta` jumps by minus the
//! step and its slope by minus the kink, and is zero beyond a half-length `h` chosen so that
//! the added curvature stays small (about 0.005 1/m for a step, 0.02 1/m for a kink; `h`
//! between 0.5 and 15 m). The road edges do not move: the widths are corrected by `delta`
//! (left `- delta`, right `+ delta`). Each smoothed joint is listed in
//! [`RouteRoad::smoothed`], and [`RouteRoad::max_offset`] says how far the reference line lies
//! from the file's lane centre.
//!
//! # Inner widths
//!
//! The road-aligned frame needs `|kappa| * w < 1` for the width `w` on the inside of a curve
//! (the edge there must not reach the centre of curvature). A lane-centre line through a tight
//! corner with a wide drivable area (`edges = "road"` on Town07's R 4.5 m corner) can break
//! that, so the inner width is clipped to `FitOptions::inner_limit / |kappa|` (0.9 / |kappa|);
//! every clipped stretch is listed in [`RouteRoad::clipped`].
//!
//! # Width steps
//!
//! The drivable area can change abruptly: a lane starts or ends at a lane-section or road
//! boundary (the ring entry of a roundabout), or a lane's width steps between two roads. A
//! width table with such a step is discontinuous, which the planner's corridor only
//! approximates and the independent check (which bounds the clearance between its samples
//! with the widths' largest slope) cannot handle. So each width is replaced by its lower
//! envelope of slope [`FitOptions::max_width_slope`] (1: a lane that opens is usable after
//! as many metres as it is wide); the narrowed stretches are listed in
//! [`RouteRoad::ramped`].

use super::{ReferenceLine, Road, Segment, Widths};
use crate::error::{Error, Result};
use tractrix_opendrive::RouteLine;

/// Options of [`road_from_route`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Largest distance, m, between a merged clothoid piece and any sample it covers.
    pub tolerance: f64,
    /// Longest piece, m.
    pub max_piece: f64,
    /// Largest `|kappa| * inner width` kept; wider inner widths are clipped.
    pub inner_limit: f64,
    /// Largest slope `|dw/ds|` of a width; steeper changes (a lane that starts or ends, a
    /// width that steps between roads) become ramps inside the drivable area.
    pub max_width_slope: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            tolerance: 1e-3,
            max_piece: 50.0,
            inner_limit: 0.9,
            max_width_slope: 1.0,
        }
    }
}

/// A joint of the route where the lane centre stepped or kinked and was smoothed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smoothed {
    /// Arc length of the joint along the fitted reference line, m.
    pub s: f64,
    /// Sideways step of the lane centre there (positive: to the left), m.
    pub step: f64,
    /// Heading kink there, rad.
    pub kink: f64,
    /// The offset is spread over `[s - half_length, s + half_length]`, m.
    pub half_length: f64,
}

/// Side of the reference line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeSide {
    /// Left (positive lateral offsets).
    Left,
    /// Right.
    Right,
}

impl EdgeSide {
    /// `left` or `right`.
    pub fn name(self) -> &'static str {
        match self {
            EdgeSide::Left => "left",
            EdgeSide::Right => "right",
        }
    }
}

/// A stretch where the width on the inside of a curve was clipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clipped {
    /// Which width.
    pub side: EdgeSide,
    /// Start of the stretch (reference-line arc length), m.
    pub s_start: f64,
    /// End of the stretch, m.
    pub s_end: f64,
    /// Largest amount removed, m.
    pub max_cut: f64,
}

/// The road built from a route, with what the fit did.
#[derive(Debug, Clone)]
pub struct RouteRoad {
    /// The road (reference line = fitted lane centre; widths from the route's edges).
    pub road: Road,
    /// Number of clothoid pieces.
    pub pieces: usize,
    /// Number of width stations kept.
    pub stations: usize,
    /// Largest distance between a piece's end and the sample pose it was solved to reach, m.
    pub max_end_position_error: f64,
    /// Largest heading difference there, rad.
    pub max_end_heading_error: f64,
    /// Largest distance between the reference line and a (smoothed) sample, over all samples
    /// including those inside merged pieces, m.
    pub max_fit_error: f64,
    /// Largest distance between the reference line and the file's lane centre, m (the
    /// smoothing offset plus the fit error).
    pub max_offset: f64,
    /// Joints whose steps or kinks were smoothed.
    pub smoothed: Vec<Smoothed>,
    /// Stretches where an inner width was clipped.
    pub clipped: Vec<Clipped>,
    /// Stretches where a width was narrowed to keep its slope within
    /// [`FitOptions::max_width_slope`] (next to steps of the drivable area).
    pub ramped: Vec<Clipped>,
}

/// Builds a planner road from a route's lane-centre samples. Errors when the route has fewer
/// than two distinct samples or non-finite values.
pub fn road_from_route(route: &RouteLine, opts: &FitOptions) -> Result<RouteRoad> {
    let valid = opts.tolerance.is_finite()
        && opts.tolerance > 0.0
        && opts.max_piece.is_finite()
        && opts.max_piece > 0.0
        && opts.inner_limit > 0.0
        && opts.inner_limit < 1.0
        && opts.max_width_slope.is_finite()
        && opts.max_width_slope > 0.0;
    if !valid {
        return Err(Error::invalid(
            "route",
            format!(
                "bad fit options {opts:?} (tolerance and max_piece > 0, inner_limit in (0, 1))"
            ),
        ));
    }
    let n = route.samples.len();
    if n < 2 || route.length() <= 1e-3 {
        return Err(Error::invalid(
            "route",
            format!(
                "the route is too short to plan on ({} samples, {:.4} m)",
                n,
                route.length()
            ),
        ));
    }
    let mut raw = Vec::with_capacity(n);
    for (i, p) in route.samples.iter().enumerate() {
        let vals = [
            p.s,
            p.x,
            p.y,
            p.heading,
            p.curvature,
            p.left_width,
            p.right_width,
        ];
        if vals.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "route",
                format!(
                    "sample {i} (road '{}' lane {} s {:.3}) has a non-finite value",
                    p.road_id, p.lane, p.road_s
                ),
            ));
        }
        raw.push(Raw {
            s: p.s,
            x: p.x,
            y: p.y,
            th: p.heading,
            k: p.curvature,
            lw: p.left_width.max(0.0),
            rw: p.right_width.max(0.0),
        });
    }

    // --- Smoothing of steps and kinks.
    let defects = defects(route, &raw);
    let mut delta = vec![0.0; n];
    let mut ddelta = vec![0.0; n];
    for d in &defects {
        // Samples within the window, each on its side of the joint.
        let lo = raw.partition_point(|p| p.s < d.s - d.h);
        let hi = raw.partition_point(|p| p.s <= d.s + d.h + d.gap);
        for m in lo..hi {
            let after = m >= d.first_after;
            let u = raw[m].s - d.s;
            let (v, dv) = offset(u, after, d.h, d.step, d.kink);
            delta[m] += v;
            ddelta[m] += dv;
        }
    }
    let mut targets: Vec<Target> = Vec::with_capacity(n);
    let mut stations: Vec<Station> = Vec::with_capacity(n);
    for (m, p) in raw.iter().enumerate() {
        let (sn, cs) = p.th.sin_cos();
        let dl = delta[m];
        let a = 1.0 - p.k * dl;
        let t = Target {
            x: p.x - dl * sn,
            y: p.y + dl * cs,
            th: p.th + ddelta[m].atan2(a),
            // arc length along the smoothed samples, filled below
            s: 0.0,
            speed: a.hypot(ddelta[m]),
            k: p.k,
        };
        targets.push(t);
        stations.push(Station {
            target: 0,
            lw: (p.lw - dl).max(0.0),
            rw: (p.rw + dl).max(0.0),
        });
    }
    // Arc length of the smoothed samples: the offset curve's speed between ordinary samples,
    // the straight distance across a step (whose sideways part the offset removed).
    let gap_after: Vec<bool> = {
        let mut v = vec![false; n];
        for j in &route.joints {
            if j.gap > 0.0 && j.index < n {
                v[j.index] = true;
            }
        }
        v
    };
    for m in 1..n {
        let (a, b) = (&targets[m - 1], &targets[m]);
        let ds = if gap_after[m] {
            (b.x - a.x).hypot(b.y - a.y)
        } else {
            (raw[m].s - raw[m - 1].s) * 0.5 * (a.speed + b.speed)
        };
        targets[m].s = targets[m - 1].s + ds.max(0.0);
    }
    // Pose targets: drop samples closer than MIN_PIECE to the previous kept one (the last
    // sample is always kept, replacing the one before it); their widths stay as stations.
    let mut keep: Vec<usize> = vec![0];
    for m in 1..n {
        let last = *keep.last().unwrap_or(&0);
        if targets[m].s - targets[last].s >= MIN_PIECE {
            keep.push(m);
        } else if m == n - 1 && keep.len() > 1 {
            keep.pop();
            keep.push(m);
        }
    }
    if keep.len() < 2 {
        return Err(Error::invalid(
            "route",
            format!(
                "the route is too short to plan on ({:.4} m)",
                route.length()
            ),
        ));
    }
    let poses: Vec<Target> = keep.iter().map(|&m| targets[m].clone()).collect();
    // Each station refers to the pose target at or before it.
    {
        let mut t = 0;
        for (m, st) in stations.iter_mut().enumerate() {
            while t + 1 < keep.len() && keep[t + 1] <= m {
                t += 1;
            }
            st.target = t;
        }
    }

    // Pieces end at every record boundary of the route (where the curvature or its slope
    // may jump), so that merging never blends two records' curvatures.
    let mut breaks = vec![false; poses.len()];
    for j in &route.joints {
        for m in [j.index.saturating_sub(usize::from(j.gap > 0.0)), j.index] {
            if m < n {
                breaks[stations[m].target] = true;
            }
        }
    }

    // next_break[i]: the first break after target i (or the last target)
    let mut next_break = vec![poses.len() - 1; poses.len()];
    for m in (0..poses.len().saturating_sub(1)).rev() {
        next_break[m] = if breaks[m + 1] {
            m + 1
        } else {
            next_break[m + 1]
        };
    }

    // --- Chained clothoid fit.
    let mut segments: Vec<Segment> = Vec::new();
    let mut line_s = vec![0.0; poses.len()];
    let mut max_end_pos: f64 = 0.0;
    let mut max_end_hdg: f64 = 0.0;
    let mut max_fit: f64 = 0.0;
    let mut start = (poses[0].x, poses[0].y, poses[0].th);
    let mut s_line = 0.0;
    let mut i = 0;
    while i + 1 < poses.len() {
        let limit = next_break[i];
        let (j, fit) = longest_piece(&poses, i, limit, start, opts);
        let seg = Segment::new(s_line, fit.length, start, fit.k0, fit.k1);
        // Positions of the covered samples along the piece, proportional to their arc length.
        let span = poses[j].s - poses[i].s;
        for m in i + 1..=j {
            let u = if span > 0.0 {
                (poses[m].s - poses[i].s) / span * fit.length
            } else {
                fit.length
            };
            line_s[m] = s_line + u;
        }
        let end = seg.end();
        max_end_pos = max_end_pos.max((end.x - poses[j].x).hypot(end.y - poses[j].y));
        max_end_hdg = max_end_hdg.max((end.theta - poses[j].th).abs());
        max_fit = max_fit.max(fit.max_dev);
        start = (end.x, end.y, end.theta);
        s_line += fit.length;
        segments.push(seg);
        i = j;
    }
    let line = ReferenceLine::from_segments(segments);
    // Distance from the line to every sample at its station: to the smoothed sample (the fit
    // error) and sideways to the file's lane centre (the offset).
    let mut max_offset: f64 = 0.0;
    for (m, st) in stations.iter().enumerate() {
        let s = station_s(&poses, &line_s, &targets, st.target, m);
        let f = line.frame(s);
        let t = &targets[m];
        max_fit = max_fit.max((f.x - t.x).hypot(f.y - t.y));
        max_offset = max_offset.max(lateral(&f, raw[m].x, raw[m].y).abs());
    }

    // --- Width stations, inner-width clipping and thinning.
    let mut st_s = Vec::with_capacity(n);
    let mut st_l = Vec::with_capacity(n);
    let mut st_r = Vec::with_capacity(n);
    let mut clipped: Vec<Clipped> = Vec::new();
    for (m, st) in stations.iter().enumerate() {
        let s = station_s(&poses, &line_s, &targets, st.target, m);
        let s = st_s.last().map_or(s, |&l: &f64| s.max(l));
        let k_left = [line.kappa(s - 1e-9), line.kappa(s + 1e-9)]
            .into_iter()
            .fold(0.0, f64::max);
        let k_right = [line.kappa(s - 1e-9), line.kappa(s + 1e-9)]
            .into_iter()
            .fold(0.0, |a: f64, k| a.max(-k));
        let mut lw = st.lw;
        let mut rw = st.rw;
        for (side, w, k) in [
            (EdgeSide::Left, &mut lw, k_left),
            (EdgeSide::Right, &mut rw, k_right),
        ] {
            if k * *w > opts.inner_limit {
                let cut = *w - opts.inner_limit / k;
                *w = opts.inner_limit / k;
                match clipped.last_mut() {
                    Some(c) if c.side == side && s - c.s_end <= 1.0 => {
                        c.s_end = s;
                        c.max_cut = c.max_cut.max(cut);
                    }
                    _ => clipped.push(Clipped {
                        side,
                        s_start: s,
                        s_end: s,
                        max_cut: cut,
                    }),
                }
            }
        }
        st_s.push(s);
        st_l.push(lw);
        st_r.push(rw);
    }
    clipped.sort_by(|a, b| a.s_start.total_cmp(&b.s_start));
    let mut ramped = Vec::new();
    for (side, w) in [(EdgeSide::Left, &mut st_l), (EdgeSide::Right, &mut st_r)] {
        ramped.extend(limit_slope(&st_s, w, opts.max_width_slope, side));
    }
    ramped.sort_by(|a, b| a.s_start.total_cmp(&b.s_start));
    let (st_s, st_l, st_r) = thin(&st_s, &st_l, &st_r, opts.tolerance);

    let smoothed = defects
        .iter()
        .map(|d| {
            let m = d.first_after.min(n - 1);
            Smoothed {
                s: station_s(&poses, &line_s, &targets, stations[m].target, m),
                step: d.step,
                kink: d.kink,
                half_length: d.h,
            }
        })
        .collect();
    Ok(RouteRoad {
        pieces: line.segments().len(),
        stations: st_s.len(),
        road: Road::new(
            line,
            Widths::Table {
                s: st_s,
                left: st_l,
                right: st_r,
            },
        ),
        max_end_position_error: max_end_pos,
        max_end_heading_error: max_end_hdg,
        max_fit_error: max_fit,
        max_offset,
        smoothed,
        clipped,
        ramped,
    })
}

/// Replaces `w` by the largest function below it whose slope stays within `slope` (its lower
/// Lipschitz envelope, by a forward and a backward pass over the stations): a step up in the
/// drivable area starts to widen at the step, a step down narrows before it. Returns the
/// stretches where width was removed.
fn limit_slope(s: &[f64], w: &mut [f64], slope: f64, side: EdgeSide) -> Vec<Clipped> {
    let orig = w.to_vec();
    for j in 1..w.len() {
        w[j] = w[j].min(w[j - 1] + slope * (s[j] - s[j - 1]));
    }
    for j in (0..w.len().saturating_sub(1)).rev() {
        w[j] = w[j].min(w[j + 1] + slope * (s[j + 1] - s[j]));
    }
    let mut out: Vec<Clipped> = Vec::new();
    for j in 0..w.len() {
        let cut = orig[j] - w[j];
        if cut <= 1e-9 {
            continue;
        }
        match out.last_mut() {
            Some(c) if s[j] - c.s_end <= 1.0 => {
                c.s_end = s[j];
                c.max_cut = c.max_cut.max(cut);
            }
            _ => out.push(Clipped {
                side,
                s_start: s[j],
                s_end: s[j],
                max_cut: cut,
            }),
        }
    }
    out
}

/// Shortest distance between pose targets kept for the fit, m: shorter pieces would need
/// huge curvatures to absorb any sideways residual.
const MIN_PIECE: f64 = 0.01;
/// Longest run of width stations merged into one (keeps thinning linear in time).
const MAX_THIN_RUN: usize = 400;
/// Curvature added by smoothing a sideways step, 1/m (sets the window length).
const STEP_CURVATURE: f64 = 0.005;
/// Curvature added by smoothing a heading kink, 1/m.
const KINK_CURVATURE: f64 = 0.02;
/// Window half-length bounds, m.
const H_MIN: f64 = 0.5;
const H_MAX: f64 = 15.0;
/// Steps and kinks below these are round-off and left to the fit.
const STEP_EPS: f64 = 1e-9;
const KINK_EPS: f64 = 1e-9;

#[derive(Debug, Clone, Copy)]
struct Raw {
    s: f64,
    x: f64,
    y: f64,
    th: f64,
    k: f64,
    lw: f64,
    rw: f64,
}

#[derive(Debug, Clone)]
struct Target {
    x: f64,
    y: f64,
    th: f64,
    s: f64,
    speed: f64,
    /// Curvature of the file's lane centre there (an initial guess for the fit).
    k: f64,
}

#[derive(Debug, Clone, Copy)]
struct Station {
    /// Pose target at or before this sample.
    target: usize,
    lw: f64,
    rw: f64,
}

/// Arc length of sample `m` along the fitted line: that of its pose target plus its distance
/// along the smoothed samples beyond it.
fn station_s(poses: &[Target], line_s: &[f64], targets: &[Target], t: usize, m: usize) -> f64 {
    line_s[t] + (targets[m].s - poses[t].s).max(0.0)
}

/// Signed lateral offset of `(x, y)` from a frame.
fn lateral(f: &super::Frame, x: f64, y: f64) -> f64 {
    let n = f.normal();
    (x - f.x) * n[0] + (y - f.y) * n[1]
}

/// A step or kink to smooth.
#[derive(Debug, Clone, Copy)]
struct Defect {
    /// Route s of the joint (the last sample before it).
    s: f64,
    /// Length of the straight step the reader inserted (0 when the sides meet).
    gap: f64,
    /// First sample on the far side.
    first_after: usize,
    /// Sideways step (positive left) and heading kink.
    step: f64,
    kink: f64,
    /// Window half-length.
    h: f64,
}

fn defects(route: &RouteLine, raw: &[Raw]) -> Vec<Defect> {
    let n = raw.len();
    let mut out = Vec::new();
    for j in &route.joints {
        if j.index == 0 || j.index >= n {
            continue;
        }
        let (before, first_after, gap) = if j.gap > 0.0 {
            (j.index - 1, j.index, raw[j.index].s - raw[j.index - 1].s)
        } else {
            (j.index, j.index + 1, 0.0)
        };
        if first_after >= n {
            continue;
        }
        let b = &raw[before];
        let (step, kink) = if j.gap > 0.0 {
            let a = &raw[j.index];
            let nrm = [-b.th.sin(), b.th.cos()];
            let d = (a.x - b.x) * nrm[0] + (a.y - b.y) * nrm[1];
            (d, a.th - b.th)
        } else {
            (0.0, j.heading_jump)
        };
        if step.abs() < STEP_EPS && kink.abs() < KINK_EPS {
            continue;
        }
        let h_step = (2.9 * step.abs() / STEP_CURVATURE).sqrt();
        let h_kink = 1.5 * kink.abs() / KINK_CURVATURE;
        let h = h_step.max(h_kink).clamp(H_MIN, H_MAX);
        out.push(Defect {
            s: b.s,
            gap,
            first_after,
            step,
            kink,
            h,
        });
    }
    out
}

/// `1 - smoothstep(t)` (quintic, C2 at both ends) and its first two derivatives.
fn fade(t: f64) -> (f64, f64) {
    if t >= 1.0 {
        return (0.0, 0.0);
    }
    let t = t.max(0.0);
    let s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
    let ds = 30.0 * t * t * (1.0 - t) * (1.0 - t);
    (1.0 - s, -ds)
}

/// Offset `delta` and its slope at distance `u` from a joint (`after`: the sample lies beyond
/// it), for a step `d` and kink `phi` smoothed over half-length `h`: `delta` jumps by `-d`
/// and its slope by `-phi` across the joint, and both vanish (C2) at `|u| = h`.
fn offset(u: f64, after: bool, h: f64, d: f64, phi: f64) -> (f64, f64) {
    let sg = if after { 1.0 } else { -1.0 };
    let a = u.abs();
    let (b, db) = fade(a / h);
    // f_step = sg/2 B, f_kink = |u|/2 B; d/du |u| = sg.
    let f_step = 0.5 * sg * b;
    let df_step = 0.5 * sg * sg * db / h;
    let f_kink = 0.5 * a * b;
    let df_kink = 0.5 * sg * (b + a / h * db);
    (-d * f_step - phi * f_kink, -d * df_step - phi * df_kink)
}

/// Keeps the width stations needed to stay within `tol` of the linear interpolation of all of
/// them (greedy), always keeping repeated stations (steps) and the ends.
fn thin(s: &[f64], l: &[f64], r: &[f64], tol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = s.len();
    let mut keep = vec![0usize];
    let mut a = 0;
    let mut j = 1;
    while j < n {
        // Can we go from a straight to j + 1, skipping j?
        let ok = j + 1 < n && j - a < MAX_THIN_RUN && s[j] > s[a] && s[j + 1] > s[j] && {
            (a + 1..=j).all(|m| {
                let t = (s[m] - s[a]) / (s[j + 1] - s[a]);
                (l[a] + t * (l[j + 1] - l[a]) - l[m]).abs() <= tol
                    && (r[a] + t * (r[j + 1] - r[a]) - r[m]).abs() <= tol
            })
        };
        if !ok {
            keep.push(j);
            a = j;
        }
        j += 1;
    }
    let mut os = Vec::with_capacity(keep.len());
    let mut ol = Vec::with_capacity(keep.len());
    let mut or = Vec::with_capacity(keep.len());
    for &m in &keep {
        os.push(s[m]);
        ol.push(l[m]);
        or.push(r[m]);
    }
    (os, ol, or)
}

/// A solved piece.
#[derive(Debug, Clone, Copy)]
struct PieceFit {
    k0: f64,
    k1: f64,
    length: f64,
    /// Largest lateral distance to the samples it covers.
    max_dev: f64,
    converged: bool,
}

/// The longest run of samples from `i` (up to `last`) that one clothoid from `start` covers
/// within the tolerance: exponential search, then bisection.
fn longest_piece(
    poses: &[Target],
    i: usize,
    last: usize,
    start: (f64, f64, f64),
    opts: &FitOptions,
) -> (usize, PieceFit) {
    let mut best_j = i + 1;
    let mut best = solve(poses, i, i + 1, start);
    let ok = |f: &PieceFit| f.converged && f.max_dev <= opts.tolerance;
    if !ok(&best) {
        return (best_j, best);
    }
    let mut step = 1;
    let mut bad: Option<usize> = None;
    loop {
        step *= 2;
        let j = (i + step).min(last);
        if j <= best_j || poses[j].s - poses[i].s > opts.max_piece {
            if j > best_j {
                bad = Some(j);
            }
            break;
        }
        let f = solve(poses, i, j, start);
        if ok(&f) {
            best_j = j;
            best = f;
            if j == last {
                break;
            }
        } else {
            bad = Some(j);
            break;
        }
    }
    if let Some(mut hi) = bad {
        let mut lo = best_j;
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if poses[mid].s - poses[i].s > opts.max_piece {
                hi = mid;
                continue;
            }
            let f = solve(poses, i, mid, start);
            if ok(&f) {
                lo = mid;
                best = f;
            } else {
                hi = mid;
            }
        }
        best_j = lo;
    }
    (best_j, best)
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1].
const GL: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// A clothoid from a start pose, evaluated by quadrature.
struct Clothoid {
    x0: f64,
    y0: f64,
    th0: f64,
    k0: f64,
    k1: f64,
    len: f64,
}

/// End pose of a clothoid and the derivatives of its end position with respect to
/// `(k0, k1, length)`.
struct EndJac {
    x: f64,
    y: f64,
    th: f64,
    dp: [[f64; 2]; 3],
    dth: [f64; 3],
}

impl Clothoid {
    /// The clothoid from pose `(x, y, heading)` with curvature `k0` .. `k1` over `len`.
    fn from_start(start: (f64, f64, f64), k0: f64, k1: f64, len: f64) -> Clothoid {
        Clothoid {
            x0: start.0,
            y0: start.1,
            th0: start.2,
            k0,
            k1,
            len,
        }
    }

    fn theta(&self, u: f64) -> f64 {
        self.th0 + self.k0 * u + 0.5 * (self.k1 - self.k0) * u * u / self.len
    }

    /// Positions at increasing local arc lengths `us`.
    fn positions(&self, us: &[f64]) -> Vec<(f64, f64, f64)> {
        let mut out = Vec::with_capacity(us.len());
        let (mut x, mut y, mut a) = (self.x0, self.y0, 0.0);
        for &b in us {
            // sub-intervals of at most 0.5 m
            let m = ((b - a) / 0.5).ceil().max(1.0) as usize;
            let h = (b - a) / m as f64;
            for q in 0..m {
                let lo = a + q as f64 * h;
                let mid = lo + 0.5 * h;
                for (t, w) in GL {
                    let th = self.theta(mid + 0.5 * h * t);
                    x += 0.5 * h * w * th.cos();
                    y += 0.5 * h * w * th.sin();
                }
            }
            a = b;
            out.push((x, y, self.theta(b)));
        }
        out
    }

    fn end_jac(&self) -> EndJac {
        let l = self.len;
        let m = (l / 0.5).ceil().max(1.0) as usize;
        let h = l / m as f64;
        let (mut x, mut y) = (self.x0, self.y0);
        let mut dp = [[0.0; 2]; 3];
        for q in 0..m {
            let mid = (q as f64 + 0.5) * h;
            for (t, w) in GL {
                let u = mid + 0.5 * h * t;
                let th = self.theta(u);
                let (sn, cs) = th.sin_cos();
                let wt = 0.5 * h * w;
                x += wt * cs;
                y += wt * sn;
                // d(position)/d(param) = integral of the normal times d(theta)/d(param)
                let g = [
                    u - 0.5 * u * u / l,
                    0.5 * u * u / l,
                    -0.5 * (self.k1 - self.k0) * u * u / (l * l),
                ];
                for (d, gk) in dp.iter_mut().zip(g) {
                    d[0] += wt * (-sn) * gk;
                    d[1] += wt * cs * gk;
                }
            }
        }
        let th = self.theta(l);
        dp[2][0] += th.cos();
        dp[2][1] += th.sin();
        EndJac {
            x,
            y,
            th,
            dp,
            dth: [0.5 * l, 0.5 * l, 0.5 * (self.k0 + self.k1)],
        }
    }
}

/// Solves the clothoid from `start` that ends on pose `j` (position and heading), and
/// measures its distance to the samples `i+1 .. j-1`.
fn solve(poses: &[Target], i: usize, j: usize, start: (f64, f64, f64)) -> PieceFit {
    let q = &poses[j];
    let (tq, nq) = ([q.th.cos(), q.th.sin()], [-q.th.sin(), q.th.cos()]);
    let chord = (q.x - start.0).hypot(q.y - start.1);
    let len0 = (q.s - poses[i].s).max(chord).max(MIN_PIECE * 0.5);
    // First guess: the file's curvatures at both ends; then a small-angle guess from the
    // end pose in the start frame (better next to smoothed joints).
    let dth = q.th - start.2;
    let (sn, cs) = start.2.sin_cos();
    let ylat = -(q.x - start.0) * sn + (q.y - start.1) * cs;
    let a = 2.0 * dth / len0;
    let b = 6.0 * ylat / (len0 * len0);
    let guesses = [(poses[i].k, q.k), (b - a, 2.0 * a - b)];
    let mut last = (0.0, 0.0, len0);
    let mut found = None;
    for (g0, g1) in guesses {
        let r = newton(start, q, tq, nq, g0, g1, len0);
        last = (r.0, r.1, r.2);
        if r.3 {
            found = Some((r.0, r.1, r.2));
            break;
        }
    }
    let Some((k0, k1, len)) = found else {
        // Not solved: keep a usable piece (its end error is reported).
        let (k0, k1, len) = last;
        return PieceFit {
            k0: if k0.is_finite() { k0 } else { 0.0 },
            k1: if k1.is_finite() { k1 } else { 0.0 },
            length: if len.is_finite() && len > 0.0 {
                len
            } else {
                chord.max(MIN_PIECE)
            },
            max_dev: f64::INFINITY,
            converged: false,
        };
    };
    let mut max_dev: f64 = 0.0;
    if j > i + 1 {
        let span = q.s - poses[i].s;
        let us: Vec<f64> = (i + 1..j)
            .map(|m| (poses[m].s - poses[i].s) / span * len)
            .collect();
        let c = Clothoid::from_start(start, k0, k1, len);
        for (m, (x, y, th)) in (i + 1..j).zip(c.positions(&us)) {
            let p = &poses[m];
            let d = -(p.x - x) * th.sin() + (p.y - y) * th.cos();
            max_dev = max_dev.max(d.abs());
        }
    }
    PieceFit {
        k0,
        k1,
        length: len,
        max_dev,
        converged: true,
    }
}

/// Newton on `(k0, k1, length)` for the clothoid from `start` ending on pose `q` (position
/// along and across `q`'s tangent `tq` / normal `nq`, and heading). Returns the last iterate
/// and whether it converged.
fn newton(
    start: (f64, f64, f64),
    q: &Target,
    tq: [f64; 2],
    nq: [f64; 2],
    mut k0: f64,
    mut k1: f64,
    mut len: f64,
) -> (f64, f64, f64, bool) {
    for _ in 0..30 {
        let c = Clothoid::from_start(start, k0, k1, len);
        let e = c.end_jac();
        let (dx, dy) = (e.x - q.x, e.y - q.y);
        let r = [
            dx * tq[0] + dy * tq[1],
            dx * nq[0] + dy * nq[1],
            e.th - q.th,
        ];
        if r[0].abs() < 1e-10 && r[1].abs() < 1e-10 && r[2].abs() < 1e-12 {
            return (k0, k1, len, true);
        }
        let mut jm = [[0.0; 3]; 3];
        for p in 0..3 {
            jm[0][p] = e.dp[p][0] * tq[0] + e.dp[p][1] * tq[1];
            jm[1][p] = e.dp[p][0] * nq[0] + e.dp[p][1] * nq[1];
            jm[2][p] = e.dth[p];
        }
        let Some(d) = solve3(jm, r) else {
            break;
        };
        k0 -= d[0];
        k1 -= d[1];
        // Keep the length positive: shrink instead of crossing zero.
        len = if len - d[2] > 0.1 * len {
            len - d[2]
        } else {
            0.5 * len
        };
        if !(k0.is_finite() && k1.is_finite() && len.is_finite()) || k0.abs().max(k1.abs()) > 1e3 {
            break;
        }
    }
    (k0, k1, len, false)
}

/// Solves a 3x3 linear system by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if a[p][c].abs() < 1e-300 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = a[r][c] / a[c][c];
            for k in c..3 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        let mut v = b[c];
        for k in c + 1..3 {
            v -= a[c][k] * x[k];
        }
        x[c] = v / a[c][c];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_cancels_step_and_kink() {
        let (h, d, phi) = (3.0, 0.1, 0.02);
        let (vb, db) = offset(0.0, false, h, d, phi);
        let (va, da) = offset(0.0, true, h, d, phi);
        assert!((va - vb + d).abs() < 1e-15);
        assert!((da - db + phi).abs() < 1e-15);
        for u in [h, h + 1.0] {
            assert_eq!(offset(u, true, h, d, phi), (0.0, 0.0));
            assert_eq!(offset(-u, false, h, d, phi), (0.0, 0.0));
        }
    }

    #[test]
    fn solve3_solves() {
        let a = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = solve3(a, [3.0, 5.0, 5.0]).unwrap();
        for (v, w) in x.iter().zip([1.0, 1.0, 1.0]) {
            assert!((v - w).abs() < 1e-12);
        }
    }
}
