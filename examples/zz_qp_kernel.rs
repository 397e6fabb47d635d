use tractrix::ocp::Objective;
use tractrix::qp::*;
use tractrix::scenario::builtin;
use tractrix::sqp::{self, Settings};
struct Cap { first: Option<(CscMatrix, Vec<f64>, CscMatrix, Vec<f64>, usize, Option<StageLayout>)>, inner: ClarabelBackend }
impl QpBackend for Cap {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        if self.first.is_none() { self.first = Some((qp.p.clone(), qp.q.to_vec(), qp.a.clone(), qp.b.to_vec(), qp.n_eq, qp.layout)); }
        self.inner.solve(qp, out)
    }
    fn name(&self) -> &'static str { "cap" }
}
fn main() {
    let obj = std::env::args().nth(1).unwrap_or("j3".into());
    let mut problem = builtin("paper-uturn").unwrap().problem().unwrap();
    problem.objective = Objective::parse(&obj).unwrap();
    let mut cap = Cap { first: None, inner: ClarabelBackend::default() };
    let _ = sqp::solve(&problem, &Settings::default(), &mut cap);
    let (p, q, a, b, n_eq, layout) = cap.first.unwrap();
    let qp = QpProblem { p: &p, q: &q, a: &a, b: &b, n_eq, layout };
    let mut be = RiccatiBackend::standalone();
    let mut out = QpSolution::default();
    let st = be.solve(&qp, &mut out);
    let reps: usize = std::env::args().nth(2).map(|v| v.parse().unwrap()).unwrap_or(100);
    for p in tractrix::qp::PROF.iter() { p.store(0, std::sync::atomic::Ordering::Relaxed); }
    let t = std::time::Instant::now();
    for _ in 0..reps { be.solve(&qp, &mut out); }
    let dt = t.elapsed().as_secs_f64() / reps as f64;
    let names = ["build", "residuals", "factor(all)", "newton(all)", "gather", "stage solve", "riccati factor", "-"];
    for (i, p) in tractrix::qp::PROF.iter().enumerate() { println!("{:>16}: {:.3} ms/solve", names[i], p.load(std::sync::atomic::Ordering::Relaxed) as f64 / 1e6 / reps as f64); }
    println!("{st:?} {} it, {:.3} ms/solve, m_in {}", out.iterations, dt * 1e3, a.m - n_eq);
}
