//! Road geometry: a reference line of line / arc / clothoid pieces, the road edges around it,
//! and the local projection of points onto it.
//!
//! Everything downstream (model, constraints, metrics) sees a road only through [`Road`]:
//! `frame(s)`, `project_local`, `left_width(s)` / `right_width(s)` and the list of curvature
//! joints. OpenDRIVE and CommonRoad routes (fitted by [`fit`]) and s-dependent widths enter
//! through the same type.

pub mod fit;
pub mod polyline;
mod road_frame;
mod segment;
pub mod source;
mod widths;

pub use road_frame::{RoadFrame, RoadState};
pub use segment::Segment;
pub use widths::Widths;

use std::f64::consts::PI;

/// A point on the reference line with its tangent direction and curvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Cartesian position.
    pub x: f64,
    /// Cartesian position.
    pub y: f64,
    /// Heading of the tangent, rad.
    pub theta: f64,
    /// Signed curvature, positive turning left.
    pub kappa: f64,
}

impl Frame {
    /// Unit left normal.
    pub fn normal(&self) -> [f64; 2] {
        [-self.theta.sin(), self.theta.cos()]
    }

    /// Unit tangent.
    pub fn tangent(&self) -> [f64; 2] {
        [self.theta.cos(), self.theta.sin()]
    }

    /// The point at lateral offset `e` (positive left).
    pub fn offset(&self, e: f64) -> [f64; 2] {
        let n = self.normal();
        [self.x + e * n[0], self.y + e * n[1]]
    }
}

/// A segment description, as written in a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentSpec {
    /// A straight line.
    Line {
        /// Arc length, m.
        length: f64,
    },
    /// A circular arc of constant curvature.
    Arc {
        /// Arc length, m.
        length: f64,
        /// Signed curvature, 1/m.
        curvature: f64,
    },
    /// A clothoid whose curvature varies linearly from start to end.
    Clothoid {
        /// Arc length, m.
        length: f64,
        /// Curvature at the start.
        curvature_start: f64,
        /// Curvature at the end.
        curvature_end: f64,
    },
}

impl SegmentSpec {
    /// Arc length.
    pub fn length(&self) -> f64 {
        match *self {
            SegmentSpec::Line { length }
            | SegmentSpec::Arc { length, .. }
            | SegmentSpec::Clothoid { length, .. } => length,
        }
    }

    /// Curvature at the start and at the end.
    pub fn curvatures(&self) -> (f64, f64) {
        match *self {
            SegmentSpec::Line { .. } => (0.0, 0.0),
            SegmentSpec::Arc { curvature, .. } => (curvature, curvature),
            SegmentSpec::Clothoid {
                curvature_start,
                curvature_end,
                ..
            } => (curvature_start, curvature_end),
        }
    }
}

/// The result of projecting a point onto the reference line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the foot point.
    pub s: f64,
    /// Signed lateral offset, positive left.
    pub e: f64,
    /// Frame at the foot point.
    pub frame: Frame,
    /// Unit tangent at the foot point, `(cos, sin)` of `frame.theta` (the unit left normal
    /// is `(-tangent[1], tangent[0])`), kept so that users need not recompute it.
    pub tangent: [f64; 2],
}

/// A chain of segments, continuous in position and heading, extended by straight tangent
/// lines beyond both ends.
#[derive(Debug, Clone)]
pub struct ReferenceLine {
    segments: Vec<Segment>,
    length: f64,
    start: Frame,
    end: Frame,
    /// `(sin, cos)` of the start's and the end's headings: every local search reads them
    /// (the compiler hoisted their computation out of its loop, into every projection).
    start_trig: (f64, f64),
    end_trig: (f64, f64),
}

impl ReferenceLine {
    /// Chains the given segments from a start pose. Segments must have positive finite length
    /// (callers validate; see `scenario`).
    pub fn new(start: (f64, f64), heading: f64, specs: &[SegmentSpec]) -> ReferenceLine {
        let mut segments = Vec::with_capacity(specs.len());
        let mut pose = (start.0, start.1, heading);
        let mut s0 = 0.0;
        for spec in specs {
            let (k0, k1) = spec.curvatures();
            let seg = Segment::new(s0, spec.length(), pose, k0, k1);
            let end = seg.end();
            pose = (end.x, end.y, end.theta);
            s0 += spec.length();
            segments.push(seg);
        }
        Self::from_segments(segments)
    }

