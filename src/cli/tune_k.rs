//! `tractrix tune-k`: the paper's discrete search for K over a set of roads.

use super::compare::{check_overrides, BatchBar};
use super::write;
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use tractrix::error::short;
use tractrix::evaluation::figure::k_search_chart;
use tractrix::evaluation::paper::paper_k;
use tractrix::evaluation::tune_k::UTURN_FAMILY_WIDTH;
use tractrix::evaluation::{parse_grid, search_k, uturn_family, KSearch, UTURN_FAMILY_CURVATURES};
use tractrix::scenario::{builtin, builtin_names, Scenario, VehicleSpec};
use tractrix::sqp::Settings;
use tractrix::vehicle::Preset;

#[derive(Args, Clone, Debug)]
pub struct TuneKArgs {
    /// Scenario files whose roads are searched; default: the built-in `uturn-family`
    /// (U-turns of curvature 0.04, 0.05, 0.065 and 0.08, turning left and right).
    pub scenarios: Vec<PathBuf>,
    /// Built-in scenarios to add as roads (repeatable); `uturn-family` adds the family.
    #[arg(long)]
    pub builtin: Vec<String>,
    /// Vehicle for every road: a preset (scania-24m, cebon-17m), a built-in scenario name or
    /// a scenario file (its [vehicle] is used). Default: scania-24m for the family, each
    /// scenario's own vehicle otherwise.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// K values: START:STOP:STEP (ends included) or a comma-separated list.
    #[arg(long, default_value = "0:1:0.05")]
    pub grid: String,
    /// Curvatures of the family's U-turns, 1/m (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub curvatures: Vec<f64>,
    /// Sampling distance, m (default: 0.1 for the family, the scenario's own otherwise).
    #[arg(long)]
    pub ds: Option<f64>,
    /// Output directory: DIR/tune_k.csv, DIR/tune_k.md, DIR/tune_k.svg.
    #[arg(long, default_value = "tune-k")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only errors (no progress bar).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Resolves `--vehicle`: a preset, a built-in scenario, or a scenario file.
pub fn resolve_vehicle(text: &str) -> Result<VehicleSpec> {
    if Preset::find(text).is_some() {
        return Ok(VehicleSpec {
            preset: Some(text.to_string()),
            ..VehicleSpec::default()
        });
    }
    if let Some(sc) = builtin(text) {
        return Ok(sc.vehicle);
    }
    let path = Path::new(text);
    if path.exists() {
        let sc = Scenario::from_file(path).with_context(|| format!("--vehicle {text}"))?;
        return Ok(sc.vehicle);
    }
    bail!(
        "--vehicle: \"{text}\" is neither a preset ({}), a built-in scenario ({}) nor a scenario file",
        Preset::names(),
        builtin_names().join(", ")
    )
}

/// A name for a vehicle spec: its preset, marked when fields are overridden.
pub fn vehicle_name(v: &VehicleSpec) -> String {
    let overridden = v
        != &VehicleSpec {
            preset: v.preset.clone(),
            ..VehicleSpec::default()
        };
    match (&v.preset, overridden) {
        (Some(p), false) => p.clone(),
        (Some(p), true) => format!("{p} (modified)"),
        (None, _) => "custom vehicle".into(),
    }
}

/// What a search runs on.
pub struct SearchInput {
    /// Roads with their scenarios.
    pub roads: Vec<(String, Scenario)>,
    /// Vehicle label, when all roads share one.
    pub vehicle: Option<String>,
    /// The paper's K for that vehicle, if any.
    pub paper_k: Option<f64>,
}

/// The roads of a search from the arguments.
pub fn search_input(args: &TuneKArgs) -> Result<SearchInput> {
    let vehicle = args.vehicle.as_deref().map(resolve_vehicle).transpose()?;
    let mut roads: Vec<(String, Scenario)> = Vec::new();
    for path in &args.scenarios {
        let sc = Scenario::from_file(path)?;
        let name = sc.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        });
        roads.push((name, sc));
    }
    let mut with_family = false;
    for b in &args.builtin {
        if b == "uturn-family" {
            with_family = true;
            continue;
        }
        let sc = builtin(b).ok_or_else(|| {
            anyhow!(
                "--builtin: unknown scenario \"{b}\" (known: uturn-family, {})",
                builtin_names().join(", ")
            )
        })?;
        roads.push((b.clone(), sc));
    }
    let family = roads.is_empty() || with_family;
    if !(family || args.curvatures.is_empty()) {
        bail!("--curvatures: applies only to the built-in uturn-family");
    }
    for (_, sc) in roads.iter_mut() {
        if let Some(v) = &vehicle {
            sc.vehicle = v.clone();
        }
        if let Some(ds) = args.ds {
            sc.planner.ds = ds;
        }
    }
    if family {
        let curv = if args.curvatures.is_empty() {
            UTURN_FAMILY_CURVATURES.to_vec()
        } else {
            args.curvatures.clone()
        };
        for &k in &curv {
            if !k.is_finite() || k <= 0.0 || k * UTURN_FAMILY_WIDTH >= 1.0 {
                bail!(
                    "--curvatures: {} must be positive and below {} (the family's road is {} m wide each side)",
                    short(k),
                    1.0 / UTURN_FAMILY_WIDTH,
                    UTURN_FAMILY_WIDTH
                );
            }
        }
        let v = vehicle.clone().unwrap_or(VehicleSpec {
            preset: Some("scania-24m".into()),
            ..VehicleSpec::default()
        });
        roads.extend(uturn_family(&v, &curv, args.ds.unwrap_or(0.1)));
    }
    let first = roads[0].1.vehicle.clone();
    let shared = roads.iter().all(|(_, sc)| sc.vehicle == first);
    let label = shared.then(|| vehicle_name(&first));
    let pk = if shared && label.as_deref() == first.preset.as_deref() {
        first.preset.as_deref().and_then(paper_k)
    } else {
        None
    };
    Ok(SearchInput {
        roads,
        vehicle: label,
        paper_k: pk,
    })
}

