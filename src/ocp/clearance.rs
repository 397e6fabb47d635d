//! Exact clearance rows between the bodies and the obstacles.
//!
//! The clearance between a rectangle and a polygon is attained between a vertex of one and a
//! side of the other. So, at each sample, two kinds of constraint keep it at least the margin:
//!
//! - **Body corners against obstacles**: the distance, in the plane, from each corner of each
//!   body to each obstacle polygon near it (signed: negative inside).
//! - **Obstacle vertices against body sides**: the distance of each obstacle vertex from the
//!   long side of each body that faces it (the vehicle's right side for an obstacle passed on
//!   its left, and the other way round), for the vertices level with that side.
//!
//! Both are held at every sample and at poses between samples no more than 0.1 m apart
//! (the rollout from the sample with the interval's curvature; their records depend on that
//! curvature too, the QP's rows on the stage's input). Between two poses the bodies move, and
//! the clearance between two segments (a body side and an obstacle vertex's path relative to
//! the body, or a polygon side and a corner's path) is attained at an end of one of them. The
//! ends of the paths are the poses' records; the ends of the body sides, its corners, get a
//! third kind:
//!
//! - **Corners against vertex chords** ([`chord_records`]): where a corner of the facing side
//!   has its foot strictly between the places of an obstacle vertex at two consecutive poses,
//!   in the body's frame, its signed distance from the chord between them. The chord follows
//!   the vertex's path to within its sagitta (below 0.3 mm at 0.1 m on any curve the vehicle
//!   can drive).
//!
//! So a corner cannot cut a vertex between poses while both look clear, and no side has to
//! reach beyond its ends to prevent it (that reach, one pose's motion, cost up to 12 % of the
//! objective on generated obstructions; docs/PERFORMANCE.md). A corner that moves towards an
//! obstacle's side cannot cross it while it is outside at both poses (a half-plane is
//! convex). Beyond a side's ends the distance of a vertex is the one from the nearer corner,
//! so that the constraint's value is continuous in the vertex's position and no violation
//! appears or vanishes at once (a merit that jumps stalls the SQP); a chord record appears
//! where its corner's foot enters the chord, at the distance of a pose's place from that
//! corner, so with a violation no larger than that pose's own record's. This bounds the
//! motion between samples exactly, instead of widening the obstacles in `s` by the spacing
//! of the body points (which cost up to `spacing tan(angle)` of room where a body side
//! passes an obstacle corner at an angle).
//!
//! The gradients are exact: a corner's distance changes by the unit vector from the nearest
//! point of the polygon dotted with the corner's motion; with a vertex at body coordinates
//! `(a, b)` (fixed on the ground), `da = -t . dP/dz` and `db = -n . dP/dz`, where `P` is the
//! body point at `(a, b)` and `t`, `n` the body's axis and left normal.

use super::corridor::{Corridor, ObstacleShape, ObstacleVertex};
use crate::body::{BodyPoint, Gradient, VehicleFrame};
use crate::model::{StepJacobian, MAX_NZ};
use crate::vehicle::{Body, Vehicle, MAX_UNITS};

/// One exact clearance constraint at one pose: an obstacle vertex against a body side, or
/// a body corner against an obstacle. The pose is a sample's or one between it and the next
/// (see [`Evaluator`](super::Evaluator)'s subdivision of the intervals).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClearanceRecord {
    /// The sample's stage in the QP (sample `stage + 1`).
    pub stage: usize,
    /// What it constrains, increasing within a stage: `pose_key` of the pose plus
    /// `vertex * MAX_UNITS + body` for a vertex, [`CORNER_KEYS`] `+ (obstacle * MAX_UNITS +
    /// body) * 4 + corner` for a corner, [`CHORD_KEYS`] `+ (vertex * MAX_UNITS + body) * 2 +
    /// end` for a corner against the chord from this pose to the next.
    pub key: u64,
    /// `margin - distance`: positive when the two are closer than the margin (or overlap), m.
    pub value: f64,
    /// Gradient of `value` with respect to the state of the sample.
    pub grad: Gradient,
    /// Derivative of `value` with respect to the curvature held from the sample to the next
    /// (0 at the sample itself).
    pub grad_u: f64,
}

/// The key offset of the records of the `k`-th pose of a stage (0 the sample itself, then the
/// poses between it and the next sample in order).
pub fn pose_key(k: usize) -> u64 {
    (k as u64) << 32
}

