//! Nonlinear evaluation of an iterate: exact rollout of the curvature sequence, the lateral
//! offsets of the trailer axle and of every body point at their own foot points (with
//! gradients), the objective, and the violation of the corridor.

use super::clearance::{self, ClearanceRecord};
use super::corridor::reach_along;
use super::{Corridor, Objective, Problem};
use crate::body::{BodyPoint, Gradient, VehicleFrame, PROJECTION_TRAVEL};
use crate::model::{Model, State, StepJacobian, MAX_NZ};
use crate::vehicle::Body;

/// One body point at one sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointRecord {
    /// Arc length of its foot point.
    pub s: f64,
    /// Signed lateral offset.
    pub e: f64,
    /// Corridor bounds at its foot point (margin included).
    pub lower: f64,
    /// Upper corridor bound.
    pub upper: f64,
    /// False when the point was not projected because its whole neighbourhood is proved to
    /// lie farther than the evaluator's skip distance from both bounds: then `e` and `s` are
    /// those of the neighbourhood's centre, `lower` / `upper` the tightest bounds over the
    /// range of foot points it can have, the gradients are zero, and the violation is 0.
    pub exact: bool,
    /// Where its gradients are in [`Evaluation::point_gradients`] (exact records only).
    gradients: u32,
}

/// The gradients of an exactly projected body point, with respect to the state of its sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointGradients {
    /// Of its offset `e`.
    pub grad: Gradient,
    /// Of the upper-bound constraint `e - upper(s)`.
    pub grad_upper: Gradient,
    /// Of the lower-bound constraint `lower(s) - e`.
    pub grad_lower: Gradient,
}

impl PointRecord {
    /// How far the point lies outside its corridor (0 inside).
    pub fn violation(&self) -> f64 {
        (self.e - self.upper).max(self.lower - self.e).max(0.0)
    }
}

/// Everything the SQP needs to know about one iterate. Buffers are reused across iterations.
#[derive(Debug, Clone, Default)]
pub struct Evaluation {
    /// Inputs `kappa_0 .. kappa_{N-1}`.
    pub kappas: Vec<f64>,
    /// States `z_0 .. z_N`.
    pub states: Vec<State>,
    /// Lateral offsets of the last unit's axle ("trailer") at samples `0..=N`.
    pub trailer_e: Vec<f64>,
    /// Their gradients.
    pub trailer_grad: Vec<Gradient>,
    /// For j4 with three units or more: the axle offsets of the units between the first and
    /// the last, `middle_e[i * (m - 2) + k]` for sample `i` and unit `k + 2`.
    pub middle_e: Vec<f64>,
    /// Their gradients.
    pub middle_grad: Vec<Gradient>,
    /// Body points, `points[(i - 1) * P + p]` for sample `i = 1..=N` and point `p`.
    pub points: Vec<PointRecord>,
    /// The gradients of the exact records of `points`, `2 nz` values each: those of the
    /// offset `e` and of the foot point's station `s`, without the unused components of
    /// [`MAX_NZ`] (the point records are most of a plan's memory, and a two-unit vehicle has
    /// 3 of the 5 state components). [`Evaluator::gradients`] derives the bounds' from them.
    point_gradients: Vec<f64>,
    /// State dimension of the gradients.
    nz: usize,
    /// The exact clearance constraints between bodies and obstacles (see
    /// `src/ocp/clearance.rs`), in order of stage and key.
    pub clearances: Vec<ClearanceRecord>,
    /// Step Jacobians `d z_{i+1} / d (z_i, kappa_i)`, `i = 0..N-1` (filled when linearising).
    pub jacobians: Vec<StepJacobian>,
    /// `J_e` (for epigraph objectives: the maximum itself).
    pub j_e: f64,
    /// `J_kappa`.
    pub j_kappa: f64,
    /// Sum of the corridor and clearance violations over all points and samples, m.
    pub violation_sum: f64,
    /// Largest single violation, m.
    pub violation_max: f64,
    /// False when some point could not be projected (the iterate left the road's frame).
    pub valid: bool,
    /// Scratch: per point group of the current sample, whether it is far from the bounds.
    far_groups: Vec<Option<[f64; 4]>>,
}