/// Runs one search with a progress bar.
pub fn run_search(
    input: &SearchInput,
    ks: &[f64],
    jobs: Option<usize>,
    quiet: bool,
) -> Result<KSearch> {
    let bar = BatchBar::new(input.roads.len() * ks.len(), quiet);
    let search = search_k(&input.roads, ks, &Settings::default(), jobs, &|event| {
        bar.update(event, |p| p.status.to_string())
    })?;
    bar.finish();
    Ok(search)
}

/// Writes DIR/tune_k.csv, .md and .svg.
pub fn write_search(dir: &Path, input: &SearchInput, search: &KSearch) -> Result<()> {
    let who = input
        .vehicle
        .clone()
        .unwrap_or_else(|| "mixed vehicles".into());
    write(&dir.join("tune_k.csv"), &search.to_csv())?;
    write(
        &dir.join("tune_k.md"),
        &format!(
            "# K search ({who})\n\n{}",
            search.to_markdown(input.paper_k)
        ),
    )?;
    write(
        &dir.join("tune_k.svg"),
        &k_search_chart(
            &format!("K search for weighted-centering: {who}"),
            search,
            input.paper_k,
        )
        .to_svg(),
    )?;
    Ok(())
}

pub fn run(args: &TuneKArgs) -> Result<i32> {
    check_overrides(None, args.ds, args.jobs)?;
    let ks = parse_grid(&args.grid).map_err(|e| anyhow!("--{e}"))?;
    let input = search_input(args)?;
    let search = run_search(&input, &ks, args.jobs, args.quiet)?;
    write_search(&args.out, &input, &search)?;
    let failed = search.points.iter().filter(|p| !p.ok()).count();
    if !args.quiet {
        for rb in search.best_per_road() {
            println!(
                "{}: best K {} (|a_L - a_R| = {:.1} m^2), zero crossing {}",
                rb.road,
                rb.k_area.map_or("-".into(), |k| k.to_string()),
                rb.area_imbalance,
                rb.k_area_zero.map_or("-".into(), |k| format!("{k:.3}"))
            );
        }
        match search.best_overall() {
            Some(b) => println!(
                "best K across {} roads{}: {} (sum |a_L - a_R| = {:.1} m^2){}",
                b.roads,
                input
                    .vehicle
                    .as_ref()
                    .map_or(String::new(), |v| format!(" for {v}")),
                b.k,
                b.area_sum,
                input
                    .paper_k
                    .map_or(String::new(), |k| format!("; the paper: {k}"))
            ),
            None => println!("no usable plan: no best K"),
        }
        for (road, st) in search.failed_roads() {
            println!(
                "{road}: no verified plan at any K ({}), left out",
                tractrix::pipeline::PlanStatus::list(&st)
            );
        }
        if failed > 0 {
            println!("{failed} plans were not verified optima (see tune_k.csv)");
        }
        println!(
            "wrote {d}/tune_k.csv, {d}/tune_k.md, {d}/tune_k.svg",
            d = args.out.display()
        );
    }
    Ok(if failed == 0 {
        0
    } else {
        super::EXIT_NOT_OPTIMAL
    })
}
