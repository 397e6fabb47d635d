//! `tractrix report`: regenerates `docs/RESULTS.md` and the figures it shows, from scratch:
//! the objective comparison on the paper's U-turn, a sensitivity check of the road
//! reconstruction, the K search for both vehicles, the roundabout and the obstacle plans.
//!
//! All prose of RESULTS.md lives here, so the document is never edited by hand. Statements
//! that depend on the results are written from the measured numbers (and say so when a claim
//! of the paper does not hold).

use super::compare::{check_overrides, write_plan_outputs, BatchBar};
use super::tune_k::{run_search, SearchInput};
use super::write;
use anyhow::{anyhow, Context, Result};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use tractrix::error::short;
use tractrix::evaluation::figure::{comparison_figure, comparison_se_chart, k_search_chart};
use tractrix::evaluation::paper;
use tractrix::evaluation::tune_k::{UTURN_FAMILY_STRAIGHT, UTURN_FAMILY_WIDTH};
use tractrix::evaluation::{
    compare, objective_problems, parse_grid, uturn_family, AfterCurve, KSearch, ObjectiveRun,
    TableRow, UTURN_FAMILY_CURVATURES,
};
use tractrix::figures::{plan_figure, profiles_figure};
use tractrix::ocp::{Objective, Problem};
use tractrix::pipeline::PlanStatus;
use tractrix::scenario::{builtin, Scenario, SegmentFile, VehicleSpec};
use tractrix::sqp::Settings;

#[derive(Args, Clone, Debug)]
pub struct ReportArgs {
    /// Output directory: DIR/RESULTS.md and DIR/figures/*.svg.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    /// K grid of the search (START:STOP:STEP or a list).
    #[arg(long, default_value = "0:1:0.05")]
    pub grid: String,
    /// Curvatures of the U-turn family, 1/m (default 0.04, 0.05, 0.065, 0.08).
    #[arg(long, value_delimiter = ',')]
    pub curvatures: Vec<f64>,
    /// Also write the full plan outputs of every run under DIR/runs/ (not committed).
    #[arg(long)]
    pub keep_runs: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Which part of the report a run belongs to.
#[derive(Clone, Debug, PartialEq)]
enum Tag {
    Uturn,
    Roundabout,
    Obstacles,
    Variant(usize),
}

/// Variations of the reconstructed U-turn, to show which unknowns of the reconstruction
/// move the numbers.
fn variants(base: &Scenario) -> Vec<(String, Scenario)> {
    let with_straights = |len: f64| {
        let mut s = base.clone();
        for seg in s.road.segments.iter_mut() {
            if let SegmentFile::Line { length } = seg {
                *length = len;
            }
        }
        s
    };
    let mut narrow = base.clone();
    narrow.road.left_width = Some(6.0.into());
    narrow.road.right_width = Some(6.0.into());
    let mut coarse = base.clone();
    coarse.planner.ds = 0.2;
    let mut hitch = base.clone();
    hitch.vehicle.hitch_offset = Some(0.30);
    vec![
        (
            "straights 30 m (horizon 108.3 m)".into(),
            with_straights(30.0),
        ),
        (
            "straights 60 m (horizon 168.3 m)".into(),
            with_straights(60.0),
        ),
        ("road ±6 m instead of ±10 m".into(), narrow),
        ("ds = 0.2 m instead of 0.1 m".into(), coarse),
        (
            "hitch_offset +0.30 m (the sign of the paper's printed β′ equation)".into(),
            hitch,
        ),
    ]
}

/// Indices into [`variants`] (the text refers to them).
const V_SHORT: usize = 0;
const V_LONG: usize = 1;
const V_NARROW: usize = 2;
const V_DS: usize = 3;
const V_HITCH: usize = 4;

const VARIANT_OBJECTIVES: [Objective; 3] = [
    Objective::TractorCentering,
    Objective::TrailerCentering,
    Objective::WeightedCentering,
];

fn ok(run: &ObjectiveRun) -> bool {
    run.outcome.is_verified_optimum()
}

fn mark(holds: bool) -> &'static str {
    if holds {
        "holds"
    } else {
        "**does not hold**"
    }
}

