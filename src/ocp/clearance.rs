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
//! curvature too, the QP's rows on the stage's input). Between two poses a body moves along
//! its axis, so a vertex that is just ahead of a body's front (or just behind its rear) at
//! one pose may be level with its side at the next, and the body's corner would cut it in
//! between while both poses look clear. So the side line counts as reaching beyond either
//! end by the distance the vertex can move along the body's axis until the next pose
//! ([`sweep_factor`] times the rear axle's travel): that is where the vertex will be at the
//! next pose. The poses keep that reach short where the samples are far apart (on generated
//! obstructions at `ds` 0.2-0.5, a reach of one sample cost 0.2-52 % of the objective; see
//! docs/PERFORMANCE.md). Beyond that sweep the distance is the one from the end of the
//! extended side, so that the constraint's value is continuous in the
//! vertex's position and no violation appears or vanishes at once (a merit that jumps stalls
//! the SQP). A corner that moves towards an obstacle's side between samples cannot cross it
//! while it is outside at both (a half-plane is convex), so the corners need no such sweep.
//! This is the between-sample bound the issue asked for, computed, instead of widening the
//! obstacles in `s` by the spacing of the body points (which cost up to `spacing tan(angle)`
//! of room where a body side passes an obstacle corner at an angle).
//!
//! The gradients are exact: a corner's distance changes by the unit vector from the nearest
//! point of the polygon dotted with the corner's motion; with a vertex at body coordinates
//! `(a, b)` (fixed on the ground), `da = -t . dP/dz` and `db = -n . dP/dz`, where `P` is the
//! body point at `(a, b)` and `t`, `n` the body's axis and left normal.

use super::corridor::{Corridor, ObstacleShape, Side};
use crate::body::{BodyPoint, Gradient, VehicleFrame};
use crate::model::MAX_NZ;
use crate::vehicle::{Vehicle, MAX_UNITS};

/// One exact clearance constraint at one pose: an obstacle vertex against a body side, or
/// a body corner against an obstacle. The pose is a sample's or one between it and the next
/// (see [`Evaluator`](super::Evaluator)'s subdivision of the intervals).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClearanceRecord {
    /// The sample's stage in the QP (sample `stage + 1`).
    pub stage: usize,
    /// What it constrains, increasing within a stage: [`pose_key`] of the pose plus
    /// `vertex * MAX_UNITS + body` for a vertex, [`CORNER_KEYS`] `+ (obstacle * MAX_UNITS +
    /// body) * 4 + corner` for a corner.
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

/// Bound on how far a point fixed on the ground moves along a body's axis, relative to the
/// body, per metre driven by unit 1's rear axle: a towed axle moves at most `1 + kappa |M|`
/// times as fast (its hitch's speed, `kappa` the largest curvature and `M` the hitch offset
/// ahead of it), and the body's turning adds `kappa` times the point's distance from the axis
/// (half a width and the margin).
pub(crate) fn sweep_factor(vehicle: &Vehicle, margin: f64) -> f64 {
    let k = vehicle.max_curvature;
    let hitch = (0..vehicle.units() - 1)
        .map(|j| vehicle.link(j).0.abs())
        .fold(0.0, f64::max);
    let half = vehicle
        .bodies()
        .map(|b| 0.5 * vehicle.body_width(b))
        .fold(0.0, f64::max);
    (1.0 + k * hitch) * (1.0 + k * (half + margin))
}

