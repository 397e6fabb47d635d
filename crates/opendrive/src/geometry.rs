//! Plan-view geometry records and their evaluation.
//!
//! All kinds are evaluated in the network's local (origin-shifted) frame:
//!
//! * `line` and `arc`: closed form (the arc uses a `sinc` form that stays
//!   exact for tiny curvatures).
//! * `spiral` (clothoid, curvature linear in s, any start curvature): the
//!   heading is a quadratic in s and the position is integrated with 10-point
//!   Gauss-Legendre quadrature over sub-intervals along which the heading
//!   turns by at most 0.25 rad; the start points of the sub-intervals are
//!   cached, so an evaluation integrates over one sub-interval only. The error
//!   is far below 1e-9 m.
//! * `poly3` (local `v(u) = a + b u + c u^2 + d u^3`, `u` the local x axis)
//!   and `paramPoly3` (`pRange` `arcLength` or `normalized`): a table of arc
//!   length against the curve parameter is integrated (Gauss-Legendre over
//!   sub-intervals), and an arc length is mapped to the parameter by a
//!   safeguarded Newton iteration on that integral. For `poly3` the end
//!   parameter is the `u` whose arc length equals the record's `length`. For
//!   `paramPoly3` the arc length is scaled so that `s = length` lands on the
//!   parameter's end (`p = length` or `p = 1`), which keeps the record's
//!   intended end point even when `length` and the curve's true arc length
//!   differ slightly.
//!
//! Geometries shorter than [`DEGENERATE_LENGTH`] are treated as a point with
//! the record's heading.

use std::sync::OnceLock;

/// Geometries shorter than this (metres) are treated as a single point.
pub const DEGENERATE_LENGTH: f64 = 1e-6;

/// Upper bound on sub-intervals of any one geometry (keeps absurd input from
/// exhausting memory or time).
const MAX_SUBINTERVALS: usize = 20_000;

/// A cubic polynomial `a + b x + c x^2 + d x^3`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cubic {
    /// Constant term.
    pub a: f64,
    /// Linear term.
    pub b: f64,
    /// Quadratic term.
    pub c: f64,
    /// Cubic term.
    pub d: f64,
}

impl Cubic {
    /// Builds a cubic from its coefficients.
    pub const fn new(a: f64, b: f64, c: f64, d: f64) -> Self {
        Self { a, b, c, d }
    }

    /// Value at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        ((self.d * x + self.c) * x + self.b) * x + self.a
    }

    /// First derivative at `x`.
    pub fn d1(&self, x: f64) -> f64 {
        (3.0 * self.d * x + 2.0 * self.c) * x + self.b
    }

    /// Second derivative at `x`.
    pub fn d2(&self, x: f64) -> f64 {
        6.0 * self.d * x + 2.0 * self.c
    }

    /// Third derivative (constant).
    pub fn d3(&self) -> f64 {
        6.0 * self.d
    }

    /// Value and first two derivatives at `x`.
    pub fn eval3(&self, x: f64) -> [f64; 3] {
        [self.eval(x), self.d1(x), self.d2(x)]
    }
}

/// Range of the `paramPoly3` parameter p.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PRange {
    /// p runs from 0 to the geometry's length.
    ArcLength,
    /// p runs from 0 to 1.
    Normalized,
}

/// The kind of a plan-view geometry record with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryKind {
    /// Straight line.
    Line,
    /// Circular arc of constant curvature (positive = left turn).
    Arc {
        /// Curvature in 1/m.
        curvature: f64,
    },
    /// Clothoid: curvature changes linearly from `curv_start` to `curv_end`.
    Spiral {
        /// Curvature at the start (1/m).
        curv_start: f64,
        /// Curvature at the end (1/m).
        curv_end: f64,
    },
    /// Cubic polynomial `v(u) = a + b u + c u^2 + d u^3` in the local frame
    /// (u along the start heading, v to the left). Deprecated in OpenDRIVE 1.6.
    Poly3 {
        /// The polynomial v(u).
        v: Cubic,
    },
    /// Parametric cubic curve `(u(p), v(p))` in the local frame.
    ParamPoly3 {
        /// u(p).
        u: Cubic,
        /// v(p).
        v: Cubic,
        /// Range of p.
        p_range: PRange,
    },
}

impl GeometryKind {
    /// The OpenDRIVE tag of this kind (`line`, `arc`, ...).
    pub fn tag(&self) -> &'static str {
        match self {
            GeometryKind::Line => "line",
            GeometryKind::Arc { .. } => "arc",
            GeometryKind::Spiral { .. } => "spiral",
            GeometryKind::Poly3 { .. } => "poly3",
            GeometryKind::ParamPoly3 { .. } => "paramPoly3",
        }
    }
}

