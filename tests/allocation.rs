//! The SQP inner loop allocates nothing once its buffers are warm: one more evaluation with
//! Jacobians, QP assembly and interior-point solve of the same problem, counted by a global
//! allocator that tallies this thread's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use tractrix::ocp::{Evaluation, Evaluator, Objective};
use tractrix::qp::{QpBackend, QpSolution, RiccatiBackend};
use tractrix::scenario::builtin;
use tractrix::sqp::{initial_guess, Settings, Subproblem};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Evaluates, assembles and solves around `kappas`; returns the allocations it made.
#[allow(clippy::too_many_arguments)]
fn round(
    problem: &tractrix::ocp::Problem,
    evaluator: &Evaluator<'_>,
    kappas: &[f64],
    ev: &mut Evaluation,
    sub: &mut Subproblem,
    backend: &mut RiccatiBackend,
    out: &mut QpSolution,
    settings: &Settings,
) -> u64 {
    let before = allocations();
    evaluator.evaluate(kappas, true, ev);
    sub.assemble(
        problem,
        evaluator,
        ev,
        settings.initial_trust,
        settings.penalty,
        settings,
    );
    // Solved or not (the first j5 QP, from a start far off its optimum, runs to the
    // iteration limit), the solve must have worked through its iterations in place.
    let _status = backend.solve(&sub.qp(), out);
    let made = allocations() - before;
    assert!(out.iterations > 0 && !out.x.is_empty());
    made
}

#[test]
fn evaluation_assembly_and_qp_solve_allocate_nothing_when_warm() {
    for (name, objective) in [
        ("paper-uturn", Objective::WeightedCentering),
        ("paper-uturn", Objective::MaxSideDeviation),
        ("paper-obstacles", Objective::WeightedCentering),
    ] {
        let mut problem = builtin(name).unwrap().problem().unwrap();
        problem.objective = objective;
        let settings = Settings::default();
        let evaluator = Evaluator::new(&problem).skipping_far_points(settings.activation_distance);
        let kappas = initial_guess(&problem);
        // A second iterate near the first, as the SQP's next one is: the same buffers must
        // serve it although its rows differ.
        let nudged: Vec<f64> = kappas.iter().map(|k| 0.999 * k).collect();
        let mut ev = Evaluation::default();
        let mut sub = Subproblem::new(&problem);
        let mut backend = RiccatiBackend::standalone();
        let mut out = QpSolution::default();
        let first = round(
            &problem,
            &evaluator,
            &kappas,
            &mut ev,
            &mut sub,
            &mut backend,
            &mut out,
            &settings,
        );
        assert!(first > 0, "the counter sees the first round's buffers");
        let again = round(
            &problem,
            &evaluator,
            &kappas,
            &mut ev,
            &mut sub,
            &mut backend,
            &mut out,
            &settings,
        );
        assert_eq!(
            again,
            0,
            "{name} {}: the warm round allocated",
            objective.alias()
        );
        let _ = round(
            &problem,
            &evaluator,
            &nudged,
            &mut ev,
            &mut sub,
            &mut backend,
            &mut out,
            &settings,
        );
        let back = round(
            &problem,
            &evaluator,
            &kappas,
            &mut ev,
            &mut sub,
            &mut backend,
            &mut out,
            &settings,
        );
        assert_eq!(back, 0, "{name} {}: returning allocated", objective.alias());
    }
}
