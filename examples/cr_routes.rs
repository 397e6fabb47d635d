//! Plans the CommonRoad route scenarios of `docs/COMMONROAD.md` and prints one table row per
//! scenario:
//!
//! ```text
//! cargo run --release --example cr_routes -- [--out DIR] [--figures DIR] examples/cr_*.toml
//! ```
//!
//! Each scenario's `report.json`, `plan.svg`, `profiles.svg` and its plan go to `DIR/NAME/`
//! (default `out/cr`): `path.csv` when verified, else `violating_path.csv`. With
//! `--figures`, `FIGURES/NAME.svg` is `plan.svg` framed on the first obstacle on the road
//! (30 m around it) when there is one, else the whole plan, and `FIGURES/cr_network_*.svg`
//! draws each file read (`tractrix commonroad svg`).

use std::path::{Path, PathBuf};
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::output::{path_csv, Report};
use tractrix::pipeline;
use tractrix::scenario::Scenario;
use tractrix::sqp::Settings;
use tractrix_commonroad::scenario_svg;

fn main() {
    let mut out = PathBuf::from("out/cr");
    let mut figures: Option<PathBuf> = None;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from).unwrap_or(out),
            "--figures" => figures = args.next().map(PathBuf::from),
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() {
        eprintln!("usage: cr_routes [--out DIR] [--figures DIR] SCENARIO.toml ...");
        std::process::exit(2);
    }
    println!("| scenario | lanelets | length | vehicle | edges | obstacles on the road | status | verified | max left / right (m) | min clearance (m) | SQP it | solve (s) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut failed = false;
    for f in &files {
        if let Err(e) = run(f, &out, figures.as_deref()) {
            eprintln!("{}: {e}", f.display());
            failed = true;
        }
    }
    if failed {
        std::process::exit(1);
    }
}

fn run(file: &Path, out: &Path, figures: Option<&Path>) -> Result<(), Box<dyn std::error::Error>> {
    let sc = Scenario::from_file(file)?;
    let name = sc.name.clone().unwrap_or_else(|| "scenario".into());
    let problem = sc.problem()?;
    let c = sc.commonroad_road()?;
    for n in c.notes() {
        eprintln!("{name}: {n}");
    }
    let o = pipeline::run(&problem, &Settings::default());
    let dir = out.join(&name);
    std::fs::create_dir_all(&dir)?;
    let (keep, stale) = if o.checked.verified {
        ("path.csv", "violating_path.csv")
    } else {
        ("violating_path.csv", "path.csv")
    };
    std::fs::write(dir.join(keep), path_csv(&o.checked.plan))?;
    let _ = std::fs::remove_file(dir.join(stale));
    std::fs::write(
        dir.join("report.json"),
        Report::new(&name, &problem, &o).to_json(),
    )?;
    let mark = if o.checked.verified {
        ""
    } else {
        " — VIOLATES CONSTRAINTS, not a valid plan"
    };
    let mut plan = plan_figure(&format!("{name}: planned swept path{mark}"), &problem, &o);
    std::fs::write(dir.join("plan.svg"), plan.to_svg())?;
    std::fs::write(
        dir.join("profiles.svg"),
        profiles_figure(&format!("{name}: state profiles"), &problem, &o).to_svg(),
    )?;
    if let Some(fig) = figures {
        std::fs::create_dir_all(fig)?;
        let pts: Vec<[f64; 2]> = problem
            .obstacles
            .first()
            .map(|ob| ob.polygon.clone())
            .unwrap_or_default();
        if !pts.is_empty() {
            let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
            for p in &pts {
                x0 = x0.min(p[0]);
                y0 = y0.min(p[1]);
                x1 = x1.max(p[0]);
                y1 = y1.max(p[1]);
            }
            plan.set_view(x0 - 30.0, y0 - 30.0, x1 + 30.0, y1 + 30.0);
        }
        std::fs::write(fig.join(format!("{name}.svg")), plan.to_svg())?;
        let stem = c
            .file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        std::fs::write(
            fig.join(format!("cr_network_{}.svg", stem.trim_start_matches("cr_"))),
            scenario_svg(&c.map, &stem),
        )?;
    }
    let r = &sc.road;
    println!(
        "| {name} | {} | {:.0} m | {} | {} | {} | {} | {} | {:.2} / {:.2} | {:.2} | {} | {:.1} |",
        c.route
            .lanelets()
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" "),
        problem.n as f64 * problem.ds,
        sc.vehicle.preset.clone().unwrap_or_default(),
        r.edges.clone().unwrap_or_else(|| "lane".into()),
        c.obstacles.len(),
        o.checked.status,
        if o.checked.verified { "yes" } else { "no" },
        o.metrics.max_left,
        o.metrics.max_right,
        o.metrics.min_clearance,
        o.checked.solution.iterations,
        o.checked.solution.solve_time_s,
    );
    for d in &o.checked.diagnosis {
        eprintln!(
            "{name}:   {} ({}) s = {:.1} .. {:.1} m by {:.3}",
            d.constraint, d.body, d.s_start, d.s_end, d.violation
        );
    }
    Ok(())
}
