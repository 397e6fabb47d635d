//! Smooth centre lines through polylines: map sources that give a lane as vertices
//! (CommonRoad lanelets) are interpolated by a natural cubic spline in chord length and
//! sampled densely with heading and curvature, which the clothoid fit ([`super::fit`])
//! needs.

use super::wrap_angle;

/// A point `[x, y]`.
pub type Point = [f64; 2];

/// A natural cubic spline through points, parameterised by the cumulative chord length.
#[derive(Debug, Clone)]
pub struct Spline {
    /// Parameter (cumulative chord length) at each point.
    t: Vec<f64>,
    x: Coefficients,
    y: Coefficients,
}

/// One coordinate: values and second derivatives at the knots.
#[derive(Debug, Clone)]
struct Coefficients {
    v: Vec<f64>,
    m: Vec<f64>,
}

/// Position, first and second derivative with respect to the parameter.
#[derive(Debug, Clone, Copy)]
pub struct SplinePoint {
    /// Position.
    pub p: Point,
    /// First derivative.
    pub d1: Point,
    /// Second derivative.
    pub d2: Point,
}

impl SplinePoint {
    /// Heading of the tangent, rad.
    pub fn heading(&self) -> f64 {
        self.d1[1].atan2(self.d1[0])
    }

    /// Signed curvature, 1/m.
    pub fn curvature(&self) -> f64 {
        let v = self.d1[0].hypot(self.d1[1]);
        (self.d1[0] * self.d2[1] - self.d1[1] * self.d2[0]) / (v * v * v)
    }

    /// Speed `|d1|`.
    pub fn speed(&self) -> f64 {
        self.d1[0].hypot(self.d1[1])
    }
}

impl Spline {
    /// The spline through `points` (at least two, consecutive points distinct).
    pub fn new(points: &[Point]) -> Spline {
        let mut t = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                let q = points[i - 1];
                acc += (p[0] - q[0]).hypot(p[1] - q[1]);
            }
            t.push(acc);
        }
        let xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
        Spline {
            x: Coefficients::natural(&t, xs),
            y: Coefficients::natural(&t, ys),
            t,
        }
    }

    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.t.len() - 1
    }

    /// Parameter range of interval `i`.
    pub fn interval(&self, i: usize) -> (f64, f64) {
        (self.t[i], self.t[i + 1])
    }

    /// The spline at parameter `u` on interval `i`.
    pub fn at(&self, i: usize, u: f64) -> SplinePoint {
        let h = self.t[i + 1] - self.t[i];
        let w = u - self.t[i];
        let (x, dx, ddx) = self.x.eval(i, h, w);
        let (y, dy, ddy) = self.y.eval(i, h, w);
        SplinePoint {
            p: [x, y],
            d1: [dx, dy],
            d2: [ddx, ddy],
        }
    }

    /// Arc length of interval `i` between parameters `a` and `b` (Gauss-Legendre, 5 points).
    pub fn arc(&self, i: usize, a: f64, b: f64) -> f64 {
        const G: [(f64, f64); 5] = [
            (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
            (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
            (0.0, 0.568_888_888_888_888_9),
            (0.538_469_310_105_683, 0.478_628_670_499_366_5),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ];
        let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
        G.iter()
            .map(|&(x, w)| w * self.at(i, m + r * x).speed())
            .sum::<f64>()
            * r
    }
}

impl Coefficients {
    /// Second derivatives of the natural spline (zero at both ends) by the tridiagonal
    /// (Thomas) algorithm.
    fn natural(t: &[f64], v: Vec<f64>) -> Coefficients {
        let n = v.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut upper = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                diag[j] = 2.0 * (h0 + h1);
                upper[j] = h1;
                rhs[j] = 6.0 * ((v[i + 1] - v[i]) / h1 - (v[i] - v[i - 1]) / h0);
            }
            // Forward sweep; the sub-diagonal entry of row j is h0 of row j = upper[j - 1].
            for j in 1..k {
                let f = upper[j - 1] / diag[j - 1];
                diag[j] -= f * upper[j - 1];
                rhs[j] -= f * rhs[j - 1];
            }
            for j in (0..k).rev() {
                let next = if j + 1 < k { m[j + 2] } else { 0.0 };
                m[j + 1] = (rhs[j] - upper[j] * next) / diag[j];
            }
        }
        Coefficients { v, m }
    }

    /// Value, first and second derivative at offset `w` into interval `i` of length `h`.
    fn eval(&self, i: usize, h: f64, w: f64) -> (f64, f64, f64) {
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let c = 0.5 * m0;
        let d = (m1 - m0) / (6.0 * h);
        let b = (self.v[i + 1] - self.v[i]) / h - h * (2.0 * m0 + m1) / 6.0;
        (
            self.v[i] + w * (b + w * (c + w * d)),
            b + w * (2.0 * c + 3.0 * d * w),
            2.0 * c + 6.0 * d * w,
        )
    }
}

