//! Bounded time (DESIGN "Bounded time"): a deadline stops the planner with `time_limit` and
//! never an `optimal` label; a generous one changes nothing; `planner.max_time` and
//! `--max-time` are validated; `report.json` has `qp_fallbacks` and `solve_time_split`; tight
//! and infeasible roads end in a bounded number of SQP iterations.

use std::process::Command;
use std::time::Instant;
use tractrix::ocp::Objective;
use tractrix::pipeline::{self, Outcome, PlanStatus};
use tractrix::scenario::{builtin, Scenario};
use tractrix::sqp::Settings;
use tractrix::verify;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");

fn plan(name: &str, objective: Objective, max_time: Option<f64>) -> Outcome {
    let mut problem = builtin(name).expect("built in").problem().expect("valid");
    problem.objective = objective;
    let settings = Settings {
        max_time,
        ..Settings::default()
    };
    pipeline::run(&problem, &settings)
}

#[test]
fn a_deadline_that_passes_ends_time_limit_with_a_checked_plan() {
    // j5 on the tight junction needs tens of SQP iterations; a millisecond is far too
    // little, whatever the machine.
    let o = plan("junction-right90", Objective::MaxSideDeviation, Some(1e-3));
    assert_eq!(o.checked.status, PlanStatus::TimeLimit);
    // The flag is the independent check's verdict on the plan returned, nothing else.
    assert_eq!(o.checked.verified, o.checked.check.ok);
    assert!(
        !o.checked.diagnosis.is_empty(),
        "a plan that is not optimal is diagnosed"
    );
    let full = plan("junction-right90", Objective::MaxSideDeviation, None);
    assert_eq!(full.checked.status, PlanStatus::Optimal);
    assert!(o.checked.solution.iterations < full.checked.solution.iterations);
}

#[test]
fn a_generous_deadline_changes_nothing() {
    let free = plan("paper-roundabout", Objective::WeightedCentering, None);
    let bounded = plan(
        "paper-roundabout",
        Objective::WeightedCentering,
        Some(600.0),
    );
    assert_eq!(bounded.checked.status, PlanStatus::Optimal);
    assert_eq!(
        bounded.checked.solution.iterations,
        free.checked.solution.iterations
    );
    assert_eq!(
        bounded.checked.solution.kappas,
        free.checked.solution.kappas
    );
}

#[test]
fn tight_junction_converges_in_few_sqp_iterations() {
    // Issue 14's target: at most 12 SQP iterations on the junction for the least-squares
    // objectives (the L-infinity ones, j4/j5, still need more; see docs/PERFORMANCE.md).
    for objective in [
        Objective::TractorCentering,
        Objective::TrailerCentering,
        Objective::WeightedCentering,
    ] {
        let o = plan("junction-right90", objective, None);
        assert_eq!(
            o.checked.status,
            PlanStatus::Optimal,
            "{}",
            objective.alias()
        );
        assert!(o.checked.verified);
        assert!(
            o.checked.solution.iterations <= 12,
            "{}: {} SQP iterations",
            objective.alias(),
            o.checked.solution.iterations
        );
    }
}

#[test]
fn infeasible_roads_are_diagnosed_in_a_bounded_number_of_iterations() {
    for name in ["blocked-road", "narrow-curve", "tight-curve"] {
        let o = plan(name, Objective::WeightedCentering, None);
        assert_eq!(o.checked.status, PlanStatus::Infeasible, "{name}");
        assert!(!o.checked.diagnosis.is_empty(), "{name}");
        assert!(
            o.checked.solution.iterations <= 30,
            "{name}: {} SQP iterations",
            o.checked.solution.iterations
        );
    }
}

#[test]
fn max_time_is_validated_in_the_scenario_and_on_the_command_line() {
    for bad in ["0", "-1", "nan", "inf"] {
        let text = format!("[vehicle]\npreset = \"scania-24m\"\n[road]\nleft_width = 4.0\nright_width = 4.0\nsegments = [{{ kind = \"line\", length = 50.0 }}]\n[planner]\nmax_time = {bad}\n");
        let err = Scenario::from_toml(&text, "t.toml")
            .and_then(|sc| sc.settings())
            .expect_err(bad);
        let msg = err.to_string();
        assert!(msg.contains("planner.max_time"), "{bad}: {msg}");
    }
    let out = Command::new(BIN)
        .args(["plan", "--builtin", "paper-uturn", "--max-time=-2"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("max_time"), "{stderr}");
}

#[test]
fn report_has_the_fallback_count_and_the_time_split() {
    let dir = std::env::temp_dir().join(format!("tractrix-bounded-{}", std::process::id()));
    let out = Command::new(BIN)
        .args([
            "plan",
            "--builtin",
            "paper-roundabout",
            "-q",
            "--max-time",
            "60",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["qp_fallbacks"], 0);
    let split = &report["solve_time_split"];
    let mut sum = 0.0;
    for part in ["evaluate", "assemble", "qp", "verify"] {
        let v = split[part].as_f64().unwrap_or(-1.0);
        assert!(v.is_finite() && v >= 0.0, "{part}: {v}");
        sum += v;
    }
    let solve = report["solve_time_s"].as_f64().unwrap();
    // The SQP's parts lie within its wall time; the check comes on top.
    assert!(sum - split["verify"].as_f64().unwrap() <= solve + 1e-9);
    assert_eq!(report["settings"]["planner"]["max_time"], 60.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_check_cut_short_by_the_deadline_leaves_the_plan_unverified() {
    let problem = builtin("paper-roundabout").unwrap().problem().unwrap();
    let o = pipeline::run(&problem, &Settings::default());
    assert_eq!(o.checked.status, PlanStatus::Optimal);
    // The same optimum, finished once more with a deadline that has already passed.
    let late = pipeline::finish_until(&problem, o.checked.solution.clone(), Some(Instant::now()));
    assert!(late.checked.check.unfinished);
    assert!(!late.checked.verified && !late.checked.check.ok);
    assert_eq!(
        late.checked.status,
        PlanStatus::TimeLimit,
        "an unchecked optimum is not optimal"
    );
    assert!(late
        .checked
        .check
        .failures
        .iter()
        .any(|f| f.constraint == "deadline"));
    // Without a deadline the check finishes and passes.
    let full = verify::check_problem(&problem, &o.checked.plan);
    assert!(full.ok && !full.unfinished);
}
