//! The interactive viewer `plan.html` (DESIGN "Interactive viewer"): one self-contained
//! file, the data embedded as JSON, plain JavaScript (`src/viewer.html`), nothing fetched.
//! Pan and zoom over the road, edges, obstacles, the swept envelope of each unit and the
//! axle paths; a slider over `s` (and play) that draws the vehicle at that sample and marks
//! the same `s` on the profiles; a readout of `s`, clearance and the joint angles; the
//! smallest clearance and any violation highlighted.
//!
//! The vehicle is drawn from per-unit poses: the file holds a list of units (name, colour,
//! extent behind and ahead of the unit's reference point, width) and per sample one pose
//! per unit, so a chain of more units needs no change of the page.

use crate::figures::{edge_stations, envelope_polygons, units};
use crate::metrics::{self, Metrics, ProfileColumn};
use crate::ocp::Problem;
use crate::pipeline::{Diagnosis, Outcome};
use crate::plan::Plan;
use crate::vehicle::Body;
use crate::verify::{CheckReport, ClearancePoint};
use geo::{Distance, Euclidean, LineString, Polygon};
use serde::Serialize;

const TEMPLATE: &str = include_str!("viewer.html");
const DATA_SLOT: &str = "/*TRACTRIX_DATA*/";

/// One plan shown in the viewer: what `plan` and `compare` pass from an [`Outcome`], and
/// what a driven motion (`drive`) passes from its plan, check and metrics.
#[derive(Debug, Clone, Copy)]
pub struct ViewerPlan<'a> {
    /// Shown in the plan selector (`j3`, `driven`).
    pub name: &'a str,
    /// `optimal`, `infeasible`, ...
    pub status: crate::pipeline::PlanStatus,
    /// True when the independent check passed.
    pub verified: bool,
    /// The motion, one row per sample.
    pub plan: &'a Plan,
    /// Its metrics (swept envelopes).
    pub metrics: &'a Metrics,
    /// Its independent check (smallest clearance and where).
    pub check: &'a CheckReport,
    /// Violated stretches.
    pub diagnosis: &'a [Diagnosis],
}

impl<'a> ViewerPlan<'a> {
    /// The plan of an outcome.
    pub fn from_outcome(name: &'a str, o: &'a Outcome) -> ViewerPlan<'a> {
        ViewerPlan {
            name,
            status: o.checked.status,
            verified: o.checked.verified,
            plan: &o.checked.plan,
            metrics: &o.metrics,
            check: &o.checked.check,
            diagnosis: &o.checked.diagnosis,
        }
    }
}

#[derive(Serialize)]
struct Data {
    title: String,
    subtitle: String,
    road: RoadData,
    obstacles: Vec<Vec<[f64; 2]>>,
    units: Vec<UnitData>,
    plans: Vec<PlanData>,
}

#[derive(Serialize)]
struct RoadData {
    reference: Vec<[f64; 2]>,
    left: Vec<[f64; 2]>,
    right: Vec<[f64; 2]>,
}

/// One unit: its rectangle relative to its pose.
#[derive(Serialize)]
struct UnitData {
    name: String,
    color: String,
    /// Extent behind the reference point, m.
    rear: f64,
    /// Extent ahead of it, m.
    front: f64,
    width: f64,
}

#[derive(Serialize)]
struct PlanData {
    name: String,
    status: crate::pipeline::PlanStatus,
    verified: bool,
    s: Vec<f64>,
    /// Per sample, one `[x, y, heading]` per unit.
    poses: Vec<Vec<[f64; 3]>>,
    /// Lateral offset of the first unit's reference point.
    e_y: Vec<f64>,
    /// Lateral offset of the last unit's axle.
    last_e_y: Vec<f64>,
    /// Per sample, the joint angles `beta_1 ..`.
    joint_angles: Vec<Vec<f64>>,
    /// Per sample, the smallest clearance of any unit to a road edge or obstacle, m.
    clearance: Vec<f64>,
    /// Per unit, the swept envelope's polygons.
    envelopes: Vec<Vec<Vec<[f64; 2]>>>,
    /// Where the swept region leaves the road.
    violations: Vec<Vec<[f64; 2]>>,
    /// `[s_start, s_end]` of every violated stretch.
    violated: Vec<[f64; 2]>,
    min_clearance: Option<ClearancePoint>,
}

/// `plan.html` for the plans of one problem (one for `plan`, one per objective for
/// `compare`, the driven motion for `drive`).
pub fn viewer_html(title: &str, subtitle: &str, problem: &Problem, plans: &[ViewerPlan]) -> String {
    let data = Data {
        title: title.to_string(),
        subtitle: subtitle.to_string(),
        road: road_data(problem, plans),
        obstacles: problem
            .obstacles
            .iter()
            .map(|o| o.polygon.clone())
            .collect(),
        units: units(&problem.vehicle)
            .iter()
            .map(|(body, name, color)| {
                let (rear, front) = problem.vehicle.body_extent(*body);
                UnitData {
                    name: name.to_string(),
                    color: color.to_hex(),
                    rear: -rear,
                    front,
                    width: problem.vehicle.body_width(*body),
                }
            })
            .collect(),
        plans: plans.iter().map(|p| plan_data(problem, p)).collect(),
    };
    // `</` inside the JSON would end the script element; `<\/` is the same JSON string.
    let json = serde_json::to_string(&data)
        .unwrap_or_else(|_| "{}".into())
        .replace("</", "<\\/");
    TEMPLATE.replacen(DATA_SLOT, &json, 1)
}

