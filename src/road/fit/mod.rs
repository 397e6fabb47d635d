//! The one clothoid fit every map source uses: a centre line given as samples (position,
//! heading, curvature and the widths of the drivable area, every <= 0.25 m) becomes the
//! planner's [`Road`], a chain of clothoid pieces with s-dependent widths. OpenDRIVE routes
//! (lane centres) and CommonRoad routes (the midpoints of lanelet bounds) both come here.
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
//! tangent) and heading. On a centre line whose curvature is linear between samples this gives
//! back the samples' curvatures; elsewhere it is the clothoid through both poses.
//!
//! Neighbouring pieces are merged greedily while one clothoid through the end poses passes
//! within [`FitOptions::tolerance`] (1 mm) of every sample in between, up to
//! [`FitOptions::max_piece`], but never across a joint of the source's records
//! ([`CentreLine::joints`]), where the curvature or its slope may jump; every piece end is a
//! curvature joint for the model integrator, so fewer pieces plan faster.
//!
//! # Kinks and steps
//!
//! Where the source's records do not join, the centre line can step sideways (7.5 cm where
//! the two-lane roundabout's lane width changes from 3.65 to 3.5 m between roads) or kink (up
//! to 0.07 rad where a tapering lane starts, 0.02 rad at the piecewise-linear `<border>`
//! records of Kopplerstrasse). A clothoid cannot follow either, so the samples are first moved
//! sideways along their normals by a smooth offset `delta(s)` that cancels each step and kink
//! locally, half on each side of it: `delta` jumps by minus the step and its slope by minus
//! the kink, and is zero beyond a half-length `h` chosen so that the added curvature stays
//! small (about 0.005 1/m for a step, 0.02 1/m for a kink; `h` between 0.5 and 15 m). The road
//! edges do not move: the widths are corrected by `delta` (left `- delta`, right `+ delta`).
//! Each smoothed joint is listed in [`FittedRoad::smoothed`], and
//! [`FittedRoad::max_offset`] says how far the reference line lies from the source's centre
//! line.
//!
//! # Inner widths
//!
//! The road-aligned frame needs `|kappa| * w < 1` for the width `w` on the inside of a curve
//! (the edge there must not reach the centre of curvature). A centre line through a tight
//! corner with a wide drivable area (`edges = "road"` on Town07's R 4.5 m corner) can break
//! that, so the inner width is clipped to `FitOptions::inner_limit / |kappa|` (0.9 / |kappa|);
//! every clipped stretch is listed in [`FittedRoad::clipped`].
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
//! [`FittedRoad::ramped`].

mod piece;
mod smooth;
mod widths;

use super::{Frame, ReferenceLine, Road, Segment, Widths};
use crate::error::{short, Error, Result};

/// One sample of a centre line to fit, in the direction of travel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreSample {
    /// Arc length along the centre line from its start (non-decreasing), m.
    pub s: f64,
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Heading (unwrapped: continuous along the line), rad.
    pub heading: f64,
    /// Curvature (positive turning left), 1/m.
    pub curvature: f64,
    /// Distance to the left edge of the drivable area, m.
    pub left_width: f64,
    /// Distance to the right edge, m.
    pub right_width: f64,
}

/// A place where the source's records change (a road, lane section, geometry or width record
/// starts): the curvature or its slope may jump there, and the two sides may step or kink.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreJoint {
    /// Index of the first sample evaluated with the records after the joint. When the two
    /// sides meet (`gap` 0) they share this sample, which carries the values from before the
    /// joint, and `heading_jump` says how the heading changes there. Otherwise the sample
    /// before it ends the records before the joint, and the two are joined by a straight step
    /// of length `gap`.
    pub index: usize,
    /// Distance between the two sides, m.
    pub gap: f64,
    /// Heading after minus heading before, rad.
    pub heading_jump: f64,
}

/// A centre line as a map source hands it to the fit.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CentreLine {
    /// The samples, in the direction of travel.
    pub samples: Vec<CentreSample>,
    /// Joints of the source's records, in order (may be empty).
    pub joints: Vec<CentreJoint>,
}

impl CentreLine {
    /// Arc length of the last sample.
    pub fn length(&self) -> f64 {
        self.samples.last().map_or(0.0, |p| p.s)
    }
}

/// Options of [`fit_road`].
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

impl FitOptions {
    /// Errors unless every option is finite and in range.
    pub fn validate(&self) -> Result<()> {
        let valid = self.tolerance.is_finite()
            && self.tolerance > 0.0
            && self.max_piece.is_finite()
            && self.max_piece > 0.0
            && self.inner_limit > 0.0
            && self.inner_limit < 1.0
            && self.max_width_slope.is_finite()
            && self.max_width_slope > 0.0;
        if valid {
            Ok(())
        } else {
            Err(Error::invalid(
                "route",
                format!(
                    "bad fit options {self:?} (tolerance and max_piece > 0, inner_limit in (0, 1))"
                ),
            ))
        }
    }
}

