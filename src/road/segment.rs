//! One piece of a reference line: a clothoid whose curvature varies linearly with arc length.
//!
//! Lines (`k0 = k1 = 0`) and arcs (`k0 = k1`) are the special cases and are evaluated in closed
//! form; a true clothoid is integrated with Gauss-Legendre quadrature from the nearest cached
//! knot, which keeps every evaluation short (< 1 m of arc) and accurate to round-off.

use super::Frame;

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1].
const GL_NODES: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_WEIGHTS: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// Spacing of the cached knots along a clothoid, metres. Short enough that the heading change
/// over one knot interval stays small on any drivable curve, so one 8-point rule is exact to
/// round-off.
const KNOT_SPACING: f64 = 1.0;

/// A reference-line piece with curvature `k0 + (k1 - k0) u / length` at local arc length `u`.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Arc length of the segment start along the whole reference line.
    pub s0: f64,
    /// Arc length of the segment, > 0.
    pub length: f64,
    /// Start pose.
    pub x0: f64,
    /// Start pose.
    pub y0: f64,
    /// Start heading, rad.
    pub theta0: f64,
    /// Curvature at the start.
    pub k0: f64,
    /// Curvature at the end.
    pub k1: f64,
    /// Poses at `u = j * KNOT_SPACING` (clothoids only).
    knots: Vec<(f64, f64)>,
    /// `(sin, cos)` of `theta0`: every projection onto a line or arc needs them.
    trig0: (f64, f64),
}

impl Segment {
    /// Whether the piece bends (an arc or a clothoid, not a straight line).
    pub fn is_curved(&self) -> bool {
        self.k0 != 0.0 || self.k1 != 0.0
    }

    /// Arc length of the segment end along the whole reference line.
    pub fn s_end(&self) -> f64 {
        self.s0 + self.length
    }

    /// A segment starting at the given pose. `length` must be positive and finite.
    pub fn new(s0: f64, length: f64, start: (f64, f64, f64), k0: f64, k1: f64) -> Segment {
        let mut seg = Segment {
            s0,
            length,
            x0: start.0,
            y0: start.1,
            theta0: start.2,
            k0,
            k1,
            knots: Vec::new(),
            trig0: start.2.sin_cos(),
        };
        if seg.is_clothoid() {
            let n = (length / KNOT_SPACING).ceil() as usize;
            let mut knots = Vec::with_capacity(n + 1);
            let (mut x, mut y) = (seg.x0, seg.y0);
            knots.push((x, y));
            for j in 0..n {
                let a = j as f64 * KNOT_SPACING;
                let b = ((j + 1) as f64 * KNOT_SPACING).min(length);
                let (dx, dy) = seg.integrate(a, b);
                x += dx;
                y += dy;
                knots.push((x, y));
            }
            seg.knots = knots;
        }
        seg
    }

    fn is_clothoid(&self) -> bool {
        self.k0 != self.k1
    }

    /// Rate of change of curvature, 1/m^2.
    pub fn sharpness(&self) -> f64 {
        (self.k1 - self.k0) / self.length
    }

    /// `(sin, cos)` of the start heading.
    pub fn start_sin_cos(&self) -> (f64, f64) {
        self.trig0
    }

    /// Frame and unit tangent `(cos, sin)` at local arc length `u` of a straight segment
    /// (`k0 = k1 = 0`), from the cached start heading: no trigonometry.
    pub fn line_frame(&self, u: f64) -> (Frame, [f64; 2]) {
        let (sn, cs) = self.trig0;
        let frame = Frame {
            x: self.x0 + u * cs,
            y: self.y0 + u * sn,
            theta: self.theta0,
            kappa: 0.0,
        };
        (frame, [cs, sn])
    }

    /// Centre of curvature of an arc (`k0 == k1 != 0`): the start point plus the unit normal
    /// over the curvature.
    pub fn arc_centre(&self) -> [f64; 2] {
        let (sn0, cs0) = self.trig0;
        [self.x0 - sn0 / self.k0, self.y0 + cs0 / self.k0]
    }

