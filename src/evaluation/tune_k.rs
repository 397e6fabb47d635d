//! The paper's discrete search for the `K` of weighted-centering (its section 4.2): plan
//! with `j3` for every `K` of a grid on a set of roads, measure how unbalanced each swept
//! area is, and pick the `K` that balances best across the set.
//!
//! Criteria, per road and `K`: the paper's `|a_L - a_R|` (swept area left minus right of the
//! reference line, `(s, e)` plane) and, as a second view, `|max_left - max_right|`. The best
//! `K` across the set minimises the sum of `|a_L - a_R|` over the roads, among the `K` at
//! which every road's plan is a verified optimum. Per road, the signed `a_L - a_R` is also
//! interpolated linearly to its zero crossing, which locates the balance point between grid
//! values.

use super::batch::{par_map, Progress};
use crate::error::{short, Error, Result};
use crate::pipeline;
use crate::scenario::{InitialSpec, PlannerSpec, RoadSpec, Scenario, SegmentFile, VehicleSpec};
use crate::sqp::Settings;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Curvatures of the built-in `uturn-family`, 1/m.
pub const UTURN_FAMILY_CURVATURES: [f64; 4] = [0.04, 0.05, 0.065, 0.08];

/// Length of the straights before and after each U-turn of the family (those of the
/// paper's U-turn, whose horizon is 2 x 42.934 + pi / 0.065 = 134.2 m).
pub const UTURN_FAMILY_STRAIGHT: f64 = 42.934;

/// Half width of the family's roads, m (as the paper's U-turn; inside every radius).
pub const UTURN_FAMILY_WIDTH: f64 = 10.0;

/// Parses a K grid: `START:STOP:STEP` (both ends included) or a comma-separated list.
/// Every value must lie in [0, 1]; the result is ascending without duplicates.
pub fn parse_grid(text: &str) -> Result<Vec<f64>> {
    let bad = |m: String| Error::invalid("grid", m);
    let num = |t: &str| -> Result<f64> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("`{}` is not a number", t.trim())))
    };
    let mut ks: Vec<f64> = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(format!(
                "`{text}`: expected START:STOP:STEP (e.g. 0:1:0.05) or a list (0.4,0.45)"
            )));
        }
        let (a, b, h) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if h <= 0.0 {
            return Err(bad(format!("step must be positive, got {}", short(h))));
        }
        if b < a {
            return Err(bad(format!(
                "stop {} is below start {}",
                short(b),
                short(a)
            )));
        }
        let n = ((b - a) / h + 1e-9).floor() as usize;
        if n > 10_000 {
            return Err(bad(format!("{} values are too many", n + 1)));
        }
        // Rounded to 1e-9 so that 0.1 * 3 prints as 0.3.
        (0..=n)
            .map(|i| ((a + i as f64 * h) * 1e9).round() / 1e9)
            .collect()
    } else {
        text.split(',').map(num).collect::<Result<Vec<f64>>>()?
    };
    if ks.is_empty() {
        return Err(bad("no K values".into()));
    }
    if let Some(k) = ks.iter().find(|k| !(0.0..=1.0).contains(*k)) {
        return Err(bad(format!("K must lie in [0, 1], got {}", short(*k))));
    }
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    Ok(ks)
}

/// The built-in `uturn-family`: for every curvature and both turning directions, a U-turn
/// (180 degrees) between two straights, planned with weighted-centering for `vehicle` at
/// sampling distance `ds`. Names are `uturn-0.065-left` etc.
pub fn uturn_family(vehicle: &VehicleSpec, curvatures: &[f64], ds: f64) -> Vec<(String, Scenario)> {
    let mut out = Vec::with_capacity(2 * curvatures.len());
    for &k in curvatures {
        for (side, sign) in [("left", 1.0), ("right", -1.0)] {
            let name = format!("uturn-{k:.3}-{side}");
            out.push((
                name.clone(),
                Scenario {
                    base_dir: None,
                    name: Some(name),
                    vehicle: vehicle.clone(),
                    road: RoadSpec {
                        start: [0.0, 0.0],
                        heading: 0.0,
                        left_width: Some(UTURN_FAMILY_WIDTH.into()),
                        right_width: Some(UTURN_FAMILY_WIDTH.into()),
                        segments: vec![
                            SegmentFile::Line {
                                length: UTURN_FAMILY_STRAIGHT,
                            },
                            SegmentFile::Arc {
                                length: PI / k.abs(),
                                curvature: sign * k.abs(),
                            },
                            SegmentFile::Line {
                                length: UTURN_FAMILY_STRAIGHT,
                            },
                        ],
                        ..RoadSpec::default()
                    },
                    obstacles: vec![],
                    planner: PlannerSpec {
                        objective: "j3".into(),
                        k: 0.45,
                        ds,
                        horizon: None,
                        initial: InitialSpec::default(),
                        margin: None,
                        max_time: None,
                    },
                },
            ));
        }
    }
    out
}

