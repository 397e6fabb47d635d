//! Solves a built-in scenario with one objective and prints the SQP log and the metrics:
//! `cargo run --release --example solve -- paper-uturn j3`.

use tractrix::ocp::Objective;
use tractrix::qp::ClarabelBackend;
use tractrix::scenario::builtin;
use tractrix::sqp::{solve, Settings};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(|s| s.as_str()).unwrap_or("paper-uturn");
    let obj = args.get(2).map(|s| s.as_str()).unwrap_or("j3");
    let sc = builtin(name).unwrap();
    let mut pb = sc.problem().unwrap();
    pb.objective = Objective::parse(obj).unwrap();
    let mut be = ClarabelBackend::default();
    let st = Settings::default();
    let sol = solve(&pb, &st, &mut be);
    for h in &sol.history {
        println!("{:3} cost {:14.6} viol {:10.3e} step {:9.2e} pred {:10.3e} rho {:7.3} trust {:8.2e} {}", h.iteration, h.cost, h.violation, h.step, h.predicted, h.ratio, h.trust, h.accepted);
    }
    let maxe = sol
        .states
        .iter()
        .map(|z| z[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let mine = sol
        .states
        .iter()
        .map(|z| z[0])
        .fold(f64::INFINITY, f64::min);
    let maxt = sol
        .trailer_e
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    let mint = sol.trailer_e.iter().cloned().fold(f64::INFINITY, f64::min);
    let plan = tractrix::plan::Plan::new(
        &pb.road.line,
        &pb.vehicle,
        pb.s0,
        pb.ds,
        &sol.kappas,
        &sol.states,
    );
    let t = std::time::Instant::now();
    let m = tractrix::metrics::compute(&pb.road, &pb.vehicle, &pb.obstacles, &plan);
    println!("metrics in {:.3}s: max_left {:.3} max_right {:.3} aL {:.1} aR {:.1} aL-aR {:.1} ground {:.1} {:.1} clear {:.3} (tractor {:.2}/{:.2}, trailer {:.2}/{:.2})", t.elapsed().as_secs_f64(), m.max_left, m.max_right, m.area_left, m.area_right, m.area_left_minus_right, m.area_left_ground, m.area_right_ground, m.min_clearance, m.tractor.max_left, m.tractor.max_right, m.trailer.max_left, m.trailer.max_right);
    println!(
        "{:?} it {} qpit {} time {:.3}s cost {:.6} viol {:.2e} ey [{:.3},{:.3}] te [{:.3},{:.3}]",
        sol.status,
        sol.iterations,
        sol.qp_iterations,
        sol.solve_time_s,
        sol.cost,
        sol.violation_max,
        mine,
        maxe,
        mint,
        maxt
    );
}
