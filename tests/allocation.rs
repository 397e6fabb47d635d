//! The SQP inner loop allocates nothing once its buffers are warm: one more evaluation with
//! Jacobians, QP assembly and interior-point solve of the same problem, counted by a global
//! allocator that tallies this thread's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use tractrix::ocp::{Evaluation, Evaluator, Objective, Problem};
use tractrix::qp::{QpBackend, RiccatiBackend, StageSolution};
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

/// The buffers of one SQP iteration for one problem.
struct Rig<'a> {
    problem: &'a Problem,
    settings: Settings,
    evaluator: Evaluator<'a>,
    ev: Evaluation,
    sub: Subproblem,
    backend: RiccatiBackend,
    out: StageSolution,
}

impl<'a> Rig<'a> {
    fn new(problem: &'a Problem) -> Rig<'a> {
        let settings = Settings::default();
        Rig {
            problem,
            evaluator: Evaluator::new(problem).skipping_far_points(settings.activation_distance),
            settings,
            ev: Evaluation::default(),
            sub: Subproblem::new(),
            backend: RiccatiBackend::default(),
            out: StageSolution::default(),
        }
    }

    /// Evaluates, assembles and solves around `kappas`; returns the allocations it made.
    fn round(&mut self, kappas: &[f64]) -> u64 {
        let before = allocations();
        self.evaluator.evaluate(kappas, true, &mut self.ev);
        let s = &self.settings;
        self.sub.assemble(
            self.problem,
            &self.evaluator,
            &self.ev,
            s.initial_trust,
            s.penalty,
            s,
        );
        // Solved or not (the first j5 QP, from a start far off its optimum, runs to the
        // iteration limit), the solve must have worked through its iterations in place.
        self.backend.solve(self.sub.qp(), &mut self.out, None);
        let made = allocations() - before;
        assert!(self.out.iterations > 0 && !self.out.u.is_empty());
        made
    }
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
        let kappas = initial_guess(&problem);
        // A second iterate near the first, as the SQP's next one is: the same buffers must
        // serve it although its rows differ.
        let nudged: Vec<f64> = kappas.iter().map(|k| 0.999 * k).collect();
        let mut rig = Rig::new(&problem);
        assert!(
            rig.round(&kappas) > 0,
            "the counter sees the first round's buffers"
        );
        let what = format!("{name} {}", objective.alias());
        assert_eq!(rig.round(&kappas), 0, "{what}: the warm round allocated");
        rig.round(&nudged);
        assert_eq!(rig.round(&kappas), 0, "{what}: returning allocated");
    }
}