    /// Builds a line from already placed segments (e.g. fitted to OpenDRIVE lane centres).
    /// Their `s0` must be consecutive.
    pub fn from_segments(segments: Vec<Segment>) -> ReferenceLine {
        assert!(!segments.is_empty(), "a reference line needs a segment");
        let first = &segments[0];
        let start = first.frame_at(0.0);
        let last = segments.last().expect("non-empty");
        let end = last.end();
        let length = last.s0 + last.length - first.s0;
        ReferenceLine {
            segments,
            length,
            start_trig: start.theta.sin_cos(),
            end_trig: end.theta.sin_cos(),
            start,
            end,
        }
    }

    /// Total arc length.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The pieces.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Where the last curved piece ends; `None` on a line without curves.
    pub fn last_curve_end(&self) -> Option<f64> {
        self.segments
            .iter()
            .filter(|g| g.is_curved())
            .map(Segment::s_end)
            .reduce(f64::max)
    }

    /// Index of the segment holding `s` (clamped to the first / last one).
    pub fn segment_index(&self, s: f64) -> usize {
        match self
            .segments
            .binary_search_by(|seg| seg.s0.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => i - 1,
        }
    }

    /// The first arc length strictly greater than `s` where the curvature may jump: a
    /// segment joint, or an end of the line where the tangent extensions begin;
    /// `f64::INFINITY` past the end. Integrators split their steps there.
    pub fn next_joint(&self, s: f64) -> f64 {
        if s < 0.0 {
            return 0.0;
        }
        if s >= self.length {
            return f64::INFINITY;
        }
        let seg = &self.segments[self.segment_index(s)];
        let end = seg.s0 + seg.length;
        if end > s {
            end
        } else {
            self.length
        }
    }

    /// Curvature at `s` (zero on the extensions).
    pub fn kappa(&self, s: f64) -> f64 {
        if s < 0.0 || s > self.length {
            return 0.0;
        }
        let seg = &self.segments[self.segment_index(s)];
        seg.kappa(s - seg.s0)
    }

