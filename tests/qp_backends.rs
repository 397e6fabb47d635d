//! The stage-wise Riccati interior-point backend against Clarabel: on every QP the planner
//! builds for the paper's scenarios, on random small stage QPs, and on QPs it must refuse.
//! (Whole plans with either backend are compared in `speed_regression.rs`.)

use proptest::prelude::*;
use tractrix::ocp::Objective;
use tractrix::qp::{
    ClarabelBackend, CscMatrix, QpBackend, QpProblem, QpSolution, QpStatus, RiccatiBackend,
    StageLayout, TripletBuilder,
};
use tractrix::scenario::builtin;
use tractrix::sqp::{self, Settings};

/// Largest differences seen between the two backends over a sequence of QPs.
#[derive(Debug, Default, Clone)]
struct Diffs {
    qps: usize,
    /// QPs Clarabel solved.
    solved: usize,
    /// Of those, the ones the Riccati backend also solved.
    both: usize,
    x: f64,
    /// The curvature-step block of the primal solution.
    kappa: f64,
    objective: f64,
    corridor_dual: f64,
    max_corridor_dual: f64,
    clarabel_iterations: u64,
    riccati_iterations: u64,
    riccati_failures: Vec<String>,
    clarabel_s: f64,
    riccati_s: f64,
}

/// Solves every QP with Clarabel (whose solution the SQP continues with) and with the
/// Riccati backend, recording how far apart they are.
struct Compare {
    reference: ClarabelBackend,
    riccati: RiccatiBackend,
    other: QpSolution,
    diffs: Diffs,
}

/// Tolerance of both backends in the QP-by-QP comparisons: at the default 1e-9 the two
/// solutions of a QP differ by up to ~1e-5 relative (each is that far from the exact one,
/// as tighter tolerances show), so agreement to 1e-6 is checked on solutions accurate enough
/// to have it.
const TIGHT: f64 = 1e-11;

impl Compare {
    fn new() -> Compare {
        let mut riccati = RiccatiBackend::standalone();
        riccati.tolerance = TIGHT;
        Compare {
            reference: ClarabelBackend {
                tolerance: TIGHT,
                ..ClarabelBackend::default()
            },
            riccati,
            other: QpSolution::default(),
            diffs: Diffs::default(),
        }
    }
}

fn objective(qp: &QpProblem<'_>, x: &[f64]) -> f64 {
    0.5 * qp.p.quad_form_upper(x) + qp.q.iter().zip(x).map(|(a, b)| a * b).sum::<f64>()
}

/// Rows that hold an elastic slack (the corridor rows whose multipliers the SQP reads).
fn slack_rows(qp: &QpProblem<'_>) -> Vec<usize> {
    let mut rows = Vec::new();
    if let Some(l) = qp.layout {
        for c in l.slack_offset..l.slack_offset + l.slacks {
            for k in qp.a.colptr[c]..qp.a.colptr[c + 1] {
                let r = qp.a.rowval[k];
                // The corridor row, not the slack's own bound row.
                let others = (0..qp.a.n).any(|cc| {
                    cc != c && (qp.a.colptr[cc]..qp.a.colptr[cc + 1]).any(|kk| qp.a.rowval[kk] == r)
                });
                if others {
                    rows.push(r);
                }
            }
        }
    }
    rows
}

