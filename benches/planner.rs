//! Criterion benchmarks: the kernels (rollout with Jacobians, one nonlinear evaluation of an
//! iterate, one QP solve through the backend) and whole plans.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tractrix::ocp::{Evaluation, Evaluator, Objective};
use tractrix::scenario::builtin;
use tractrix::sqp::{self, initial_guess, Settings};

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
        g.bench_function(format!("{name} {}", objective.alias()), |b| {
            b.iter(|| {
                let mut backend = tractrix::qp::ClarabelBackend::default();
                sqp::solve(&problem, &settings, &mut backend)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, kernels, plans);
criterion_main!(benches);