pub fn run(args: &ReportArgs) -> Result<i32> {
    let started = std::time::Instant::now();
    check_overrides(None, None, args.jobs)?;
    let ks = parse_grid(&args.grid).map_err(|e| anyhow!("--{e}"))?;
    let curvatures = if args.curvatures.is_empty() {
        UTURN_FAMILY_CURVATURES.to_vec()
    } else {
        args.curvatures.clone()
    };
    for &k in &curvatures {
        if !k.is_finite() || k <= 0.0 || k * UTURN_FAMILY_WIDTH >= 1.0 {
            anyhow::bail!(
                "--curvatures: {} must be positive and below {}",
                short(k),
                1.0 / UTURN_FAMILY_WIDTH
            );
        }
    }
    let uturn = builtin("paper-uturn").context("built-in paper-uturn")?;
    let roundabout = builtin("paper-roundabout").context("built-in paper-roundabout")?;
    let obstacles = builtin("paper-obstacles").context("built-in paper-obstacles")?;

    // Phase 1: every single plan, in one pool (the long L-infinity runs go first).
    let mut problems: Vec<Problem> = Vec::new();
    let mut tags: Vec<Tag> = Vec::new();
    for p in objective_problems(&uturn, &[], None)? {
        problems.push(p);
        tags.push(Tag::Uturn);
    }
    problems.push(roundabout.problem()?);
    tags.push(Tag::Roundabout);
    problems.push(obstacles.problem()?);
    tags.push(Tag::Obstacles);
    let vars = variants(&uturn);
    for (vi, (_, sc)) in vars.iter().enumerate() {
        for p in objective_problems(sc, &VARIANT_OBJECTIVES, None)? {
            problems.push(p);
            tags.push(Tag::Variant(vi));
        }
    }
    if !args.quiet {
        eprintln!(
            "1/3: {} single plans (the five objectives, roundabout, obstacles, sensitivity)",
            problems.len()
        );
    }
    let bar = BatchBar::new(problems.len(), args.quiet);
    let runs = compare(problems, &Settings::default(), args.jobs, &|event| {
        bar.update(event, |r| r.outcome.checked.status.to_string())
    })?;
    bar.finish();
    let pick = |t: Tag| -> Vec<&ObjectiveRun> {
        runs.iter()
            .zip(&tags)
            .filter(|(_, tag)| **tag == t)
            .map(|(r, _)| r)
            .collect()
    };
    let uturn_runs: Vec<ObjectiveRun> = pick(Tag::Uturn).into_iter().cloned().collect();
    let round_run = pick(Tag::Roundabout)[0].clone();
    let obst_run = pick(Tag::Obstacles)[0].clone();

    // Phases 2 and 3: the K search for both vehicles.
    let mut searches: Vec<(String, SearchInput, KSearch)> = Vec::new();
    for (i, preset) in ["scania-24m", "cebon-17m"].into_iter().enumerate() {
        let spec = VehicleSpec {
            preset: Some(preset.into()),
            ..VehicleSpec::default()
        };
        let input = SearchInput {
            roads: uturn_family(&spec, &curvatures, 0.1),
            vehicle: Some(preset.into()),
            paper_k: paper::paper_k(preset),
        };
        if !args.quiet {
            eprintln!(
                "{}/3: K search for {preset}: {} roads x {} K values",
                i + 2,
                input.roads.len(),
                ks.len()
            );
        }
        let search = run_search(&input, &ks, args.jobs, args.quiet)?;
        searches.push((preset.to_string(), input, search));
    }

    // Figures.
    let fig = args.out.join("figures");
    let svg = |name: &str, text: String| write(&fig.join(name), &text);
    svg(
        "uturn-comparison.svg",
        comparison_figure(
            "paper-uturn: swept envelopes of the five objectives",
            &uturn_runs,
        )
        .to_svg(),
    )?;
    svg(
        "uturn-comparison-se.svg",
        comparison_se_chart("paper-uturn: swept envelopes along the road", &uturn_runs).to_svg(),
    )?;
    let j3 = uturn_runs
        .iter()
        .find(|r| r.objective == Objective::WeightedCentering)
        .context("j3 run")?;
    svg(
        "uturn-j3-plan.svg",
        plan_figure(
            "paper-uturn: weighted-centering (j3), K = 0.45",
            &j3.problem,
            &j3.outcome,
        )
        .to_svg(),
    )?;
    for (stem, title, run) in [
        (
            "roundabout",
            "paper-roundabout: 450-degree turn, cebon-17m, j3 K = 0.40",
            &round_run,
        ),
        (
            "obstacles",
            "paper-obstacles: U-turn with two obstacles, scania-24m, j3 K = 0.45",
            &obst_run,
        ),
    ] {
        svg(
            &format!("{stem}-plan.svg"),
            plan_figure(title, &run.problem, &run.outcome).to_svg(),
        )?;
        svg(
            &format!("{stem}-profiles.svg"),
            profiles_figure(title, &run.problem, &run.outcome).to_svg(),
        )?;
    }
    for (preset, input, search) in &searches {
        svg(
            &format!("tune-k-{preset}.svg"),
            k_search_chart(
                &format!("K search for weighted-centering on the U-turn family: {preset}"),
                search,
                input.paper_k,
            )
            .to_svg(),
        )?;
    }
    if args.keep_runs {
        let dir = args.out.join("runs");
        for (r, t) in runs.iter().zip(&tags) {
            let sub = match t {
                Tag::Uturn => format!("paper-uturn/{}", r.objective.alias()),
                Tag::Roundabout => "paper-roundabout".into(),
                Tag::Obstacles => "paper-obstacles".into(),
                Tag::Variant(v) => format!("variant-{v}/{}", r.objective.alias()),
            };
            write_plan_outputs(&dir.join(sub), "report", &r.problem, r, None)?;
        }
        for (preset, _, search) in &searches {
            write(&dir.join(format!("tune-k-{preset}.csv")), &search.to_csv())?;
        }
    }

    let md = results_md(&ReportData {
        args,
        ks: &ks,
        curvatures: &curvatures,
        uturn: &uturn_runs,
        roundabout: &round_run,
        obstacles: &obst_run,
        variants: &vars,
        variant_runs: &runs
            .iter()
            .zip(&tags)
            .filter_map(|(r, t)| match t {
                Tag::Variant(v) => Some((*v, r)),
                _ => None,
            })
            .collect::<Vec<_>>(),
        searches: &searches,
        seconds: started.elapsed().as_secs_f64(),
    });
    write(&args.out.join("RESULTS.md"), &md)?;
    if !args.quiet {
        println!(
            "wrote {}/RESULTS.md and {}/*.svg",
            args.out.display(),
            fig.display()
        );
    }
    let all_ok = runs.iter().all(ok) && searches.iter().all(|s| s.2.points.iter().all(|p| p.ok()));
    Ok(if all_ok { 0 } else { super::EXIT_NOT_OPTIMAL })
}

struct ReportData<'a> {
    args: &'a ReportArgs,
    ks: &'a [f64],
    curvatures: &'a [f64],
    uturn: &'a [ObjectiveRun],
    roundabout: &'a ObjectiveRun,
    obstacles: &'a ObjectiveRun,
    variants: &'a [(String, Scenario)],
    variant_runs: &'a [(usize, &'a ObjectiveRun)],
    searches: &'a [(String, SearchInput, KSearch)],
    seconds: f64,
}