fn compare(qp: &QpProblem<'_>, a: &QpSolution, b: &QpSolution, d: &mut Diffs) {
    let xs = a.x.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    d.x = d.x.max(
        a.x.iter()
            .zip(&b.x)
            .fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()))
            / xs,
    );
    if let Some(l) = qp.layout {
        let block = l.kappa_offset..l.kappa_offset + l.stages - 1;
        let ks = a.x[block.clone()]
            .iter()
            .fold(1e-3_f64, |m, v| m.max(v.abs()));
        let dk = block.fold(0.0_f64, |m, c| m.max((a.x[c] - b.x[c]).abs()));
        d.kappa = d.kappa.max(dk / ks);
    }
    let (fa, fb) = (objective(qp, &a.x), objective(qp, &b.x));
    d.objective = d.objective.max((fa - fb).abs() / fa.abs().max(1.0));
    let rows = slack_rows(qp);
    let ys = rows.iter().fold(1.0_f64, |m, &r| m.max(a.y[r].abs()));
    let worst = rows
        .iter()
        .fold(0.0_f64, |m, &r| m.max((a.y[r] - b.y[r]).abs()));
    d.corridor_dual = d.corridor_dual.max(worst / ys);
    let (ma, mb) = rows.iter().fold((0.0_f64, 0.0_f64), |(p, q), &r| {
        (p.max(a.y[r]), q.max(b.y[r]))
    });
    d.max_corridor_dual = d.max_corridor_dual.max((ma - mb).abs() / ma.abs().max(1.0));
}

impl QpBackend for Compare {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        let t0 = std::time::Instant::now();
        let st = self.reference.solve(qp, out);
        let t1 = std::time::Instant::now();
        let sr = self.riccati.solve(qp, &mut self.other);
        let d = &mut self.diffs;
        d.clarabel_s += (t1 - t0).as_secs_f64();
        d.riccati_s += t1.elapsed().as_secs_f64();
        d.qps += 1;
        if st == QpStatus::Solved {
            d.solved += 1;
            d.clarabel_iterations += u64::from(out.iterations);
            d.riccati_iterations += u64::from(self.other.iterations);
            if sr == QpStatus::Solved {
                d.both += 1;
                compare(qp, out, &self.other, d);
            } else {
                d.riccati_failures.push(format!(
                    "{sr:?} after {} iterations ({:?})",
                    self.other.iterations,
                    self.riccati.last_failure()
                ));
            }
        }
        st
    }

    fn name(&self) -> &'static str {
        "compare"
    }
}

fn problem(name: &str, objective: Objective) -> tractrix::ocp::Problem {
    let mut p = builtin(name).unwrap().problem().unwrap();
    p.objective = objective;
    p
}

/// What a QP-by-QP comparison must show.
struct Expect {
    /// Least share of the QPs Clarabel solves that the standalone Riccati backend solves too
    /// (the default backend hands the others to Clarabel).
    solved_share: f64,
    /// Largest relative difference of the primal solutions; `None` where the QPs leave it
    /// ill-determined (the L-infinity objectives and the obstacle QPs are nearly linear
    /// programs: a plateau of near-optimal steps that only the tiny curvature penalty
    /// separates, so solutions whose objectives agree to 1e-10 still differ by ~1e-2).
    x: Option<f64>,
}

/// Every QP of a whole plan, solved by both backends.
fn same_qps(name: &str, objective: Objective, expect: Expect) {
    let p = problem(name, objective);
    let mut cmp = Compare::new();
    let sol = sqp::solve(&p, &Settings::default(), &mut cmp);
    let d = cmp.diffs;
    println!(
        "{name} {}: {:?}, {} QPs, Clarabel {:.1} it/QP, Riccati {:.1} it/QP, {d:?}",
        objective.alias(),
        sol.status,
        d.qps,
        d.clarabel_iterations as f64 / d.solved.max(1) as f64,
        d.riccati_iterations as f64 / d.solved.max(1) as f64,
    );
    assert!(d.solved > 0);
    assert!(
        d.both as f64 >= expect.solved_share * d.solved as f64,
        "{} of {} solved: {:?}",
        d.both,
        d.solved,
        d.riccati_failures
    );
    if let Some(tol) = expect.x {
        assert!(d.x <= tol, "primal solutions differ by {:e}", d.x);
    }
    assert!(
        d.objective <= 1e-9,
        "objectives differ by {:e}",
        d.objective
    );
    assert!(
        d.max_corridor_dual <= 1e-6,
        "largest corridor multipliers differ by {:e}",
        d.max_corridor_dual
    );
    assert!(
        d.corridor_dual <= 1e-4,
        "corridor multipliers differ by {:e}",
        d.corridor_dual
    );
}