impl Evaluation {
    /// The gradients of `e` and `s` of body-point record `idx`, `nz` values each (`None`
    /// for one that was not projected).
    fn offset_gradients(&self, idx: usize) -> Option<(&[f64], &[f64])> {
        let r = &self.points[idx];
        r.exact.then(|| {
            let nz = self.nz;
            let at = r.gradients as usize * 2 * nz;
            let g = &self.point_gradients[at..at + 2 * nz];
            g.split_at(nz)
        })
    }

    /// Appends an exact record and the gradients of its `e` and `s`.
    fn push_exact(&mut self, mut rec: PointRecord, g: &Gradient, gs: &Gradient) {
        rec.exact = true;
        rec.gradients = self.new_gradients(g, gs);
        self.points.push(rec);
    }

    fn new_gradients(&mut self, g: &Gradient, gs: &Gradient) -> u32 {
        let nz = self.nz;
        let index = self.point_gradients.len() / (2 * nz);
        self.point_gradients.extend_from_slice(&g[..nz]);
        self.point_gradients.extend_from_slice(&gs[..nz]);
        // A plan has far fewer body-point samples than u32 holds (MAX_BODY_POINT_SAMPLES).
        index as u32
    }

    /// Objective value `J_e + J_kappa`.
    pub fn cost(&self) -> f64 {
        self.j_e + self.j_kappa
    }
}

/// Evaluates iterates of one problem.
#[derive(Debug, Clone)]
pub struct Evaluator<'a> {
    /// The problem.
    pub problem: &'a Problem,
    /// Its corridor.
    pub corridor: Corridor,
    /// Body points (constraints and j5).
    pub points: Vec<BodyPoint>,
    model: Model,
    /// Groups of nearby body points (see [`Evaluator::skipping_far_points`]).
    groups: Vec<PointGroup>,
    /// Group of each body point.
    group_of: Vec<usize>,
    /// Points of a group farther than this from both corridor bounds are not projected.
    skip_distance: Option<f64>,
    /// Largest |curvature| of the reference line.
    kappa_max: f64,
    /// The long sides of the bodies.
    sides: Vec<SideRange>,
    /// Units whose axle offsets enter j4 besides the first and the last.
    middle_axles: Vec<Body>,
    /// How far behind and ahead of a sample an obstacle vertex can meet a body, m.
    vertex_reach: (f64, f64),
    /// Poses per interval with clearance records: the sample and `poses - 1` between it and
    /// the next (see [`POSE_SPACING`]).
    poses: usize,
}

/// Longest distance between two poses with clearance records, m. Between two poses the
/// chord records follow an obstacle vertex's path relative to a body to within its sagitta,
/// which grows with the square of this.
const POSE_SPACING: f64 = 0.1;

/// A long side of a body: consecutive body points from its rear corner to its front corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SideRange {
    /// Index of the rear corner among the body points.
    pub start: usize,
    /// Number of points along the side.
    pub len: usize,
    /// True for a left side (it faces the upper corridor bound), false for a right one.
    pub left: bool,
}

/// Body points within `radius` of a centre point fixed to the same body: the signed lateral
/// offset is 1-Lipschitz, so one projection of the centre bounds the offsets of all of them.
#[derive(Debug, Clone, Copy)]
struct PointGroup {
    centre: BodyPoint,
    radius: f64,
}

/// Longest stretch of a body side that one group covers, m: short enough that most groups of
/// a vehicle centred in a wide lane are far from both edges, long enough that a group saves
/// several projections.
const GROUP_LENGTH: f64 = 4.0;

