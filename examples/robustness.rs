//! SQP robustness over generated feasible scenarios (docs/ROBUSTNESS.md):
//! `cargo run --release --example robustness -- [COUNT] [FIRST_SEED] [--verbose] [--exact]`
//! (`--exact`: the exact obstacle model, `ObstacleModel::Exact`).
//!
//! Each scenario comes from `tractrix::scenario::random::feasible`, which only returns
//! scenarios with a known plan that passes the independent check with 0.3 m clearance; so a
//! run that does not end `optimal` and verified is a failure of the planner, not of the
//! scenario. Prints one line per scenario and the summary figures.

use std::time::Instant;
use tractrix::ocp::{ObstacleModel, Problem};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::scenario::random::{feasible, Options};
use tractrix::sqp::Settings;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "--verbose");
    let model = if args.iter().any(|a| a == "--exact") {
        ObstacleModel::Exact
    } else {
        ObstacleModel::Dilated
    };
    let nums: Vec<u64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let count = nums.first().copied().unwrap_or(200);
    let first = nums.get(1).copied().unwrap_or(0);
    let opts = Options::default();
    let settings = Settings::default();
    let mut iterations = Vec::new();
    let mut times = Vec::new();
    let mut converged = 0usize;
    let mut failures = Vec::new();
    let mut n_obstacles = 0usize;
    let mut resolves = 0usize;
    let mut total_length = 0.0;
    let t_all = Instant::now();
    for seed in first..first + count {
        let Some(sc) = feasible(seed, &opts) else {
            println!("seed {seed}: generator gave up");
            continue;
        };
        let pb = match sc.problem() {
            Ok(p) => Problem {
                obstacle_model: model,
                ..p
            },
            Err(e) => {
                println!("seed {seed}: invalid scenario: {e}");
                continue;
            }
        };
        n_obstacles += pb.obstacles.len();
        total_length += pb.road.length();
        let o = pipeline::run(&pb, &settings);
        let ok = o.checked.status == PlanStatus::Optimal && o.checked.verified;
        resolves += usize::from(o.checked.elastic_resolve);
        converged += usize::from(ok);
        iterations.push(o.checked.solution.iterations);
        times.push(o.checked.solution.solve_time_s);
        let line = format!(
            "seed {seed:4}: {:10} {:4} {:>18} N {:4} ds {:4} obstacles {} length {:6.1} m  {:3} it  {:7.3} s  cost {:.9e}{}",
            pb.vehicle_name(),
            pb.objective.alias(),
            o.checked.status,
            pb.n,
            pb.ds,
            pb.obstacles.len(),
            pb.road.length(),
            o.checked.solution.iterations,
            o.checked.solution.solve_time_s,
            o.checked.solution.cost,
            if o.checked.verified { "" } else { "  NOT verified" }
        ) + if o.checked.elastic_resolve { "  (elastic re-solve)" } else { "" };
        if verbose || !ok {
            println!("{line}");
        }
        if !ok {
            failures.push(line);
        }
    }
    let n = iterations.len();
    if n == 0 {
        println!("no scenarios");
        return;
    }
    let mut its = iterations.clone();
    its.sort_unstable();
    let q = |p: f64| its[((p * (n - 1) as f64).round() as usize).min(n - 1)];
    let mut ts = times.clone();
    ts.sort_by(f64::total_cmp);
    let worst = ts[n - 1];
    let median_t = ts[n / 2];
    println!();
    println!(
        "scenarios: {n} (seeds {first}..{}), {n_obstacles} obstacles, mean road length {:.1} m",
        first + count - 1,
        total_length / n as f64
    );
    println!(
        "converged to a verified optimum: {converged}/{n} = {:.1} %",
        100.0 * converged as f64 / n as f64
    );
    println!(
        "SQP iterations: min {} / p25 {} / median {} / p75 {} / p90 {} / max {}",
        its[0],
        q(0.25),
        q(0.5),
        q(0.75),
        q(0.9),
        its[n - 1]
    );
    let bins = [
        (1, 5),
        (6, 10),
        (11, 20),
        (21, 40),
        (41, 70),
        (71, 100),
        (101, usize::MAX),
    ];
    for (lo, hi) in bins {
        let c = its.iter().filter(|&&x| x >= lo && x <= hi).count();
        if c > 0 {
            let label = if hi == usize::MAX {
                format!("> {}", lo - 1)
            } else {
                format!("{lo}-{hi}")
            };
            println!(
                "  {label:>8} iterations: {c:4} {}",
                "#".repeat(c.div_ceil(2))
            );
        }
    }
    println!("runs that needed the elastic re-solve: {resolves}");
    println!("solve time: median {median_t:.3} s, worst {worst:.3} s (planning only)");
    println!(
        "wall time of the whole run: {:.1} s",
        t_all.elapsed().as_secs_f64()
    );
    if !failures.is_empty() {
        println!("not converged:");
        for f in failures {
            println!("  {f}");
        }
    }
}

trait VehicleName {
    fn vehicle_name(&self) -> &'static str;
}

impl VehicleName for tractrix::ocp::Problem {
    fn vehicle_name(&self) -> &'static str {
        tractrix::vehicle::PRESETS
            .iter()
            .find(|p| p.vehicle() == self.vehicle)
            .map_or("custom", |p| p.name)
    }
}