fn road_data(problem: &Problem, plans: &[ViewerPlan]) -> RoadData {
    let road = &problem.road;
    let v = &problem.vehicle;
    let s_first = plans
        .iter()
        .filter_map(|p| p.plan.samples.first())
        .map(|p| p.s)
        .fold(0.0, f64::min);
    let s_last = plans
        .iter()
        .filter_map(|p| p.plan.samples.last())
        .map(|p| p.s)
        .fold(road.length(), f64::max);
    let s_a = s_first - v.overall_length() - 2.0;
    let s_b = s_last + v.wheelbase + v.front_overhang + 2.0;
    let stations = edge_stations(road, s_a, s_b, 0.5);
    let at = |e: &dyn Fn(f64) -> f64| -> Vec<[f64; 2]> {
        stations
            .iter()
            .map(|&s| road.frame(s).offset(e(s)))
            .collect()
    };
    RoadData {
        reference: at(&|_| 0.0),
        left: at(&|s| road.left_width(s)),
        right: at(&|s| -road.right_width(s)),
    }
}

fn plan_data(problem: &Problem, p: &ViewerPlan) -> PlanData {
    let road = &problem.road;
    let samples = &p.plan.samples;
    let poses = samples
        .iter()
        .map(|smp| {
            problem
                .vehicle
                .bodies()
                .map(|body| {
                    let q = smp.pose(body);
                    [q.x, q.y, q.theta]
                })
                .collect()
        })
        .collect();
    let cut = |body: Body| move |c: &ProfileColumn| c.cuts[body.0];
    let outside = |c: &ProfileColumn, left: bool| {
        if left {
            let w = road.left_width(c.s);
            (c.e_max > w + 1e-6).then_some((w, c.e_max))
        } else {
            let w = -road.right_width(c.s);
            (c.e_min < w - 1e-6).then_some((c.e_min, w))
        }
    };
    let profile = &p.metrics.profile;
    let points = |polys: Vec<Vec<(f64, f64)>>| -> Vec<Vec<[f64; 2]>> {
        polys
            .into_iter()
            .map(|poly| poly.into_iter().map(|(x, y)| [x, y]).collect())
            .collect()
    };
    PlanData {
        name: p.name.to_string(),
        status: p.status,
        verified: p.verified,
        s: samples.iter().map(|x| x.s).collect(),
        poses,
        e_y: samples.iter().map(|x| x.z[0]).collect(),
        last_e_y: samples.iter().map(|x| x.trailer_e_y()).collect(),
        joint_angles: samples
            .iter()
            .map(|x| x.z[2..problem.vehicle.state_dim()].to_vec())
            .collect(),
        clearance: sample_clearances(problem, p.plan),
        envelopes: problem
            .vehicle
            .bodies()
            .map(|body| points(envelope_polygons(road, profile, cut(body))))
            .collect(),
        violations: [true, false]
            .iter()
            .flat_map(|&left| points(envelope_polygons(road, profile, |c| outside(c, left))))
            .collect(),
        violated: p.diagnosis.iter().map(|d| [d.s_start, d.s_end]).collect(),
        min_clearance: p.check.min_clearance_at.clone(),
    }
}

/// The smallest clearance of any unit at each sample: road edges along the normal
/// (sampled along the rectangle edges, within a centimetre), obstacles by polygon distance.
fn sample_clearances(problem: &Problem, plan: &Plan) -> Vec<f64> {
    let v = &problem.vehicle;
    let polys: Vec<Polygon<f64>> = problem
        .obstacles
        .iter()
        .map(|o| {
            Polygon::new(
                LineString::from(o.polygon.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                vec![],
            )
        })
        .collect();
    plan.samples
        .iter()
        .map(|smp| {
            v.bodies()
                .map(|body| {
                    let (pose, hint) = (smp.pose(body), v.axle_station_from(smp.s, body));
                    let never = [f64::INFINITY; 4];
                    let (_, _, left, right) =
                        metrics::rect_extremes(&problem.road, v, body, pose, hint, never);
                    let c = crate::vehicle::body_corners(v, body, pose);
                    let rect = Polygon::new(
                        LineString::from(c.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
                        vec![],
                    );
                    polys
                        .iter()
                        .map(|o| Euclidean.distance(&rect, o))
                        .fold(left.min(right), f64::min)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The colour of violations, as the page draws them.
pub const VIOLATION_HEX: &str = "#cc0000";

#[cfg(test)]
mod tests {
    #[test]
    fn template_has_one_data_slot_and_the_violation_colour() {
        assert_eq!(super::TEMPLATE.matches(super::DATA_SLOT).count(), 1);
        assert_eq!(crate::figures::VIOLATION.to_hex(), super::VIOLATION_HEX);
        assert!(super::TEMPLATE.contains(super::VIOLATION_HEX));
    }
}
