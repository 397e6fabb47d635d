// scratch: record plan outcomes (not committed)
use tractrix::ocp::Objective;
use tractrix::pipeline;
use tractrix::scenario::random::{feasible, Options};
use tractrix::scenario::{builtin, builtin_names, Scenario};
use tractrix::sqp::Settings;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut out = Vec::new();
    let settings = Settings::default();
    let mut cases: Vec<(String, Scenario, Option<Objective>)> = Vec::new();
    if args.iter().any(|a| a == "builtins") {
        for name in builtin_names() {
            for o in Objective::ALL { cases.push((format!("{name}/{}", o.alias()), builtin(name).unwrap(), Some(o))); }
        }
    }
    if let Some(pos) = args.iter().position(|a| a == "robust") {
        let count: u64 = args[pos + 1].parse().unwrap();
        for seed in 0..count {
            if let Some(sc) = feasible(seed, &Options::default()) { cases.push((format!("seed{seed}"), sc, None)); }
        }
    }
    for (label, sc, obj) in cases {
        let mut pb = sc.problem().unwrap();
        if let Some(o) = obj { pb.objective = o; }
        let o = pipeline::run(&pb, &settings);
        let line = serde_json::json!({"case": label, "status": o.status, "verified": o.verified, "cost": o.solution.cost, "time": o.solution.solve_time_s, "it": o.solution.iterations, "qpit": o.solution.qp_iterations, "n": pb.n, "kappas": o.solution.kappas});
        eprintln!("{label} {} {} {:.9} {:.3}s {}", o.status, o.verified, o.solution.cost, o.solution.solve_time_s, o.solution.iterations);
        out.push(line);
    }
    println!("{}", serde_json::Value::Array(out));
}