/// Points of `points` kept so that consecutive kept points are at least `min_spacing`
/// apart; the first and last are always kept. Returns their indices.
pub fn thin(points: &[Point], min_spacing: f64) -> Vec<usize> {
    let mut keep: Vec<usize> = vec![0];
    let n = points.len();
    for i in 1..n {
        let last = points[*keep.last().unwrap_or(&0)];
        let d = (points[i][0] - last[0]).hypot(points[i][1] - last[1]);
        if d >= min_spacing {
            keep.push(i);
        } else if i == n - 1 {
            if keep.len() > 1 {
                keep.pop();
            }
            if d > 0.0 || keep.len() > 1 {
                keep.push(i);
            }
        }
    }
    keep
}

/// Distance from `p` along the unit direction `dir` to the nearest crossing of `line`
/// (extended by `extend` metres along its end segments), or `None` when the ray misses it.
pub fn ray_distance(p: Point, dir: Point, line: &[Point], extend: f64) -> Option<f64> {
    let n = line.len();
    if n < 2 {
        return None;
    }
    let unit = |a: Point, b: Point| {
        let l = (b[0] - a[0]).hypot(b[1] - a[1]).max(1e-12);
        [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
    };
    let u0 = unit(line[1], line[0]);
    let u1 = unit(line[n - 2], line[n - 1]);
    let head = [line[0][0] + extend * u0[0], line[0][1] + extend * u0[1]];
    let tail = [
        line[n - 1][0] + extend * u1[0],
        line[n - 1][1] + extend * u1[1],
    ];
    let pts = std::iter::once(head)
        .chain(line.iter().copied())
        .chain(std::iter::once(tail));
    let v: Vec<Point> = pts.collect();
    let mut best: Option<f64> = None;
    for w in v.windows(2) {
        let (a, b) = (w[0], w[1]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let den = dir[0] * e[1] - dir[1] * e[0];
        if den.abs() < 1e-12 {
            continue;
        }
        let r = [a[0] - p[0], a[1] - p[1]];
        let lambda = (r[0] * e[1] - r[1] * e[0]) / den;
        let mu = (r[0] * dir[1] - r[1] * dir[0]) / den;
        if lambda >= -1e-9 && (-1e-12..=1.0 + 1e-12).contains(&mu) {
            let l = lambda.max(0.0);
            if best.is_none_or(|b| l < b) {
                best = Some(l);
            }
        }
    }
    best
}

/// Distance from `p` to the nearest point of `line`.
pub fn distance_to(p: Point, line: &[Point]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let e = [b[0] - a[0], b[1] - a[1]];
            let l2 = e[0] * e[0] + e[1] * e[1];
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - t * e[0]).hypot(p[1] - a[1] - t * e[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// `a` unwrapped to lie within pi of `reference`.
pub fn unwrap_near(a: f64, reference: f64) -> f64 {
    reference + wrap_angle(a - reference)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_through_points_on_a_circle_has_its_curvature() {
        let r = 20.0;
        let pts: Vec<Point> = (0..=40)
            .map(|j| {
                let a = j as f64 * 0.05;
                [r * a.sin(), r * (1.0 - a.cos())]
            })
            .collect();
        let sp = Spline::new(&pts);
        // away from the natural ends, the curvature is the circle's
        for i in 10..30 {
            let (a, b) = sp.interval(i);
            let q = sp.at(i, 0.5 * (a + b));
            assert!((q.curvature() - 1.0 / r).abs() < 1e-4, "{}", q.curvature());
            let d = (q.p[0].hypot(q.p[1] - r) - r).abs();
            assert!(d < 1e-5, "{d}");
        }
        // it interpolates the points
        for (i, p) in pts.iter().enumerate().take(40) {
            let q = sp.at(i, sp.interval(i).0);
            assert!((q.p[0] - p[0]).abs() < 1e-12 && (q.p[1] - p[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn ray_hits_the_nearest_crossing_and_the_extension() {
        let line = [[0.0, 2.0], [10.0, 2.0], [10.0, 5.0]];
        assert_eq!(ray_distance([5.0, 0.0], [0.0, 1.0], &line, 5.0), Some(2.0));
        // beyond the start: on the extension
        let d = ray_distance([-2.0, 0.0], [0.0, 1.0], &line, 5.0).unwrap();
        assert!((d - 2.0).abs() < 1e-12);
        assert_eq!(ray_distance([-9.0, 0.0], [0.0, 1.0], &line, 5.0), None);
        assert!((distance_to([5.0, 0.0], &line) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn thinning_keeps_ends_and_spacing() {
        let pts: Vec<Point> = (0..=100).map(|j| [j as f64 * 0.01, 0.0]).collect();
        let k = thin(&pts, 0.3);
        assert_eq!(k, vec![0, 30, 60, 100]);
    }
}