/// The least-squares objectives: every QP solved, solutions equal to 1e-5 of their largest
/// entry (observed: up to 2e-6 with objectives agreeing to 1e-12, i.e. both within the
/// optimality tolerance of weakly curved directions); the plans built from them agree to
/// 1e-9 (see the whole-plan tests).
const WELL_POSED: Expect = Expect {
    solved_share: 1.0,
    x: Some(1e-5),
};

/// The L-infinity objectives: nearly linear QPs, some left to the fallback, solutions
/// ill-determined (see [`Expect::x`]).
const L_INFINITY: Expect = Expect {
    solved_share: 0.8,
    x: None,
};

#[test]
fn uturn_j1_qps_match_clarabel() {
    same_qps("paper-uturn", Objective::TractorCentering, WELL_POSED);
}

#[test]
fn uturn_j3_qps_match_clarabel() {
    same_qps("paper-uturn", Objective::WeightedCentering, WELL_POSED);
}

#[test]
fn roundabout_j3_qps_match_clarabel() {
    same_qps("paper-roundabout", Objective::WeightedCentering, WELL_POSED);
}

#[test]
fn uturn_j4_qps_match_clarabel() {
    same_qps("paper-uturn", Objective::MaxAxleDeviation, L_INFINITY);
}

#[test]
fn uturn_j5_qps_match_clarabel() {
    same_qps("paper-uturn", Objective::MaxSideDeviation, L_INFINITY);
}

#[test]
fn obstacles_j3_qps_match_clarabel() {
    // The hardest QPs: many violated elastic rows at a large penalty weight. The standalone
    // method needs up to its iteration limit on half of them; the default backend falls
    // back to Clarabel there.
    let expect = Expect {
        solved_share: 0.4,
        x: None,
    };
    same_qps("paper-obstacles", Objective::WeightedCentering, expect);
}

/// A random QP with the SQP's stage structure.
#[derive(Debug, Clone)]
struct StageQp {
    p: CscMatrix,
    q: Vec<f64>,
    a: CscMatrix,
    b: Vec<f64>,
    n_eq: usize,
    layout: StageLayout,
}

impl StageQp {
    fn qp(&self) -> QpProblem<'_> {
        QpProblem {
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            n_eq: self.n_eq,
            layout: Some(self.layout),
        }
    }
}

