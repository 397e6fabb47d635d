//! [`ProblemBuilder`]: the one place that turns a road, a vehicle and the planner's numbers
//! into a valid [`Problem`]. The TOML loader and library users both build through it, so a
//! value is checked once, the same way, with an error that names its scenario field.

use super::reach::{self, Rect, MAX_OBSTACLE_DISTANCE};
use super::{point_spacing, Objective, Obstacle, ObstacleModel, Problem, DEFAULT_MARGIN};
use crate::body::outline_points;
use crate::error::{short, Error, Result};
use crate::model::{self, MAX_NZ};
use crate::road::{Road, Widths};
use crate::vehicle::Vehicle;

/// Largest number of samples a plan may have (memory and time stay bounded).
pub const MAX_SAMPLES: usize = 200_000;

/// Largest number of body-point samples a plan may have: samples times the constraint points
/// on the bodies' outlines ([`Problem::body_points`]). A plan's memory grows with them, up to
/// about 1.8 kB each with the L-infinity objectives (every side point in the epigraph), so a
/// plan at this size stays under 3 GB; docs/PERFORMANCE.md has the measurements.
pub const MAX_BODY_POINT_SAMPLES: usize = 1_500_000;

/// The largest |e_psi| the road-aligned model is used at, rad (well below pi/2, where the
/// model's `1 / cos(e_psi)` has its pole).
pub const MAX_HEADING_ERROR: f64 = 1.2;

/// The largest |beta| of a joint, rad (80 degrees: beyond, the trailer folds in).
pub const MAX_JOINT_ANGLE: f64 = 1.4;

/// Builds a [`Problem`] (see [`Problem::builder`]); every value has a default except the road
/// and the vehicle.
#[derive(Debug, Clone)]
pub struct ProblemBuilder {
    road: Road,
    vehicle: Vehicle,
    obstacles: Vec<(String, Obstacle)>,
    objective: Objective,
    k: f64,
    ds: f64,
    start: f64,
    horizon: Option<f64>,
    initial: Vec<f64>,
    kappa0: f64,
    margin: f64,
    obstacle_model: ObstacleModel,
    require_fit: bool,
}

impl Problem {
    /// A builder for a problem on `road` with `vehicle`: objective j3 with `K = 0.45`,
    /// `ds = 0.1`, the whole road from `s = 0`, the vehicle straight on the reference line,
    /// the default margin, no obstacles.
    pub fn builder(road: Road, vehicle: Vehicle) -> ProblemBuilder {
        ProblemBuilder {
            road,
            vehicle,
            obstacles: Vec::new(),
            objective: Objective::WeightedCentering,
            k: 0.45,
            ds: 0.1,
            start: 0.0,
            horizon: None,
            initial: Vec::new(),
            kappa0: 0.0,
            margin: DEFAULT_MARGIN,
            obstacle_model: ObstacleModel::default(),
            require_fit: true,
        }
    }
}

impl ProblemBuilder {
    /// The objective.
    pub fn objective(mut self, objective: Objective) -> Self {
        self.objective = objective;
        self
    }

    /// `K` of the weighted-centering objective, in `[0, 1]`.
    pub fn k(mut self, k: f64) -> Self {
        self.k = k;
        self
    }

    /// The sampling distance, m.
    pub fn ds(mut self, ds: f64) -> Self {
        self.ds = ds;
        self
    }

    /// The reference station of sample 0, m (0 by default: the road's start).
    pub fn start(mut self, s0: f64) -> Self {
        self.start = s0;
        self
    }

    /// How far to plan from the start, m; by default to the road's end.
    pub fn horizon(mut self, horizon: f64) -> Self {
        self.horizon = Some(horizon);
        self
    }

    /// The state at the start `(e_y, e_psi, beta_1, .., beta_{m-1})`, one joint angle per
    /// trailer; fewer values leave the rest 0.
    pub fn initial_state(mut self, state: &[f64]) -> Self {
        self.initial = state.to_vec();
        self
    }