    /// The curvature along the piece that contains `inside`, as a function of `s`:
    /// integrators evaluate a sub-interval that lies within one piece at its ends too, where
    /// `kappa(s)` would give the neighbour's value. Found once for all the sub-steps of a
    /// piece.
    pub fn piece_curvature(&self, inside: f64) -> PieceCurvature<'_> {
        PieceCurvature(
            (0.0..=self.length)
                .contains(&inside)
                .then(|| &self.segments[self.segment_index(inside)]),
        )
    }

    /// Frame at arc length `s`, on the tangent extensions outside `[0, length]`.
    pub fn frame(&self, s: f64) -> Frame {
        if s < 0.0 {
            let f = self.start;
            return Frame {
                x: f.x + s * f.theta.cos(),
                y: f.y + s * f.theta.sin(),
                theta: f.theta,
                kappa: 0.0,
            };
        }
        if s > self.length {
            let f = self.end;
            let u = s - self.length;
            return Frame {
                x: f.x + u * f.theta.cos(),
                y: f.y + u * f.theta.sin(),
                theta: f.theta,
                kappa: 0.0,
            };
        }
        let seg = &self.segments[self.segment_index(s)];
        seg.frame_at(s - seg.s0)
    }

    /// The frame at `s` and its unit tangent `(cos, sin)` of its heading (the unit left normal
    /// is `(-tangent[1], tangent[0])`): on lines and on arcs of radius up to 10 km without
    /// the sines and cosines that [`ReferenceLine::frame`] and [`Frame::tangent`] would
    /// compute apart, for iterations that need both at every step.
    pub fn frame_tangent(&self, s: f64) -> (Frame, [f64; 2]) {
        if (0.0..=self.length).contains(&s) {
            let seg = &self.segments[self.segment_index(s)];
            let u = s - seg.s0;
            if !seg.is_curved() {
                return seg.line_frame(u);
            }
            // About the centre c: p(u) - c = (sin, -cos)(theta(u)) / k; its coordinates are
            // exact to round-off times the radius.
            if let Some(c) = seg.near_centre() {
                let k = seg.k0;
                let theta = seg.theta(u);
                let (sn, cs) = theta.sin_cos();
                let frame = Frame {
                    x: c[0] + sn / k,
                    y: c[1] - cs / k,
                    theta,
                    kappa: k,
                };
                return (frame, [cs, sn]);
            }
        }
        let f = self.frame(s);
        let (sn, cs) = f.theta.sin_cos();
        (f, [cs, sn])
    }

    /// Local projection: the foot point nearest to `hint` where the segment from the reference
    /// line to `p` is normal to it, `g(s) = (p - c(s)) . t(s) = 0`. On lines, arcs and the
    /// tangent extensions the foot point of a piece is found in closed form (the arc's one
    /// nearest to the hint's angle); on clothoids by Newton's method, whose derivative of `g`
    /// is `-(1 - e kappa)`. A foot point outside its piece moves the search to the neighbouring
    /// piece, so the search walks along the line from the hint and never jumps to another pass
    /// of a self-overlapping line. Returns `None` when no foot point is found within
    /// `max_travel` of the hint or the point lies beyond the centre of curvature
    /// (`1 - e kappa <= 0`).
    pub fn project_local(&self, p: [f64; 2], hint: f64, max_travel: f64) -> Option<Projection> {
        let found = self.find_foot(p, hint, max_travel)?;
        found.settled.or_else(|| self.foot(found.piece, found.s, p))
    }

    /// The station and offset of [`ReferenceLine::project_local`]'s foot point, without its
    /// frame: on an arc from the distance to the centre, one square root instead of the
    /// frame's four sines and cosines. The offset agrees with `project_local`'s to round-off
    /// times the radius (arcs of radius up to 10 km; beyond, and on clothoids, it is that
    /// projection's), for tests that only compare offsets with bounds.
    pub fn station_offset(&self, p: [f64; 2], hint: f64, max_travel: f64) -> Option<(f64, f64)> {
        let found = self.find_foot(p, hint, max_travel)?;
        if let Some(pr) = found.settled {
            return Some((pr.s, pr.e));
        }
        if let Piece::Segment(i) = found.piece {
            let seg = &self.segments[i];
            if let Some([cx, cy]) = seg.near_centre() {
                // p - c = (1 - e k) (sin, -cos)(theta) / k about the centre c.
                let k = seg.k0;
                let d = (k * (p[0] - cx)).hypot(k * (p[1] - cy));
                return (d > 0.0).then_some((found.s, (1.0 - d) / k));
            }
        }
        self.foot(found.piece, found.s, p).map(|pr| (pr.s, pr.e))
    }

    /// The search of [`ReferenceLine::project_local`]: the piece holding the foot point, its
    /// station, and the projection when the search computed it on the way.
    fn find_foot(&self, p: [f64; 2], hint: f64, max_travel: f64) -> Option<FootSearch> {
        let mut s = hint;
        let mut piece = self.piece_of(s);
        let mut came_from = None;
        for _ in 0..64 {
            let (lo, hi) = self.piece_range(piece);
            // The foot point's station, and its projection when the search already has it:
            // Newton on a clothoid ends with the frame there computed (a clothoid's position is
            // a quadrature, the largest cost of projecting onto fitted map routes).
            let (sf, settled) = match piece {
                Piece::Start => Some((line_foot(&self.start, self.start_trig, 0.0, p), None)),
                Piece::End => Some((line_foot(&self.end, self.end_trig, self.length, p), None)),
                Piece::Segment(i) => {
                    let seg = &self.segments[i];
                    if !seg.is_curved() {
                        let (sn, cs) = seg.start_sin_cos();
                        Some((seg.s0 + (p[0] - seg.x0) * cs + (p[1] - seg.y0) * sn, None))
                    } else if seg.k0 == seg.k1 {
                        arc_foot(seg, s, p).map(|sf| (sf, None))
                    } else {
                        clothoid_foot(seg, s, p)
                    }
                }
            }?;
            if (sf - hint).abs() > max_travel {
                return None;
            }
            // A foot point on this piece (a hair beyond its ends counts: the pieces join with
            // the same tangent) ends the search; else it moves to the neighbour it points at.
            let tol = 1e-9;
            let inside = sf >= lo - tol && sf <= hi + tol;
            let next = if inside {
                None
            } else if sf < lo {
                self.piece_before(piece)
            } else {
                self.piece_after(piece)
            };
            // Two neighbours that each put the foot point on the other's side leave it at
            // their joint (round-off at a joint with one tangent).
            let sf = if !inside && next.is_some() && next == came_from {
                if sf < lo {
                    lo
                } else {
                    hi
                }
            } else {
                sf
            };
            if inside || (next.is_some() && next == came_from) {
                return Some(FootSearch {
                    piece,
                    s: sf,
                    settled: settled.filter(|pr| pr.s == sf),
                });
            }
            let next = next?;
            s = if sf < lo { lo } else { hi };
            // Leaving a curve, the foot point passes its end; a point beyond the centre of
            // curvature there would have its foot jump across the centre (a trailer folded
            // over the centre of a tight turn): outside the road's frame.
            if let Piece::Segment(i) = piece {
                if self.segments[i].is_curved() {
                    let f = self.frame_on(piece, s);
                    let (sn, cs) = f.theta.sin_cos();
                    let e = -(p[0] - f.x) * sn + (p[1] - f.y) * cs;
                    if 1.0 - e * f.kappa <= 0.0 {
                        return None;
                    }
                }
            }
            came_from = Some(piece);
            piece = next;
        }
        None
    }

    /// The piece of the line (a segment or an extension) holding `s`.
    fn piece_of(&self, s: f64) -> Piece {
        if s < 0.0 {
            Piece::Start
        } else if s > self.length {
            Piece::End
        } else {
            Piece::Segment(self.segment_index(s))
        }
    }

    fn piece_range(&self, piece: Piece) -> (f64, f64) {
        match piece {
            Piece::Start => (f64::NEG_INFINITY, 0.0),
            Piece::End => (self.length, f64::INFINITY),
            Piece::Segment(i) => {
                let seg = &self.segments[i];
                (seg.s0, seg.s0 + seg.length)
            }
        }
    }

    fn piece_before(&self, piece: Piece) -> Option<Piece> {
        match piece {
            Piece::Start => None,
            Piece::Segment(0) => Some(Piece::Start),
            Piece::Segment(i) => Some(Piece::Segment(i - 1)),
            Piece::End => Some(Piece::Segment(self.segments.len() - 1)),
        }
    }

    fn piece_after(&self, piece: Piece) -> Option<Piece> {
        match piece {
            Piece::Start => Some(Piece::Segment(0)),
            Piece::Segment(i) if i + 1 < self.segments.len() => Some(Piece::Segment(i + 1)),
            Piece::Segment(_) => Some(Piece::End),
            Piece::End => None,
        }
    }

    /// The frame at `s` on `piece` (its formula continued a hair beyond its ends).
    /// The projection of `p` at the foot point `sf` on `piece`; `None` beyond the centre of
    /// curvature.
    #[inline]
    fn foot(&self, piece: Piece, sf: f64, p: [f64; 2]) -> Option<Projection> {
        let seg = match piece {
            Piece::Segment(i) => Some(&self.segments[i]),
            _ => None,
        };
        // On a line the frame follows from the segment's cached heading: sines and cosines
        // recomputed here were an eighth of the cost of evaluating an iterate. (A frame on an
        // arc from its centre saved 2 % more but changed the last bits of the offsets, and
        // paper-obstacles j3 is sensitive to those: it lost its convergence.)
        let (frame, tangent, e) = match seg {
            Some(seg) if !seg.is_curved() => {
                let (f, t) = seg.line_frame(sf - seg.s0);
                let e = -(p[0] - f.x) * t[1] + (p[1] - f.y) * t[0];
                (f, t, e)
            }
            _ => {
                let f = self.frame_on(piece, sf);
                let (sn, cs) = f.theta.sin_cos();
                let e = -(p[0] - f.x) * sn + (p[1] - f.y) * cs;
                (f, [cs, sn], e)
            }
        };
        (1.0 - e * frame.kappa > 0.0).then_some(Projection {
            s: sf,
            e,
            frame,
            tangent,
        })
    }

    fn frame_on(&self, piece: Piece, s: f64) -> Frame {
        match piece {
            Piece::Start | Piece::End => {
                let (f, (sn, cs), s_ref) = if piece == Piece::Start {
                    (self.start, self.start_trig, 0.0)
                } else {
                    (self.end, self.end_trig, self.length)
                };
                let u = s - s_ref;
                Frame {
                    x: f.x + u * cs,
                    y: f.y + u * sn,
                    theta: f.theta,
                    kappa: 0.0,
                }
            }
            Piece::Segment(i) => {
                let seg = &self.segments[i];
                seg.frame_at(s - seg.s0)
            }
        }
    }

    /// Global projection: the foot point with the smallest |e| among local projections started
    /// from hints every few metres. Used only where no hint exists (obstacle polygons).
    pub fn project_global(&self, p: [f64; 2]) -> Option<Projection> {
        let step = 2.0;
        let n = (self.length / step).ceil() as usize;
        let mut best: Option<Projection> = None;
        for j in 0..=n + 20 {
            let hint = -20.0 + j as f64 * step;
            if let Some(pr) = self.project_local(p, hint, 3.0) {
                let better = best.is_none_or(|b| pr.e.abs() < b.e.abs() - 1e-9);
                if better {
                    best = Some(pr);
                }
            }
        }
        best
    }

    /// Total turning (sum of |dtheta|) over the line, rad; used to describe roads.
    pub fn total_turning(&self) -> f64 {
        self.segments
            .iter()
            .map(|seg| 0.5 * (seg.k0.abs() + seg.k1.abs()) * seg.length)
            .sum::<f64>()
    }

    /// Largest |curvature| on the line.
    pub fn max_abs_kappa(&self) -> f64 {
        self.segments
            .iter()
            .map(|seg| seg.k0.abs().max(seg.k1.abs()))
            .fold(0.0, f64::max)
    }
}