/// A pose on the reference line, with curvature and its derivative along s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefPose {
    /// x (local frame, metres).
    pub x: f64,
    /// y (local frame, metres).
    pub y: f64,
    /// Heading (radians, not normalised).
    pub hdg: f64,
    /// Curvature (1/m, positive = turning left).
    pub curvature: f64,
    /// Derivative of the curvature with respect to s (1/m^2).
    pub dcurvature: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Cache {
    None,
    /// Spiral: start point of each sub-interval of length `h`.
    Spiral {
        h: f64,
        nodes: Vec<(f64, f64)>,
    },
    /// poly3 / paramPoly3: parameter and cumulative arc length at each table node.
    Curve {
        u: Cubic,
        v: Cubic,
        table: Vec<(f64, f64)>,
        /// end parameter
        p_end: f64,
        /// arc length multiplier: target integral = s * scale
        scale: f64,
    },
}

/// One `<geometry>` record of a road's plan view.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Start s on the road's reference line.
    pub s: f64,
    /// Start x (local frame, i.e. file x minus the network origin).
    pub x: f64,
    /// Start y (local frame).
    pub y: f64,
    /// Start heading (radians).
    pub hdg: f64,
    /// Arc length of the record (metres).
    pub length: f64,
    /// Kind and parameters.
    pub kind: GeometryKind,
    cache: Cache,
}

/// Gauss-Legendre nodes and weights on [-1, 1].
fn gauss_legendre() -> &'static [(f64, f64)] {
    static GL: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    GL.get_or_init(|| {
        const N: usize = 10;
        let mut out = Vec::with_capacity(N);
        for i in 0..N {
            // Initial guess (Chebyshev-like), then Newton on P_N.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=N {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = N as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            out.push((x, w));
        }
        out
    })
}

/// Integrates `f` over [a, b] with 10-point Gauss-Legendre.
pub(crate) fn gl_integrate(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let mut sum = 0.0;
    for &(x, w) in gauss_legendre() {
        sum += w * f(mid + half * x);
    }
    sum * half
}

/// Integrates the pair (cos θ, sin θ) over [a, b] for θ(u) = h0 + k0 u + c u²/2.
fn gl_clothoid(a: f64, b: f64, h0: f64, k0: f64, c: f64) -> (f64, f64) {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let (mut sx, mut sy) = (0.0, 0.0);
    for &(x, w) in gauss_legendre() {
        let u = mid + half * x;
        let th = h0 + k0 * u + 0.5 * c * u * u;
        let (s, co) = th.sin_cos();
        sx += w * co;
        sy += w * s;
    }
    (sx * half, sy * half)
}

/// `sin(x)/x`, accurate near 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

impl Geometry {
    /// Builds a geometry record (positions in the local frame) and its
    /// evaluation cache. Non-finite or negative lengths are treated as 0.
    pub fn new(s: f64, x: f64, y: f64, hdg: f64, length: f64, kind: GeometryKind) -> Self {
        let length = if length.is_finite() && length > 0.0 {
            length
        } else {
            0.0
        };
        let mut g = Geometry {
            s,
            x,
            y,
            hdg,
            length,
            kind,
            cache: Cache::None,
        };
        g.cache = g.build_cache();
        g
    }

    /// True when the record is shorter than [`DEGENERATE_LENGTH`].
    pub fn is_degenerate(&self) -> bool {
        self.length < DEGENERATE_LENGTH
    }

    /// s at the end of the record.
    pub fn s_end(&self) -> f64 {
        self.s + self.length
    }