/// One plan of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct KPoint {
    /// Index of the road in [`KSearch::roads`].
    pub road: usize,
    /// K.
    pub k: f64,
    /// Pipeline status.
    pub status: crate::pipeline::PlanStatus,
    /// True when the plan passed the independent check.
    pub verified: bool,
    /// `a_L - a_R`, m^2 (`(s, e)` plane).
    pub area_left_minus_right: f64,
    /// The same difference measured on the ground (`area_left_ground - area_right_ground`),
    /// m^2: a second convention, to show how much the choice of measure moves the best K.
    pub ground_left_minus_right: f64,
    /// `max_left`, m.
    pub max_left: f64,
    /// `max_right`, m.
    pub max_right: f64,
    /// Planning time, s.
    pub solve_time_s: f64,
    /// SQP iterations.
    pub sqp_iterations: usize,
}

impl KPoint {
    /// True when the plan is a verified optimum.
    pub fn ok(&self) -> bool {
        self.status == crate::pipeline::PlanStatus::Optimal && self.verified
    }

    /// The paper's criterion `|a_L - a_R|`.
    pub fn area_imbalance(&self) -> f64 {
        self.area_left_minus_right.abs()
    }

    /// `|max_left - max_right|`.
    pub fn max_imbalance(&self) -> f64 {
        (self.max_left - self.max_right).abs()
    }
}

/// The best K of one road.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadBest {
    /// Road name.
    pub road: String,
    /// Grid K with the smallest `|a_L - a_R|` (verified plans only).
    pub k_area: Option<f64>,
    /// That smallest `|a_L - a_R|`.
    pub area_imbalance: f64,
    /// Grid K with the smallest `|max_left - max_right|`.
    pub k_max: Option<f64>,
    /// That smallest `|max_left - max_right|`.
    pub max_imbalance: f64,
    /// K where the signed `a_L - a_R`, interpolated linearly between grid values, crosses
    /// zero (the first crossing), if it does.
    pub k_area_zero: Option<f64>,
}

/// The best K across all roads.
#[derive(Debug, Clone, PartialEq)]
pub struct OverallBest {
    /// The K minimising the sum of `|a_L - a_R|` over the roads.
    pub k: f64,
    /// That sum, m^2.
    pub area_sum: f64,
    /// The largest `|a_L - a_R|` of any road at that K, m^2.
    pub area_worst: f64,
    /// The K minimising the sum of `|max_left - max_right|`.
    pub k_max: f64,
    /// That sum, m.
    pub max_sum: f64,
    /// The K minimising the sum of the ground-area imbalance instead.
    pub k_ground: f64,
    /// That sum, m^2.
    pub ground_sum: f64,
    /// False when no K had a verified optimum on every usable road (then all plans were
    /// used).
    pub complete: bool,
    /// Number of roads the choice was made on (see [`KSearch::usable_roads`]).
    pub roads: usize,
}

/// All plans of a search: `points[road * ks.len() + j]` is road `road` at `ks[j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct KSearch {
    /// Road names.
    pub roads: Vec<String>,
    /// The K grid, ascending.
    pub ks: Vec<f64>,
    /// One point per road and K.
    pub points: Vec<KPoint>,
}

