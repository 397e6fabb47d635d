// scratch probe (not committed)
use tractrix::qp::{QpBackend, StageQp, StageSolution, QpStatus, RiccatiBackend, ClarabelBackend};
use tractrix::scenario::Scenario;
use tractrix::sqp::{solve, Settings};
use tractrix::ocp::Objective;
use std::time::Instant;

struct Probe { inner: RiccatiBackend, reference: Option<ClarabelBackend>, log: Vec<String> }
impl QpBackend for Probe {
    fn solve(&mut self, qp: &StageQp, out: &mut StageSolution, d: Option<Instant>) -> QpStatus {
        let t = Instant::now();
        let st = self.inner.solve(qp, out, d);
        let el = t.elapsed().as_secs_f64();
        let mut extra = String::new();
        if let Some(r) = &mut self.reference {
            let mut o2 = StageSolution::default();
            let t2 = Instant::now();
            let st2 = r.solve(qp, &mut o2, None);
            let du = out.u.iter().zip(&o2.u).map(|(a,b)| (a-b).abs()).fold(0.0, f64::max);
            extra = format!(" | clarabel {:?} it {} {:.4}s obj {:.9e} vs {:.9e} du {:.2e}", st2, o2.iterations, t2.elapsed().as_secs_f64(), qp.objective(&o2), qp.objective(out), du);
        }
        self.log.push(format!("qp n {} rows {} it {} {:?} {:.4}s fail {:?}{}", qp.n, qp.rows.len(), out.iterations, st, el, self.inner.last_failure(), extra));
        st
    }
    fn name(&self) -> &'static str { "probe" }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = if let Some(b) = tractrix::scenario::builtin(&args[1]) { b } else { Scenario::from_file(std::path::Path::new(&args[1])).unwrap() };
    let mut pb = sc.problem().unwrap();
    if let Some(o) = args.get(2) { pb.objective = Objective::parse(o).unwrap(); }
    let cmp = args.iter().any(|a| a == "cmp");
    let mut be = Probe { inner: RiccatiBackend::default(), reference: cmp.then(ClarabelBackend::default), log: vec![] };
    let st = Settings::default();
    let sol = solve(&pb, &st, &mut be);
    for h in &sol.history {
        println!("{:3} cost {:14.6} viol {:10.3e} step {:9.2e} pred {:10.3e} rho {:7.3} trust {:8.2e} {}", h.iteration, h.cost, h.violation, h.step, h.predicted, h.ratio, h.trust, h.accepted);
    }
    for l in &be.log { println!("{l}"); }
    println!("{:?} it {} qpit {} time {:.3}s cost {:.9} eval {:.3} asm {:.3} qp {:.3} N {}", sol.status, sol.iterations, sol.qp_iterations, sol.solve_time_s, sol.cost, sol.timing.evaluate_s, sol.timing.assemble_s, sol.timing.qp_s, pb.n);
}
