//! The plan reader and the independent check on arbitrary bytes, against a small fixed
//! scenario with an obstacle: no panic, no hang, whatever the rows hold.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;
use tractrix::ocp::Problem;
use tractrix::output::read_path_csv;
use tractrix::scenario::Scenario;

const SCENARIO: &str = r#"
[vehicle]
preset = "cebon-17m"
[road]
left_width = 4.0
right_width = 4.0
segments = [
  { kind = "line", length = 5.0 },
  { kind = "arc", length = 10.0, curvature = 0.08 },
  { kind = "clothoid", length = 5.0, curvature_start = 0.08, curvature_end = 0.0 },
]
[[obstacles]]
polygon = [[6.0, 2.8], [8.0, 2.8], [8.0, 3.6], [6.0, 3.6]]
[planner]
ds = 0.5
"#;

fn problem() -> &'static Problem {
    static P: OnceLock<Problem> = OnceLock::new();
    P.get_or_init(|| {
        Scenario::from_toml(SCENARIO, "fuzz")
            .and_then(|s| s.problem())
            .expect("valid fixed scenario")
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(plan) = read_path_csv(text, "fuzz.csv") else {
        return;
    };
    let rep = tractrix::verify::check_problem(problem(), &plan);
    // A report that says ok has no failures, and the other way round.
    assert_eq!(rep.ok, rep.failures.is_empty());
    let _ = rep.summary();
});