    fn build_cache(&self) -> Cache {
        if self.is_degenerate() {
            return Cache::None;
        }
        match &self.kind {
            GeometryKind::Line | GeometryKind::Arc { .. } => Cache::None,
            GeometryKind::Spiral {
                curv_start,
                curv_end,
            } => {
                let l = self.length;
                let kmax = curv_start.abs().max(curv_end.abs());
                let m = ((kmax * l / 0.25).ceil().max((l / 10.0).ceil()).max(1.0) as usize)
                    .min(MAX_SUBINTERVALS);
                let h = l / m as f64;
                let c = (curv_end - curv_start) / l;
                let mut nodes = Vec::with_capacity(m + 1);
                let (mut px, mut py) = (self.x, self.y);
                nodes.push((px, py));
                for i in 0..m {
                    let (dx, dy) =
                        gl_clothoid(i as f64 * h, (i + 1) as f64 * h, self.hdg, *curv_start, c);
                    px += dx;
                    py += dy;
                    nodes.push((px, py));
                }
                Cache::Spiral { h, nodes }
            }
            GeometryKind::Poly3 { v } => {
                let u = Cubic::new(0.0, 1.0, 0.0, 0.0);
                // speed >= 1, so u_end <= length.
                let table = arc_table(&u, v, self.length, self.length);
                let total = table.last().map_or(0.0, |t| t.1);
                let p_end = if total <= self.length {
                    self.length
                } else {
                    invert_arc(&u, v, &table, self.length)
                };
                Cache::Curve {
                    u,
                    v: *v,
                    table,
                    p_end,
                    scale: 1.0,
                }
            }
            GeometryKind::ParamPoly3 { u, v, p_range } => {
                let p_end = match p_range {
                    PRange::ArcLength => self.length,
                    PRange::Normalized => 1.0,
                };
                let table = arc_table(u, v, p_end, self.length);
                let total = table.last().map_or(0.0, |t| t.1);
                let scale = if total > 0.0 && total.is_finite() {
                    total / self.length
                } else {
                    1.0
                };
                Cache::Curve {
                    u: *u,
                    v: *v,
                    table,
                    p_end,
                    scale,
                }
            }
        }
    }

    /// Pose at local arc length `ds` from the record's start, clamped to
    /// `[0, length]`.
    pub fn eval(&self, ds: f64) -> RefPose {
        let ds = if ds.is_nan() {
            0.0
        } else {
            ds.clamp(0.0, self.length)
        };
        if self.is_degenerate() {
            let k = match self.kind {
                GeometryKind::Arc { curvature } => curvature,
                GeometryKind::Spiral { curv_start, .. } => curv_start,
                _ => 0.0,
            };
            return RefPose {
                x: self.x,
                y: self.y,
                hdg: self.hdg,
                curvature: k,
                dcurvature: 0.0,
            };
        }
        match (&self.kind, &self.cache) {
            (GeometryKind::Line, _) => {
                let (s, c) = self.hdg.sin_cos();
                RefPose {
                    x: self.x + c * ds,
                    y: self.y + s * ds,
                    hdg: self.hdg,
                    curvature: 0.0,
                    dcurvature: 0.0,
                }
            }
            (GeometryKind::Arc { curvature }, _) => {
                let k = *curvature;
                let half = 0.5 * k * ds;
                let chord = ds * sinc(half);
                let (s, c) = (self.hdg + half).sin_cos();
                RefPose {
                    x: self.x + chord * c,
                    y: self.y + chord * s,
                    hdg: self.hdg + k * ds,
                    curvature: k,
                    dcurvature: 0.0,
                }
            }
            (
                GeometryKind::Spiral {
                    curv_start,
                    curv_end,
                },
                Cache::Spiral { h, nodes },
            ) => {
                let c = (curv_end - curv_start) / self.length;
                let m = nodes.len().saturating_sub(1).max(1);
                let i = ((ds / h).floor() as usize).min(m - 1);
                let (nx, ny) = nodes.get(i).copied().unwrap_or((self.x, self.y));
                let u0 = i as f64 * h;
                let (dx, dy) = gl_clothoid(u0, ds, self.hdg, *curv_start, c);
                RefPose {
                    x: nx + dx,
                    y: ny + dy,
                    hdg: self.hdg + curv_start * ds + 0.5 * c * ds * ds,
                    curvature: curv_start + c * ds,
                    dcurvature: c,
                }
            }
            (
                _,
                Cache::Curve {
                    u,
                    v,
                    table,
                    p_end,
                    scale,
                },
            ) => {
                let target = ds * scale;
                let p = if ds >= self.length {
                    *p_end
                } else {
                    invert_arc(u, v, table, target).min(*p_end)
                };
                self.curve_pose(u, v, p)
            }
            // Unreachable combinations (cache always matches kind): fall back to a point.
            _ => RefPose {
                x: self.x,
                y: self.y,
                hdg: self.hdg,
                curvature: 0.0,
                dcurvature: 0.0,
            },
        }
    }