/// Builds a stage QP from a stream of numbers in [-1, 1] (consumed cyclically).
fn stage_qp(n: usize, epigraph: bool, corridor: usize, r: &[f64]) -> StageQp {
    let mut k = 0;
    let mut next = || {
        k += 1;
        r[(k - 1) % r.len()]
    };
    let zi = |i: usize, c: usize| 3 * (i - 1) + c;
    let ki = |i: usize| 3 * n + i - 1;
    let base = 4 * n - 1 + usize::from(epigraph);
    let t = 4 * n - 1;
    let mut pt = TripletBuilder::default();
    let mut at = TripletBuilder::default();
    let mut q = vec![0.0; base];
    let mut b = Vec::new();
    let mut row = 0;
    for i in 0..n {
        for rr in 0..3 {
            at.push(row, zi(i + 1, rr), 1.0);
            if i >= 1 {
                for c in 0..3 {
                    let v = if c == rr { 1.0 } else { 0.3 * next() };
                    at.push(row, zi(i, c), -v);
                }
                at.push(row, ki(i), -next());
            }
            b.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    for i in 1..n {
        pt.push(ki(i), ki(i), 2.0 + 1e-10);
        q[ki(i)] = 0.5 * next();
        if i >= 2 {
            pt.push(ki(i - 1), ki(i - 1), 2.0);
            pt.push(ki(i - 1), ki(i), -2.0);
        }
    }
    for i in 1..=n {
        // A random PSD stage block c c' + 0.1 I when there is no epigraph.
        if !epigraph {
            let c = [next(), next(), next()];
            for a in 0..3 {
                q[zi(i, a)] = next();
                for bb in a..3 {
                    let v = 2.0 * c[a] * c[bb] + if a == bb { 0.1 } else { 0.0 };
                    pt.push(zi(i, a), zi(i, bb), v);
                }
            }
        }
    }
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    for i in 1..n {
        let ub = 0.05 + 0.5 * (1.0 + next());
        rows.push((vec![(ki(i), 1.0)], ub));
        rows.push((vec![(ki(i), -1.0)], ub));
        let rate = 0.02 + 0.2 * (1.0 + next());
        if i >= 2 {
            rows.push((vec![(ki(i), 1.0), (ki(i - 1), -1.0)], rate));
            rows.push((vec![(ki(i), -1.0), (ki(i - 1), 1.0)], rate));
        } else {
            rows.push((vec![(ki(i), 1.0)], rate));
            rows.push((vec![(ki(i), -1.0)], rate));
        }
    }
    if epigraph {
        q[t] = 1.0;
        for i in 1..=n {
            let g = [1.0, 0.5 * next(), 0.5 * next()];
            let e = next();
            for sign in [1.0, -1.0] {
                let mut ent: Vec<(usize, f64)> = (0..3).map(|c| (zi(i, c), sign * g[c])).collect();
                ent.push((t, -1.0));
                rows.push((ent, -sign * e));
            }
        }
    }
    let mut n_var = base;
    for j in 0..corridor {
        let i = 1 + (j % n);
        let g = [next(), next(), 0.2 * next()];
        let rhs = 0.5 * next();
        let s = n_var;
        n_var += 1;
        q.push(10.0 + 100.0 * (1.0 + next()));
        let mut ent: Vec<(usize, f64)> = (0..3).map(|c| (zi(i, c), g[c])).collect();
        ent.push((s, -1.0));
        rows.push((ent, rhs));
        rows.push((vec![(s, -1.0)], 0.0));
    }
    for (ent, rhs) in rows {
        for (c, v) in ent {
            at.push(row, c, v);
        }
        b.push(rhs);
        row += 1;
    }
    let mut p = CscMatrix::default();
    let mut a = CscMatrix::default();
    pt.compress_into(n_var, n_var, &mut p);
    at.compress_into(row, n_var, &mut a);
    StageQp {
        p,
        q,
        a,
        b,
        n_eq,
        layout: StageLayout {
            stages: n,
            kappa_offset: 3 * n,
            epigraph: epigraph.then_some(t),
            slack_offset: base,
            slacks: n_var - base,
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_stage_qps_match_clarabel(
        n in 2usize..7,
        epigraph in any::<bool>(),
        corridor in 0usize..12,
        r in proptest::collection::vec(-1.0f64..1.0, 64..65),
    ) {
        let sq = stage_qp(n, epigraph, corridor, &r);
        let qp = sq.qp();
        let (mut a, mut b) = (QpSolution::default(), QpSolution::default());
        let sa = ClarabelBackend { tolerance: TIGHT, ..ClarabelBackend::default() }.solve(&qp, &mut a);
        let mut ric = RiccatiBackend::standalone();
        ric.tolerance = TIGHT;
        let sb = ric.solve(&qp, &mut b);
        prop_assert_eq!(sa, QpStatus::Solved);
        prop_assert_eq!(sb, QpStatus::Solved, "{:?}", ric.last_failure());
        let mut d = Diffs::default();
        compare(&qp, &a, &b, &mut d);
        prop_assert!(d.x <= 1e-5, "x differs by {:e}", d.x);
        prop_assert!(d.objective <= 1e-9, "objective differs by {:e}", d.objective);
        prop_assert!(d.corridor_dual <= 1e-4, "corridor multipliers differ by {:e}", d.corridor_dual);
        // All multipliers, in Clarabel's convention.
        let ys = a.y.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        let dy = a.y.iter().zip(&b.y).fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()));
        prop_assert!(dy / ys <= 1e-4, "multipliers differ by {:e}", dy / ys);
    }
}

#[test]
fn contradictory_bounds_are_not_solved() {
    let r: Vec<f64> = (0..64)
        .map(|i| ((i * 37 % 64) as f64 / 32.0) - 1.0)
        .collect();
    let mut sq = stage_qp(4, false, 3, &r);
    // dkappa_1 <= -1 and -dkappa_1 <= -1 cannot both hold... with the bound rows of dkappa_1
    // (the first two inequality rows) turned into dkappa_1 <= -1 and dkappa_1 >= 1.
    sq.b[sq.n_eq] = -1.0;
    sq.b[sq.n_eq + 1] = -1.0;
    let mut out = QpSolution::default();
    let st = RiccatiBackend::standalone().solve(&sq.qp(), &mut out);
    assert_ne!(st, QpStatus::Solved);
    assert_ne!(st, QpStatus::AlmostSolved);
    let st = ClarabelBackend::default().solve(&sq.qp(), &mut out);
    assert_eq!(st, QpStatus::Infeasible);
}

#[test]
fn qps_outside_the_stage_structure_fail_cleanly() {
    let r: Vec<f64> = (0..64)
        .map(|i| ((i * 13 % 64) as f64 / 32.0) - 1.0)
        .collect();
    let sq = stage_qp(5, true, 4, &r);
    let mut out = QpSolution::default();
    let mut ric = RiccatiBackend::standalone();
    // No layout.
    let mut qp = sq.qp();
    qp.layout = None;
    assert_eq!(ric.solve(&qp, &mut out), QpStatus::Failed);
    assert!(ric.last_failure().is_some());
    // A layout that does not match the columns.
    let mut qp = sq.qp();
    qp.layout = Some(StageLayout {
        stages: 4,
        ..sq.layout
    });
    assert_eq!(ric.solve(&qp, &mut out), QpStatus::Failed);
    // Absurd sizes.
    let mut qp = sq.qp();
    qp.layout = Some(StageLayout {
        stages: usize::MAX,
        slacks: usize::MAX,
        ..sq.layout
    });
    assert_eq!(ric.solve(&qp, &mut out), QpStatus::Failed);
    // A row coupling dz_1 and dz_3.
    let mut bad = sq.clone();
    let mut t = TripletBuilder::default();
    for c in 0..bad.a.n {
        for k in bad.a.colptr[c]..bad.a.colptr[c + 1] {
            t.push(bad.a.rowval[k], c, bad.a.nzval[k]);
        }
    }
    let row = bad.a.m;
    t.push(row, 0, 1.0);
    t.push(row, 6, 1.0);
    bad.b.push(1.0);
    t.compress_into(row + 1, bad.a.n, &mut bad.a);
    assert_eq!(ric.solve(&bad.qp(), &mut out), QpStatus::Failed);
    assert!(ric.last_failure().is_some());
    // Non-finite data.
    let mut nan = sq.clone();
    nan.q[0] = f64::NAN;
    assert_eq!(ric.solve(&nan.qp(), &mut out), QpStatus::Failed);
    // The same backend still solves a good QP afterwards.
    assert_eq!(ric.solve(&sq.qp(), &mut out), QpStatus::Solved);
}

/// Solves every QP of an SQP cold (whose solution the SQP continues with) and warm-started
/// (from the previous QP the warm backend solved).
struct WarmVsCold {
    cold: RiccatiBackend,
    warm: RiccatiBackend,
    other: QpSolution,
    diffs: Diffs,
}

impl QpBackend for WarmVsCold {
    fn solve(&mut self, qp: &QpProblem<'_>, out: &mut QpSolution) -> QpStatus {
        let st = self.cold.solve(qp, out);
        let sw = self.warm.solve(qp, &mut self.other);
        let d = &mut self.diffs;
        d.qps += 1;
        if st == QpStatus::Solved {
            d.solved += 1;
            d.clarabel_iterations += u64::from(out.iterations);
            d.riccati_iterations += u64::from(self.other.iterations);
            if sw == QpStatus::Solved {
                d.both += 1;
                compare(qp, out, &self.other, d);
            }
        }
        st
    }

    fn name(&self) -> &'static str {
        "warm-vs-cold"
    }
}

/// Warm starts solve the same QPs to the same solutions in fewer iterations.
#[test]
fn warm_starts_change_no_solution() {
    for (name, objective) in [
        ("paper-uturn", Objective::WeightedCentering),
        ("paper-roundabout", Objective::TrailerCentering),
        ("paper-obstacles", Objective::WeightedCentering),
    ] {
        let p = problem(name, objective);
        // At the tight tolerance, so that the solutions are accurate enough to be compared.
        let mut cold = RiccatiBackend::standalone();
        cold.warm_start = false;
        cold.tolerance = TIGHT;
        let mut warm = RiccatiBackend::standalone();
        warm.tolerance = TIGHT;
        let mut cmp = WarmVsCold {
            cold,
            warm,
            other: QpSolution::default(),
            diffs: Diffs::default(),
        };
        let sol = sqp::solve(&p, &Settings::default(), &mut cmp);
        let d = &cmp.diffs;
        let (started, retried) = cmp.warm.warm_starts;
        println!(
            "{name} {}: {:?}, {} QPs, {} solved cold, {} of them warm too; {started} warm starts, \
             {retried} retried cold; iterations cold {}, warm {}; {d:?}",
            objective.alias(),
            sol.status,
            d.qps,
            d.solved,
            d.both,
            d.clarabel_iterations,
            d.riccati_iterations
        );
        assert!(started > 0, "no QP was warm-started");
        // A warm start that fails is retried cold, so warm solves every QP cold solves.
        assert_eq!(d.both, d.solved);
        assert!(
            d.objective <= 1e-9,
            "objectives differ by {:e}",
            d.objective
        );
        assert!(d.max_corridor_dual <= 1e-6);
        if name == "paper-obstacles" {
            // Its QPs are the nearly linear ones (see `obstacles_j3_qps_match_clarabel`):
            // solutions only agree as far as their objectives, and a warm start that stalls
            // costs its iterations before the cold retry.
            continue;
        }
        assert!(d.x <= 1e-6, "primal solutions differ by {:e}", d.x);
        assert!(
            d.riccati_iterations < d.clarabel_iterations,
            "warm starts did not save iterations"
        );
    }
}

/// A QP whose matrices do not match their dimensions (here: never assembled) is a failure
/// each backend reports, not a panic.
#[test]
fn malformed_qps_fail_cleanly() {
    let p = problem("paper-uturn", Objective::WeightedCentering);
    let sub = sqp::Subproblem::new(&p);
    let empty = sub.qp();
    assert!(!empty.is_well_formed());
    let mut out = QpSolution::default();
    assert_eq!(
        ClarabelBackend::default().solve(&empty, &mut out),
        QpStatus::Failed
    );
    let mut ric = RiccatiBackend::standalone();
    assert_eq!(ric.solve(&empty, &mut out), QpStatus::Failed);
    assert!(ric.last_failure().is_some());
    // One index out of range in an otherwise well-formed QP.
    let sq = stage_qp(4, false, 1, &[0.3, 0.7, 0.1, 0.9]);
    assert!(sq.qp().is_well_formed());
    let mut bad_a = sq.a.clone();
    bad_a.rowval[0] = bad_a.m;
    let bad = QpProblem {
        a: &bad_a,
        ..sq.qp()
    };
    assert!(!bad.is_well_formed());
    assert_eq!(
        ClarabelBackend::default().solve(&bad, &mut out),
        QpStatus::Failed
    );
    assert_eq!(ric.solve(&bad, &mut out), QpStatus::Failed);
}