/// A joint where the centre line stepped or kinked and was smoothed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smoothed {
    /// Arc length of the joint along the fitted reference line, m.
    pub s: f64,
    /// Sideways step of the centre line there (positive: to the left), m.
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

/// A stretch where a width was narrowed.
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

/// The road fitted to a centre line, with what the fit did.
#[derive(Debug, Clone)]
pub struct FittedRoad {
    /// The road (reference line = fitted centre line; widths from the samples).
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
    /// Largest distance between the reference line and the source's centre line, m (the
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

/// Fits the planner road to a centre line. Errors when the line has fewer than two distinct
/// samples or non-finite values.
pub fn fit_road(line: &CentreLine, opts: &FitOptions) -> Result<FittedRoad> {
    opts.validate()?;
    let raw = raw_samples(line)?;
    let defects = smooth::defects(line, &raw);
    let (targets, mut stations) = smooth::smoothed(line, &raw, &defects);
    let keep = pose_targets(&targets, line.length())?;
    let poses: Vec<Target> = keep.iter().map(|&m| targets[m].clone()).collect();
    assign_stations(&mut stations, &keep);
    let next_break = next_breaks(line, &stations, poses.len());
    let chain = chain(&poses, &next_break, opts);
    let reference = ReferenceLine::from_segments(chain.segments);
    let station_s: Vec<f64> = stations
        .iter()
        .enumerate()
        .map(|(m, st)| chain.line_s[st.target] + (targets[m].s - poses[st.target].s).max(0.0))
        .collect();
    // Distance from the line to every sample at its station: to the smoothed sample (the fit
    // error) and sideways to the source's centre line (the offset).
    let mut max_fit = chain.max_dev;
    let mut max_offset: f64 = 0.0;
    for (m, &s) in station_s.iter().enumerate() {
        let f = reference.frame(s);
        let t = &targets[m];
        max_fit = max_fit.max((f.x - t.x).hypot(f.y - t.y));
        max_offset = max_offset.max(lateral(&f, raw[m].x, raw[m].y).abs());
    }
    let tables = width_tables(&reference, &stations, &station_s, opts);
    let smoothed = defects
        .iter()
        .map(|d| Smoothed {
            s: station_s[d.first_after.min(raw.len() - 1)],
            step: d.step,
            kink: d.kink,
            half_length: d.h,
        })
        .collect();
    Ok(FittedRoad {
        pieces: reference.segments().len(),
        stations: tables.s.len(),
        road: Road::new(
            reference,
            Widths::Table {
                s: tables.s,
                left: tables.left,
                right: tables.right,
            },
        ),
        max_end_position_error: chain.max_end_position,
        max_end_heading_error: chain.max_end_heading,
        max_fit_error: max_fit,
        max_offset,
        smoothed,
        clipped: tables.clipped,
        ramped: tables.ramped,
    })
}

/// The samples, checked for length and finite values.
fn raw_samples(line: &CentreLine) -> Result<Vec<Raw>> {
    let n = line.samples.len();
    if n < 2 || line.length() <= 1e-3 {
        return Err(Error::invalid(
            "route",
            format!(
                "the route is too short to plan on ({} samples, {} m)",
                n,
                short(line.length())
            ),
        ));
    }
    line.samples
        .iter()
        .enumerate()
        .map(|(i, p)| {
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
                    format!("sample {i} (s {} m) has a non-finite value", short(p.s)),
                ));
            }
            Ok(Raw {
                s: p.s,
                x: p.x,
                y: p.y,
                th: p.heading,
                k: p.curvature,
                lw: p.left_width.max(0.0),
                rw: p.right_width.max(0.0),
            })
        })
        .collect()
}

/// Indices of the pose targets: samples closer than [`MIN_PIECE`] to the previous kept one
/// are dropped (the last sample is always kept, replacing the one before it); their widths
/// stay as stations.
fn pose_targets(targets: &[Target], length: f64) -> Result<Vec<usize>> {
    let n = targets.len();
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
            format!("the route is too short to plan on ({length:.4} m)"),
        ));
    }
    Ok(keep)
}

/// Points each station at the pose target at or before it.
fn assign_stations(stations: &mut [Station], keep: &[usize]) {
    let mut t = 0;
    for (m, st) in stations.iter_mut().enumerate() {
        while t + 1 < keep.len() && keep[t + 1] <= m {
            t += 1;
        }
        st.target = t;
    }
}

