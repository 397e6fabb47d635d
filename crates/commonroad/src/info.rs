//! A summary of a scenario (for `tractrix commonroad info`).

use std::fmt;

use crate::map::{CommonRoad, Lanelet, Point};

/// Distance, m, between the points that the centre-line radius is measured through.
pub const RADIUS_BASE: f64 = 2.0;

/// One lanelet in the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneletInfo {
    /// Id.
    pub id: i64,
    /// Centre polyline length, m.
    pub length: f64,
    /// Vertices per bound.
    pub points: usize,
    /// Smallest, mean and largest distance between paired bound vertices, m.
    pub widths: (f64, f64, f64),
    /// Smallest radius of the centre line, m: of circles through centre vertices at least
    /// [`RADIUS_BASE`] apart (infinite when straight or too short).
    pub min_radius: f64,
    /// Predecessor ids.
    pub predecessors: Vec<i64>,
    /// Successor ids.
    pub successors: Vec<i64>,
    /// Left neighbour and its direction (`same` / `opposite`).
    pub left: Option<(i64, &'static str)>,
    /// Right neighbour.
    pub right: Option<(i64, &'static str)>,
    /// `laneletType` values.
    pub types: Vec<String>,
}

/// A summary of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    /// Version and benchmark id.
    pub version: String,
    /// `benchmarkID`.
    pub benchmark_id: String,
    /// Lanelets.
    pub lanelets: Vec<LaneletInfo>,
    /// Static obstacles: one line each.
    pub static_obstacles: Vec<String>,
    /// Dynamic obstacles: one line each.
    pub dynamic_obstacles: Vec<String>,
    /// Planning problems: one line each.
    pub planning_problems: Vec<String>,
}

/// Summarises a scenario.
pub fn scenario_info(map: &CommonRoad) -> Info {
    Info {
        version: map.version.clone(),
        benchmark_id: map.benchmark_id.clone(),
        lanelets: map.lanelets.iter().map(lanelet_info).collect(),
        static_obstacles: map
            .static_obstacles
            .iter()
            .map(|o| {
                let p = o.initial.position;
                format!(
                    "{} {} {} at ({:.3}, {:.3}) orientation {:.4} rad: {}",
                    o.id,
                    o.kind,
                    o.shape.kind(),
                    p[0],
                    p[1],
                    o.initial.orientation,
                    describe_outlines(&o.occupancy().outlines())
                )
            })
            .collect(),
        dynamic_obstacles: map
            .dynamic_obstacles
            .iter()
            .map(|o| match o.position {
                Some(p) => format!("{} {} starting at ({:.3}, {:.3})", o.id, o.kind, p[0], p[1]),
                None => format!("{} {}", o.id, o.kind),
            })
            .collect(),
        planning_problems: map
            .planning_problems
            .iter()
            .map(|p| {
                let s = &p.initial;
                format!(
                    "{}: initial state ({:.3}, {:.3}) orientation {:.4} rad{}, {} goal state(s){}",
                    p.id,
                    s.pose.position[0],
                    s.pose.position[1],
                    s.pose.orientation,
                    s.velocity
                        .map_or(String::new(), |v| format!(", velocity {v:.2} m/s")),
                    p.goals,
                    containing(map, s.pose.position)
                        .map_or(String::new(), |id| format!(", on lanelet {id}"))
                )
            })
            .collect(),
    }
}