impl<'a> Evaluator<'a> {
    /// An evaluator for `problem`.
    pub fn new(problem: &'a Problem) -> Evaluator<'a> {
        let points = problem.body_points();
        let (groups, group_of) = point_groups(problem, &points);
        let sides = side_ranges(&points);
        let v = &problem.vehicle;
        let middle_axles = if problem.objective == Objective::MaxAxleDeviation {
            v.bodies()
                .skip(1)
                .take(v.units().saturating_sub(2))
                .collect()
        } else {
            Vec::new()
        };
        Evaluator {
            middle_axles,
            sides,
            problem,
            corridor: Corridor::new(problem),
            points,
            model: problem.model(),
            groups,
            group_of,
            skip_distance: None,
            kappa_max: problem.road.line.max_abs_kappa(),
            vertex_reach: reach_along(&problem.vehicle),
            poses: poses_per_interval(problem.ds),
        }
    }

    /// Leaves out the exact projection of body points that are provably farther than
    /// `distance` from both corridor bounds (their records have `exact == false`). The SQP
    /// gives such points no QP row anyway (its activation distance), so the iterates are
    /// the same, found with a fraction of the projections when the vehicle is far from the
    /// edges. Not used for j5, whose objective needs every side point's offset.
    pub fn skipping_far_points(mut self, distance: f64) -> Self {
        let j5 = self.problem.objective == Objective::MaxSideDeviation;
        self.skip_distance = (!j5 && distance.is_finite() && distance >= 0.0).then_some(distance);
        self
    }

    /// The exact record of body point `p` at the sample of `fr` and the gradients of its `e`
    /// and `s`; `None` when the point cannot be projected.
    fn exact_record(
        &self,
        fr: &VehicleFrame,
        p: usize,
    ) -> Option<(PointRecord, Gradient, Gradient)> {
        let (pr, g, gs) = fr.lateral_full(&self.problem.road.line, &self.points[p], None)?;
        let b = self.corridor.bounds(pr.s);
        let rec = PointRecord {
            s: pr.s,
            e: pr.e,
            lower: b.lower,
            upper: b.upper,
            exact: true,
            gradients: 0,
        };
        Some((rec, g, gs))
    }

    /// The gradients of body-point record `idx` of `ev` (zero for one that was not
    /// projected): the bounds' follow from those of `e` and `s` and the corridor's slopes at
    /// the foot point, as the evaluation found them.
    pub fn gradients(&self, ev: &Evaluation, idx: usize) -> PointGradients {
        let mut out = PointGradients::default();
        if let Some((g, gs)) = ev.offset_gradients(idx) {
            let b = self.corridor.bounds(ev.points[idx].s);
            for c in 0..g.len() {
                out.grad[c] = g[c];
                out.grad_upper[c] = g[c] - b.upper_slope * gs[c];
                out.grad_lower[c] = b.lower_slope * gs[c] - g[c];
            }
        }
        out
    }

    /// Replaces the record `points[idx]` of an evaluated iterate by its exact value when it was
    /// left out as far from the bounds (a QP row is wanted for it after all: the trial step
    /// moved it across a bound, or a second-order correction needs its value).
    pub fn refine(&self, ev: &mut Evaluation, idx: usize) {
        let np = self.points.len();
        if ev.points.get(idx).is_none_or(|r| r.exact) || np == 0 {
            return;
        }
        let i = idx / np + 1;
        let fr = VehicleFrame::new(
            &self.problem.road.line,
            &self.problem.vehicle,
            self.problem.s(i),
            &ev.states[i],
        );
        // The neighbourhood of the point was projectable, so the point is too, except in a
        // degenerate frame; then the approximate record (no violation) stays.
        if let Some((mut rec, g, gs)) = self.exact_record(&fr, idx % np) {
            rec.gradients = ev.new_gradients(&g, &gs);
            ev.points[idx] = rec;
        }
    }

    /// For each group at sample state `fr`: `Some((s, e, lower, upper))` of its centre when
    /// all its points are far from both bounds.
    fn far_group(&self, fr: &VehicleFrame, g: &PointGroup, skip: f64) -> Option<[f64; 4]> {
        let line = &self.problem.road.line;
        // Only the centre's foot station and offset are needed, not its frame or gradient.
        // Their round-off (times the radius on an arc) is far below the radius's slack, and a
        // far record's values decide nothing beyond this test: every row and trial test finds
        // such a point more than the skip distance inside its bounds, exact or not.
        let (s, e) =
            line.station_offset(fr.point(&g.centre), fr.hint(&g.centre), PROJECTION_TRAVEL)?;
        let reach = e.abs() + g.radius;
        if reach * self.kappa_max >= 0.9 {
            return None;
        }
        // Foot points of the group's members lie within radius / (1 - reach kappa) of the
        // centre's foot point along the line.
        let ds = g.radius / (1.0 - reach * self.kappa_max);
        let (lo, up) = self.corridor.range(s - ds, s + ds);
        let far = e + g.radius + skip <= up && e - g.radius - skip >= lo;
        far.then_some([s, e, lo, up])
    }

    /// Appends the exact clearance records of sample `i` (frame `fr`, QP stage `i - 1`) and,
    /// where it has any, of the poses between it and the next sample to `ev`, and adds their
    /// violations. Those between depend on the curvature held over the interval too; where
    /// the sample has none, the poses after it are too far from every obstacle to matter.
    fn clearance_records(&self, fr: &VehicleFrame, i: usize, ev: &mut Evaluation) {
        let first = ev.clearances.len();
        let kappa = ev.kappas.get(i).copied().unwrap_or(0.0);
        let z = ev.states[i];
        self.stage_records(fr, &z, i, kappa, &mut ev.clearances);
        for r in &ev.clearances[first..] {
            ev.violation_sum += r.violation();
            ev.violation_max = ev.violation_max.max(r.violation());
        }
    }

    /// The clearance records of sample `i` (frame `fr`, state `z`) and of the poses after it
    /// with `kappa` held, with the chord records between each pose and the next (the last
    /// one's next being sample `i + 1`), appended to `out` in key order (see
    /// [`Evaluator::clearance_records`]).
    fn stage_records(
        &self,
        fr: &VehicleFrame,
        z: &State,
        i: usize,
        kappa: f64,
        out: &mut Vec<ClearanceRecord>,
    ) {
        let pb = self.problem;
        let stage = i - 1;
        let cl = clearance::Clearances {
            vehicle: &pb.vehicle,
            corridor: &self.corridor,
            reach: self.vertex_reach,
        };
        let first = out.len();
        cl.records(fr, stage, out);
        if i == pb.n || out.len() == first {
            return;
        }
        let line = &pb.road.line;
        let nz = self.model.nz();
        let mut prev = (*fr, clearance::identity_step(nz));
        for k in 1..=self.poses {
            let h = pb.ds * k as f64 / self.poses as f64;
            let (zt, jac) = self.model.step_jac(line, fr.s, h, z, kappa);
            let frt = VehicleFrame::new(line, &pb.vehicle, fr.s + h, &zt);
            let key = clearance::pose_key(k - 1);
            cl.chords((&prev.0, &prev.1), (&frt, &jac), nz, (stage, key), out);
            if k == self.poses {
                break;
            }
            let start = out.len();
            cl.records(&frt, stage, out);
            for r in &mut out[start..] {
                r.key += clearance::pose_key(k);
                (r.grad, r.grad_u) = clearance::chain(&r.grad, &jac, nz);
            }
            prev = (frt, jac);
        }
    }

    /// Units whose axle offsets enter j4 besides unit 1 and the last unit.
    pub fn middle_axles(&self) -> usize {
        self.middle_axles.len()
    }

    /// Number of body points per sample.
    pub fn n_points(&self) -> usize {
        self.points.len()
    }

    /// Points that enter j5: those on the long sides (corners included).
    pub fn is_side_point(&self, p: usize) -> bool {
        self.points[p].b != 0.0
    }

    /// The long sides of the bodies, as ranges of body points.
    pub fn sides(&self) -> &[SideRange] {
        &self.sides
    }

    /// Lateral offset of a unit's axle and its gradient (NaN when it cannot be projected).
    fn axle_offset(&self, fr: &VehicleFrame, body: Body) -> (f64, Gradient) {
        fr.lateral(&self.problem.road.line, &BodyPoint::axle(body), None)
            .map_or((f64::NAN, [0.0; MAX_NZ]), |(pr, g)| (pr.e, g))
    }

    /// Evaluates `kappas` into `ev` (rollout, offsets, objective, violation); with
    /// `linearise`, also the step Jacobians.
    pub fn evaluate(&self, kappas: &[f64], linearise: bool, ev: &mut Evaluation) {
        let pb = self.problem;
        let line = &pb.road.line;
        let n = pb.n;
        ev.kappas.clear();
        ev.kappas.extend_from_slice(kappas);
        ev.states.clear();
        ev.states.push(pb.z0);
        ev.jacobians.clear();
        let mut z = pb.z0;
        for (i, &k) in kappas.iter().enumerate() {
            if linearise {
                let (zn, jac) = self.model.step_jac(line, pb.s(i), pb.ds, &z, k);
                ev.jacobians.push(jac);
                z = zn;
            } else {
                z = self.model.step(line, pb.s(i), pb.ds, &z, k);
            }
            ev.states.push(z);
        }
        ev.valid = true;
        ev.trailer_e.clear();
        ev.trailer_grad.clear();
        ev.middle_e.clear();
        ev.middle_grad.clear();
        ev.points.clear();
        // Exactly: a doubling vector would hold up to twice the records (about 100 MB each
        // on a 1 km route).
        ev.points.reserve_exact(n * self.points.len());
        ev.point_gradients.clear();
        ev.point_gradients
            .reserve_exact(2 * self.model.nz() * n * self.points.len());
        ev.nz = self.model.nz();
        ev.clearances.clear();
        ev.violation_sum = 0.0;
        ev.violation_max = 0.0;
        let np = self.points.len();
        let mut far = std::mem::take(&mut ev.far_groups);
        for i in 0..=n {
            let s = pb.s(i);
            let fr = VehicleFrame::new(line, &pb.vehicle, s, &ev.states[i]);
            let (e, g) = self.axle_offset(&fr, self.problem.vehicle.last());
            ev.valid &= e.is_finite();
            ev.trailer_e.push(e);
            ev.trailer_grad.push(g);
            for &b in &self.middle_axles {
                let (e, g) = self.axle_offset(&fr, b);
                ev.valid &= e.is_finite();
                ev.middle_e.push(e);
                ev.middle_grad.push(g);
            }
            if i == 0 {
                continue;
            }
            if !self.corridor.shapes.is_empty() {
                self.clearance_records(&fr, i, ev);
            }
            far.clear();
            if let Some(skip) = self.skip_distance {
                far.extend(self.groups.iter().map(|g| self.far_group(&fr, g, skip)));
            }
            for p in 0..np {
                if let Some(Some([s, e, lower, upper])) = far.get(self.group_of[p]) {
                    ev.points.push(PointRecord {
                        s: *s,
                        e: *e,
                        lower: *lower,
                        upper: *upper,
                        exact: false,
                        ..PointRecord::default()
                    });
                    continue;
                }
                let (rec, g, gs) = self.exact_record(&fr, p).unwrap_or_else(|| {
                    ev.valid = false;
                    let rec = PointRecord {
                        s: fr.hint(&self.points[p]),
                        e: f64::NAN,
                        ..PointRecord::default()
                    };
                    (rec, [0.0; MAX_NZ], [0.0; MAX_NZ])
                });
                let v = rec.violation();
                ev.violation_sum += v;
                ev.violation_max = ev.violation_max.max(v);
                ev.push_exact(rec, &g, &gs);
            }
        }
        ev.far_groups = far;
        debug_assert_eq!(ev.points.len(), n * np);
        // J_kappa over i = 1..N-1.
        ev.j_kappa = kappas.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
        ev.j_e = self.objective_value(ev);
        if !ev.valid {
            ev.j_e = f64::INFINITY;
            ev.violation_sum = f64::INFINITY;
            ev.violation_max = f64::INFINITY;
        }
    }

    /// `J_e` of an evaluated iterate.
    fn objective_value(&self, ev: &Evaluation) -> f64 {
        let pb = self.problem;
        let n = pb.n;
        let ey = |i: usize| ev.states[i][0];
        match pb.objective {
            Objective::TractorCentering => (1..=n).map(|i| ey(i).powi(2)).sum(),
            Objective::TrailerCentering => (1..=n).map(|i| ev.trailer_e[i].powi(2)).sum(),
            Objective::WeightedCentering => (1..=n)
                .map(|i| ((1.0 - pb.k) * ey(i) + pb.k * ev.trailer_e[i]).powi(2))
                .sum(),
            Objective::MaxAxleDeviation => {
                // Sample 0 is fixed: it does not enter the objective.
                let middle = ev.middle_e[self.middle_axles.len()..]
                    .iter()
                    .fold(0.0_f64, |m, e| m.max(e.abs()));
                (1..=n)
                    .map(|i| ey(i).abs().max(ev.trailer_e[i].abs()))
                    .fold(middle, f64::max)
            }
            Objective::MaxSideDeviation => {
                let np = self.points.len();
                let mut m: f64 = 0.0;
                for i in 1..=n {
                    for p in 0..np {
                        if self.is_side_point(p) {
                            m = m.max(ev.points[(i - 1) * np + p].e.abs());
                        }
                    }
                }
                m
            }
        }
    }
}

/// Runs of consecutive points on the same body and the same long side.
fn side_ranges(points: &[BodyPoint]) -> Vec<SideRange> {
    let mut out: Vec<SideRange> = Vec::new();
    for (p, pt) in points.iter().enumerate() {
        if pt.b == 0.0 {
            continue;
        }
        match out.last_mut() {
            Some(r)
                if r.start + r.len == p
                    && points[r.start].body == pt.body
                    && points[r.start].b == pt.b =>
            {
                r.len += 1
            }
            _ => out.push(SideRange {
                start: p,
                len: 1,
                left: pt.b > 0.0,
            }),
        }
    }
    out
}

/// Splits each body's points into groups along the body of at most [`GROUP_LENGTH`], each with
/// the centre of its stretch of the body axis and the largest distance of a member from it.
fn point_groups(problem: &Problem, points: &[BodyPoint]) -> (Vec<PointGroup>, Vec<usize>) {
    let v = &problem.vehicle;
    let mut groups = Vec::new();
    let mut group_of = vec![0; points.len()];
    for body in v.bodies() {
        let (r, f) = v.body_extent(body);
        let m = ((f - r) / GROUP_LENGTH).ceil().max(1.0) as usize;
        let len = (f - r) / m as f64;
        let first = groups.len();
        for k in 0..m {
            groups.push(PointGroup {
                centre: BodyPoint {
                    body,
                    a: r + (k as f64 + 0.5) * len,
                    b: 0.0,
                },
                radius: 0.0,
            });
        }
        for (p, pt) in points.iter().enumerate() {
            if pt.body != body {
                continue;
            }
            let k = (((pt.a - r) / len).floor().max(0.0) as usize).min(m - 1);
            let g = &mut groups[first + k];
            let d = (pt.a - g.centre.a).hypot(pt.b - g.centre.b);
            // A little slack for the round-off of the projections.
            g.radius = g.radius.max(d + 1e-9);
            group_of[p] = first + k;
        }
    }
    (groups, group_of)
}

/// Most poses per interval: the records of an interval grow with them, so beyond
/// `MAX_POSES * POSE_SPACING` = 1.6 m the poses lie further apart instead.
const MAX_POSES: usize = 16;

/// Poses per interval of length `ds` with clearance records, at most [`POSE_SPACING`] apart
/// (up to [`MAX_POSES`] of them).
fn poses_per_interval(ds: f64) -> usize {
    // A little slack so that ds = 0.1 (to round-off) keeps one pose.
    ((ds / POSE_SPACING) - 1e-9)
        .ceil()
        .clamp(1.0, MAX_POSES as f64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::{find_clearance, ObstacleModel};

    /// The records of the poses between two samples, and the chord records between poses,
    /// against central differences in the sample's state and in the curvature held after it,
    /// at states that put bodies next to
    /// and inside the obstacles of the obstacle scenario.
    #[test]
    fn records_between_samples_match_finite_differences() {
        let pb = Problem {
            obstacle_model: ObstacleModel::Exact,
            ..crate::scenario::builtin("paper-obstacles")
                .unwrap()
                .problem()
                .unwrap()
        };
        let evaluator = Evaluator::new(&pb);
        assert!(
            evaluator.poses > 1,
            "ds {} has no poses between samples",
            pb.ds
        );
        let mut ev = Evaluation {
            states: vec![pb.z0; pb.n + 1],
            kappas: vec![0.0; pb.n],
            ..Evaluation::default()
        };
        let records = |ev: &mut Evaluation, i: usize| {
            ev.clearances.clear();
            let fr = VehicleFrame::new(&pb.road.line, &pb.vehicle, pb.s(i), &ev.states[i]);
            evaluator.clearance_records(&fr, i, ev);
            std::mem::take(&mut ev.clearances)
        };
        let h = 1e-6;
        let (mut checked, mut chords) = (0, 0);
        // Every 0.7 m, so that vertices come past the bodies' ends (chord records).
        for s in (0..110).map(|k| 38.0 + 0.7 * k as f64) {
            let i = ((s - pb.s0) / pb.ds).round() as usize;
            for (ey, epsi, beta, kappa) in [
                (0.0, 0.0, 0.0, 0.06),
                (2.5, 0.2, -0.3, -0.04),
                (-3.0, -0.3, 0.4, 0.1),
            ] {
                ev.states[i][..3].copy_from_slice(&[ey, epsi, beta]);
                ev.kappas[i] = kappa;
                let base = records(&mut ev, i);
                for c in 0..=pb.vehicle.state_dim() {
                    let nudge = |ev: &mut Evaluation, d: f64| {
                        if c < pb.vehicle.state_dim() {
                            ev.states[i][c] += d;
                        } else {
                            ev.kappas[i] += d;
                        }
                    };
                    nudge(&mut ev, h);
                    let plus = records(&mut ev, i);
                    nudge(&mut ev, -2.0 * h);
                    let minus = records(&mut ev, i);
                    nudge(&mut ev, h);
                    let between = |r: &&ClearanceRecord| {
                        r.key >= clearance::pose_key(1) || r.key >= clearance::CHORD_KEYS
                    };
                    for r in base.iter().filter(between) {
                        let (Some(p), Some(m)) = (
                            find_clearance(&plus, r.stage, r.key),
                            find_clearance(&minus, r.stage, r.key),
                        ) else {
                            continue;
                        };
                        // Skip the kinks (a nearest side or region that changes within h).
                        if (p.value - 2.0 * r.value + m.value).abs() > 1e-7 {
                            continue;
                        }
                        let fd = (p.value - m.value) / (2.0 * h);
                        let g = if c < pb.vehicle.state_dim() {
                            r.grad[c]
                        } else {
                            r.grad_u
                        };
                        assert!(
                            (fd - g).abs() <= 1e-5 * (1.0 + fd.abs()),
                            "s {s} key {:#x} component {c}: {fd} vs {g}",
                            r.key
                        );
                        checked += 1;
                        chords +=
                            usize::from(r.key % clearance::pose_key(1) >= clearance::CHORD_KEYS);
                    }
                }
            }
        }
        assert!(checked > 100, "only {checked} comparisons");
        assert!(chords > 10, "only {chords} comparisons of chord records");
    }
}