/// For each pose target, the first target after it where a piece must end (a joint of the
/// source's records, where the curvature or its slope may jump, so that merging never blends
/// two records' curvatures), or the last target.
fn next_breaks(line: &CentreLine, stations: &[Station], n_poses: usize) -> Vec<usize> {
    let n = stations.len();
    let mut breaks = vec![false; n_poses];
    for j in &line.joints {
        for m in [j.index.saturating_sub(usize::from(j.gap > 0.0)), j.index] {
            if m < n {
                breaks[stations[m].target] = true;
            }
        }
    }
    let mut next_break = vec![n_poses - 1; n_poses];
    for m in (0..n_poses.saturating_sub(1)).rev() {
        next_break[m] = if breaks[m + 1] {
            m + 1
        } else {
            next_break[m + 1]
        };
    }
    next_break
}

/// The chained pieces and where the pose targets lie along them.
struct Chain {
    segments: Vec<Segment>,
    /// Arc length of each pose target along the chain.
    line_s: Vec<f64>,
    max_end_position: f64,
    max_end_heading: f64,
    /// Largest distance of a pose target inside a piece from it.
    max_dev: f64,
}

/// The chained clothoid fit: from the first pose, the longest piece that covers the next
/// targets within the tolerance, then on from its end.
fn chain(poses: &[Target], next_break: &[usize], opts: &FitOptions) -> Chain {
    let mut out = Chain {
        segments: Vec::new(),
        line_s: vec![0.0; poses.len()],
        max_end_position: 0.0,
        max_end_heading: 0.0,
        max_dev: 0.0,
    };
    let mut start = (poses[0].x, poses[0].y, poses[0].th);
    let mut s_line = 0.0;
    let mut i = 0;
    while i + 1 < poses.len() {
        let (j, fit) = piece::longest_piece(poses, i, next_break[i], start, opts);
        let seg = Segment::new(s_line, fit.length, start, fit.k0, fit.k1);
        // Positions of the covered samples along the piece, proportional to their arc length.
        let span = poses[j].s - poses[i].s;
        for m in i + 1..=j {
            let u = if span > 0.0 {
                (poses[m].s - poses[i].s) / span * fit.length
            } else {
                fit.length
            };
            out.line_s[m] = s_line + u;
        }
        let end = seg.end();
        out.max_end_position = out
            .max_end_position
            .max((end.x - poses[j].x).hypot(end.y - poses[j].y));
        out.max_end_heading = out.max_end_heading.max((end.theta - poses[j].th).abs());
        out.max_dev = out.max_dev.max(fit.max_dev);
        start = (end.x, end.y, end.theta);
        s_line += fit.length;
        out.segments.push(seg);
        i = j;
    }
    out
}

/// The width tables and what was narrowed.
struct Tables {
    s: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    clipped: Vec<Clipped>,
    ramped: Vec<Clipped>,
}

/// Width stations along the fitted line: inner widths clipped, steps made ramps, stations
/// thinned.
fn width_tables(
    line: &ReferenceLine,
    stations: &[Station],
    station_s: &[f64],
    opts: &FitOptions,
) -> Tables {
    let n = stations.len();
    let mut st_s = Vec::with_capacity(n);
    let mut st_l = Vec::with_capacity(n);
    let mut st_r = Vec::with_capacity(n);
    let mut clipped: Vec<Clipped> = Vec::new();
    for (st, &s) in stations.iter().zip(station_s) {
        let s = st_s.last().map_or(s, |&l: &f64| s.max(l));
        let kappas = [line.kappa(s - 1e-9), line.kappa(s + 1e-9)];
        let k_left = kappas.into_iter().fold(0.0, f64::max);
        let k_right = kappas.into_iter().fold(0.0, |a: f64, k| a.max(-k));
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
        ramped.extend(widths::limit_slope(&st_s, w, opts.max_width_slope, side));
    }
    ramped.sort_by(|a, b| a.s_start.total_cmp(&b.s_start));
    let (s, left, right) = widths::thin(&st_s, &st_l, &st_r, opts.tolerance);
    Tables {
        s,
        left,
        right,
        clipped,
        ramped,
    }
}

/// Signed lateral offset of `(x, y)` from a frame.
fn lateral(f: &Frame, x: f64, y: f64) -> f64 {
    let n = f.normal();
    (x - f.x) * n[0] + (y - f.y) * n[1]
}

/// Shortest distance between pose targets kept for the fit, m: shorter pieces would need
/// huge curvatures to absorb any sideways residual.
const MIN_PIECE: f64 = 0.01;

/// A sample as the fit uses it.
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

/// A (smoothed) sample pose the chain aims at.
#[derive(Debug, Clone)]
struct Target {
    x: f64,
    y: f64,
    th: f64,
    /// Arc length along the smoothed samples.
    s: f64,
    /// Speed of the offset curve relative to the source's arc length.
    speed: f64,
    /// Curvature of the source's centre line there (an initial guess for the fit).
    k: f64,
}

/// The widths at a sample and the pose target at or before it.
#[derive(Debug, Clone, Copy)]
struct Station {
    target: usize,
    lw: f64,
    rw: f64,
}