fn describe_outlines(outlines: &[Vec<Point>]) -> String {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in outlines.iter().flatten() {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    format!(
        "{} outline(s) within x {x0:.2} .. {x1:.2}, y {y0:.2} .. {y1:.2}",
        outlines.len()
    )
}

fn lanelet_info(l: &Lanelet) -> LaneletInfo {
    LaneletInfo {
        id: l.id,
        length: l.length(),
        points: l.left.len(),
        widths: l.widths(),
        min_radius: min_radius(&l.centre(), RADIUS_BASE),
        predecessors: l.predecessors.clone(),
        successors: l.successors.clone(),
        left: l.adjacent_left.map(|a| (a.lanelet, a.direction.name())),
        right: l.adjacent_right.map(|a| (a.lanelet, a.direction.name())),
        types: l.types.clone(),
    }
}

/// Smallest radius of circles through a vertex and the nearest vertices at least `base`
/// before and after it along the polyline.
pub fn min_radius(p: &[Point], base: f64) -> f64 {
    let n = p.len();
    let mut s = vec![0.0; n];
    for i in 1..n {
        s[i] = s[i - 1] + (p[i][0] - p[i - 1][0]).hypot(p[i][1] - p[i - 1][1]);
    }
    let mut best = f64::INFINITY;
    for i in 0..n {
        let Some(a) = (0..i).rev().find(|&a| s[i] - s[a] >= base) else {
            continue;
        };
        let Some(c) = (i + 1..n).find(|&c| s[c] - s[i] >= base) else {
            continue;
        };
        best = best.min(circumradius(p[a], p[i], p[c]));
    }
    best
}

fn circumradius(a: Point, b: Point, c: Point) -> f64 {
    let ab = (b[0] - a[0]).hypot(b[1] - a[1]);
    let bc = (c[0] - b[0]).hypot(c[1] - b[1]);
    let ca = (a[0] - c[0]).hypot(a[1] - c[1]);
    let cross = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
    if cross < 1e-12 {
        f64::INFINITY
    } else {
        ab * bc * ca / (2.0 * cross)
    }
}

/// The first lanelet whose area (left bound, then the right bound backwards) contains `p`.
pub fn containing(map: &CommonRoad, p: Point) -> Option<i64> {
    map.lanelets
        .iter()
        .find(|l| inside(&outline(l), p))
        .map(|l| l.id)
}

/// A lanelet's area as a polygon.
pub fn outline(l: &Lanelet) -> Vec<Point> {
    l.left.iter().chain(l.right.iter().rev()).copied().collect()
}

/// Even-odd point-in-polygon test.
fn inside(poly: &[Point], p: Point) -> bool {
    let n = poly.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            c = !c;
        }
    }
    c
}

impl fmt::Display for Info {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "CommonRoad {}, benchmark {}",
            self.version, self.benchmark_id
        )?;
        let total: f64 = self.lanelets.iter().map(|l| l.length).sum();
        writeln!(
            f,
            "lanelets: {} (centre lines {:.1} m in all)",
            self.lanelets.len(),
            total
        )?;
        let ids = |v: &[i64]| {
            if v.is_empty() {
                "-".to_string()
            } else {
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            }
        };
        let adj = |a: Option<(i64, &str)>| a.map_or("-".to_string(), |(id, d)| format!("{id} {d}"));
        for l in &self.lanelets {
            writeln!(
                f,
                "  {:>6}  {:8.2} m  {:3} pts  width {:.2}/{:.2}/{:.2} m  min radius {}  pred {}  succ {}  left {}  right {}  {}",
                l.id,
                l.length,
                l.points,
                l.widths.0,
                l.widths.1,
                l.widths.2,
                if l.min_radius.is_finite() {
                    format!("{:7.2} m", l.min_radius)
                } else {
                    "straight".into()
                },
                ids(&l.predecessors),
                ids(&l.successors),
                adj(l.left),
                adj(l.right),
                l.types.join(",")
            )?;
        }
        writeln!(f, "static obstacles: {}", self.static_obstacles.len())?;
        for o in &self.static_obstacles {
            writeln!(f, "  {o}")?;
        }
        writeln!(
            f,
            "dynamic obstacles: {} (listed only; the planner ignores them)",
            self.dynamic_obstacles.len()
        )?;
        for o in &self.dynamic_obstacles {
            writeln!(f, "  {o}")?;
        }
        writeln!(f, "planning problems: {}", self.planning_problems.len())?;
        for p in &self.planning_problems {
            writeln!(f, "  {p}")?;
        }
        Ok(())
    }
}