fn grid_text(ks: &[f64]) -> String {
    if ks.len() > 2 {
        let step = ks[1] - ks[0];
        let uniform = ks.windows(2).all(|w| ((w[1] - w[0]) - step).abs() < 1e-9);
        if uniform {
            return format!(
                "{} to {} in steps of {}",
                ks[0],
                ks[ks.len() - 1],
                (step * 1e9).round() / 1e9
            );
        }
    }
    ks.iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn command_line(a: &ReportArgs) -> String {
    let mut s = format!("cargo run --release -- report --out {}", a.out.display());
    if a.grid != "0:1:0.05" {
        let _ = write!(s, " --grid {}", a.grid);
    }
    if !a.curvatures.is_empty() {
        let _ = write!(
            s,
            " --curvatures {}",
            a.curvatures
                .iter()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(",")
        );
    }
    s
}

fn results_md(d: &ReportData) -> String {
    let mut s = String::new();
    let rows: Vec<TableRow> = d.uturn.iter().map(TableRow::from_run).collect();
    let row = |alias: &str| rows.iter().find(|r| r.alias == alias);
    let run_of = |o: Objective| d.uturn.iter().find(|r| r.objective == o);

    let _ = writeln!(
        s,
        "# Results: reproducing and extending Oliveira et al. (IFAC 2020)\n"
    );
    let _ = writeln!(
        s,
        "This file is generated. Regenerate it and every figure it shows with\n\n```sh\n{}\n```\n\n\
         ({} K search plans and {} single plans; this run took {:.0} s on two cores). \
         The text is written by `src/cli/report.rs`; do not edit this file by hand. Every number is deterministic \
         except the solve times, which depend on the machine and its load.\n",
        command_line(d.args),
        d.searches.iter().map(|x| x.2.points.len()).sum::<usize>(),
        d.uturn.len() + 2 + d.variant_runs.len(),
        d.seconds
    );
    let _ = writeln!(
        s,
        "Conventions are those of `DESIGN.md`: `e` is the lateral offset from the reference line \
         (the lane centre), positive to the left; *max left* / *max right* are the largest offsets of any \
         point of either body's rectangle to the left / right; *a_L* and *a_R* are the areas swept by the \
         union of all body rectangles of the plan left and right of the reference line, measured in the \
         road-aligned (s, e) plane (the paper's convention; ground areas are given too). Plans are checked \
         independently (Cartesian re-integration, exact rectangles against road edges and obstacles); \
         *optimal* below always means a verified optimum.\n"
    );

    // ------------------------------------------------------------------ Table 3
    let _ = writeln!(
        s,
        "## 1. The five objectives on the paper's U-turn (its Table 3 and figure 4)\n"
    );
    let _ = writeln!(
        s,
        "Scenario `paper-uturn`: vehicle `scania-24m` (the paper's Table 1), a 180° left U-turn of curvature \
         0.065 1/m (radius 15.38 m) between two straights of 42.934 m, horizon 134.2 m, ds = 0.1 m, lanes of \
         ±10 m, j3 with K = 0.45. All five objectives were run with `tractrix compare --builtin paper-uturn`.\n"
    );
    s.push_str("| objective | max left [m] ours / paper | max right [m] ours / paper | a_L − a_R [m²] ours / paper | solve time [s] ours / paper CPU | SQP iterations | status |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---|\n");
    for r in &rows {
        let p = paper::table3(&r.alias);
        let pr = |f: &dyn Fn(&paper::PaperRow) -> String| p.map_or("—".into(), f);
        let _ = writeln!(
            s,
            "| {} | {:.2} / {} | {:.2} / {} | {:+.1} / {} | {:.2} / {} | {} | {} |",
            r.label(),
            r.max_left,
            pr(&|p| format!("{:.2}", p.max_left)),
            r.max_right,
            pr(&|p| {
                if p.max_right_printed < 0.0 {
                    format!(
                        "{:.2} (printed {:.2})",
                        -p.max_right_printed, p.max_right_printed
                    )
                } else {
                    format!("{:.2}", p.max_right_printed)
                }
            }),
            r.area_left_minus_right,
            pr(&|p| format!("{:+.0}", p.area_left_minus_right)),
            r.solve_time_s,
            pr(&|p| format!("{:.2}", p.cpu_time_s)),
            r.sqp_iterations,
            if r.verified {
                r.status.to_string()
            } else {
                format!("{} (NOT verified)", r.status)
            }
        );
    }
    s.push_str(
        "\nThe paper prints the max right of j3 and j4 as −4.82 m although *max right* is a distance to the \
         right (its text calls the j2 value \"7.83 m from the road center\" and the j3 figure shows the tractor \
         cutting out to the right); we read −4.82 as 4.82.\n\n",
    );
    s.push_str(
        "![Swept envelopes of the five objectives on the U-turn](figures/uturn-comparison.svg)\n\n",
    );
    s.push_str("The same envelopes unrolled along the road (upper curve: left edge of the swept area; lower curve: right edge), with the swept width w(s):\n\n");
    s.push_str("![Swept envelopes in the (s, e) plane](figures/uturn-comparison-se.svg)\n\n");
    s.push_str("The j3 plan alone (the paper's figure 5):\n\n![j3 plan on the U-turn](figures/uturn-j3-plan.svg)\n\n");

    // Claims.
    let _ = writeln!(s, "### The paper's observations, checked on our plans\n");
    if rows.len() == 5 {
        let by = |f: &dyn Fn(&TableRow) -> f64| -> &TableRow {
            rows.iter()
                .max_by(|a, b| f(a).total_cmp(&f(b)))
                .expect("five rows")
        };
        let j1 = row("j1").expect("j1");
        let j2 = row("j2").expect("j2");
        let j3r = row("j3").expect("j3");
        let most_left = by(&|r| r.max_left);
        let most_pos = by(&|r| r.area_left_minus_right);
        let most_right = by(&|r| r.max_right);
        let most_neg = by(&|r| -r.area_left_minus_right);
        let ls_neg = rows[..3]
            .iter()
            .min_by(|a, b| a.area_left_minus_right.total_cmp(&b.area_left_minus_right))
            .expect("rows");
        let _ = writeln!(
            s,
            "- j1 has the largest max left ({:.2} m; next {:.2} m) and the largest positive a_L − a_R ({:+.1} m²): {}.",
            j1.max_left,
            rows.iter().filter(|r| r.alias != "j1").map(|r| r.max_left).fold(f64::NEG_INFINITY, f64::max),
            j1.area_left_minus_right,
            mark(most_left.alias == "j1" && most_pos.alias == "j1")
        );
        let _ = writeln!(
            s,
            "- j2 has the largest max right ({:.2} m; next {:.2} m): {}. Its a_L − a_R ({:+.1} m²) is the most negative of the \
             least-squares objectives j1–j3: {}; of all five it is {} — {} has {:+.1} m². The paper's own table has the same \
             order (j2 −302 m², j4 −406 m²), so \"j2 the most negative\" holds only among j1–j3 there too.",
            j2.max_right,
            rows.iter().filter(|r| r.alias != "j2").map(|r| r.max_right).fold(f64::NEG_INFINITY, f64::max),
            mark(most_right.alias == "j2"),
            j2.area_left_minus_right,
            mark(ls_neg.alias == "j2"),
            if most_neg.alias == "j2" { "also the most negative".to_string() } else { "not the most negative".to_string() },
            most_neg.alias,
            most_neg.area_left_minus_right
        );
        let bal = (j3r.max_left - j3r.max_right).abs();
        let area_bal = j3r.area_left_minus_right.abs() / (j3r.area_left + j3r.area_right);
        let _ = writeln!(
            s,
            "- j3 is balanced: max left {:.2} m against max right {:.2} m (difference {:.2} m), a_L − a_R = {:+.1} m² \
             ({:.1} % of the swept area; the paper: −5 m²): {}.",
            j3r.max_left,
            j3r.max_right,
            bal,
            j3r.area_left_minus_right,
            100.0 * area_bal,
            mark(bal < 0.05 * j3r.max_left.max(j3r.max_right) && area_bal < 0.05)
        );
        // No pull back after the turn.
        let after: Vec<(Objective, AfterCurve)> = d
            .uturn
            .iter()
            .map(|r| (r.objective, AfterCurve::of(r)))
            .collect();
        let af = |o: Objective| after.iter().find(|a| a.0 == o).map(|a| a.1);
        if let (Some(a3), Some(a4), Some(a5)) = (
            af(Objective::WeightedCentering),
            af(Objective::MaxAxleDeviation),
            af(Objective::MaxSideDeviation),
        ) {
            let holds =
                a4.final_offset() > 0.5 && a5.final_offset() > 0.5 && a3.final_offset() < 0.25;
            let _ = writeln!(
                s,
                "- j4 and j5 do not pull the vehicle back to the centre after the turn: at the end of the plan the axles are \
                 {:.2} m (j4) and {:.2} m (j5) off the centre, against {:.2} m for j3: {}. Over the last straight, once \
                 the whole vehicle has left the curve (s ≥ {:.1} m), the RMS offsets of the two axles are:\n",
                a4.final_offset(),
                a5.final_offset(),
                a3.final_offset(),
                mark(holds),
                a3.s_from
            );
            s.push_str("  | objective | RMS e_y [m] | RMS trailer e_y [m] | e_y at the end [m] | trailer e_y at the end [m] |\n  |---|---:|---:|---:|---:|\n");
            for (o, a) in &after {
                let _ = writeln!(
                    s,
                    "  | {} {} | {:.2} | {:.2} | {:+.2} | {:+.2} |",
                    o.alias(),
                    o.name(),
                    a.rms_e_y,
                    a.rms_trailer_e_y,
                    a.final_e_y,
                    a.final_trailer_e_y
                );
            }
            s.push('\n');
        }
        let _ = writeln!(
            s,
            "- Cost: j4 took {:.1} s ({} SQP iterations) and j5 {:.1} s ({} iterations), against {:.2}–{:.2} s for j1–j3. \
             In the paper only j5 is expensive (770.71 s); its j4 (13.53 s) is as fast as j1–j3 (7.92–22.03 s). Our \
             trust-region SQP converges only linearly on the flat L-infinity optima (see section 5), so j4 costs us \
             tens of iterations where j1–j3 need a handful.\n",
            row("j4").map_or(f64::NAN, |r| r.solve_time_s),
            row("j4").map_or(0, |r| r.sqp_iterations),
            row("j5").map_or(f64::NAN, |r| r.solve_time_s),
            row("j5").map_or(0, |r| r.sqp_iterations),
            rows[..3]
                .iter()
                .map(|r| r.solve_time_s)
                .fold(f64::INFINITY, f64::min),
            rows[..3]
                .iter()
                .map(|r| r.solve_time_s)
                .fold(f64::NEG_INFINITY, f64::max),
        );
    }

    // Both area conventions, and where the extremes are.
    let _ = writeln!(
        s,
        "### Areas in both measures, and which body reaches the extremes\n"
    );
    s.push_str("| objective | a_L (s,e) | a_R (s,e) | a_L ground | a_R ground | a_L − a_R ground | max left by | at s [m] | max right by | at s [m] |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---|---:|---|---:|\n");
    for r in d.uturn {
        let m = &r.outcome.metrics;
        let left_by = if m.tractor.max_left >= m.trailer.max_left {
            "tractor"
        } else {
            "trailer"
        };
        let right_by = if m.tractor.max_right >= m.trailer.max_right {
            "tractor"
        } else {
            "trailer"
        };
        let s_left = m
            .profile
            .iter()
            .max_by(|a, b| a.e_max.total_cmp(&b.e_max))
            .map_or(f64::NAN, |c| c.s);
        let s_right = m
            .profile
            .iter()
            .min_by(|a, b| a.e_min.total_cmp(&b.e_min))
            .map_or(f64::NAN, |c| c.s);
        let _ = writeln!(
            s,
            "| {} {} | {:.1} | {:.1} | {:.1} | {:.1} | {:+.1} | {} | {:.1} | {} | {:.1} |",
            r.objective.alias(),
            r.objective.name(),
            m.area_left,
            m.area_right,
            m.area_left_ground,
            m.area_right_ground,
            m.area_left_ground - m.area_right_ground,
            left_by,
            s_left,
            right_by,
            s_right
        );
    }
    s.push_str(
        "\nOn a left turn the inside (left) is compressed on the ground and the outside stretched, so the ground \
         measure shifts every a_L − a_R towards negative values; the paper's −5 m² for j3 matches the (s, e) \
         measure, which is why DESIGN adopts it. The curve runs from s = 42.9 m to 91.3 m.\n\n",
    );

    // Sensitivity.
    let _ = writeln!(s, "### Which unknowns of the road reconstruction matter\n");
    s.push_str(
        "The paper gives the U-turn's curvature, horizon (134.2 m) and sampling distance, not the split of the \
         horizon into straights nor the road width. We take two equal straights and ±10 m. The objectives j1–j3 on \
         variations of that choice:\n\n",
    );
    s.push_str("| variant | j1 max L / max R / a_L − a_R | j2 max L / max R / a_L − a_R | j3 max L / max R / a_L − a_R |\n|---|---|---|---|\n");
    let fmt_run = |r: Option<&ObjectiveRun>| -> String {
        r.map_or("—".into(), |r| {
            let m = &r.outcome.metrics;
            format!(
                "{:.2} / {:.2} / {:+.1}{}",
                m.max_left,
                m.max_right,
                m.area_left_minus_right,
                if ok(r) { "" } else { " (not optimal)" }
            )
        })
    };
    let _ = writeln!(
        s,
        "| baseline (straights 42.934 m, ±10 m, ds 0.1) | {} | {} | {} |",
        fmt_run(run_of(Objective::TractorCentering)),
        fmt_run(run_of(Objective::TrailerCentering)),
        fmt_run(run_of(Objective::WeightedCentering))
    );
    for (vi, (label, _)) in d.variants.iter().enumerate() {
        let get = |o: Objective| {
            d.variant_runs
                .iter()
                .find(|(v, r)| *v == vi && r.objective == o)
                .map(|(_, r)| *r)
        };
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {} |",
            fmt_run(get(Objective::TractorCentering)),
            fmt_run(get(Objective::TrailerCentering)),
            fmt_run(get(Objective::WeightedCentering))
        );
    }
    s.push('\n');
    s.push_str(&sensitivity_text(d));
    s.push('\n');

    // ------------------------------------------------------------------ K search
    let _ = writeln!(s, "## 2. The K search (the paper's section 4.2)\n");
    let _ = writeln!(
        s,
        "`tractrix tune-k` plans with j3 for K = {} on the `uturn-family`: U-turns of curvature {} 1/m, each turning left \
         and right, between straights of {} m, lanes of ±{} m, ds = 0.1 m. The criterion is the paper's |a_L − a_R| \
         ((s, e) plane); the best K across the family minimises its sum over the roads, among the K at which every road's \
         plan is a verified optimum. For each road we also interpolate the K where the signed a_L − a_R crosses zero. \
         One search alone: `tractrix tune-k --vehicle cebon-17m --out DIR` (the default vehicle is scania-24m).\n",
        grid_text(d.ks),
        d.curvatures.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", "),
        UTURN_FAMILY_STRAIGHT,
        UTURN_FAMILY_WIDTH
    );
    s.push_str("| vehicle | best K (ours) | the paper | per-road best K | per-road zero crossings | best K by max L/R balance | best K by ground areas | plans not optimal |\n");
    s.push_str("|---|---:|---:|---|---|---:|---:|---:|\n");
    for (preset, input, search) in d.searches {
        let best = search.best_overall();
        let per = search.best_per_road();
        let list = |f: &dyn Fn(&tractrix::evaluation::tune_k::RoadBest) -> Option<f64>,
                    prec: usize| {
            let v: Vec<f64> = per.iter().filter_map(f).collect();
            if v.is_empty() {
                "—".to_string()
            } else {
                let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                format!("{lo:.prec$} … {hi:.prec$}")
            }
        };
        let _ = writeln!(
            s,
            "| {preset} | **{}** | {} | {} | {} | {} | {} | {} |",
            best.as_ref().map_or("—".into(), |b| b.k.to_string()),
            input.paper_k.map_or("—".into(), |k| k.to_string()),
            list(&|r| r.k_area, 2),
            list(&|r| r.k_area_zero, 3),
            best.as_ref().map_or("—".into(), |b| b.k_max.to_string()),
            best.as_ref().map_or("—".into(), |b| b.k_ground.to_string()),
            search.points.iter().filter(|p| !p.ok()).count()
        );
    }
    s.push('\n');
    for (preset, input, search) in d.searches {
        let _ = writeln!(s, "### {preset}\n");
        let _ = writeln!(s, "![K search for {preset}](figures/tune-k-{preset}.svg)\n");
        s.push_str(&search.to_markdown(input.paper_k));
        s.push('\n');
    }
    // Discussion of the K result.
    let _ = writeln!(s, "### How our K compares with the paper's\n");
    for (preset, input, search) in d.searches {
        let (Some(best), Some(pk)) = (search.best_overall(), input.paper_k) else {
            continue;
        };
        let per = search.best_per_road();
        let zeros: Vec<(String, f64)> = per
            .iter()
            .filter_map(|r| r.k_area_zero.map(|z| (r.road.clone(), z)))
            .collect();
        let agree = (best.k - pk).abs() < 1e-9;
        let _ = write!(
            s,
            "- **{preset}**: our best K is {} against the paper's {pk} — {}. ",
            best.k,
            if agree {
                "the same value".to_string()
            } else {
                format!("{:+.2} off", best.k - pk)
            }
        );
        if !zeros.is_empty() {
            let _ = write!(
                s,
                "The balance point (zero of a_L − a_R) of the individual roads lies between {:.3} ({}) and {:.3} ({}). ",
                zeros.iter().map(|z| z.1).fold(f64::INFINITY, f64::min),
                zeros.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map_or("", |z| z.0.as_str()),
                zeros.iter().map(|z| z.1).fold(f64::NEG_INFINITY, f64::max),
                zeros.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map_or("", |z| z.0.as_str()),
            );
        }
        let mirror = per
            .chunks(2)
            .all(|c| c.len() == 2 && c[0].k_area == c[1].k_area);
        let _ = writeln!(
            s,
            "{}",
            if mirror {
                "Left and right turns give the same best K (the problem is mirror-symmetric and so are our plans)."
            } else {
                "Left and right turns do not all give the same best K, which a mirror-symmetric problem should: see the table."
            }
        );
        let failed = search.failed_roads();
        if !failed.is_empty() {
            let names: Vec<&str> = failed.iter().map(|f| f.0.as_str()).collect();
            let mut statuses: Vec<PlanStatus> = Vec::new();
            for &st in failed.iter().flat_map(|f| f.1.iter()) {
                if !statuses.contains(&st) {
                    statuses.push(st);
                }
            }
            let _ = write!(
                s,
                "  - Left out of the {preset} set: {} — no verified plan at any K (status {}).",
                names.join(", "),
                PlanStatus::list(&statuses)
            );
            if statuses.contains(&PlanStatus::InvalidStart) {
                s.push_str(
                    " `invalid_start` means the planner could not evaluate its first iterate, the tractor following \
                     the reference line.",
                );
                if preset == "scania-24m" && names.iter().all(|n| n.contains("0.080")) {
                    s.push_str(
                        " We traced this case: on the 12.5 m radius — shorter than the trailer's 13.97 m — that \
                         iterate folds the trailer to a joint angle of about 57°, and a point near the trailer's rear \
                         then lies about 12 m of arc from the hint it is projected from (its distance back along the \
                         unfolded vehicle), beyond the reach of the local projection (`PROJECTION_TRAVEL` = 12 m in \
                         `src/body.rs`). It is a limitation of the planner's start, not a proof that no plan exists; \
                         the paper does not say which curvatures its set held.",
                    );
                }
            }
            s.push('\n');
        }
    }
    // Does one K suit every road? Compare the spread of the per-road balance points with
    // the grid step.
    let step = if d.ks.len() > 1 {
        d.ks.windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    } else {
        f64::NAN
    };
    let step = (step * 1e9).round() / 1e9;
    s.push_str("\nThe paper reports that one K performs best on every road of its (unpublished) set of U-turns. ");
    for (preset, _, search) in d.searches {
        let per = search.best_per_road();
        let zeros: Vec<f64> = per.iter().filter_map(|r| r.k_area_zero).collect();
        let ks: Vec<f64> = per.iter().filter_map(|r| r.k_area).collect();
        if zeros.len() < 2 || ks.is_empty() {
            continue;
        }
        let spread = zeros.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - zeros.iter().cloned().fold(f64::INFINITY, f64::min);
        let same = ks.iter().all(|k| (k - ks[0]).abs() < 1e-12);
        let _ = write!(
            s,
            "For {preset} the per-road balance points spread over {spread:.3} in K ({} the grid step of {step}), and {}. ",
            if spread < step { "less than" } else { "more than" },
            if same {
                format!("every road has the same best grid value, {}", ks[0])
            } else {
                "the roads' best grid values differ, so the set's best K is a compromise".to_string()
            }
        );
    }
    let all_agree =
        d.searches.iter().all(
            |(_, input, search)| match (search.best_overall(), input.paper_k) {
                (Some(b), Some(pk)) => (b.k - pk).abs() < 1e-9,
                _ => true,
            },
        );
    if all_agree {
        s.push_str("On this grid our best K equals the paper's for both vehicles. ");
        let mut finer = Vec::new();
        for (preset, _, search) in d.searches {
            let zeros: Vec<f64> = search
                .best_per_road()
                .iter()
                .filter_map(|r| r.k_area_zero)
                .collect();
            if zeros.is_empty() {
                continue;
            }
            let mean = zeros.iter().sum::<f64>() / zeros.len() as f64;
            finer.push(format!("K ≈ {mean:.3} for {preset}"));
        }
        if !finer.is_empty() {
            let _ = write!(
                s,
                "The zero crossings say what a finer grid would find: {} on average over the roads. ",
                finer.join(" and ")
            );
        }
        s.push_str(
            "Measured on the ground instead of in the (s, e) plane, the best K would move (ground-area column of \
             the summary table): the paper's values are reproduced with the (s, e) convention, which supports DESIGN's \
             reading of its −5 m².\n\n",
        );
    } else {
        s.push_str(
            "Where our value differs from the paper's, the candidates are: the roads of the family (the paper gives neither \
             its curvatures nor its straights or widths, and the balance point depends on the curvature and on how much of \
             the trailer's settling after the turn lies within the horizon), the grid (the paper's step is not stated; a \
             zero crossing near the middle of two grid values can be resolved either way), and the area measure (the \
             ground-area column shows where the other convention would put K).\n\n",
        );
    }

    // ------------------------------------------------------------------ roundabout & obstacles
    for (title, run, about, paper_time) in [
        (
            "## 3. The 450° roundabout (the paper's figure 6)",
            d.roundabout,
            "Scenario `paper-roundabout`: vehicle `cebon-17m` (the paper's Table 2), a 450° turn of curvature 0.056 1/m \
             (radius 17.88 m) between two equal straights, horizon 245.8 m, ds = 0.2 m, lanes of ±10 m, j3 with the \
             paper's K = 0.40. The reference line overlaps itself on the ground (450°): areas are per pass.",
            11.88,
        ),
        (
            "## 4. Collision avoidance on the U-turn (the paper's figure 7)",
            d.obstacles,
            "Scenario `paper-obstacles`: vehicle `scania-24m`, the U-turn of curvature 0.065 1/m, lanes of ±8 m, ds = 0.2 m, \
             j3 with K = 0.45, and two box obstacles (the paper shows them only in a figure; ours are placed as its text \
             describes: the first on the inside early in the turn, where an unobstructed trailer cuts in, the second on the \
             outside late in the turn).",
            108.41,
        ),
    ] {
        let _ = writeln!(s, "{title}\n\n{about}\n");
        let m = &run.outcome.metrics;
        s.push_str("| status | SQP iterations | solve time [s] (paper CPU) | max left [m] | max right [m] | a_L − a_R [m²] | max swept width [m] | min clearance to road edge [m] | min clearance to obstacle [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        let _ = writeln!(
            s,
            "| {}{} | {} | {:.2} ({paper_time}) | {:.2} | {:.2} | {:+.1} | {:.2} | {:.2} | {} |\n",
            run.outcome.checked.status,
            if run.outcome.checked.verified { ", verified" } else { ", NOT verified" },
            run.outcome.checked.solution.iterations,
            run.outcome.checked.solution.solve_time_s,
            m.max_left,
            m.max_right,
            m.area_left_minus_right,
            m.max_swept_width,
            m.min_clearance_road,
            if m.min_clearance_obstacle.is_finite() {
                format!("{:.2}", m.min_clearance_obstacle)
            } else {
                "—".into()
            }
        );
        let stem = if run.problem.obstacles.is_empty() { "roundabout" } else { "obstacles" };
        let _ = writeln!(s, "![{stem} plan](figures/{stem}-plan.svg)\n\n![{stem} profiles](figures/{stem}-profiles.svg)\n");
        if !run.problem.obstacles.is_empty() {
            let report = tractrix::output::Report::new("paper-obstacles", &run.problem, &run.outcome);
            for ob in &report.obstacles {
                let _ = writeln!(
                    s,
                    "- obstacle {} (s = {:.1} … {:.1} m, e = {:+.1} … {:+.1} m) is passed on its {} side, free gap {:.2} m.",
                    ob.index, ob.s_min, ob.s_max, ob.e_min, ob.e_max, ob.pass, ob.gap
                );
            }
            s.push('\n');
        }
    }

    // ------------------------------------------------------------------ differences
    let j5 = row("j5");
    let j4 = row("j4");
    s.push_str("## 5. Differences from the paper, and which choices matter\n\n");
    {
        let (l1, r1, a1) = variant_shift(d, V_SHORT);
        let (l2, r2, a2) = variant_shift(d, V_LONG);
        let _ = writeln!(
            s,
            "1. **Road geometry is a reconstruction.** The paper publishes curvatures, horizons and sampling distances, \
             not the roads. Our U-turn splits the 134.2 m horizon into two equal straights around a half circle; the \
             roundabout likewise; the lanes are ±10 m (±8 m with the obstacles) and the obstacles are placed from the \
             text. The variants of section 1 bound the effect: the split of the horizon moves max left / max right of \
             j1–j3 by at most {:.2} / {:.2} m and a_L − a_R by at most {:.1} m²; the lane width does not matter as long \
             as no body reaches an edge (true at ±10 m, and necessarily true of the paper's road too, given its j1 and \
             j2 extremes).",
            l1.max(l2),
            r1.max(r2),
            a1.max(a2)
        );
    }
    let _ = writeln!(
        s,
        "2. **The L-infinity objectives (j4, j5) have no unique optimum.** They minimise only the single largest \
         offset; every plan that keeps all offsets below that value is equally good, and the J_kappa smoothing term \
         then picks the gentlest steering among them. Our j4 and j5 therefore sit off the centre before and after the turn \
         (the RMS table above; the paper notes the \"after\"). Their a_L − a_R is decided by this free part of the path, \
         not by the turn: ours are {} (j4) and {} (j5) against the paper's −406 and +4 m². We regard the paper's +4 m² for \
         j5 as one arbitrary member of a flat optimum as well; the max left / max right of j4 and j5, which the objectives \
         do control, are within {} of the paper's.",
        j4.map_or("—".into(), |r| format!("{:+.0} m²", r.area_left_minus_right)),
        j5.map_or("—".into(), |r| format!("{:+.0} m²", r.area_left_minus_right)),
        {
            let mut worst: f64 = 0.0;
            for a in ["j4", "j5"] {
                if let (Some(r), Some(p)) = (row(a), paper::table3(a)) {
                    worst = worst
                        .max((r.max_left - p.max_left).abs())
                        .max((r.max_right - p.max_right_printed.abs()).abs());
                }
            }
            format!("{worst:.2} m")
        }
    );
    if let Some(r2) = d
        .uturn
        .iter()
        .find(|r| r.objective == Objective::TrailerCentering)
    {
        let m = &r2.outcome.metrics;
        let col = m.profile.iter().max_by(|a, b| a.e_max.total_cmp(&b.e_max));
        let curve_end = r2
            .problem
            .road
            .line
            .last_curve_end()
            .unwrap_or(f64::NEG_INFINITY);
        let body = if m.tractor.max_left >= m.trailer.max_left {
            "tractor"
        } else {
            "trailer"
        };
        let (where_, after) = col.map_or(("—".to_string(), false), |c| {
            (format!("{:.1}", c.s), c.s > curve_end)
        });
        let _ = writeln!(
            s,
            "3. **j2's max left** is {:.2} m against the paper's 1.79 m, the largest difference in the j1–j3 rows. It is \
             reached by the {body} at s = {where_} m, {}: {}. The paper does not say where its 1.79 m occurs; a \
             different final straight or trailer model would change this overshoot (ours projects the trailer axle \
             exactly; the paper linearises the projection, which agrees with it at a converged SQP iterate).",
            m.max_left,
            if after {
                format!("after the end of the curve (s = {curve_end:.1} m)")
            } else {
                format!("before the end of the curve (s = {curve_end:.1} m)")
            },
            if after && body == "tractor" {
                "the tractor swings back to the left to bring the trailer onto the centre line, overshooting it"
            } else {
                "see the envelopes above"
            }
        );
    }
    {
        let (l, r, a) = variant_shift(d, V_HITCH);
        let _ = writeln!(
            s,
            "4. **Hitch kinematics.** The paper prints `+ M1/L2 cos(β) κ` in the joint-angle equation while calling M1 \
             negative; DESIGN implements the geometry (`− M1/L2`). The equivalent of the printed sign, M1 = +0.30 m, \
             moves j1–j3 by at most {l:.2} / {r:.2} m (max left / right) and {a:.1} m² (a_L − a_R): not a source of the \
             differences above."
        );
    }
    s.push_str(
        "5. **Metrics.** Swept areas are the union of the exact body rectangles at the plan's samples (not a \
         continuous sweep; with ds = 0.1 m the union is short of the continuous sweep by about 0.1 %), measured in \
         the (s, e) plane; the tests in `tests/metrics.rs` pin these numbers to closed-form values and to an \
         independent raster. The paper does not define its area computation beyond \"area swept left and right of the \
         road center\"; the ground measure (section 1) would give different a_L − a_R values, so this convention matters \
         for every a_L − a_R in the table and for the K search (see the ground-area column of section 2).\n",
    );
    {
        let t = |a: &str| row(a).map_or(f64::NAN, |r| r.solve_time_s);
        let ls_max = ["j1", "j2", "j3"]
            .iter()
            .map(|a| t(a))
            .fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "6. **Solver and times.** The paper solves each SQP subproblem with CVX in MATLAB on an i7-6820HQ; we use a \
             trust-region SQP in Rust whose QPs a stage-wise (Riccati) interior-point method solves (no fallback; Clarabel \
             is the reference in the tests), on a two-core machine. Absolute times are not comparable. Relative to the slowest of j1–j3, the paper's j4 takes {:.1}x and \
             its j5 {:.0}x; ours take {:.0}x and {:.0}x. Our j4 is the outlier: the trust region converges only linearly \
             on its flat optimum (item 2).",
            13.53 / 22.03,
            770.71 / 22.03,
            t("j4") / ls_max,
            t("j5") / ls_max
        );
    }
    s
}