    /// The curvature applied at the start (the fixed first input), 1/m.
    pub fn initial_kappa(mut self, kappa: f64) -> Self {
        self.kappa0 = kappa;
        self
    }

    /// The lateral safety margin to every edge and obstacle, m, in `[0, 1]`.
    pub fn margin(mut self, margin: f64) -> Self {
        self.margin = margin;
        self
    }

    /// How the margin from obstacles is kept (default [`ObstacleModel::Dilated`]).
    pub fn obstacle_model(mut self, model: ObstacleModel) -> Self {
        self.obstacle_model = model;
        self
    }

    /// An obstacle, named `obstacles[j]` in errors (`j` its index).
    pub fn obstacle(mut self, obstacle: Obstacle) -> Self {
        let name = format!("obstacles[{}]", self.obstacles.len());
        self.obstacles.push((name, obstacle));
        self
    }

    /// An obstacle with the name errors give it (a map's obstacles are named after their
    /// source).
    pub fn named_obstacle(mut self, name: impl Into<String>, obstacle: Obstacle) -> Self {
        self.obstacles.push((name.into(), obstacle));
        self
    }

    /// Whether a road narrower than the vehicle plus twice the margin is an error before
    /// planning (the default), or is planned and diagnosed (a map's lane may narrow where it
    /// ends).
    pub fn require_fit(mut self, require: bool) -> Self {
        self.require_fit = require;
        self
    }

    /// The problem, every value checked; the error names the scenario field
    /// (`planner.ds`, `planner.initial.e_y`, `obstacles[2].polygon`, ...) and the value. Each
    /// obstacle keeps the part of its polygon that a vehicle on the road can reach (the same
    /// polygon when all of it lies within reach).
    pub fn build(self) -> Result<Problem> {
        self.vehicle.validate()?;
        self.check_objective()?;
        // The margin sets the spacing of the body points, which the size check counts.
        self.check_margin()?;
        let n = self.intervals()?;
        let z0 = self.initial_state_checked()?;
        self.check_kappa()?;
        if self.require_fit {
            narrowest_fits(&self.road.widths, self.vehicle.width, self.margin)?;
        }
        let obstacles = self.obstacles_within_reach()?;
        Ok(Problem {
            obstacles,
            road: self.road,
            vehicle: self.vehicle,
            objective: self.objective,
            k: self.k,
            ds: self.ds,
            s0: self.start,
            n,
            z0,
            kappa0: self.kappa0,
            margin: self.margin,
            obstacle_model: self.obstacle_model,
        })
    }

    /// The obstacles, checked, each cut to what a vehicle on the road can reach.
    fn obstacles_within_reach(&self) -> Result<Vec<Obstacle>> {
        if self.obstacles.is_empty() {
            // A replan builds a window problem every cycle: no box to fit to the road then.
            return Ok(Vec::new());
        }
        let reach = Rect::road_reach(&self.road, &self.vehicle);
        self.obstacles
            .iter()
            .map(|(name, ob)| {
                Ok(Obstacle {
                    polygon: validate_obstacle(name, ob, &self.road, &reach)?,
                    pass: ob.pass,
                })
            })
            .collect()
    }

    fn check_objective(&self) -> Result<()> {
        if !self.k.is_finite() || !(0.0..=1.0).contains(&self.k) {
            return Err(Error::invalid(
                "planner.k",
                format!("must lie in [0, 1], got {}", short(self.k)),
            ));
        }
        Ok(())
    }

