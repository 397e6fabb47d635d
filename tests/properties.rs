//! Property tests over random roads (line / arc / clothoid chains the vehicle can follow),
//! random widths and obstacles (`tractrix::scenario::random`):
//!
//! - a scenario built around a known valid plan always gets a verified plan;
//! - any scenario gets either a plan that the independent check verifies (re-read from its
//!   `path.csv` text) or a non-optimal status with a diagnosis — never a panic, never an
//!   unverified `optimal`;
//! - the same input gives bit-identical output.
//!
//! The number of cases is bounded for CI: `PROPTEST_CASES` (default 4 per property) and the
//! seed of the case generator `PROPTEST_SEED` (default fixed, so CI runs are reproducible).

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use tractrix::output::{path_csv, read_path_csv, Report};
use tractrix::pipeline::{self, Outcome, PlanStatus};
use tractrix::scenario::random::{arbitrary, feasible, Options};
use tractrix::scenario::Scenario;
use tractrix::sqp::Settings;
use tractrix::verify;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4);
    let seed = std::env::var("PROPTEST_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_200_707);
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        // A case is a whole plan: no shrinking worth its time (the seed is the input).
        max_shrink_iters: 0,
        ..ProptestConfig::default()
    }
}

/// Short roads keep a case within seconds.
fn options() -> Options {
    Options {
        max_length: 60.0,
        ..Options::default()
    }
}

fn plan(sc: &Scenario) -> (tractrix::ocp::Problem, Outcome) {
    let pb = sc
        .problem()
        .expect("the generators only return valid scenarios");
    let o = pipeline::run(&pb, &Settings::default());
    (pb, o)
}

/// The plan a run claims is valid must pass the check again from its `path.csv` text.
fn assert_honest(pb: &tractrix::ocp::Problem, o: &Outcome, sc: &Scenario) {
    if o.checked.status == PlanStatus::Optimal {
        assert!(
            o.checked.verified,
            "optimal but not verified: {}",
            sc.to_toml()
        );
    }
    if o.checked.verified {
        let plan = read_path_csv(&path_csv(&o.checked.plan), "path.csv", pb.vehicle.units())
            .expect("round trip");
        let rep = verify::check_problem(pb, &plan);
        assert!(
            rep.ok,
            "verified plan fails the check from its csv: {:?}",
            rep.summary()
        );
    } else {
        assert_ne!(o.checked.status, PlanStatus::Optimal);
        assert!(
            !o.checked.diagnosis.is_empty(),
            "status {} without a diagnosis: {}",
            o.checked.status,
            sc.to_toml()
        );
        for d in &o.checked.diagnosis {
            assert!(d.s_start <= d.s_end && !d.constraint.is_empty() && !d.body.is_empty());
        }
    }
}

/// Everything a run writes, without the wall-clock time.
fn fingerprint(
    name: &str,
    pb: &tractrix::ocp::Problem,
    o: &Outcome,
) -> (String, serde_json::Value) {
    let mut report: serde_json::Value =
        serde_json::from_str(&Report::new(name, pb, o).to_json()).expect("json");
    if let Some(obj) = report.as_object_mut() {
        // Wall times are the only part of a report that may differ between runs.
        obj.remove("solve_time_s");
        obj.remove("solve_time_split");
    }
    (path_csv(&o.checked.plan), report)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn feasible_scenarios_get_verified_plans(seed in any::<u64>()) {
        let sc = feasible(seed, &options()).expect("generator");
        let (pb, o) = plan(&sc);
        assert_honest(&pb, &o, &sc);
        prop_assert!(
            o.checked.status == PlanStatus::Optimal && o.checked.verified,
            "seed {}: status {}, verified {}\n{}",
            seed, o.checked.status, o.checked.verified, sc.to_toml()
        );
        // Bit-identical on a second run.
        let (_, again) = plan(&sc);
        prop_assert_eq!(fingerprint("x", &pb, &o), fingerprint("x", &pb, &again));
    }

    #[test]
    fn arbitrary_scenarios_get_verified_plans_or_a_diagnosis(seed in any::<u64>()) {
        let opts = Options { max_length: 40.0, max_obstacles: 2, ..Options::default() };
        let sc = arbitrary(seed, &opts).expect("generator");
        let (pb, o) = plan(&sc);
        // Shown with --nocapture: the mix of verdicts the cases exercised.
        eprintln!(
            "arbitrary seed {seed}: {} (verified {}, {} diagnosis entries, {} obstacles)",
            o.checked.status,
            o.checked.verified,
            o.checked.diagnosis.len(),
            pb.obstacles.len()
        );
        assert_honest(&pb, &o, &sc);
    }
}

#[test]
fn scenario_round_trips_through_toml() {
    // The generated scenarios are valid TOML scenarios, not only in-memory structures.
    for seed in 0..3 {
        let sc = feasible(seed, &options()).expect("generator");
        let back = Scenario::from_toml(&sc.to_toml(), "generated").expect("parse");
        assert_eq!(sc.problem().is_ok(), back.problem().is_ok());
        assert_eq!(back.to_toml(), sc.to_toml());
    }
}
