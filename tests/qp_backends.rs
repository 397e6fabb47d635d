//! The stage-wise Riccati interior-point backend against Clarabel (which sees the same QP
//! written out as one sparse problem): on every QP the planner builds for several whole plans
//! — wide roads, a tight junction, obstacles, an infeasible road — on random stage QPs of every
//! state dimension the backend is built for, on degenerate ones, and on QPs it must refuse.
//! (Whole plans with either backend are compared in `speed_regression.rs`.)

use proptest::prelude::*;
use tractrix::ocp::{Objective, ObstacleModel};
use tractrix::qp::{
    ClarabelBackend, IpmSettings, QpBackend, QpStatus, RiccatiBackend, StageQp, StageSolution,
};
use tractrix::scenario::builtin;
use tractrix::sqp::{self, Settings};

/// Tolerance of both backends in the QP-by-QP comparisons, tighter than the planner's: the
/// solutions are compared at an accuracy where their differences are the backends', not the
/// tolerance's.
const TIGHT: f64 = 1e-11;

/// The Riccati backend solving to `TIGHT` (no early stop on the reduction's scale).
fn tight_riccati() -> RiccatiBackend {
    tight_riccati_with(IpmSettings::default().centrality_correctors)
}

/// [`tight_riccati`] with `correctors` centrality correctors per iteration (a planner's
/// replans take none: `IpmSettings::replanning`).
fn tight_riccati_with(correctors: u32) -> RiccatiBackend {
    RiccatiBackend::with_settings(IpmSettings {
        tolerance: TIGHT,
        reduction_gap: 0.0,
        centrality_correctors: correctors,
        ..IpmSettings::default()
    })
}

fn tight_clarabel() -> ClarabelBackend {
    ClarabelBackend {
        tolerance: TIGHT,
        ..ClarabelBackend::default()
    }
}

/// Largest differences seen between the two backends over a sequence of QPs.
#[derive(Debug, Default, Clone)]
struct Diffs {
    qps: usize,
    /// QPs Clarabel solved, and of those the ones Riccati solved too.
    solved: usize,
    both: usize,
    /// Largest |difference| of the curvature steps relative to the largest step.
    u: f64,
    /// Largest |difference| of the objectives relative to 1 + |objective|.
    objective: f64,
    /// Largest |difference| of the largest elastic-row multiplier relative to the penalty.
    max_dual: f64,
    clarabel_iterations: u64,
    riccati_iterations: u64,
    failures: Vec<String>,
}

/// Solves every QP with Clarabel (whose solution the SQP continues with) and with the
/// Riccati backend, recording how far apart they are.
struct Compare {
    reference: ClarabelBackend,
    riccati: RiccatiBackend,
    other: StageSolution,
    diffs: Diffs,
}

fn max_elastic_dual(qp: &StageQp, s: &StageSolution) -> f64 {
    (0..qp.rows.len())
        .filter(|&j| qp.rows.elastic[j])
        .map(|j| s.row_dual[j])
        .fold(0.0, f64::max)
}