impl ClearanceRecord {
    /// How far the vertex lies inside the margin (0 outside it).
    pub fn violation(&self) -> f64 {
        self.value.max(0.0)
    }
}

/// What the clearance records of a problem are taken against: its vehicle, the corridor's
/// obstacles and margin, and how far behind and ahead of a pose (`s`) an obstacle vertex
/// can meet a body.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clearances<'a> {
    /// The vehicle.
    pub vehicle: &'a Vehicle,
    /// The corridor, with the obstacles' shapes and vertices.
    pub corridor: &'a Corridor,
    /// `(behind, ahead)`, m.
    pub reach: (f64, f64),
}

impl Clearances<'_> {
    /// The records of one pose with frame `fr` and stage `stage`, in key order: the vertex
    /// records, then the corner records.
    pub(crate) fn records(&self, fr: &VehicleFrame, stage: usize, out: &mut Vec<ClearanceRecord>) {
        let margin = self.corridor.margin();
        vertex_records(self.vehicle, self.corridor, self.reach, fr, stage, out);
        corner_records(self.vehicle, &self.corridor.shapes, margin, fr, stage, out);
    }

    /// The chord records ([`chord_records`]) between the consecutive poses `a` and `b` of
    /// stage `stage` (`nz` state components), keyed `key + CHORD_KEYS + ...`.
    pub(crate) fn chords(
        &self,
        a: ChainedPose,
        b: ChainedPose,
        nz: usize,
        (stage, key): (usize, u64),
        out: &mut Vec<ClearanceRecord>,
    ) {
        chord_records(self, a, b, nz, (stage, key), out);
    }
}

/// Keys of corner records start here (above every vertex record's).
pub const CORNER_KEYS: u64 = 1 << 30;

/// The corner records of one sample: each corner of each body against each obstacle whose
/// bounding box lies within [`RECORD_REACH`] of it.
fn corner_records(
    vehicle: &Vehicle,
    shapes: &[ObstacleShape],
    margin: f64,
    fr: &VehicleFrame,
    stage: usize,
    out: &mut Vec<ClearanceRecord>,
) {
    for (j, shape) in shapes.iter().enumerate() {
        for body in vehicle.bodies() {
            let (rear, front) = vehicle.body_extent(body);
            let half = 0.5 * vehicle.body_width(body);
            let corners = [(rear, -half), (front, -half), (front, half), (rear, half)];
            for (c, &(a, b)) in corners.iter().enumerate() {
                let corner = BodyPoint { body, a, b };
                let q = fr.point(&corner);
                if shape.bbox.distance(q) > RECORD_REACH {
                    continue;
                }
                let Some((distance, away)) = signed_distance(&shape.polygon, q) else {
                    continue;
                };
                let jac = fr.point_jacobian(&corner);
                out.push(ClearanceRecord {
                    stage,
                    key: CORNER_KEYS + ((j * MAX_UNITS + body.0) * 4 + c) as u64,
                    value: margin - distance,
                    grad: jac.map(|col| -(away[0] * col[0] + away[1] * col[1])),
                    grad_u: 0.0,
                });
            }
        }
    }
}