/// Runs weighted-centering for every road and K (in parallel) and collects the criteria.
/// Every problem is built (and validated) before anything is solved. `progress` hears of
/// every SQP iteration and every finished plan (labelled `ROAD K = k`).
pub fn search_k(
    roads: &[(String, Scenario)],
    ks: &[f64],
    settings: &Settings,
    threads: Option<usize>,
    progress: &(dyn Fn(Progress<'_, KPoint>) + Sync),
) -> Result<KSearch> {
    if roads.is_empty() {
        return Err(Error::invalid("scenarios", "no road to search K on"));
    }
    if ks.is_empty() {
        return Err(Error::invalid("grid", "no K values"));
    }
    let mut problems = Vec::with_capacity(roads.len() * ks.len());
    for (r, (name, sc)) in roads.iter().enumerate() {
        for &k in ks {
            let mut s = sc.clone();
            s.planner.objective = "j3".into();
            s.planner.k = k;
            let p = s.problem().map_err(|e| match e {
                Error::Invalid { field, message } => {
                    Error::invalid(format!("{name}: {field}"), message)
                }
                other => other,
            })?;
            problems.push((r, k, p));
        }
    }
    let points = par_map(&problems, threads, |(r, k, p)| {
        let plan = format!("{} K = {k}", roads[*r].0);
        let o = pipeline::run_observed(p, settings, &mut |log| {
            progress(Progress::Iteration { plan: &plan, log })
        });
        let pt = KPoint {
            road: *r,
            k: *k,
            status: o.checked.status,
            verified: o.checked.verified,
            area_left_minus_right: o.metrics.area_left_minus_right,
            ground_left_minus_right: o.metrics.area_left_ground - o.metrics.area_right_ground,
            max_left: o.metrics.max_left,
            max_right: o.metrics.max_right,
            solve_time_s: o.checked.solution.solve_time_s,
            sqp_iterations: o.checked.solution.iterations,
        };
        progress(Progress::Done {
            plan: &plan,
            result: &pt,
        });
        pt
    })?;
    Ok(KSearch {
        roads: roads.iter().map(|r| r.0.clone()).collect(),
        ks: ks.to_vec(),
        points,
    })
}

/// Smallest value and its index, the first on ties (deterministic).
fn argmin(values: impl Iterator<Item = (usize, f64)>) -> Option<(usize, f64)> {
    values.fold(None, |best, (i, v)| match best {
        Some((_, bv)) if bv <= v => best,
        _ if v.is_finite() => Some((i, v)),
        _ => best,
    })
}

impl KSearch {
    /// Road `road` at grid index `j`.
    pub fn point(&self, road: usize, j: usize) -> &KPoint {
        &self.points[road * self.ks.len() + j]
    }

    /// Roads with a verified optimum at one K at least: the set the best K is chosen for.
    /// A road on which the planner fails at every K says nothing about K.
    pub fn usable_roads(&self) -> Vec<usize> {
        (0..self.roads.len())
            .filter(|&r| (0..self.ks.len()).any(|j| self.point(r, j).ok()))
            .collect()
    }

    /// Roads without any verified plan, with the statuses they ended in.
    pub fn failed_roads(&self) -> Vec<(String, Vec<crate::pipeline::PlanStatus>)> {
        let usable = self.usable_roads();
        (0..self.roads.len())
            .filter(|r| !usable.contains(r))
            .map(|r| {
                let mut st: Vec<crate::pipeline::PlanStatus> = Vec::new();
                for j in 0..self.ks.len() {
                    let status = self.point(r, j).status;
                    if !st.contains(&status) {
                        st.push(status);
                    }
                }
                (self.roads[r].clone(), st)
            })
            .collect()
    }

    /// True when every usable road's plan at grid index `j` is a verified optimum.
    pub fn complete_at(&self, j: usize) -> bool {
        self.usable_roads().iter().all(|&r| self.point(r, j).ok())
    }

    /// The best K of every road.
    pub fn best_per_road(&self) -> Vec<RoadBest> {
        (0..self.roads.len())
            .map(|r| {
                let n = self.ks.len();
                let ok = |j: &usize| self.point(r, *j).ok();
                let area = argmin(
                    (0..n)
                        .filter(ok)
                        .map(|j| (j, self.point(r, j).area_imbalance())),
                );
                let max = argmin(
                    (0..n)
                        .filter(ok)
                        .map(|j| (j, self.point(r, j).max_imbalance())),
                );
                let mut zero = None;
                for j in 1..n {
                    let (a, b) = (self.point(r, j - 1), self.point(r, j));
                    if !(a.ok() && b.ok()) {
                        continue;
                    }
                    let (ya, yb) = (a.area_left_minus_right, b.area_left_minus_right);
                    if ya == 0.0 {
                        zero = Some(a.k);
                        break;
                    }
                    if ya * yb < 0.0 || yb == 0.0 {
                        zero = Some(a.k + (b.k - a.k) * ya / (ya - yb));
                        break;
                    }
                }
                RoadBest {
                    road: self.roads[r].clone(),
                    k_area: area.map(|(j, _)| self.ks[j]),
                    area_imbalance: area.map_or(f64::NAN, |(_, v)| v),
                    k_max: max.map(|(j, _)| self.ks[j]),
                    max_imbalance: max.map_or(f64::NAN, |(_, v)| v),
                    k_area_zero: zero,
                }
            })
            .collect()
    }

    /// The best K across the roads; `None` only when no plan at all was usable.
    pub fn best_overall(&self) -> Option<OverallBest> {
        let n = self.ks.len();
        let complete: Vec<usize> = (0..n).filter(|&j| self.complete_at(j)).collect();
        let (cands, is_complete) = if complete.is_empty() {
            ((0..n).collect::<Vec<_>>(), false)
        } else {
            (complete, true)
        };
        let mut roads = self.usable_roads();
        if roads.is_empty() {
            roads = (0..self.roads.len()).collect();
        }
        let sum = |j: usize, f: &dyn Fn(&KPoint) -> f64| -> f64 {
            roads.iter().map(|&r| f(self.point(r, j))).sum()
        };
        let (ja, area_sum) = argmin(cands.iter().map(|&j| (j, sum(j, &|p| p.area_imbalance()))))?;
        let (jm, max_sum) = argmin(cands.iter().map(|&j| (j, sum(j, &|p| p.max_imbalance()))))?;
        let (jg, ground_sum) = argmin(
            cands
                .iter()
                .map(|&j| (j, sum(j, &|p| p.ground_left_minus_right.abs()))),
        )?;
        let area_worst = roads
            .iter()
            .map(|&r| self.point(r, ja).area_imbalance())
            .fold(0.0, f64::max);
        Some(OverallBest {
            k: self.ks[ja],
            area_sum,
            area_worst,
            k_max: self.ks[jm],
            max_sum,
            k_ground: self.ks[jg],
            ground_sum,
            complete: is_complete,
            roads: roads.len(),
        })
    }

    /// Every plan as CSV, one row per road and K.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "road,k,area_left_minus_right,abs_area_left_minus_right,ground_left_minus_right,max_left,max_right,abs_max_left_minus_right,status,verified,solve_time_s,sqp_iterations\n",
        );
        for p in &self.points {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                self.roads[p.road],
                p.k,
                p.area_left_minus_right,
                p.area_imbalance(),
                p.ground_left_minus_right,
                p.max_left,
                p.max_right,
                p.max_imbalance(),
                p.status,
                p.verified,
                p.solve_time_s,
                p.sqp_iterations
            );
        }
        s
    }

    /// Markdown: the per-road best K, the best K across the set (compared with `paper_k`
    /// when given), and the full grid of `a_L - a_R`.
    pub fn to_markdown(&self, paper_k: Option<f64>) -> String {
        let mut s = String::new();
        let best = self.best_overall();
        if let Some(b) = &best {
            let _ = writeln!(
                s,
                "**Best K across the {} roads: {}** (sum of |a_L − a_R| = {:.1} m², worst road {:.1} m²){}{}.\n",
                b.roads,
                b.k,
                b.area_sum,
                b.area_worst,
                paper_k.map_or(String::new(), |k| format!("; the paper: {k}")),
                if b.complete {
                    ""
                } else {
                    "; NOTE: no K had a verified optimum on every road"
                }
            );
            for (road, statuses) in self.failed_roads() {
                let _ = writeln!(
                    s,
                    "Left out: **{road}**, no verified plan at any K (status {}).\n",
                    crate::pipeline::PlanStatus::list(&statuses)
                );
            }
            let _ = writeln!(
                s,
                "By the max-left / max-right balance instead: K = {} (sum of |max left − max right| = {:.2} m). By the ground areas instead of the (s, e) plane: K = {} (sum {:.1} m²).\n",
                b.k_max, b.max_sum, b.k_ground, b.ground_sum
            );
        }
        s.push_str("| road | best K by \\|a_L − a_R\\| | \\|a_L − a_R\\| there [m²] | zero crossing of a_L − a_R | best K by \\|max L − max R\\| | \\|max L − max R\\| there [m] |\n");
        s.push_str("|---|---:|---:|---:|---:|---:|\n");
        let fmt_k = |k: Option<f64>| k.map_or("—".to_string(), |k| format!("{k}"));
        let fmt_v = |v: f64, prec: usize| {
            if v.is_finite() {
                format!("{v:.prec$}")
            } else {
                "—".to_string()
            }
        };
        for rb in self.best_per_road() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                rb.road,
                fmt_k(rb.k_area),
                fmt_v(rb.area_imbalance, 1),
                rb.k_area_zero
                    .map_or("—".to_string(), |k| format!("{k:.3}")),
                fmt_k(rb.k_max),
                fmt_v(rb.max_imbalance, 2)
            );
        }
        s.push_str("\nSigned a_L − a_R [m²] for every road (columns) and K (rows); `*` marks a plan that is not a verified optimum:\n\n");
        let _ = write!(s, "| K |");
        for r in &self.roads {
            let _ = write!(s, " {r} |");
        }
        s.push('\n');
        s.push_str("|---:|");
        for _ in &self.roads {
            s.push_str("---:|");
        }
        s.push('\n');
        for (j, k) in self.ks.iter().enumerate() {
            let mark = if best.as_ref().is_some_and(|b| b.k == *k) {
                " ◀"
            } else {
                ""
            };
            let _ = write!(s, "| {k}{mark} |");
            for r in 0..self.roads.len() {
                let p = self.point(r, j);
                let _ = write!(
                    s,
                    " {:+.1}{} |",
                    p.area_left_minus_right,
                    if p.ok() { "" } else { "*" }
                );
            }
            s.push('\n');
        }
        s
    }
}