    /// The centre of curvature of an arc of radius up to 10 km (`k0 == k1`, `|k0| >= 1e-4`),
    /// about which positions on it are exact to round-off times the radius; `None` for
    /// other segments.
    pub fn near_centre(&self) -> Option<[f64; 2]> {
        (self.k0 == self.k1 && self.k0.abs() >= 1e-4).then(|| self.arc_centre())
    }

    /// Heading at local arc length `u`.
    pub fn theta(&self, u: f64) -> f64 {
        self.theta0 + self.k0 * u + 0.5 * self.sharpness() * u * u
    }

    /// Curvature at local arc length `u`.
    pub fn kappa(&self, u: f64) -> f64 {
        self.k0 + self.sharpness() * u
    }

    /// Integral of the unit tangent over `[a, b]` (local arc lengths), by Gauss-Legendre.
    ///
    /// The heading at the nodes is the mid-point heading turned by a small angle `delta`
    /// (at most [`SMALL_TURN`] over a knot interval on any road a vehicle drives): one
    /// `sin_cos` and a series per node instead of one `sin_cos` per node, which was half the
    /// time of planning and checking on fitted (all-clothoid) map routes.
    fn integrate(&self, a: f64, b: f64) -> (f64, f64) {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        // delta(t) = theta(mid + half t) - theta(mid) = d1 t + d2 t^2 on t in [-1, 1].
        let d1 = self.kappa(mid) * half;
        let d2 = 0.5 * self.sharpness() * half * half;
        let (mut sx, mut sy) = (0.0, 0.0);
        if d1.abs() + d2.abs() <= SMALL_TURN {
            let (sm, cm) = self.theta(mid).sin_cos();
            for (t, w) in GL_NODES.iter().zip(GL_WEIGHTS.iter()) {
                let (sd, cd) = small_sin_cos(d1 * t + d2 * t * t);
                sx += w * (cm * cd - sm * sd);
                sy += w * (sm * cd + cm * sd);
            }
        } else {
            for (t, w) in GL_NODES.iter().zip(GL_WEIGHTS.iter()) {
                let (s, c) = self.theta(mid + half * t).sin_cos();
                sx += w * c;
                sy += w * s;
            }
        }
        (sx * half, sy * half)
    }

    /// Frame at local arc length `u` (not clamped: lines and arcs extend naturally).
    pub fn frame_at(&self, u: f64) -> Frame {
        let theta = self.theta(u);
        let kappa = self.kappa(u);
        let (x, y) = if self.is_clothoid() {
            let j = ((u / KNOT_SPACING).floor().max(0.0) as usize).min(self.knots.len() - 1);
            let a = j as f64 * KNOT_SPACING;
            let (dx, dy) = self.integrate(a, u);
            (self.knots[j].0 + dx, self.knots[j].1 + dy)
        } else {
            // A chord of length u*sinc(dtheta/2) in the direction of the mean heading: exact for
            // arcs and stable as the curvature goes to zero.
            if self.k0 == 0.0 {
                let (sn0, cs0) = self.trig0;
                (self.x0 + u * cs0, self.y0 + u * sn0)
            } else {
                let dth = self.k0 * u;
                let chord = u * sinc(0.5 * dth);
                let dir = self.theta0 + 0.5 * dth;
                (self.x0 + chord * dir.cos(), self.y0 + chord * dir.sin())
            }
        };
        Frame { x, y, theta, kappa }
    }

    /// Pose at the end of the segment.
    pub fn end(&self) -> Frame {
        self.frame_at(self.length)
    }
}

/// Largest turn over half a knot interval for which [`small_sin_cos`] is used, rad.
const SMALL_TURN: f64 = 0.25;

/// `(sin x, cos x)` for `|x| <= SMALL_TURN` by their Taylor series to `x^11` and `x^12`:
/// the first term left out is below `0.25^13 / 13! = 2.4e-18`.
fn small_sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let s = x
        * (1.0
            - x2 / 6.0
                * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (1.0 - x2 / 110.0)))));
    let c = 1.0
        - x2 / 2.0
            * (1.0
                - x2 / 12.0
                    * (1.0
                        - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0 * (1.0 - x2 / 132.0)))));
    (s, c)
}

/// sin(x)/x, accurate near zero.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}