    /// The number of intervals from the start, the horizon and `ds`.
    fn intervals(&self) -> Result<usize> {
        let length = self.road.length();
        if !self.start.is_finite() || self.start < 0.0 || self.start >= length {
            return Err(Error::invalid(
                "planner.start",
                format!(
                    "{} m is not a station of the road (0 to {} m)",
                    short(self.start),
                    short(length)
                ),
            ));
        }
        let remaining = length - self.start;
        self.check_ds(remaining)?;
        let horizon = match self.horizon {
            None => remaining,
            Some(h) if !h.is_finite() || h <= 0.0 => {
                return Err(Error::invalid(
                    "planner.horizon",
                    format!("must be a positive finite distance, got {}", short(h)),
                ))
            }
            Some(h) if h > remaining + 1e-9 => {
                return Err(Error::invalid(
                    "planner.horizon",
                    format!(
                        "{} m is longer than the road ahead of the start ({} m)",
                        short(h),
                        short(remaining)
                    ),
                ))
            }
            Some(h) => h,
        };
        let n_f = (horizon / self.ds + 1e-9).floor();
        if n_f > MAX_SAMPLES as f64 {
            return Err(Error::invalid(
                "planner.ds",
                format!(
                    "{} m over {} m gives {} samples; at most {MAX_SAMPLES} are allowed",
                    short(self.ds),
                    short(horizon),
                    short(n_f)
                ),
            ));
        }
        let points = outline_points(&self.vehicle, point_spacing(&self.road, self.margin)).len();
        let budget = (MAX_BODY_POINT_SAMPLES / points) as f64;
        if n_f > budget {
            return Err(Error::invalid(
                "planner.ds",
                format!(
                    "{} m over {} m gives {} samples of {points} body points each; at most {MAX_BODY_POINT_SAMPLES} body-point samples fit the memory a plan may take ({} samples of this vehicle): plan with ds >= {} m or a shorter planner.horizon",
                    short(self.ds),
                    short(horizon),
                    short(n_f),
                    short(budget),
                    short((horizon / budget * 1000.0).ceil() / 1000.0)
                ),
            ));
        }
        if n_f < 2.0 {
            return Err(Error::invalid(
                "planner.horizon",
                format!(
                    "horizon {} m with ds {} m holds fewer than 2 intervals",
                    short(horizon),
                    short(self.ds)
                ),
            ));
        }
        Ok(n_f as usize)
    }

    fn check_ds(&self, remaining: f64) -> Result<()> {
        let ds = self.ds;
        if !ds.is_finite() || ds <= 0.0 {
            return Err(Error::invalid(
                "planner.ds",
                format!("must be a positive finite distance, got {}", short(ds)),
            ));
        }
        if ds > remaining {
            return Err(Error::invalid(
                "planner.ds",
                format!(
                    "{} m is longer than the road ahead ({} m)",
                    short(ds),
                    short(remaining)
                ),
            ));
        }
        let shortest = shortest_body(&self.vehicle);
        if ds > 0.25 * shortest {
            // A step of a metre or more on a vehicle of ordinary bodies is likely centimetres.
            let hint = if ds >= 1.0 {
                format!(
                    "; distances are in metres: was it given in centimetres ({} cm = {} m)?",
                    short(ds),
                    short(ds / 100.0)
                )
            } else {
                String::new()
            };
            return Err(Error::invalid(
                "planner.ds",
                format!(
                    "{} m is coarser than a quarter of the shortest body ({} m): the vehicle moves too far between samples to be planned and checked{hint}",
                    short(ds),
                    short(shortest)
                ),
            ));
        }
        Ok(())
    }