    fn curve_pose(&self, u: &Cubic, v: &Cubic, p: f64) -> RefPose {
        let (lu, lv) = (u.eval(p), v.eval(p));
        let (u1, v1) = (u.d1(p), v.d1(p));
        let (u2, v2) = (u.d2(p), v.d2(p));
        let (u3, v3) = (u.d3(), v.d3());
        let (sh, ch) = self.hdg.sin_cos();
        let x = self.x + ch * lu - sh * lv;
        let y = self.y + sh * lu + ch * lv;
        let sp2 = u1 * u1 + v1 * v1;
        let sp = sp2.sqrt();
        if sp < 1e-12 {
            return RefPose {
                x,
                y,
                hdg: self.hdg,
                curvature: 0.0,
                dcurvature: 0.0,
            };
        }
        let cross = u1 * v2 - v1 * u2;
        let k = cross / (sp2 * sp);
        let dk_dp =
            (u1 * v3 - v1 * u3) / (sp2 * sp) - 3.0 * cross * (u1 * u2 + v1 * v2) / (sp2 * sp2 * sp);
        RefPose {
            x,
            y,
            hdg: self.hdg + v1.atan2(u1),
            curvature: k,
            dcurvature: dk_dp / sp,
        }
    }

    /// Pose at the end of the record.
    pub fn end(&self) -> RefPose {
        self.eval(self.length)
    }

    /// Like [`Geometry::eval`], but beyond the end (`ds > length`) the curve
    /// continues along the circle (or line) of its end pose and end
    /// curvature. Used where a road is longer than its plan view.
    pub fn eval_extended(&self, ds: f64) -> RefPose {
        if ds.is_nan() || ds <= self.length {
            return self.eval(ds);
        }
        let e = self.end();
        let d = ds - self.length;
        let half = 0.5 * e.curvature * d;
        let chord = d * sinc(half);
        let (sn, cs) = (e.hdg + half).sin_cos();
        RefPose {
            x: e.x + chord * cs,
            y: e.y + chord * sn,
            hdg: e.hdg + e.curvature * d,
            curvature: e.curvature,
            dcurvature: 0.0,
        }
    }
}

/// Cumulative arc length table of the curve (u(p), v(p)) for p in [0, p_end].
fn arc_table(u: &Cubic, v: &Cubic, p_end: f64, length: f64) -> Vec<(f64, f64)> {
    let n = ((length / 1.0).ceil().max(8.0) as usize).min(MAX_SUBINTERVALS);
    let mut table = Vec::with_capacity(n + 1);
    let mut acc = 0.0;
    table.push((0.0, 0.0));
    for i in 0..n {
        let a = p_end * i as f64 / n as f64;
        let b = p_end * (i + 1) as f64 / n as f64;
        acc += gl_integrate(a, b, |p| speed(u, v, p));
        table.push((b, acc));
    }
    table
}

fn speed(u: &Cubic, v: &Cubic, p: f64) -> f64 {
    let (a, b) = (u.d1(p), v.d1(p));
    (a * a + b * b).sqrt()
}

/// Parameter p at which the arc length from 0 equals `target`.
fn invert_arc(u: &Cubic, v: &Cubic, table: &[(f64, f64)], target: f64) -> f64 {
    let n = table.len();
    if n < 2 {
        return 0.0;
    }
    if target <= 0.0 {
        return 0.0;
    }
    // First node whose arc length is >= target.
    let j = table.partition_point(|&(_, s)| s < target);
    if j >= n {
        return table[n - 1].0;
    }
    if j == 0 {
        return table[0].0;
    }
    let (p0, s0) = table[j - 1];
    let (p1, s1) = table[j];
    let (mut lo, mut hi) = (p0, p1);
    let mut p = if s1 > s0 {
        p0 + (target - s0) / (s1 - s0) * (p1 - p0)
    } else {
        p0
    };
    for _ in 0..60 {
        let f = s0 + gl_integrate(p0, p, |q| speed(u, v, q)) - target;
        if f.abs() < 1e-13 {
            break;
        }
        if f > 0.0 {
            hi = p;
        } else {
            lo = p;
        }
        let sp = speed(u, v, p);
        let mut next = if sp > 1e-12 { p - f / sp } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - p).abs() < 1e-15 {
            p = next;
            break;
        }
        p = next;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        // degree 19 is exact for 10 points
        let v = gl_integrate(0.0, 2.0, |x| x.powi(19));
        assert!((v - 2f64.powi(20) / 20.0).abs() < 1e-6);
        let w: f64 = gauss_legendre().iter().map(|p| p.1).sum();
        assert!((w - 2.0).abs() < 1e-14);
    }

    #[test]
    fn arc_quarter_circle() {
        let g = Geometry::new(
            0.0,
            0.0,
            0.0,
            0.0,
            std::f64::consts::FRAC_PI_2 * 10.0,
            GeometryKind::Arc { curvature: 0.1 },
        );
        let e = g.end();
        assert!((e.x - 10.0).abs() < 1e-12 && (e.y - 10.0).abs() < 1e-12);
    }
}