/// The records of one pose with frame `fr` and stage `stage`, in key order: the vertex
/// records, then the corner records, against the corridor's obstacles and margin. `sweep`
/// is how far a vertex moves along a body until the next pose, with its gradient.
pub(crate) fn records(
    vehicle: &Vehicle,
    corridor: &Corridor,
    reach: (f64, f64),
    sweep: (f64, &Gradient),
    fr: &VehicleFrame,
    stage: usize,
    out: &mut Vec<ClearanceRecord>,
) {
    let margin = corridor.margin();
    vertex_records(vehicle, corridor, reach, sweep, fr, stage, out);
    corner_records(vehicle, &corridor.shapes, margin, fr, stage, out);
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

/// The records of one sample with frame `fr` and stage `stage`: every vertex of the corridor's
/// obstacles (ordered by `s`) whose foot lies within `(behind, ahead)` of the sample, against
/// every body within [`RECORD_REACH`] of its extent along its axis lengthened by `sweep` at
/// either end (`d_sweep` its gradient), appended to `out` in key order.
fn vertex_records(
    vehicle: &Vehicle,
    corridor: &Corridor,
    (behind, ahead): (f64, f64),
    (sweep, d_sweep): (f64, &Gradient),
    fr: &VehicleFrame,
    stage: usize,
    out: &mut Vec<ClearanceRecord>,
) {
    let (vertices, margin) = (&corridor.vertices, corridor.margin());
    let first = vertices.partition_point(|v| v.s < fr.s - behind);
    for (k, v) in vertices.iter().enumerate().skip(first) {
        if v.s > fr.s + ahead {
            break;
        }
        for body in vehicle.bodies() {
            let pose = fr.poses[body.0];
            let (sin, cos) = pose.theta.sin_cos();
            let (dx, dy) = (v.xy[0] - pose.x, v.xy[1] - pose.y);
            let along = dx * cos + dy * sin;
            let across = -dx * sin + dy * cos;
            let (rear, front) = vehicle.body_extent(body);
            let (rear, front) = (rear - sweep, front + sweep);
            let beyond = (rear - along).max(along - front);
            if beyond > RECORD_REACH {
                continue;
            }
            // The side facing an obstacle passed on its left is the vehicle's right side.
            let out_sign = match v.side {
                Side::Left => -1.0,
                Side::Right => 1.0,
            };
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
            // Derivatives of the vertex's body coordinates: those of the body point at the
            // vertex, turned into the body's frame and negated (the vertex itself is fixed).
            let jac = fr.point_jacobian(&BodyPoint {
                body,
                a: along,
                b: across,
            });
            let (axis, normal) = ([cos, sin], [-out_sign * sin, out_sign * cos]);
            let d_lateral = jac.map(|c| -fold * (normal[0] * c[0] + normal[1] * c[1]));
            let mut d_beyond = [0.0; MAX_NZ];
            for (d, (c, ds)) in d_beyond.iter_mut().zip(jac.iter().zip(d_sweep)) {
                let d_along = -(axis[0] * c[0] + axis[1] * c[1]);
                *d = if along > front { d_along } else { -d_along } - ds;
            }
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

/// How far beyond the ends of a body's sweep a vertex still gets a record, m: its value
/// there is below `margin - RECORD_REACH`, so no violation appears or vanishes with it.
const RECORD_REACH: f64 = 3.0;

/// The distance of a vertex from the facing side of a body's sweep (its side line between
/// the sweep's ends), from how far it lies `beyond` the nearer end (negative within them) and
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

    /// Every record's gradient against central differences of its value, on the obstacle
    /// scenario at states that put bodies next to, beyond and inside obstacles (so vertices
    /// level with a side, beyond its sweep, and corners near and inside the polygons).
    #[test]
    fn gradients_match_finite_differences() {
        let pb = crate::ocp::Problem {
            obstacle_model: crate::ocp::ObstacleModel::Exact,
            ..crate::scenario::builtin("paper-obstacles")
                .unwrap()
                .problem()
                .unwrap()
        };
        let corridor = Corridor::new(&pb);
        let line = &pb.road.line;
        let reach = reach_along(&pb.vehicle);
        let sweep = 0.3;
        let no_sweep_change = [0.0; MAX_NZ];
        let records_at = |s: f64, z: &State, out: &mut Vec<ClearanceRecord>| {
            out.clear();
            let fr = VehicleFrame::new(line, &pb.vehicle, s, z);
            let sw = (sweep, &no_sweep_change);
            records(&pb.vehicle, &corridor, reach, sw, &fr, 0, out);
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
