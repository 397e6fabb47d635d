//! The planner end to end on the paper's scenarios: every objective ends optimal and
//! verified, the paper's Table 3 is reproduced for j1-j3, and `path.csv` holds the exact
//! integration of its own `kappa` column.

use tractrix::ocp::Objective;
use tractrix::output::{path_csv, read_path_csv};
use tractrix::pipeline::{self, Outcome, PlanStatus};
use tractrix::scenario::builtin;
use tractrix::sqp::Settings;

fn plan(name: &str, objective: Objective) -> (tractrix::ocp::Problem, Outcome) {
    let mut problem = builtin(name).unwrap().problem().unwrap();
    problem.objective = objective;
    let o = pipeline::run(&problem, &Settings::default());
    println!(
        "{name} {}: {} verified={} it={} t={:.3}s max_left={:.3} max_right={:.3} aL-aR={:.1}",
        objective.alias(),
        o.checked.status,
        o.checked.verified,
        o.checked.solution.iterations,
        o.checked.solution.solve_time_s,
        o.metrics.max_left,
        o.metrics.max_right,
        o.metrics.area_left_minus_right
    );
    assert_eq!(
        o.checked.status,
        PlanStatus::Optimal,
        "{name} {}: {:?}",
        objective.alias(),
        o.checked.diagnosis
    );
    assert!(o.checked.verified);
    (problem, o)
}

fn within(x: f64, target: f64, tol: f64, what: &str) {
    assert!(
        (x - target).abs() <= tol,
        "{what}: {x:.3} is not within {tol} of the paper's {target}"
    );
}

#[test]
fn uturn_j1_reproduces_table3() {
    let (_, o) = plan("paper-uturn", Objective::TractorCentering);
    within(o.metrics.max_left, 8.34, 0.3, "j1 max left");
    within(o.metrics.area_left_minus_right, 312.0, 15.0, "j1 a_L - a_R");
}

#[test]
fn uturn_j2_reproduces_table3() {
    let (_, o) = plan("paper-uturn", Objective::TrailerCentering);
    within(o.metrics.max_right, 7.83, 0.4, "j2 max right");
    within(
        o.metrics.area_left_minus_right,
        -302.0,
        15.0,
        "j2 a_L - a_R",
    );
}

#[test]
fn uturn_j3_reproduces_table3_and_path_csv_is_exact() {
    let (problem, o) = plan("paper-uturn", Objective::WeightedCentering);
    within(o.metrics.max_left, 4.79, 0.3, "j3 max left");
    within(o.metrics.max_right, 4.82, 0.3, "j3 max right");
    within(o.metrics.area_left_minus_right, -5.0, 5.0, "j3 a_L - a_R");

    // Write, read back, and integrate the kappa column independently: the DESIGN spatial
    // model with RK4 at 0.01 m steps, split at the U-turn's curvature joints.
    let text = path_csv(&o.checked.plan);
    let plan = read_path_csv(&text, "path.csv", 2).unwrap();
    assert_eq!(plan.samples.len(), problem.n + 1);
    let (l2, m1) = (
        problem.vehicle.trailers[0].length,
        problem.vehicle.trailers[0].hitch_offset,
    );
    let k_arc = 0.065;
    let (j1, j2) = (42.934, 42.934 + std::f64::consts::PI / k_arc);
    let kg = |s: f64| if s > j1 && s < j2 { k_arc } else { 0.0 };
    let f = |g: f64, z: [f64; 3], k: f64| {
        let d = 1.0 - z[0] * g;
        let r = d / z[1].cos();
        [
            d * z[1].tan(),
            r * k - g,
            r * (k - z[2].sin() / l2 - (m1 / l2) * z[2].cos() * k),
        ]
    };
    let z0 = plan.samples[0].z;
    let mut z = [z0[0], z0[1], z0[2]];
    for i in 0..problem.n {
        let (a, b) = (plan.samples[i].s, plan.samples[i + 1].s);
        let k = plan.samples[i].kappa;
        // Sub-intervals that never straddle a joint.
        let mut cuts = vec![a];
        for j in [j1, j2] {
            if j > a && j < b {
                cuts.push(j);
            }
        }
        cuts.push(b);
        for w in cuts.windows(2) {
            let m = ((w[1] - w[0]) / 0.01).ceil() as usize;
            let h = (w[1] - w[0]) / m as f64;
            // The road curvature of this sub-interval (constant: no clothoids here).
            let curv = kg(0.5 * (w[0] + w[1]));
            for _ in 0..m {
                let k1 = f(curv, z, k);
                let k2 = f(curv, add(z, k1, 0.5 * h), k);
                let k3 = f(curv, add(z, k2, 0.5 * h), k);
                let k4 = f(curv, add(z, k3, h), k);
                for c in 0..3 {
                    z[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
                }
            }
        }
        let row = plan.samples[i + 1].z;
        for c in 0..3 {
            assert!(
                (row[c] - z[c]).abs() < 1e-6,
                "row {} state {c}: csv {} vs integrated {}",
                i + 1,
                row[c],
                z[c]
            );
        }
    }
}

fn add(z: [f64; 3], k: [f64; 3], h: f64) -> [f64; 3] {
    [z[0] + h * k[0], z[1] + h * k[1], z[2] + h * k[2]]
}

#[test]
fn uturn_j4_is_optimal_and_verified() {
    let (_, o) = plan("paper-uturn", Objective::MaxAxleDeviation);
    // The L-infinity optimum balances the two axles' largest offsets.
    let ey = o
        .checked
        .plan
        .samples
        .iter()
        .map(|p| p.z[0].abs())
        .fold(0.0, f64::max);
    let te = o
        .checked
        .plan
        .samples
        .iter()
        .map(|p| p.trailer_e_y().abs())
        .fold(0.0, f64::max);
    assert!(
        (ey - te).abs() < 1e-3,
        "axle maxima {ey} and {te} should balance"
    );
}

#[test]
fn uturn_j5_is_optimal_and_verified() {
    let (_, o) = plan("paper-uturn", Objective::MaxSideDeviation);
    // Minimising the largest side offset balances the left and right sweeps.
    assert!((o.metrics.max_left - o.metrics.max_right).abs() < 0.05);
}

#[test]
fn roundabout_all_objectives_are_optimal_and_verified() {
    for objective in Objective::ALL {
        plan("paper-roundabout", objective);
    }
}
