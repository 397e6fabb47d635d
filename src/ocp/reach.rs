//! The part of the plane a vehicle on a road can reach, and obstacles cut down to it.
//!
//! Every body point of a plan lies near the reference line, between a little behind its start
//! and a little past its end, so no part of an obstacle outside an axis-aligned box around
//! that stretch of the line can touch a body. Cutting each polygon to such a box before it is
//! densified, projected or drawn makes memory and time depend on the road and on the part of
//! the obstacle within reach, never on how far the polygon extends: a triangle with a vertex
//! 1e7 m away is a few hundred metres of outline once cut.

use crate::road::Road;
use crate::vehicle::Vehicle;

/// Farthest an obstacle vertex may lie from the box the vehicle can reach, m. No place on
/// Earth is this far (2.5 times its circumference) from a road in any map frame; a vertex
/// beyond is a unit or coordinate-frame mistake, and refusing it keeps every product of two
/// coordinates far from overflow.
pub const MAX_OBSTACLE_DISTANCE: f64 = 1e8;

/// How far beyond the widest road edge the corridor keeps an obstacle, m: only the obstacle's
/// extent between the edges sets a bound, the rest only has to stay beyond them.
pub(crate) const CORRIDOR_CLEARANCE: f64 = 10.0;

/// Reference-line samples a box is fitted to, at most (a longer stretch gets coarser samples
/// and a wider pad).
const MAX_BOX_SAMPLES: usize = 100_000;

/// An axis-aligned box, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    /// The box around the reference line over `[s_lo, s_hi]` (beyond the road's ends, its
    /// tangent lines), widened by `pad` on every side.
    pub(crate) fn around_line(road: &Road, s_lo: f64, s_hi: f64, pad: f64) -> Rect {
        let len = (s_hi - s_lo).max(0.0);
        let m = (len.ceil() as usize).clamp(1, MAX_BOX_SAMPLES);
        let step = len / m as f64;
        let mut r = Rect {
            x0: f64::INFINITY,
            y0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y1: f64::NEG_INFINITY,
        };
        for j in 0..=m {
            let f = road.frame(s_lo + j as f64 * step);
            r.x0 = r.x0.min(f.x);
            r.y0 = r.y0.min(f.y);
            r.x1 = r.x1.max(f.x);
            r.y1 = r.y1.max(f.y);
        }
        // Between two samples the line stays within one step of either.
        let pad = pad + step;
        Rect {
            x0: r.x0 - pad,
            y0: r.y0 - pad,
            x1: r.x1 + pad,
            y1: r.y1 + pad,
        }
    }

    /// The box a vehicle on `road` can reach anywhere along it: the stretch of the line the
    /// corridor of a plan over the whole road covers, widened by the widest edge and the
    /// vehicle's length (a body of a plan that leaves the road is still measured against every
    /// obstacle it can touch).
    pub(crate) fn road_reach(road: &Road, vehicle: &Vehicle) -> Rect {
        let (left, right) = road.widths.max();
        let pad = left.max(right) + vehicle.overall_length() + CORRIDOR_CLEARANCE;
        let (behind, ahead) = super::corridor::reach_along(vehicle);
        Rect::around_line(road, -behind, road.length() + ahead, pad)
    }

    /// The box around `points` (empty, with infinite bounds, for no points).
    pub(crate) fn around_points(points: &[[f64; 2]]) -> Rect {
        points.iter().fold(
            Rect {
                x0: f64::INFINITY,
                y0: f64::INFINITY,
                x1: f64::NEG_INFINITY,
                y1: f64::NEG_INFINITY,
            },
            |r, p| Rect {
                x0: r.x0.min(p[0]),
                y0: r.y0.min(p[1]),
                x1: r.x1.max(p[0]),
                y1: r.y1.max(p[1]),
            },
        )
    }

    fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.x0 && p[0] <= self.x1 && p[1] >= self.y0 && p[1] <= self.y1
    }

    /// Distance from `p` to the box, 0 inside.
    pub(crate) fn distance(&self, p: [f64; 2]) -> f64 {
        let dx = (self.x0 - p[0]).max(p[0] - self.x1).max(0.0);
        let dy = (self.y0 - p[1]).max(p[1] - self.y1).max(0.0);
        dx.hypot(dy)
    }

    /// The box's centre.
    pub(crate) fn centre(&self) -> [f64; 2] {
        [0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1)]
    }
}

