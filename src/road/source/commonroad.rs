//! CommonRoad routes as planner roads: the centre vertices of a lanelet route (midpoints of
//! the bounds' vertices, `tractrix-commonroad`) become the same [`crate::road::Road`] as every other
//! source.
//!
//! 1. **Vertices.** The route's centre vertices, a vertex shared by two lanelets once,
//!    thinned to at least [`MIN_VERTEX_SPACING`] apart (the Starnberg file has lanelets of
//!    50 vertices over 0.5 m; the loading bay 2 vertices over 1.1 km).
//! 2. **Centre line.** A natural cubic spline in chord length through them (continuous in
//!    heading and curvature across lanelet joints, where the polyline kinks), sampled every
//!    <= [`SAMPLE_STEP`] with heading and curvature.
//! 3. **Widths.** At each sample, the distance along the normal to the left and right bounds
//!    of its lanelet: its own bounds (`edges = "lane"`) or the outer bounds over adjacent
//!    lanelets of both directions (`"road"`), the bounds extended along their end segments
//!    so that samples at lanelet ends still meet them.
//! 4. **Fit.** The samples go to the clothoid fit shared with OpenDRIVE ([`crate::road::fit`]);
//!    its ramps (width steps where a neighbour lanelet starts or ends) and inner-width
//!    clipping apply as there.
//!
//! [`LaneletRoad::max_vertex_offset`] is the largest distance between the fitted reference
//! line and any centre vertex of the file (thinned ones included).

use super::super::fit::{fit_road, CentreLine, CentreSample, FitOptions, FittedRoad};
use super::super::polyline::{distance_to, ray_distance, thin, unwrap_near, Spline};
use crate::error::{short, Error, Result};
use tractrix_commonroad::{Point, Route};

/// Smallest distance between centre vertices kept for the spline, m.
pub const MIN_VERTEX_SPACING: f64 = 0.5;
/// Largest sample spacing along the spline, m.
pub const SAMPLE_STEP: f64 = 0.25;
/// How far the bounds are extended beyond their ends to meet the normals of samples near a
/// lanelet's end, m.
const BOUND_EXTENSION: f64 = 20.0;

/// The drivable area around a lanelet route.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneletEdges {
    /// The route's own lanelet bounds.
    Lane,
    /// Widened over the adjacent lanelets of both directions.
    Road,
}

impl LaneletEdges {
    /// `lane` or `road`.
    pub fn name(self) -> &'static str {
        match self {
            LaneletEdges::Lane => "lane",
            LaneletEdges::Road => "road",
        }
    }
}

/// The road built from a lanelet route, with what the fit did.
#[derive(Debug, Clone)]
pub struct LaneletRoad {
    /// The fit (its `road` is the planner road).
    pub fit: FittedRoad,
    /// Centre vertices of the route, and how many were kept for the spline.
    pub vertices: usize,
    /// Vertices kept for the spline.
    pub kept: usize,
    /// Largest distance from a centre vertex of the file to the reference line, m.
    pub max_vertex_offset: f64,
    /// Samples whose normal missed a bound (the distance to the bound was used), per side.
    pub missed: [usize; 2],
}

/// Builds the planner road of a lanelet route.
pub fn road_from_lanelets(
    route: &Route,
    edges: LaneletEdges,
    opts: &FitOptions,
) -> Result<LaneletRoad> {
    let vertices = route.vertices();
    let points: Vec<Point> = vertices.iter().map(|(p, _)| *p).collect();
    let keep = thin(&points, MIN_VERTEX_SPACING);
    if keep.len() < 2 {
        return Err(Error::invalid(
            "road.lanelets",
            format!(
                "the route's centre line is too short to plan on ({} m)",
                short(route.length())
            ),
        ));
    }
    let kept: Vec<Point> = keep.iter().map(|&i| points[i]).collect();
    let spline = Spline::new(&kept);
    let bounds: Vec<(&[Point], &[Point])> = route
        .legs
        .iter()
        .map(|l| l.bounds(edges == LaneletEdges::Road))
        .collect();
    let mut samples: Vec<CentreSample> = Vec::new();
    // Arc length of each kept vertex along the spline.
    let mut knot_s = vec![0.0; kept.len()];
    let mut missed = [0usize; 2];
    let mut s = 0.0;
    for i in 0..spline.intervals() {
        let (a, b) = spline.interval(i);
        let leg = vertices[keep[i + 1]].1;
        let m = ((b - a) / SAMPLE_STEP).ceil().max(1.0) as usize;
        let first = if i == 0 { 0 } else { 1 };
        for j in first..=m {
            let u = a + (b - a) * j as f64 / m as f64;
            if j > 0 {
                s += spline.arc(i, a + (b - a) * (j - 1) as f64 / m as f64, u);
            }
            let q = spline.at(i, u);
            let heading = match samples.last() {
                Some(prev) => unwrap_near(q.heading(), prev.heading),
                None => q.heading(),
            };
            let (sn, cs) = heading.sin_cos();
            let normal = [-sn, cs];
            let (left, right) = bounds[leg];
            let mut width = |line: &[Point], dir: Point, k: usize| {
                ray_distance(q.p, dir, line, BOUND_EXTENSION).unwrap_or_else(|| {
                    missed[k] += 1;
                    distance_to(q.p, line)
                })
            };
            let lw = width(left, normal, 0);
            let rw = width(right, [-normal[0], -normal[1]], 1);
            samples.push(CentreSample {
                s,
                x: q.p[0],
                y: q.p[1],
                heading,
                curvature: q.curvature(),
                left_width: lw,
                right_width: rw,
            });
        }
        knot_s[i + 1] = s;
    }
    let fit = fit_road(
        &CentreLine {
            samples,
            joints: Vec::new(),
        },
        opts,
    )
    .map_err(|e| match e {
        Error::Invalid { message, .. } => Error::invalid("road.lanelets", message),
        other => other,
    })?;
    let max_vertex_offset = vertex_offset(&fit, &points, &keep, &knot_s);
    Ok(LaneletRoad {
        vertices: points.len(),
        kept: kept.len(),
        max_vertex_offset,
        missed,
        fit,
    })
}

/// Largest distance from the vertices to the fitted line, each projected near its arc length
/// (that of the kept vertex before it plus the straight distance from there).
fn vertex_offset(fit: &FittedRoad, points: &[Point], keep: &[usize], knot_s: &[f64]) -> f64 {
    let line = &fit.road.line;
    let mut worst: f64 = 0.0;
    let mut k = 0;
    for (i, p) in points.iter().enumerate() {
        while k + 1 < keep.len() && keep[k + 1] <= i {
            k += 1;
        }
        let base = points[keep[k]];
        let hint = knot_s[k] + (p[0] - base[0]).hypot(p[1] - base[1]);
        let e = match line.project_local(*p, hint, 10.0) {
            Some(pr) => pr.e.abs(),
            None => f64::INFINITY,
        };
        worst = worst.max(e);
    }
    worst
}