impl QpBackend for Compare {
    fn solve(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<std::time::Instant>,
    ) -> QpStatus {
        let st = self.reference.solve(qp, out, deadline);
        let sr = self.riccati.solve(qp, &mut self.other, deadline);
        let d = &mut self.diffs;
        d.qps += 1;
        if st == QpStatus::Solved {
            d.solved += 1;
            d.clarabel_iterations += u64::from(out.iterations);
            d.riccati_iterations += u64::from(self.other.iterations);
            if sr.is_usable() {
                d.both += 1;
                let oc = qp.objective(out);
                let or = qp.objective(&self.other);
                d.objective = d.objective.max((oc - or).abs() / (1.0 + oc.abs()));
                // Relative to the largest step, but no finer than 1e-4 1/m: the last QPs of a
                // converged plan have steps of round-off size.
                let scale = out.u.iter().fold(1e-4_f64, |a, b| a.max(b.abs()));
                let du = out
                    .u
                    .iter()
                    .zip(&self.other.u)
                    .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
                d.u = d.u.max(du / scale);
                if qp.penalty > 0.0 {
                    let dd = (max_elastic_dual(qp, out) - max_elastic_dual(qp, &self.other)).abs();
                    d.max_dual = d.max_dual.max(dd / qp.penalty);
                }
            } else {
                d.failures.push(format!(
                    "QP {} ({} rows): {sr:?} ({:?})",
                    d.qps,
                    qp.rows.len(),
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

/// What a QP-by-QP comparison must show.
struct Expect {
    /// Largest relative difference of the curvature steps; `None` where the QPs leave them
    /// ill-determined (the L-infinity objectives and the QPs with many violated elastic rows
    /// are nearly linear programs: a plateau of near-optimal steps that only the tiny
    /// curvature penalty separates, so solutions whose objectives agree to 1e-10 still differ
    /// by ~1e-2).
    u: Option<f64>,
    /// Largest relative difference of the objectives. The nearly linear QPs' last digits of
    /// the gap close slowly, and a solve that stops with a gap below 1e-4 of the objective
    /// but residuals at the tolerance counts as usable.
    objective: f64,
}

/// The least-squares objectives on roads where few rows bind. The steps agree to 0.5 % of the
/// largest one while the objectives agree to 1e-12: the differences lie along directions the
/// objective barely curves (a trust-region box that binds on a stretch of inputs), where both
/// solutions are optimal to the tolerance; the plans built from them agree to 1e-9 (see the
/// whole-plan tests).
const WELL_POSED: Expect = Expect {
    u: Some(5e-3),
    objective: 1e-10,
};

/// Nearly linear QPs (see [`Expect::u`]).
const NEARLY_LINEAR: Expect = Expect {
    u: None,
    objective: 1e-6,
};

/// Every QP of a whole plan, solved by both backends: Riccati solves every QP Clarabel
/// solves, with the same objective and the same largest multiplier of the elastic rows (the
/// penalty update reads it).
fn same_qps(name: &str, objective: Objective, expect: Expect) {
    same_qps_with(
        name,
        objective,
        ObstacleModel::Dilated,
        tight_riccati(),
        expect,
    );
}

/// [`same_qps`] under the obstacle model `model`, with `riccati` as the backend compared.
fn same_qps_with(
    name: &str,
    objective: Objective,
    model: ObstacleModel,
    riccati: RiccatiBackend,
    expect: Expect,
) {
    let mut p = builtin(name).unwrap().problem().unwrap();
    p.objective = objective;
    p.obstacle_model = model;
    let mut cmp = Compare {
        reference: tight_clarabel(),
        riccati,
        other: StageSolution::default(),
        diffs: Diffs::default(),
    };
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
    assert_eq!(d.both, d.solved, "Riccati did not solve: {:?}", d.failures);
    if let Some(tol) = expect.u {
        assert!(d.u <= tol, "curvature steps differ by {:e}", d.u);
    }
    assert!(
        d.objective <= expect.objective,
        "objectives differ by {:e}",
        d.objective
    );
    assert!(
        d.max_dual <= 1e-5,
        "largest elastic multipliers differ by {:e} of the penalty",
        d.max_dual
    );
}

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
fn uturn_j5_qps_match_clarabel() {
    same_qps("paper-uturn", Objective::MaxSideDeviation, NEARLY_LINEAR);
}

#[test]
fn junction_j3_qps_match_clarabel() {
    // A tight road: thousands of elastic rows near their bounds, many violated at first.
    same_qps(
        "junction-right90",
        Objective::WeightedCentering,
        NEARLY_LINEAR,
    );
}

#[test]
fn obstacles_j3_qps_match_clarabel() {
    same_qps(
        "paper-obstacles",
        Objective::WeightedCentering,
        NEARLY_LINEAR,
    );
}

/// The settings a planner replans with, on the QPs where the correctors are most used.
#[test]
fn obstacles_j3_qps_match_clarabel_without_centrality_correctors() {
    same_qps_with(
        "paper-obstacles",
        Objective::WeightedCentering,
        ObstacleModel::Dilated,
        tight_riccati_with(IpmSettings::replanning().centrality_correctors),
        NEARLY_LINEAR,
    );
}

#[test]
fn obstacles_exact_j2_qps_match_clarabel() {
    // Clearance rows at poses between samples read the stage's input too (`Rows::gu`).
    // Three of these 44 QPs (about 12 000 rows, hundreds violated at a penalty near 1e5)
    // need 100-120 interior-point iterations from a cold start: more than the default limit
    // of 100, which the planner meets as a failed QP and a cut trust region (once in a
    // whole plan there, with its own QP sequence). Here the limit is raised, at the
    // planner's tolerance of 1e-9.
    let riccati = RiccatiBackend::with_settings(IpmSettings {
        tolerance: 1e-9,
        max_iter: 200,
        reduction_gap: 0.0,
        ..IpmSettings::default()
    });
    same_qps_with(
        "paper-obstacles",
        Objective::TrailerCentering,
        ObstacleModel::Exact,
        riccati,
        NEARLY_LINEAR,
    );
}

#[test]
fn infeasible_road_qps_match_clarabel() {
    // No plan exists: every QP has violated rows at the least violation.
    same_qps("narrow-curve", Objective::WeightedCentering, NEARLY_LINEAR);
}

/// A random stage QP: `n` stages of dimension `nz`, `rows` rows per stage (hard rows feasible
/// at the step zero, as the SQP's are), numbers from `r` in [-1, 1] used cyclically.
fn random_qp(n: usize, nz: usize, epigraph: bool, rows: usize, r: &[f64]) -> StageQp {
    let mut k = 0;
    let mut next = || {
        k += 1;
        r[(k - 1) % r.len()]
    };
    let mut qp = StageQp::default();
    qp.reset(n, nz, epigraph);
    for i in 0..n - 1 {
        for rr in 0..nz {
            for c in 0..nz {
                qp.a[i * nz * nz + rr * nz + c] = 0.3 * next() + if rr == c { 1.0 } else { 0.0 };
            }
            qp.b[i * nz + rr] = next();
        }
        qp.huu[i] = 2.0 + next().abs();
        if i > 0 {
            qp.hup[i] = -1.0;
            qp.hpp[i] = 1.0;
        }
        qp.qu[i] = next();
        qp.u_lo[i] = -0.2 - 0.5 * next().abs();
        qp.u_hi[i] = 0.2 + 0.5 * next().abs();
        qp.r_lo[i] = -0.1 - 0.5 * next().abs();
        qp.r_hi[i] = 0.1 + 0.5 * next().abs();
    }
    for i in 0..n {
        let c: Vec<f64> = (0..nz).map(|_| next()).collect();
        for rr in 0..nz {
            qp.qz[i * nz + rr] = next();
            for cc in 0..nz {
                qp.hzz[i * nz * nz + rr * nz + cc] = 2.0 * c[rr] * c[cc];
            }
        }
    }
    qp.penalty = 5.0 + 10.0 * next().abs();
    if epigraph {
        qp.qt = 1.0;
    }
    let mut key = 0;
    for i in 0..n {
        for _ in 0..rows {
            let g: Vec<f64> = (0..nz).map(|_| next()).collect();
            // Some rows read the stage's input too (not in the last stage, which has none).
            let gu = if i + 1 < n && next() > 0.0 {
                next()
            } else {
                0.0
            };
            let elastic = next() > -0.3;
            if elastic {
                qp.push_row(&g, gu, 0.0, next(), true, key);
            } else if epigraph {
                // |value + g . dz| <= t, value in [-1, 1].
                let v = next();
                qp.push_row(&g, 0.0, -1.0, -v, false, key);
                let neg: Vec<f64> = g.iter().map(|x| -x).collect();
                key += 1;
                qp.push_row(&neg, 0.0, -1.0, v, false, key);
            } else {
                qp.push_row(&g, gu, 0.0, next().abs() + 0.05, false, key);
            }
            key += 1;
        }
        qp.close_stage();
    }
    qp
}

/// Solves `qp` with both backends: `None` when Clarabel does not solve it, else whether the
/// Riccati backend solves it too, to a usable status and Clarabel's optimal value, with and
/// without centrality correctors.
fn riccati_vs_clarabel(qp: &StageQp) -> Option<Result<(), String>> {
    let (mut a, mut b) = (StageSolution::default(), StageSolution::default());
    if tight_clarabel().solve(qp, &mut a, None) != QpStatus::Solved {
        return None;
    }
    let oa = qp.objective(&a);
    for correctors in [0, IpmSettings::default().centrality_correctors] {
        let mut riccati = tight_riccati_with(correctors);
        let sr = riccati.solve(qp, &mut b, None);
        let ob = qp.objective(&b);
        if !sr.is_usable() {
            return Some(Err(format!(
                "{correctors} correctors: {sr:?} ({:?})",
                riccati.last_failure()
            )));
        } else if (oa - ob).abs() > 1e-7 * (1.0 + oa.abs()) {
            return Some(Err(format!(
                "{correctors} correctors: {sr:?}: {oa} vs {ob}"
            )));
        }
    }
    Some(Ok(()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random stage QPs of every dimension the backend is built for: the same optimal value
    /// as Clarabel on the sparse form.
    #[test]
    fn random_stage_qps_match_clarabel(
        n in 2usize..8,
        nz in 2usize..=6,
        epigraph in any::<bool>(),
        rows in 0usize..4,
        r in prop::collection::vec(-1.0f64..1.0, 64),
    ) {
        let qp = random_qp(n, nz, epigraph, rows, &r);
        prop_assert!(qp.check().is_ok());
        match riccati_vs_clarabel(&qp) {
            None => return Err(TestCaseError::reject("Clarabel does not solve it")),
            Some(result) => result.map_err(TestCaseError::fail)?,
        }
    }
}

/// Asserts that Clarabel solves `qp` and the Riccati backend agrees (`riccati_vs_clarabel`).
fn assert_matches_clarabel(what: &str, qp: &StageQp) {
    assert!(qp.check().is_ok(), "{what}");
    let result =
        riccati_vs_clarabel(qp).unwrap_or_else(|| panic!("{what}: Clarabel does not solve it"));
    assert_eq!(result, Ok(()), "{what}");
}

/// `random_qp`'s numbers: zero but for the given ones.
fn sparse(nonzero: &[(usize, f64)]) -> Vec<f64> {
    let mut r = vec![0.0; 64];
    for &(k, v) in nonzero {
        r[k] = v;
    }
    r
}

/// Degenerate stage QPs, on which the Riccati backend agrees with Clarabel:
/// - every number `random_qp` draws zero: no cost but the inputs' own curvature, dynamics
///   the identity with no input column, rows with zero gradients and right-hand sides;
/// - nearly so, the QPs `random_stage_qps_match_clarabel` and a search over sparse numbers
///   found: their costs `2 c c'` have rank one with zeros in `c`, and the Cholesky pivots of
///   the directions without curvature came out as round-off of 1e-32 to 1e-47 of their
///   diagonals. Taken for curvature, they put entries of 1e7 into the factor of the terminal
///   value function, pinning a direction the QP leaves free; the first QP (no rows) then
///   stalled at a scaled dual residual of 0.405 and failed after 100 iterations, the other
///   two stopped `AlmostSolved` 2e-4 above the optimum.
#[test]
fn degenerate_stage_qps_match_clarabel() {
    for n in [2, 4, 7] {
        for nz in 2..=6 {
            for rows in [0, 1, 3] {
                let what = format!("all zero, n {n}, nz {nz}, {rows} rows per stage");
                assert_matches_clarabel(&what, &random_qp(n, nz, false, rows, &[0.0]));
            }
        }
    }
    let proptest_failure = sparse(&[
        (41, -0.53373513310758),
        (52, 0.5123023417163683),
        (53, -0.02187678946689181),
        (55, 0.03253596905284973),
        (56, 0.4909624037513916),
        (57, 0.8326194429560265),
        (63, -0.40512296051498137),
    ]);
    assert_matches_clarabel(
        "the proptest failure (no rows)",
        &random_qp(4, 6, false, 0, &proptest_failure),
    );
    let one_row = sparse(&[
        (2, 0.24668892285986277),
        (4, -0.6846733069430719),
        (27, -0.05794244297424167),
        (28, -0.7087208679184436),
        (29, 0.2608072972137032),
        (30, -0.03276005084715061),
        (35, -0.9646322892818333),
        (54, -0.9775215828053512),
        (59, 0.20225119313142104),
        (61, -0.6871875210690823),
    ]);
    assert_matches_clarabel(
        "sparse, one row per stage",
        &random_qp(6, 5, false, 1, &one_row),
    );
    let three_rows = sparse(&[
        (4, 0.4730448537908212),
        (19, 0.4322128863668029),
        (21, 0.9950307109541925),
        (26, -0.3206202607154618),
        (36, 0.5953304584935011),
        (38, -0.3069705484471301),
        (49, 0.8961551161510153),
        (50, -0.604808663079355),
        (61, -0.1073897457367019),
    ]);
    assert_matches_clarabel(
        "sparse, three rows per stage",
        &random_qp(7, 6, false, 3, &three_rows),
    );
}

/// Stage QPs on which Mehrotra's predictor-corrector with Gondzio's correctors cycles (found
/// by `random_stage_qps_match_clarabel` and a search over its distribution, once in 2000 QPs;
/// numbers rounded and zeroed while the cycle persisted): the costs `2 c c'` of rank one
/// leave the QP nearly flat across a box of bounds or rows, and the iterates jump between its
/// sides with the gap stuck at 1e-1 until the iteration limit. The backend retries such a
/// solve with careful steps and agrees with Clarabel.
#[test]
fn cycling_stage_qps_match_clarabel() {
    let box_of_bounds = [
        -1.0, -1.0, -1.0, 1.0, 0.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0,
    ];
    assert_matches_clarabel(
        "input bounds only",
        &random_qp(4, 5, false, 0, &box_of_bounds),
    );
    let one_row = [
        0.0, -0.9, -0.9, 0.0, 0.0, -0.5, -0.4, 0.0, -0.2, 0.9, -0.9, -0.3, -0.2, 0.1, -0.9, -0.4,
        0.0, 0.0, 0.0, -0.9, 0.0, -0.6, 0.0, -0.9, 0.6, 0.0, 0.0, -0.6, 1.0, 0.0, 0.0, 0.0, 0.0,
        -0.3, 0.0, -0.2, 0.7, 0.9, 0.0, -0.8, -0.5, 0.0, -0.7, 0.0, 0.0, -0.5, 0.5, 0.7, 0.9, 0.0,
        0.2, 0.1, 0.0, 0.0, 0.9, 0.7, 0.0, 0.0, 0.0, -0.8, 0.0, 0.8, -0.4, -0.7,
    ];
    assert_matches_clarabel("one row per stage", &random_qp(5, 4, false, 1, &one_row));
    let epigraph = [
        0.0, 0.0, 0.0, 0.0, 0.0, -0.66, 0.92, 0.66, 0.71, 0.0, -0.29, 0.86, 0.0, 0.53, -0.67, 0.0,
        0.22, -0.48, 0.0, -0.74, 0.0, 0.0, 0.0, -0.63, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.65, 0.0, -0.38, -0.7, 0.0, 0.0, 0.0, -0.97, 0.0, 0.0, -0.64, -0.58, -0.77, -0.94, -0.77,
        -0.59, 0.94, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    assert_matches_clarabel(
        "epigraph rows, one per stage",
        &random_qp(3, 2, true, 1, &epigraph),
    );
}

/// A QP with bounds only: the interior-point method run to convergence, with the direct
/// Newton step of the unconstrained problem turned off, and the default backend.
fn direct_and_interior(qp: &StageQp) -> (StageSolution, StageSolution, RiccatiBackend) {
    let (mut ipm, mut direct) = (StageSolution::default(), StageSolution::default());
    let mut interior = RiccatiBackend::with_settings(IpmSettings {
        try_unconstrained: false,
        ..IpmSettings::default()
    });
    assert_eq!(interior.solve(qp, &mut ipm, None), QpStatus::Solved);
    let mut riccati = RiccatiBackend::default();
    assert_eq!(riccati.solve(qp, &mut direct, None), QpStatus::Solved);
    (ipm, direct, riccati)
}

/// Largest |a - b| over two slices.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// `g' dz_i + gu u_i` of every row of `qp` at the solution `sol`.
fn row_values(qp: &StageQp, sol: &StageSolution) -> Vec<f64> {
    let (rows, nz) = (&qp.rows, qp.nz);
    let mut out = Vec::with_capacity(rows.len());
    for i in 0..qp.n {
        let u = sol.u.get(i).copied().unwrap_or(0.0);
        for j in rows.of_stage(i) {
            let g = &rows.g[j * nz..(j + 1) * nz];
            let dz = &sol.dz[i * nz..(i + 1) * nz];
            out.push(rows.gu[j] * u + g.iter().zip(dz).map(|(a, b)| a * b).sum::<f64>());
        }
    }
    out
}

/// A QP whose unconstrained optimum lies inside all its rows and bounds is solved by one
/// Newton step: the interior-point method's solution and Clarabel's, at every state dimension,
/// without rows and with rows of both kinds. With a bound, or a row, that cuts the
/// unconstrained optimum the backend falls back to the interior-point method and still finds
/// Clarabel's solution.
#[test]
fn qps_are_solved_directly_when_no_row_or_bound_binds() {
    let r: Vec<f64> = (0..97)
        .map(|k| ((k * 37 % 97) as f64 / 48.5) - 1.0)
        .collect();
    for (nz, rows) in (2..=6).flat_map(|nz| [(nz, 0), (nz, 2)]) {
        let what = format!("nz {nz}, {rows} rows per stage");
        let mut qp = random_qp(12, nz, false, rows, &r);
        for v in [&mut qp.u_hi, &mut qp.r_hi] {
            v.fill(100.0);
        }
        for v in [&mut qp.u_lo, &mut qp.r_lo] {
            v.fill(-100.0);
        }
        qp.rows.h.fill(100.0);
        let (ipm, direct, riccati) = direct_and_interior(&qp);
        assert_eq!((riccati.stats.direct, direct.iterations), (1, 1), "{what}");
        assert!(ipm.iterations > 1, "{what}");
        let scale = direct.u.iter().fold(1.0_f64, |m, u| m.max(u.abs()));
        assert!(max_diff(&direct.u, &ipm.u) <= 1e-6 * scale, "{what}");
        assert!(max_diff(&direct.dz, &ipm.dz) <= 1e-6 * scale, "{what}");
        assert!(
            direct
                .sigma
                .iter()
                .chain(&direct.row_dual)
                .all(|&v| v == 0.0),
            "{what}"
        );
        assert_matches_clarabel(&format!("unbound, {what}"), &qp);

        // A row at half its unconstrained value binds (when a row has a positive value).
        let values = row_values(&qp, &direct);
        if let Some(j) = (0..values.len()).max_by(|&a, &b| values[a].total_cmp(&values[b])) {
            if values[j] > 0.0 {
                let mut cut = qp.clone();
                cut.rows.h[j] = 0.5 * values[j];
                let (ipm, direct, riccati) = direct_and_interior(&cut);
                assert_eq!(riccati.stats.direct, 0, "{what}");
                let v = row_values(&cut, &direct)[j] - direct.sigma[j];
                assert!(v <= cut.rows.h[j] + 1e-9, "{what}");
                assert!(max_diff(&direct.u, &ipm.u) <= 1e-6 * scale, "{what}");
                assert_matches_clarabel(&format!("row cut, {what}"), &cut);
            }
        }

        // Half the largest unconstrained input as the bound: it binds.
        let cut = 0.5 * direct.u.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
        qp.u_hi.fill(cut);
        qp.u_lo.fill(-cut);
        let (ipm, direct, riccati) = direct_and_interior(&qp);
        assert_eq!(riccati.stats.direct, 0, "{what}");
        assert!(
            direct.u.iter().all(|u| u.abs() <= cut * (1.0 + 1e-9)),
            "{what}"
        );
        assert!(max_diff(&direct.u, &ipm.u) <= 1e-6 * cut, "{what}");
        assert_matches_clarabel(&format!("bound cut, {what}"), &qp);
    }
}

/// Warm starts (the default) and cold starts reach the same solutions on every QP of three
/// plans, the warm ones in fewer iterations overall.
#[test]
fn warm_starts_change_no_solution() {
    struct Both {
        warm: RiccatiBackend,
        cold: RiccatiBackend,
        other: StageSolution,
        worst: f64,
        iterations: (u64, u64),
    }
    impl QpBackend for Both {
        fn solve(
            &mut self,
            qp: &StageQp,
            out: &mut StageSolution,
            deadline: Option<std::time::Instant>,
        ) -> QpStatus {
            let sw = self.warm.solve(qp, out, deadline);
            let sc = self.cold.solve(qp, &mut self.other, deadline);
            if sw.is_usable() && sc.is_usable() {
                let (a, b) = (qp.objective(out), qp.objective(&self.other));
                // Both stop once the gap is below 1e-3 of the reduction (the planner's
                // setting): compare to that accuracy.
                let scale = 1.0 + a.abs().max(qp.objective_scale);
                self.worst = self.worst.max((a - b).abs() / scale);
                self.iterations.0 += u64::from(out.iterations);
                self.iterations.1 += u64::from(self.other.iterations);
            }
            sw
        }
        fn name(&self) -> &'static str {
            "both"
        }
    }
    let mut warm_total = 0;
    let mut cold_total = 0;
    for (name, objective) in [
        ("paper-uturn", Objective::WeightedCentering),
        ("junction-right90", Objective::WeightedCentering),
        ("paper-roundabout", Objective::MaxSideDeviation),
    ] {
        let mut p = builtin(name).unwrap().problem().unwrap();
        p.objective = objective;
        let cold = RiccatiBackend::with_settings(IpmSettings {
            warm_start: false,
            ..IpmSettings::default()
        });
        let mut both = Both {
            warm: RiccatiBackend::default(),
            cold,
            other: StageSolution::default(),
            worst: 0.0,
            iterations: (0, 0),
        };
        let sol = sqp::solve(&p, &Settings::default(), &mut both);
        println!(
            "{name} {}: {:?}, warm {} vs cold {} iterations, objectives within {:e}",
            objective.alias(),
            sol.status,
            both.iterations.0,
            both.iterations.1,
            both.worst
        );
        assert!(
            both.worst <= 1e-6,
            "{name}: objectives differ by {:e}",
            both.worst
        );
        warm_total += both.iterations.0;
        cold_total += both.iterations.1;
    }
    assert!(
        warm_total < cold_total,
        "warm {warm_total} vs cold {cold_total}"
    );
}

/// Malformed QPs end as `Failed` with a reason, in both backends, never a panic.
#[test]
fn malformed_qps_fail_cleanly() {
    let good = random_qp(4, 3, true, 2, &[0.3, -0.7, 0.2, 0.9, -0.1, 0.5]);
    assert!(good.check().is_ok());
    let mut cases: Vec<(&str, StageQp)> = Vec::new();
    let mut q = good.clone();
    q.a.pop();
    cases.push(("short dynamics", q));
    let mut q = good.clone();
    q.qz[2] = f64::NAN;
    cases.push(("NaN cost", q));
    let mut q = good.clone();
    q.rows.h[0] = f64::INFINITY;
    cases.push(("infinite right-hand side", q));
    let mut q = good.clone();
    q.u_lo[1] = 1.0;
    q.u_hi[1] = -1.0;
    cases.push(("contradictory bounds", q));
    let mut q = good.clone();
    q.rows.key.swap(0, 1);
    cases.push(("keys out of order", q));
    let mut q = good.clone();
    q.epigraph = false;
    q.rows.ct[0] = -1.0;
    cases.push(("epigraph row without the variable", q));
    let mut q = good.clone();
    let last = q.rows.stage_ptr[q.n - 1];
    q.rows.gu[last] = 1.0;
    cases.push(("a row on the input the last stage does not have", q));
    let mut q = good.clone();
    q.rows.stage_ptr[2] = q.rows.h.len() + 5;
    cases.push(("row ranges beyond the rows", q));
    let mut q = good.clone();
    q.n = 1;
    cases.push(("a single stage", q));
    let mut seven = StageQp::default();
    seven.reset(3, 7, false);
    for _ in 0..3 {
        seven.close_stage();
    }
    for (what, qp) in cases {
        assert!(qp.check().is_err(), "{what}: accepted");
        let mut out = StageSolution::default();
        let mut riccati = RiccatiBackend::default();
        assert_eq!(
            riccati.solve(&qp, &mut out, None),
            QpStatus::Failed,
            "{what}"
        );
        assert!(riccati.last_failure().is_some(), "{what}: no reason");
        assert_eq!(
            ClarabelBackend::default().solve(&qp, &mut out, None),
            QpStatus::Failed,
            "{what}"
        );
    }
    // A well-formed QP of a state dimension the backend is not built for.
    assert!(seven.check().is_ok());
    let mut riccati = RiccatiBackend::default();
    let mut out = StageSolution::default();
    assert_eq!(riccati.solve(&seven, &mut out, None), QpStatus::Failed);
    assert!(riccati
        .last_failure()
        .is_some_and(|f| f.contains("not built for")));
}

/// Records every QP a plan solves (Clarabel solves them for the SQP).
struct Recorder {
    reference: ClarabelBackend,
    qps: Vec<StageQp>,
}

impl QpBackend for Recorder {
    fn solve(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<std::time::Instant>,
    ) -> QpStatus {
        self.qps.push(qp.clone());
        self.reference.solve(qp, out, deadline)
    }

    fn name(&self) -> &'static str {
        "recorder"
    }
}

/// `StageQp::full_accuracy` turns off the interior-point method's early stop on the scale of
/// the reduction: on the QPs of paper-obstacles j1 (the plan whose tail asks for it) the
/// default backend then meets its own tolerance against a tightly solved Clarabel, which
/// without the flag it need not and on some QPs does not.
#[test]
fn full_accuracy_solves_to_the_tolerance() {
    let mut p = builtin("paper-obstacles").unwrap().problem().unwrap();
    p.objective = Objective::TractorCentering;
    let mut rec = Recorder {
        reference: ClarabelBackend::default(),
        qps: Vec::new(),
    };
    let settings = Settings {
        max_iterations: 12,
        ..Settings::default()
    };
    sqp::solve(&p, &settings, &mut rec);
    let tolerance = IpmSettings::default().tolerance;
    let (mut worst_exact, mut worst_early) = (0.0_f64, 0.0_f64);
    let (mut reference, mut riccati, mut out) = (
        tight_clarabel(),
        RiccatiBackend::default(),
        StageSolution::default(),
    );
    let mut compared = 0;
    for qp in &mut rec.qps {
        if reference.solve(qp, &mut out, None) != QpStatus::Solved {
            continue;
        }
        let best = qp.objective(&out);
        // The duality gap is measured against the larger of 1, the objective and its scale.
        let scale = 1.0_f64.max(best.abs()).max(qp.objective_scale.abs());
        for exact in [false, true] {
            qp.full_accuracy = exact;
            let st = riccati.solve(qp, &mut out, None);
            assert!(st.is_usable(), "QP {compared}: {st:?}");
            let err = (qp.objective(&out) - best).abs() / scale;
            if exact {
                worst_exact = worst_exact.max(err);
            } else {
                worst_early = worst_early.max(err);
            }
        }
        compared += 1;
    }
    println!("{compared} QPs: objective error {worst_early:e} early, {worst_exact:e} exact");
    assert!(compared >= 8, "only {compared} QPs compared");
    assert!(
        worst_exact <= 10.0 * tolerance,
        "with full accuracy the objectives are off by {worst_exact:e} of their scale"
    );
    assert!(
        worst_early > 10.0 * worst_exact,
        "the early stop changed nothing ({worst_early:e} against {worst_exact:e})"
    );
}