/// Largest changes of (max left, max right, a_L - a_R) over j1-j3 between the baseline
/// U-turn and variant `vi`.
fn variant_shift(d: &ReportData, vi: usize) -> (f64, f64, f64) {
    let mut out = (0.0f64, 0.0f64, 0.0f64);
    for o in VARIANT_OBJECTIVES {
        let base = d.uturn.iter().find(|r| r.objective == o);
        let var = d
            .variant_runs
            .iter()
            .find(|(v, r)| *v == vi && r.objective == o)
            .map(|(_, r)| *r);
        if let (Some(b), Some(v)) = (base, var) {
            let (mb, mv) = (&b.outcome.metrics, &v.outcome.metrics);
            out.0 = out.0.max((mb.max_left - mv.max_left).abs());
            out.1 = out.1.max((mb.max_right - mv.max_right).abs());
            out.2 = out
                .2
                .max((mb.area_left_minus_right - mv.area_left_minus_right).abs());
        }
    }
    out
}

/// The paragraph under the sensitivity table, from the measured differences.
fn sensitivity_text(d: &ReportData) -> String {
    let mut s = String::new();
    let shift = |vi: usize| variant_shift(d, vi);
    let (l1, r1, a1) = shift(V_SHORT);
    let (l2, r2, a2) = shift(V_LONG);
    let _ = writeln!(
        s,
        "- **Straights.** 30 m or 60 m instead of 42.934 m change max left / max right of j1–j3 by at most {:.2} / {:.2} m \
         and a_L − a_R by at most {:.1} m². The extremes are reached in the turn; the areas change through the tail after \
         the turn, where the trailer settles back to the centre over tens of metres and a shorter final straight counts \
         less of it.",
        l1.max(l2),
        r1.max(r2),
        a1.max(a2)
    );
    // Narrow road: which objectives reach the edge.
    let narrow = &d.variants[V_NARROW].1;
    let width = |w: &Option<tractrix::scenario::WidthSpec>| {
        w.as_ref().and_then(|w| w.constant()).unwrap_or(f64::NAN)
    };
    let w = width(&narrow.road.left_width).min(width(&narrow.road.right_width));
    let mut capped = Vec::new();
    let mut free = Vec::new();
    for o in VARIANT_OBJECTIVES {
        if let Some((_, r)) = d
            .variant_runs
            .iter()
            .find(|(v, r)| *v == V_NARROW && r.objective == o)
        {
            let m = &r.outcome.metrics;
            if m.max_left.max(m.max_right) > w - 0.2 {
                capped.push(format!(
                    "{} (max left / right {:.2} / {:.2} m, a_L − a_R {:+.1} m²)",
                    o.alias(),
                    m.max_left,
                    m.max_right,
                    m.area_left_minus_right
                ));
            } else {
                free.push(o.alias());
            }
        }
    }
    let clearance = d
        .uturn
        .iter()
        .map(|r| r.outcome.metrics.min_clearance_road)
        .fold(f64::INFINITY, f64::min);
    let margin = d.uturn.first().map_or(0.0, |r| r.problem.margin);
    let base_w = d
        .uturn
        .first()
        .map_or(f64::NAN, |r| r.problem.road.left_width(0.0));
    let _ = writeln!(
        s,
        "- **Road width.** At ±{w} m the road edge becomes a constraint for {}; {} {} unchanged. At ±{base_w} m no \
         body comes within {clearance:.2} m of an edge in any of the five plans (the planner keeps a {margin} m margin), \
         so every lane wider than about ±{:.1} m gives the same plans. The paper's j1 reaches 8.34 m to the left (the \
         inside) and its j2 7.83 m to the right, so its lane left at least that much room on each side: an \
         unconstrained lane is consistent with its numbers.",
        if capped.is_empty() { "none of j1–j3".to_string() } else { capped.join(" and ") },
        if free.is_empty() { "none".to_string() } else { free.join(", ") },
        if free.len() == 1 { "is" } else { "are" },
        base_w - clearance + margin
    );
    let (l, r, a) = shift(V_DS);
    let _ = writeln!(
        s,
        "- **Sampling distance.** ds = 0.2 m instead of 0.1 m changes max left / max right by at most {l:.2} / {r:.2} m and \
         a_L − a_R by at most {a:.1} m²."
    );
    s
}