/// A road: reference line plus left / right edges.
#[derive(Debug, Clone)]
pub struct Road {
    /// The reference line the vehicle is planned against.
    pub line: ReferenceLine,
    /// Distance from the reference line to the road edges.
    pub widths: Widths,
}

impl Road {
    /// A road from a reference line and widths.
    pub fn new(line: ReferenceLine, widths: Widths) -> Road {
        Road { line, widths }
    }

    /// Frame at `s`.
    pub fn frame(&self, s: f64) -> Frame {
        self.line.frame(s)
    }

    /// Frame at `s` with its unit tangent (see [`ReferenceLine::frame_tangent`]).
    pub fn frame_tangent(&self, s: f64) -> (Frame, [f64; 2]) {
        self.line.frame_tangent(s)
    }

    /// Length of the reference line.
    pub fn length(&self) -> f64 {
        self.line.length()
    }

    /// Distance from the reference line to the left edge at `s`.
    pub fn left_width(&self, s: f64) -> f64 {
        self.widths.left(s)
    }

    /// Distance from the reference line to the right edge at `s`.
    pub fn right_width(&self, s: f64) -> f64 {
        self.widths.right(s)
    }

    /// Sampled left and right edge polylines over `[s_a, s_b]`, for figures and geometric
    /// checks.
    pub fn edges(&self, s_a: f64, s_b: f64, step: f64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let n = ((s_b - s_a) / step).ceil().max(1.0) as usize;
        let mut left = Vec::with_capacity(n + 1);
        let mut right = Vec::with_capacity(n + 1);
        for j in 0..=n {
            let s = s_a + (s_b - s_a) * j as f64 / n as f64;
            let f = self.frame(s);
            left.push(f.offset(self.left_width(s)));
            right.push(f.offset(-self.right_width(s)));
        }
        (left, right)
    }
}

