//! Criterion benchmarks: the kernels (rollout with Jacobians, one nonlinear evaluation of an
//! iterate, one QP solve with each backend) and whole plans.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tractrix::ocp::{Evaluation, Evaluator, Objective};
use tractrix::qp::{
    ClarabelBackend, CscMatrix, QpBackend, QpChoice, QpProblem, QpSolution, QpStatus,
    RiccatiBackend, StageLayout,
};
use tractrix::scenario::builtin;
use tractrix::sqp::{self, initial_guess, Settings};

/// An owned copy of one QP.
struct OwnedQp {
    p: CscMatrix,
    q: Vec<f64>,
    a: CscMatrix,
    b: Vec<f64>,
    n_eq: usize,
    layout: Option<StageLayout>,
}

impl OwnedQp {
    fn qp(&self) -> QpProblem<'_> {
        QpProblem {
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            n_eq: self.n_eq,
            layout: self.layout,
        }
    }
}

/// Keeps a copy of the first QP the SQP builds and solves every QP with Clarabel.
struct Capture {
    first: Option<OwnedQp>,
    inner: ClarabelBackend,
}

impl QpBackend for Capture {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        if self.first.is_none() {
            self.first = Some(OwnedQp {
                p: qp.p.clone(),
                q: qp.q.to_vec(),
                a: qp.a.clone(),
                b: qp.b.to_vec(),
                n_eq: qp.n_eq,
                layout: qp.layout,
            });
        }
        self.inner.solve(qp, out)
    }

    fn name(&self) -> &'static str {
        "capture"
    }
}

fn qp_kernels(c: &mut Criterion) {
    let mut problem = builtin("paper-uturn").unwrap().problem().unwrap();
    problem.objective = Objective::WeightedCentering;
    let mut cap = Capture {
        first: None,
        inner: ClarabelBackend::default(),
    };
    let _ = sqp::solve(&problem, &Settings::default(), &mut cap);
    let owned = cap.first.expect("the SQP solves at least one QP");
    let qp = owned.qp();
    let mut out = QpSolution::default();
    let mut g = c.benchmark_group("qp solve paper-uturn j3 first QP");
    g.sample_size(20);
    g.bench_function("clarabel", |b| {
        let mut be = ClarabelBackend::default();
        b.iter(|| be.solve(black_box(&qp), &mut out))
    });
    g.bench_function("riccati", |b| {
        let mut be = RiccatiBackend::standalone();
        b.iter(|| be.solve(black_box(&qp), &mut out))
    });
    g.finish();
}

fn kernels(c: &mut Criterion) {
    let problem = builtin("paper-uturn").unwrap().problem().unwrap();
    let model = problem.model();
    let kappas = initial_guess(&problem);
    c.bench_function("rollout+jacobians paper-uturn (N=1342)", |b| {
        b.iter(|| {
            let mut z = problem.z0;
            for (i, &k) in kappas.iter().enumerate() {
                let (zn, j) = model.step_jac(&problem.road.line, problem.s(i), problem.ds, &z, k);
                black_box(j);
                z = zn;
            }
            z
        })
    });
    let evaluator = Evaluator::new(&problem);
    let mut ev = Evaluation::default();
    c.bench_function("evaluate iterate paper-uturn (all body points)", |b| {
        b.iter(|| evaluator.evaluate(black_box(&kappas), true, &mut ev))
    });
    // As the SQP evaluates: point groups far from both bounds are not projected.
    let skipping =
        Evaluator::new(&problem).skipping_far_points(Settings::default().activation_distance);
    c.bench_function("evaluate iterate paper-uturn (far points skipped)", |b| {
        b.iter(|| skipping.evaluate(black_box(&kappas), true, &mut ev))
    });
}

fn plans(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (name, objective) in [
        ("paper-uturn", Objective::TractorCentering),
        ("paper-uturn", Objective::WeightedCentering),
        ("paper-roundabout", Objective::WeightedCentering),
    ] {
        let mut problem = builtin(name).unwrap().problem().unwrap();
        problem.objective = objective;
        let settings = Settings::default();
        for qp in QpChoice::ALL {
            g.bench_function(format!("{name} {} {}", objective.alias(), qp.name()), |b| {
                b.iter(|| sqp::solve(&problem, &settings, qp.backend().as_mut()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, kernels, qp_kernels, plans);
criterion_main!(benches);
