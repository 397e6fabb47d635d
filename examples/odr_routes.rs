//! Plans the OpenDRIVE route scenarios of `docs/OPENDRIVE.md` and prints one table row per
//! scenario:
//!
//! ```text
//! cargo run --release --example odr_routes -- [--out DIR] [--figures DIR] examples/odr_*.toml
//! ```
//!
//! Each scenario's `report.json`, `plan.svg`, `profiles.svg` and its plan go to `DIR/NAME/`
//! (default `out/odr`): `path.csv` when verified, else `violating_path.csv` (as `tractrix
//! plan --allow-violation`); with `--figures`, `plan.svg` is also copied to
//! `FIGURES/NAME.svg`.
//!
//! This is `tractrix plan --allow-violation` on each file, with one table row per scenario in
//! the format of `docs/OPENDRIVE.md`.

use std::path::{Path, PathBuf};
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::output::{path_csv, Report};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::scenario::Scenario;
use tractrix::sqp::Settings;

fn main() {
    let mut out = PathBuf::from("out/odr");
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
        eprintln!("usage: odr_routes [--out DIR] [--figures DIR] SCENARIO.toml ...");
        std::process::exit(2);
    }
    println!("| scenario | route | length | vehicle | edges | status | verified | max left / right (m) | SQP it | solve (s) | must be wider, left / right (m) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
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
    let name = sc.name.clone().unwrap_or_else(|| {
        file.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into())
    });
    let problem = sc.problem()?;
    let x = sc.xodr_road()?;
    for n in x.notes() {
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
    let plan = plan_figure(&format!("{name}: planned swept path"), &problem, &o).to_svg();
    std::fs::write(dir.join("plan.svg"), &plan)?;
    std::fs::write(
        dir.join("profiles.svg"),
        profiles_figure(&format!("{name}: state profiles"), &problem, &o).to_svg(),
    )?;
    if let Some(fig) = figures {
        std::fs::create_dir_all(fig)?;
        std::fs::write(fig.join(format!("{name}.svg")), &plan)?;
    }
    let need = |c: &str| {
        o.checked
            .diagnosis
            .iter()
            .filter(|d| d.constraint == c)
            .map(|d| d.violation)
            .fold(0.0, f64::max)
    };
    let wider = if o.checked.status == PlanStatus::Optimal {
        "-".to_string()
    } else {
        format!("{:.2} / {:.2}", need("road_left"), need("road_right"))
    };
    let r = &sc.road;
    println!(
        "| {name} | {}{} | {:.0} m | {} | {} | {} | {} | {:.2} / {:.2} | {} | {:.1} | {wider} |",
        r.route.clone().unwrap_or_default().join(" "),
        r.start_s
            .map(|s| format!(" (from s {s:.0})"))
            .unwrap_or_default(),
        problem.n as f64 * problem.ds,
        sc.vehicle.preset.clone().unwrap_or_default(),
        r.edges.clone().unwrap_or_else(|| "carriageway".into()),
        o.checked.status,
        if o.checked.verified { "yes" } else { "no" },
        o.metrics.max_left,
        o.metrics.max_right,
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