/// The curvature along one piece of a reference line ([`ReferenceLine::piece_curvature`]):
/// a segment's, or zero on a tangent extension.
#[derive(Debug, Clone, Copy)]
pub struct PieceCurvature<'a>(Option<&'a Segment>);

impl PieceCurvature<'_> {
    /// The curvature at arc length `s` (the piece's formula continued beyond its ends).
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        self.0.map_or(0.0, |seg| seg.kappa(s - seg.s0))
    }
}

/// A piece of a reference line: one of its segments or one of the tangent extensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Piece {
    Start,
    Segment(usize),
    End,
}

/// Where a local search found the foot point: its piece and station, and its projection when
/// the search already computed it there (a clothoid's Newton iteration ends with it).
struct FootSearch {
    piece: Piece,
    s: f64,
    settled: Option<Projection>,
}

/// The arc length of the foot point of `p` on the straight line through `f` (at arc length
/// `s_ref`) along its heading, whose sine and cosine are `(sn, cs)`.
#[inline]
fn line_foot(f: &Frame, (sn, cs): (f64, f64), s_ref: f64, p: [f64; 2]) -> f64 {
    s_ref + (p[0] - f.x) * cs + (p[1] - f.y) * sn
}

/// The arc length of the foot point of `p` on the circle of arc `seg`, the one whose heading
/// is nearest the heading at `s`; `None` when that stationary point of the distance is the
/// far side of the circle (the point lies beyond the centre as seen from `s`).
#[inline]
fn arc_foot(seg: &Segment, s: f64, p: [f64; 2]) -> Option<f64> {
    let k = seg.k0;
    // p(u) - c = (sin, -cos)(theta(u)) / k about the centre c.
    let [cx, cy] = seg.arc_centre();
    let (vx, vy) = (k * (p[0] - cx), k * (p[1] - cy));
    if vx == 0.0 && vy == 0.0 {
        return None;
    }
    let theta_p = vx.atan2(-vy);
    let theta_s = seg.theta(s - seg.s0);
    let delta = wrap_angle(theta_p - theta_s);
    if delta.abs() > 0.5 * PI {
        return None;
    }
    Some(s + delta / k)
}