    /// The initial state, padded; each value checked against the model's range.
    fn initial_state_checked(&self) -> Result<model::State> {
        let dim = self.vehicle.state_dim();
        if self.initial.len() > dim {
            let message = if self.vehicle.units() == 1 {
                format!(
                    "{} rad: a rigid vehicle has no joint angle",
                    short(self.initial[2])
                )
            } else {
                format!(
                    "{} values given for a state of {dim} (e_y, e_psi and one joint angle per trailer)",
                    self.initial.len()
                )
            };
            return Err(Error::invalid("planner.initial.beta", message));
        }
        let mut z = [0.0; MAX_NZ];
        z[..self.initial.len()].copy_from_slice(&self.initial);
        for (j, &x) in self.initial.iter().enumerate() {
            let field = state_field(j);
            if !x.is_finite() {
                return Err(Error::invalid(
                    field,
                    format!("must be finite, got {}", short(x)),
                ));
            }
            let (limit, what) = match j {
                0 => (f64::INFINITY, ""),
                1 => (
                    MAX_HEADING_ERROR,
                    "the road-aligned model needs |e_psi| well below pi/2",
                ),
                _ => (
                    MAX_JOINT_ANGLE,
                    "the joint angle must stay below 80 degrees",
                ),
            };
            if x.abs() >= limit {
                return Err(Error::invalid(field, format!("{} rad: {what}", short(x))));
            }
        }
        let e_y = z[0];
        if e_y >= self.road.left_width(self.start) || e_y <= -self.road.right_width(self.start) {
            return Err(Error::invalid(
                "planner.initial.e_y",
                format!("{} m puts the tractor off the road", short(e_y)),
            ));
        }
        Ok(z)
    }

    fn check_kappa(&self) -> Result<()> {
        let kappa = self.kappa0;
        if !kappa.is_finite() {
            return Err(Error::invalid(
                "planner.initial.kappa",
                format!("must be finite, got {}", short(kappa)),
            ));
        }
        if kappa.abs() > self.vehicle.max_curvature {
            return Err(Error::invalid(
                "planner.initial.kappa",
                format!(
                    "|{}| exceeds vehicle.max_curvature {}",
                    short(kappa),
                    short(self.vehicle.max_curvature)
                ),
            ));
        }
        Ok(())
    }

    fn check_margin(&self) -> Result<()> {
        let margin = self.margin;
        if !margin.is_finite() || !(0.0..=1.0).contains(&margin) {
            return Err(Error::invalid(
                "planner.margin",
                format!("must lie in [0, 1] m, got {}", short(margin)),
            ));
        }
        Ok(())
    }
}

/// The scenario field of state component `j`.
fn state_field(j: usize) -> String {
    match j {
        0 => "planner.initial.e_y".into(),
        1 => "planner.initial.e_psi".into(),
        2 => "planner.initial.beta".into(),
        j => format!("planner.initial.beta_{}", j - 1),
    }
}

/// Length of the shortest body of the vehicle, m.
fn shortest_body(v: &Vehicle) -> f64 {
    v.bodies()
        .map(|b| {
            let (rear, front) = v.body_extent(b);
            front - rear
        })
        .fold(f64::INFINITY, f64::min)
}

/// Errors when the road is anywhere narrower than the vehicle plus the margin on both sides.
/// The total width is piecewise linear, so its minimum is at a station.
fn narrowest_fits(widths: &Widths, vehicle_width: f64, margin: f64) -> Result<()> {
    let need = vehicle_width + 2.0 * margin;
    let narrow = |lw: f64, rw: f64, at: String| {
        Error::invalid(
            "road.left_width + road.right_width",
            format!(
                "{at}{} + {} = {} m is narrower than vehicle.width {} m plus twice the margin {} m",
                short(lw),
                short(rw),
                short(lw + rw),
                short(vehicle_width),
                short(margin)
            ),
        )
    };
    match widths {
        Widths::Constant { left, right } if left + right < need => {
            Err(narrow(*left, *right, String::new()))
        }
        Widths::Constant { .. } => Ok(()),
        Widths::Table { s, left, right } => {
            match (0..s.len()).find(|&j| left[j] + right[j] < need) {
                Some(j) => Err(narrow(
                    left[j],
                    right[j],
                    format!("at s = {} m, ", short(s[j])),
                )),
                None => Ok(()),
            }
        }
    }
}