/// The part of `polygon` inside the box (Sutherland-Hodgman against its four sides): the
/// polygon itself when it lies inside, an empty list when no part of it with an area does.
/// Where the polygon leaves the box and comes back, the cut follows the box side, a seam of no
/// width far from any body.
pub(crate) fn clip(polygon: &[[f64; 2]], b: &Rect) -> Vec<[f64; 2]> {
    if polygon.iter().all(|p| b.contains(*p)) {
        return polygon.to_vec();
    }
    let mut out = polygon.to_vec();
    // (axis, bound, keep the side above the bound)
    for (axis, bound, above) in [
        (0, b.x0, true),
        (0, b.x1, false),
        (1, b.y0, true),
        (1, b.y1, false),
    ] {
        let inside = |p: [f64; 2]| {
            if above {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let input = std::mem::take(&mut out);
        for k in 0..input.len() {
            let (p, q) = (input[k], input[(k + 1) % input.len()]);
            match (inside(p), inside(q)) {
                (true, true) => out.push(q),
                (true, false) => out.push(crossing(p, q, axis, bound)),
                (false, true) => {
                    out.push(crossing(p, q, axis, bound));
                    out.push(q);
                }
                (false, false) => {}
            }
        }
    }
    out.dedup();
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    if out.len() < 3 {
        out.clear();
    }
    out
}

/// Where the segment `p q` (one end on each side) crosses `p[axis] = bound`. Halved
/// differences and a convex combination stay finite for any finite ends (`q - p` of two
/// coordinates near +-1e308 does not).
fn crossing(p: [f64; 2], q: [f64; 2], axis: usize, bound: f64) -> [f64; 2] {
    let t = ((0.5 * bound - 0.5 * p[axis]) / (0.5 * q[axis] - 0.5 * p[axis])).clamp(0.0, 1.0);
    let mut x = [p[0] * (1.0 - t) + q[0] * t, p[1] * (1.0 - t) + q[1] * t];
    x[axis] = bound;
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Rect {
        Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 1.0,
            y1: 1.0,
        }
    }

    fn area(p: &[[f64; 2]]) -> f64 {
        let n = p.len();
        0.5 * (0..n)
            .map(|k| p[k][0] * p[(k + 1) % n][1] - p[(k + 1) % n][0] * p[k][1])
            .sum::<f64>()
            .abs()
    }

    #[test]
    fn a_polygon_inside_is_kept_as_it_is() {
        let tri = vec![[0.1, 0.1], [0.9, 0.2], [0.5, 0.8]];
        assert_eq!(clip(&tri, &unit_box()), tri);
    }

    #[test]
    fn a_polygon_outside_vanishes() {
        assert!(clip(&[[2.0, 2.0], [3.0, 2.0], [2.0, 3.0]], &unit_box()).is_empty());
    }

    /// A triangle reaching 1e300 m and 1e308 m away is cut to the box, finite, with the
    /// area it covers inside it.
    #[test]
    fn huge_polygons_are_cut_to_a_finite_outline() {
        for far in [1e7, 1e150, 1e300, 1.7e308] {
            let cut = clip(
                &[[0.5, -far], [far, 0.5], [0.5, far], [-far, 0.5]],
                &unit_box(),
            );
            assert!(
                cut.iter().flatten().all(|x| x.is_finite()),
                "{far}: {cut:?}"
            );
            assert!((area(&cut) - 1.0).abs() < 1e-9, "{far}: {cut:?}");
        }
        let cut = clip(&[[0.5, 0.5], [1e300, 0.5], [0.5, 1e300]], &unit_box());
        assert!((area(&cut) - 0.25).abs() < 1e-12, "{cut:?}");
    }

    #[test]
    fn distance_to_the_box() {
        let b = unit_box();
        assert_eq!(b.distance([0.5, 0.5]), 0.0);
        assert_eq!(b.distance([4.0, 5.0]), 5.0);
        assert_eq!(b.distance([-1e300, 0.5]), 1e300);
    }
}
