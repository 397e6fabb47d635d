//! Criterion benchmarks: the kernels (rollout with Jacobians, one nonlinear evaluation of an
//! iterate, the assembly of one QP, one QP solve with each backend) and whole plans.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tractrix::ocp::{Evaluation, Evaluator, Objective};
use tractrix::qp::{
    ClarabelBackend, IpmSettings, QpBackend, QpChoice, RiccatiBackend, StageSolution,
};
use tractrix::scenario::builtin;
use tractrix::sqp::{self, initial_guess, Settings, Subproblem};

fn qp_kernels(c: &mut Criterion) {
    // The first QP of the paper-uturn j3 SQP: around the initial guess, with the first trust
    // radius and penalty weight, from an evaluation that skips far points as the SQP's does.
    let mut problem = builtin("paper-uturn").unwrap().problem().unwrap();
    problem.objective = Objective::WeightedCentering;
    let settings = Settings::default();
    let evaluator = Evaluator::new(&problem).skipping_far_points(settings.activation_distance);
    let mut ev = Evaluation::default();
    evaluator.evaluate(&initial_guess(&problem), true, &mut ev);
    let mut sub = Subproblem::new();
    let (delta, mu) = (settings.initial_trust, settings.penalty);
    // Assembled once here too: the assembly bench may be filtered out.
    sub.assemble(&problem, &evaluator, &ev, delta, mu, &settings);
    c.bench_function("qp assembly paper-uturn j3 first QP", |b| {
        b.iter(|| sub.assemble(&problem, &evaluator, black_box(&ev), delta, mu, &settings))
    });
    let qp = sub.qp();
    let mut out = StageSolution::default();
    let mut g = c.benchmark_group("qp solve paper-uturn j3 first QP");
    g.sample_size(20);
    g.bench_function("clarabel", |b| {
        let mut be = ClarabelBackend::default();
        b.iter(|| be.solve(black_box(qp), &mut out, None))
    });
    g.bench_function("riccati", |b| {
        // Cold: solving the same QP again would start warm from its own solution.
        let mut be = RiccatiBackend::with_settings(IpmSettings {
            warm_start: false,
            ..IpmSettings::default()
        });
        b.iter(|| be.solve(black_box(qp), &mut out, None))
    });
    g.bench_function("riccati warm from its own solution", |b| {
        let mut be = RiccatiBackend::default();
        b.iter(|| be.solve(black_box(qp), &mut out, None))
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

/// The cases of `tractrix bench`: every paper scenario with every objective (the obstacle
/// scenario with j3) and the tight junction with every objective, with the default backend,
/// and three of them with Clarabel too.
fn plans(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    let mut cases: Vec<(&str, Objective)> = Vec::new();
    for name in ["paper-uturn", "paper-roundabout"] {
        cases.extend(Objective::ALL.iter().map(|&o| (name, o)));
    }
    cases.push(("paper-obstacles", Objective::WeightedCentering));
    cases.extend(Objective::ALL.iter().map(|&o| ("junction-right90", o)));
    for (name, objective) in cases {
        let mut problem = builtin(name).unwrap().problem().unwrap();
        problem.objective = objective;
        let settings = Settings::default();
        let compare = matches!(
            (name, objective),
            ("paper-uturn", Objective::TractorCentering)
                | ("paper-uturn", Objective::WeightedCentering)
                | ("paper-roundabout", Objective::WeightedCentering)
        );
        for qp in QpChoice::ALL {
            if qp != QpChoice::default() && !compare {
                continue;
            }
            g.bench_function(format!("{name} {} {}", objective.alias(), qp.name()), |b| {
                b.iter(|| sqp::solve(&problem, &settings, qp.backend().as_mut()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, kernels, qp_kernels, plans);
criterion_main!(benches);