/// Newton's method for the foot point of `p` on a clothoid, from `s`: exact to round-off, or
/// `None` when the point lies beyond the centre of curvature or the iteration does not settle.
/// With the foot point's station, its projection when the iteration settled on it (the
/// frame there was the last one computed; what [`ReferenceLine::foot`] would compute again).
fn clothoid_foot(seg: &Segment, s: f64, p: [f64; 2]) -> Option<(f64, Option<Projection>)> {
    let mut s = s;
    for _ in 0..40 {
        let f = seg.frame_at(s - seg.s0);
        let (sn, cs) = f.theta.sin_cos();
        let (dx, dy) = (p[0] - f.x, p[1] - f.y);
        let g = dx * cs + dy * sn;
        let e = -dx * sn + dy * cs;
        let d = 1.0 - e * f.kappa;
        if g.abs() < 1e-12 {
            let pr = Projection {
                s,
                e,
                frame: f,
                tangent: [cs, sn],
            };
            return (d > 0.0).then_some((s, Some(pr)));
        }
        // Where 1 - e kappa is small the Newton step is unreliable: move along the tangent.
        let step = (if d > 0.2 { g / d } else { g }).clamp(-2.0, 2.0);
        s += step;
        if step.abs() < 1e-13 {
            return Some((s, None));
        }
        // Leaving the piece: the caller continues on the neighbour from its end.
        let u = s - seg.s0;
        if u < -1.0 || u > seg.length + 1.0 {
            return Some((s, None));
        }
    }
    None
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let mut x = (a + PI).rem_euclid(2.0 * PI) - PI;
    if x <= -PI {
        x += 2.0 * PI;
    }
    x
}