/// The signed distance from `q` to a polygon (negative inside) and the unit direction in
/// which it grows fastest (away from the polygon's nearest point outside, towards it inside).
/// `None` for a polygon without a side.
fn signed_distance(polygon: &[[f64; 2]], q: [f64; 2]) -> Option<(f64, [f64; 2])> {
    let n = polygon.len();
    let mut best: Option<(f64, [f64; 2], [f64; 2])> = None;
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (polygon[k], polygon[(k + 1) % n]);
        // Crossing number for the inside test.
        if (a[1] > q[1]) != (b[1] > q[1]) {
            let x = a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > q[0] {
                inside = !inside;
            }
        }
        let e = [b[0] - a[0], b[1] - a[1]];
        let len2 = e[0] * e[0] + e[1] * e[1];
        if len2 == 0.0 {
            continue;
        }
        let t = (((q[0] - a[0]) * e[0] + (q[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0);
        let p = [a[0] + t * e[0], a[1] + t * e[1]];
        let d = (q[0] - p[0]).hypot(q[1] - p[1]);
        if best.is_none_or(|(bd, _, _)| d < bd) {
            // On the side itself the direction is the side's normal, pointing to q's side
            // (or outwards, by the polygon's orientation, when q is on it).
            let len = len2.sqrt();
            let normal = [e[1] / len, -e[0] / len];
            best = Some((d, p, normal));
        }
    }
    let (d, p, normal) = best?;
    let sign = if inside { -1.0 } else { 1.0 };
    let away = if d > 1e-12 {
        [sign * (q[0] - p[0]) / d, sign * (q[1] - p[1]) / d]
    } else {
        let area2: f64 = (0..n)
            .map(|k| {
                let (a, b) = (polygon[k], polygon[(k + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        // (e_y, -e_x) points out of a counter-clockwise polygon.
        let o = if area2 >= 0.0 { 1.0 } else { -1.0 };
        [o * normal[0], o * normal[1]]
    };
    Some((sign * d, away))
}

/// The corridor's obstacle vertices (with their indices) whose foot lies in `[lo, hi]`.
fn vertices_between(
    corridor: &Corridor,
    lo: f64,
    hi: f64,
) -> impl Iterator<Item = (usize, &ObstacleVertex)> {
    let first = corridor.vertices.partition_point(|v| v.s < lo);
    corridor
        .vertices
        .iter()
        .enumerate()
        .skip(first)
        .take_while(move |(_, v)| v.s <= hi)
}

/// The records of one pose with frame `fr` and stage `stage`: every vertex of the corridor's
/// obstacles (ordered by `s`) whose foot lies within `(behind, ahead)` of the pose, against
/// every body within [`RECORD_REACH`] of its extent along its axis, appended to `out` in key
/// order.
fn vertex_records(
    vehicle: &Vehicle,
    corridor: &Corridor,
    (behind, ahead): (f64, f64),
    fr: &VehicleFrame,
    stage: usize,
    out: &mut Vec<ClearanceRecord>,
) {
    let margin = corridor.margin();
    for (k, v) in vertices_between(corridor, fr.s - behind, fr.s + ahead) {
        for body in vehicle.bodies() {
            let (along, across) = body_coordinates(fr, v.xy, body);
            let (rear, front) = vehicle.body_extent(body);
            let beyond = (rear - along).max(along - front);
            if beyond > RECORD_REACH {
                continue;
            }
            let out_sign = v.side.facing_sign();
            // Beyond the far side the vertex is on the wrong side of the body but not in it:
            // its "distance" grows again from there (a fold, so that it stays continuous and a
            // vertex far off on that side, across a U-turn say, is no violation).
            let width = vehicle.body_width(body);
            let lateral = out_sign * across - 0.5 * width;
            let fold = if lateral < -width { -1.0 } else { 1.0 };
            let lateral = if fold < 0.0 {
                -2.0 * width - lateral
            } else {
                lateral
            };
            let (d_along, d_across) = body_coordinate_gradients(fr, body, along, across);
            let d_lateral = d_across.map(|d| fold * out_sign * d);
            let d_beyond = d_along.map(|d| if along > front { d } else { -d });
            let (distance, grad) = distance_to_side(beyond, lateral, &d_beyond, &d_lateral);
            out.push(ClearanceRecord {
                stage,
                key: (k * MAX_UNITS + body.0) as u64,
                value: margin - distance,
                grad: grad.map(|g| -g),
                grad_u: 0.0,
            });
        }
    }
}

/// A point fixed on the ground in a body's frame at one pose: how far it lies ahead of the
/// body's axle along its axis, and to its left.
fn body_coordinates(fr: &VehicleFrame, xy: [f64; 2], body: Body) -> (f64, f64) {
    let pose = fr.poses[body.0];
    let (sin, cos) = pose.theta.sin_cos();
    let (dx, dy) = (xy[0] - pose.x, xy[1] - pose.y);
    (dx * cos + dy * sin, -dx * sin + dy * cos)
}

/// The gradients of [`body_coordinates`] `(along, across)` with respect to the pose's state:
/// those of the body point there, turned into the body's frame and negated (the point itself
/// is fixed on the ground).
fn body_coordinate_gradients(
    fr: &VehicleFrame,
    body: Body,
    along: f64,
    across: f64,
) -> (Gradient, Gradient) {
    let (sin, cos) = fr.poses[body.0].theta.sin_cos();
    let jac = fr.point_jacobian(&BodyPoint {
        body,
        a: along,
        b: across,
    });
    (
        jac.map(|c| -(cos * c[0] + sin * c[1])),
        jac.map(|c| -(cos * c[1] - sin * c[0])),
    )
}

/// Keys of chord records start here (above every corner record's, below the next pose's).
pub const CHORD_KEYS: u64 = 1 << 31;

/// One pose given to [`chord_records`]: its frame, and the Jacobian of its state with
/// respect to the state of its stage's sample and the curvature held after it.
pub(crate) type ChainedPose<'a> = (&'a VehicleFrame, &'a StepJacobian);

/// The Jacobian of a state with respect to itself (and none on the curvature), for the pose
/// at a sample.
pub(crate) fn identity_step(nz: usize) -> StepJacobian {
    let mut jac = [[0.0; MAX_NZ + 1]; MAX_NZ];
    for (r, row) in jac.iter_mut().enumerate().take(nz) {
        row[r] = 1.0;
    }
    jac
}

/// The gradient `g` with respect to a pose's state, turned into one with respect to the
/// sample's state and (second) the curvature, through `jac` ([`ChainedPose`]).
pub(crate) fn chain(g: &Gradient, jac: &StepJacobian, nz: usize) -> (Gradient, f64) {
    let mut out = [0.0; MAX_NZ];
    let mut du = 0.0;
    for (row, gr) in jac.iter().zip(g).take(nz) {
        for c in 0..nz {
            out[c] += gr * row[c];
        }
        du += gr * row[nz];
    }
    (out, du)
}

/// The chord records between two consecutive poses `a` and `b` of stage `stage` (`nz` state
/// components), with keys `key + CHORD_KEYS + ...` in order, appended to `out`.
///
/// Between two poses an obstacle vertex moves relative to a body along a path that the chord
/// from its place at `a` to its place at `b` follows to within its sagitta (below 0.3 mm for
/// poses 0.1 m apart on any curve the vehicle can drive). The distance from that chord to the
/// body rectangle is the smaller of its ends' (the vertex records of the two poses) and of
/// the distances from the rectangle's corners to the chord. So where an end of the facing
/// side has its foot on the chord strictly between the two places, its signed distance from
/// the chord (positive when the chord passes outside the side) gets a record: the corner
/// cannot cut the vertex between the poses.
fn chord_records(
    Clearances {
        vehicle,
        corridor,
        reach: (behind, ahead),
    }: &Clearances,
    (fa, ja): ChainedPose,
    (fb, jb): ChainedPose,
    nz: usize,
    (stage, key): (usize, u64),
    out: &mut Vec<ClearanceRecord>,
) {
    let margin = corridor.margin();
    for (k, v) in vertices_between(corridor, fa.s - behind, fb.s + ahead) {
        let out_sign = v.side.facing_sign();
        for body in vehicle.bodies() {
            let width = vehicle.body_width(body);
            let (ua, xa) = body_coordinates(fa, v.xy, body);
            let (ub, xb) = body_coordinates(fb, v.xy, body);
            let (wa, wb) = (out_sign * xa - 0.5 * width, out_sign * xb - 0.5 * width);
            // Off the far side (see the fold of the vertex records) or too far out to matter.
            if wa.min(wb) < -width || wa.min(wb) > RECORD_REACH {
                continue;
            }
            let d = [ub - ua, wb - wa];
            let len2 = d[0] * d[0] + d[1] * d[1];
            if len2 == 0.0 {
                continue;
            }
            let (rear, front) = vehicle.body_extent(body);
            let len = len2.sqrt();
            let sign = if d[0] <= 0.0 { -1.0 } else { 1.0 };
            let mut places: Option<[(Gradient, f64); 4]> = None;
            for (end, uc) in [rear, front].into_iter().enumerate() {
                let e = [ua - uc, wa];
                let t = -(e[0] * d[0] + e[1] * d[1]) / len2;
                if t <= 0.0 || t >= 1.0 {
                    continue;
                }
                let f = d[0] * e[1] - d[1] * e[0];
                let sigma = sign * f / len;
                // Partial derivatives of sigma in (u_a, w_a, u_b, w_b).
                let q = f / (len2 * len);
                let partial = [
                    sign * (-wb / len + q * d[0]),
                    sign * ((ub - uc) / len + q * d[1]),
                    sign * (wa / len - q * d[0]),
                    sign * (-(ua - uc) / len - q * d[1]),
                ];
                let places = places.get_or_insert_with(|| {
                    let (a_along, a_across) = body_coordinate_gradients(fa, body, ua, xa);
                    let (b_along, b_across) = body_coordinate_gradients(fb, body, ub, xb);
                    [
                        chain(&a_along, ja, nz),
                        chain(&a_across.map(|g| out_sign * g), ja, nz),
                        chain(&b_along, jb, nz),
                        chain(&b_across.map(|g| out_sign * g), jb, nz),
                    ]
                });
                let mut grad = [0.0; MAX_NZ];
                let mut grad_u = 0.0;
                for (p, (g, gu)) in partial.iter().zip(places.iter()) {
                    for c in 0..nz {
                        grad[c] -= p * g[c];
                    }
                    grad_u -= p * gu;
                }
                out.push(ClearanceRecord {
                    stage,
                    key: key + CHORD_KEYS + ((k * MAX_UNITS + body.0) * 2 + end) as u64,
                    value: margin - sigma,
                    grad,
                    grad_u,
                });
            }
        }
    }
}

/// How far beyond the ends of a body a vertex still gets a record, m: its value
/// there is below `margin - RECORD_REACH`, so no violation appears or vanishes with it.
const RECORD_REACH: f64 = 3.0;

/// The distance of a vertex from the facing side of a body (its side line between the body's
/// ends), from how far it lies `beyond` the nearer end (negative within them) and
/// `lateral`ly outside the side line (negative inside), with its gradient. Within the ends
/// it is the lateral distance; beyond them, the distance from the end of the side (or, for a
/// vertex in line with the body, `beyond + lateral`), so that it is continuous everywhere.
fn distance_to_side(
    beyond: f64,
    lateral: f64,
    d_beyond: &Gradient,
    d_lateral: &Gradient,
) -> (f64, Gradient) {
    let mut grad = [0.0; MAX_NZ];
    if beyond <= 0.0 {
        return (lateral, *d_lateral);
    }
    if lateral <= 0.0 {
        for c in 0..MAX_NZ {
            grad[c] = d_beyond[c] + d_lateral[c];
        }
        return (beyond + lateral, grad);
    }
    let r = beyond.hypot(lateral);
    for c in 0..MAX_NZ {
        grad[c] = (beyond * d_beyond[c] + lateral * d_lateral[c]) / r;
    }
    (r, grad)
}

/// The record of `(stage, key)` in `records` (ordered by stage, then key), if there is one.
pub(crate) fn find(
    records: &[ClearanceRecord],
    stage: usize,
    key: u64,
) -> Option<&ClearanceRecord> {
    records
        .binary_search_by(|r| (r.stage, r.key).cmp(&(stage, key)))
        .ok()
        .map(|i| &records[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::State;
    use crate::ocp::corridor::reach_along;
    use crate::ocp::{ObstacleModel, Problem};

    /// The obstacle scenario under the exact obstacle model, and its corridor.
    fn exact_obstacles() -> (Problem, Corridor) {
        let pb = Problem {
            obstacle_model: ObstacleModel::Exact,
            ..crate::scenario::builtin("paper-obstacles")
                .unwrap()
                .problem()
                .unwrap()
        };
        let corridor = Corridor::new(&pb);
        (pb, corridor)
    }

    fn clearances<'a>(pb: &'a Problem, corridor: &'a Corridor) -> Clearances<'a> {
        Clearances {
            vehicle: &pb.vehicle,
            corridor,
            reach: reach_along(&pb.vehicle),
        }
    }

    /// Every record's gradient against central differences of its value, on the obstacle
    /// scenario at states that put bodies next to, beyond and inside obstacles (so vertices
    /// level with a side, beyond its ends, and corners near and inside the polygons).
    #[test]
    fn gradients_match_finite_differences() {
        let (pb, corridor) = exact_obstacles();
        let line = &pb.road.line;
        let cl = clearances(&pb, &corridor);
        let records_at = |s: f64, z: &State, out: &mut Vec<ClearanceRecord>| {
            out.clear();
            cl.records(&VehicleFrame::new(line, &pb.vehicle, s, z), 0, out);
        };
        let (mut base, mut plus, mut minus) = (Vec::new(), Vec::new(), Vec::new());
        let mut checked = 0;
        for &s in &[40.0, 55.0, 62.0, 80.0, 95.0, 110.0] {
            for &(ey, epsi, beta) in &[(0.0, 0.0, 0.0), (2.5, 0.2, -0.3), (-3.0, -0.3, 0.4)] {
                let mut z = pb.z0;
                z[0] = ey;
                z[1] = epsi;
                z[2] = beta;
                records_at(s, &z, &mut base);
                for c in 0..pb.vehicle.state_dim() {
                    let h = 1e-6;
                    let (mut zp, mut zm) = (z, z);
                    zp[c] += h;
                    zm[c] -= h;
                    records_at(s, &zp, &mut plus);
                    records_at(s, &zm, &mut minus);
                    for r in &base {
                        let (Some(p), Some(m)) =
                            (find(&plus, r.stage, r.key), find(&minus, r.stage, r.key))
                        else {
                            continue;
                        };
                        let fd = (p.value - m.value) / (2.0 * h);
                        // Skip the kinks (a nearest side or region that changes within h).
                        if (p.value - 2.0 * r.value + m.value).abs() > 1e-7 {
                            continue;
                        }
                        assert!(
                            (fd - r.grad[c]).abs() <= 1e-5 * (1.0 + fd.abs()),
                            "s {s} z {z:?} key {} component {c}: {fd} vs {}",
                            r.key,
                            r.grad[c]
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 100, "only {checked} comparisons");
    }

    /// Each chord record against the distance from its corner to the vertex's true path
    /// relative to the body between the two poses (200 poses of the model's own rollout, the
    /// vertex put into each body frame here), on the obstacle scenario with the bodies
    /// driving past the obstacles' vertices: equal to within the chord's sagitta.
    #[test]
    fn chords_follow_the_vertex_path_between_poses() {
        let (pb, corridor) = exact_obstacles();
        let (line, v) = (&pb.road.line, &pb.vehicle);
        let model = pb.model();
        let nz = model.nz();
        let cl = clearances(&pb, &corridor);
        let identity = identity_step(nz);
        let (step, fine) = (0.1, 200);
        let mut out = Vec::new();
        let mut checked = 0;
        for s in (300..1200).map(|k| 0.1 * k as f64) {
            for (ey, epsi, beta, kappa) in [(0.0, 0.0, 0.0, 0.05), (1.5, 0.1, -0.2, -0.08)] {
                let z = crate::model::state(&[ey, epsi, beta]);
                let fa = VehicleFrame::new(line, v, s, &z);
                let (zb, jb) = model.step_jac(line, s, step, &z, kappa);
                let fb = VehicleFrame::new(line, v, s + step, &zb);
                out.clear();
                cl.chords((&fa, &identity), (&fb, &jb), nz, (0, 0), &mut out);
                for r in &out {
                    let pair = ((r.key - CHORD_KEYS) / 2) as usize;
                    let (vertex, body) =
                        (&corridor.vertices[pair / MAX_UNITS], Body(pair % MAX_UNITS));
                    let (rear, front) = v.body_extent(body);
                    let corner_along = if (r.key - CHORD_KEYS).is_multiple_of(2) {
                        rear
                    } else {
                        front
                    };
                    let corner_across = vertex.side.facing_sign() * 0.5 * v.body_width(body);
                    // The vertex's path in the body's frame, and its distance from the corner.
                    let nearest = (0..=fine)
                        .map(|j| {
                            let h = step * j as f64 / fine as f64;
                            let zt = model.step_jac(line, s, h, &z, kappa).0;
                            let pose = VehicleFrame::new(line, v, s + h, &zt).poses[body.0];
                            let (dx, dy) = (vertex.xy[0] - pose.x, vertex.xy[1] - pose.y);
                            let (sin, cos) = pose.theta.sin_cos();
                            let along = dx * cos + dy * sin;
                            let across = -dx * sin + dy * cos;
                            (along - corner_along).hypot(across - corner_across)
                        })
                        .fold(f64::INFINITY, f64::min);
                    let chord = corridor.margin() - r.value;
                    assert!(
                        (chord.abs() - nearest).abs() <= 3e-4,
                        "s {s} key {:#x}: chord {chord} m, path {nearest} m",
                        r.key
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 20, "only {checked} chord records");
    }

    /// The signed distance to a square, inside and outside, with its direction.
    #[test]
    fn signed_distance_of_a_square() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let (d, u) = signed_distance(&sq, [3.0, 1.0]).unwrap();
        assert!((d - 1.0).abs() < 1e-12 && (u[0] - 1.0).abs() < 1e-12);
        let (d, u) = signed_distance(&sq, [3.0, 3.0]).unwrap();
        assert!((d - 2f64.sqrt()).abs() < 1e-12 && (u[1] - 0.5f64.sqrt()).abs() < 1e-12);
        let (d, u) = signed_distance(&sq, [1.5, 1.0]).unwrap();
        assert!((d + 0.5).abs() < 1e-12 && (u[0] - 1.0).abs() < 1e-12);
    }
}