/// Checks an obstacle's polygon (enough finite vertices within [`MAX_OBSTACLE_DISTANCE`] of
/// what the vehicle can reach, an extent, simple, on the road) and returns its part within
/// `reach`.
fn validate_obstacle(
    name: &str,
    ob: &Obstacle,
    road: &Road,
    reach: &Rect,
) -> Result<Vec<[f64; 2]>> {
    let field = format!("{name}.polygon");
    if ob.polygon.len() < 3 {
        return Err(Error::invalid(
            field,
            format!("needs at least 3 vertices, got {}", ob.polygon.len()),
        ));
    }
    for (k, p) in ob.polygon.iter().enumerate() {
        let vertex = format!("[{}, {}]", short(p[0]), short(p[1]));
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(Error::invalid(
                format!("{name}.polygon[{k}]"),
                format!("vertex must be finite, got {vertex}"),
            ));
        }
        let d = reach.distance(*p);
        if d > MAX_OBSTACLE_DISTANCE {
            return Err(Error::invalid(
                format!("{name}.polygon[{k}]"),
                format!(
                    "vertex {vertex} lies {} m from the road; at most {} m is accepted (no place on Earth is that far: are the units or the coordinate frame wrong?)",
                    short(d),
                    short(MAX_OBSTACLE_DISTANCE)
                ),
            ));
        }
    }
    // The shape is judged relative to the road, where the coordinates are small enough that
    // areas cannot overflow.
    let c = reach.centre();
    let poly = geo::Polygon::new(
        geo::LineString::from(
            ob.polygon
                .iter()
                .map(|p| (p[0] - c[0], p[1] - c[1]))
                .collect::<Vec<_>>(),
        ),
        vec![],
    );
    // Degenerate means no extent at all (collinear or repeated vertices): the convex hull
    // has no area. The polygon's own area is no test, a symmetric bow-tie has none either.
    use geo::{Area, ConvexHull};
    if poly.convex_hull().unsigned_area() < 1e-6 {
        return Err(Error::invalid(
            field,
            "is degenerate (zero area: collinear or repeated vertices)",
        ));
    }
    use geo::Validation;
    if let Err(why) = poly.check_validation() {
        return Err(Error::invalid(
            field,
            format!("is not a simple polygon (self-intersecting or repeated points): {why}"),
        ));
    }
    if poly.unsigned_area() < 1e-6 {
        return Err(Error::invalid(field, "has zero area"));
    }
    let within = reach::clip(&ob.polygon, reach);
    if !on_road(&within, road) {
        return Err(Error::invalid(
            field,
            "lies entirely outside the road (no part of it between the road edges)",
        ));
    }
    Ok(within)
}

/// True when some part of the polygon lies between the road edges.
pub(crate) fn on_road(polygon: &[[f64; 2]], road: &Road) -> bool {
    let on_road_point = |p: [f64; 2]| {
        road.line
            .project_global(p)
            .is_some_and(|pr| pr.e <= road.left_width(pr.s) && pr.e >= -road.right_width(pr.s))
    };
    if polygon.iter().any(|p| on_road_point(*p)) {
        return true;
    }
    let n = polygon.len();
    for k in 0..n {
        let (a, b) = (polygon[k], polygon[(k + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if !len.is_finite() {
            continue;
        }
        // Bounded work per edge: each point costs a global projection.
        let m = ((len / 0.5).ceil() as usize).clamp(1, 64);
        for t in 1..m {
            let u = t as f64 / m as f64;
            if on_road_point([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]) {
                return true;
            }
        }
    }
    // Only reference-line points inside the polygon's bounding box need the exact test.
    use geo::{BoundingRect, Contains};
    let poly = geo::Polygon::new(
        geo::LineString::from(polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
        vec![],
    );
    let Some(bb) = poly.bounding_rect() else {
        return false;
    };
    let m = ((road.length() / 0.5).ceil() as usize).clamp(1, 1_000_000);
    (0..=m).any(|j| {
        let f = road.frame(road.length() * j as f64 / m as f64);
        f.x >= bb.min().x
            && f.x <= bb.max().x
            && f.y >= bb.min().y
            && f.y <= bb.max().y
            && poly.contains(&geo::Point::new(f.x, f.y))
    })
}
