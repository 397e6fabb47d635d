//! `tractrix widen`: the least widening of the road edges this method finds (see
//! `tractrix::widening`), written as widening.csv, widened.toml, widening.svg, the plan on
//! the widened road (path.csv, plan.svg, plan.html) and report.json.

use super::plan::{provenance, write_scenarios};
use super::{write, ScenarioArgs, EXIT_NOT_OPTIMAL};
use anyhow::{Context, Result};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use tractrix::error::short;
use tractrix::figures::{envelope_polygons, plan_figure, plan_subtitles, units, RoadStyles};
use tractrix::metrics::ProfileColumn;
use tractrix::output::{path_csv, Report};
use tractrix::qp::QpChoice;
use tractrix::viewer::{viewer_html, ViewerPlan};
use tractrix::widening::{diagnosis_areas, widen, WidenSettings, Widening};
use tractrix_svgplot::{palette, MapFigure, Style};

#[derive(Args, Clone, Debug)]
pub struct WidenArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Spacing of the width stations of the widened road, m.
    #[arg(long, default_value_t = WidenSettings::default().station_step)]
    pub station_step: f64,
    /// Print only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: &WidenArgs) -> Result<i32> {
    let (name, scenario, _) = args.scenario.problem()?;
    if !(args.station_step.is_finite() && args.station_step > 0.0) {
        anyhow::bail!(
            "--station-step: must be a positive distance in metres, got {}",
            short(args.station_step)
        );
    }
    let opts = WidenSettings {
        station_step: args.station_step,
        ..WidenSettings::default()
    };
    let w = widen(&scenario, &scenario.settings()?, &opts)?;
    let dir = &args.out;
    write_scenarios(dir, &name, &scenario)?;
    write(&dir.join("widened.toml"), &widened_toml(&name, &w))?;
    write(&dir.join("widening.csv"), &widening_csv(&w))?;
    write(&dir.join("path.csv"), &path_csv(&w.outcome.checked.plan))?;
    let (dl, dr) = diagnosis_areas(&w.original, &w.original_problem.road);
    let report = Report::new(&name, &w.problem, &w.outcome).with_provenance(provenance(
        &args.scenario,
        &scenario,
        QpChoice::default(),
        w.problem.obstacle_model,
    )?);
    let mut json = serde_json::to_value(&report).context("cannot serialise the report")?;
    if let Some(obj) = json.as_object_mut() {
        obj.insert("widening_area_left".into(), w.area_left.into());
        obj.insert("widening_area_right".into(), w.area_right.into());
        obj.insert("widened_feasible".into(), w.feasible().into());
        obj.insert(
            "original_status".into(),
            w.original.checked.status.name().into(),
        );
        obj.insert("diagnosis_widening_area_left".into(), dl.into());
        obj.insert("diagnosis_widening_area_right".into(), dr.into());
        obj.insert(
            "widening_rounds".into(),
            serde_json::to_value(&w.rounds).context("rounds")?,
        );
    }
    let text = serde_json::to_string_pretty(&json).context("cannot serialise the report")?;
    write(&dir.join("report.json"), &text)?;
    write(
        &dir.join("widening.svg"),
        &widening_figure(&format!("{name}: least widening found"), &w).to_svg(),
    )?;
    write(
        &dir.join("plan.svg"),
        &plan_figure(
            &format!("{name} (widened): planned swept path"),
            &w.problem,
            &w.outcome,
        )
        .to_svg(),
    )?;
    let [what, result] = plan_subtitles(&w.problem, &w.outcome);
    write(
        &dir.join("plan.html"),
        &viewer_html(
            &format!("{name} (widened)"),
            &format!("{what}; {result}"),
            &w.problem,
            &[ViewerPlan::from_outcome(
                w.problem.objective.alias(),
                &w.outcome,
            )],
        ),
    )?;
    if !args.quiet {
        println!(
            "{name}: original road {}; widened by {:.1} m² on the left, {:.1} m² on the right (the diagnosis's sufficient widening: {:.1} / {:.1} m²)",
            w.original.checked.status, w.area_left, w.area_right, dl, dr
        );
        println!(
            "widened road: status {}, {}; {} rounds; wrote {}/{{widening.csv, widened.toml, widening.svg, path.csv, plan.svg, plan.html, report.json}}",
            w.outcome.checked.status,
            if w.outcome.checked.verified { "verified" } else { "NOT verified" },
            w.rounds.len(),
            dir.display()
        );
    }
    Ok(if w.feasible() { 0 } else { EXIT_NOT_OPTIMAL })
}

fn widened_toml(name: &str, w: &Widening) -> String {
    format!(
        "# {name} widened by `tractrix widen`: {:.2} m² on the left, {:.2} m² on the right\n# (widths as stations; `tractrix plan` on this file plans {} and {}).\n{}",
        w.area_left,
        w.area_right,
        w.outcome.checked.status,
        if w.outcome.checked.verified { "verified" } else { "NOT verified" },
        w.scenario.to_toml()
    )
}

fn widening_csv(w: &Widening) -> String {
    let mut out = String::from("s,left,right\n");
    for (s, l, r) in &w.profile {
        let _ = writeln!(out, "{s},{l},{r}");
    }
    out
}

/// The old and the new kerb lines, the widened area between them, and the swept envelope
/// of the plan on the widened road.
fn widening_figure(title: &str, w: &Widening) -> MapFigure {
    let mut map = MapFigure::new();
    map.set_title(title).add_subtitle(&format!(
        "widened area {:.1} m² left, {:.1} m² right (s-e plane); widened road plans {}{}",
        w.area_left,
        w.area_right,
        w.outcome.checked.status,
        if w.outcome.checked.verified {
            ", verified"
        } else {
            ", NOT verified"
        }
    ));
    let pb = &w.problem;
    let v = &pb.vehicle;
    let s_a = pb.s0 - v.overall_length() - 2.0;
    let s_b = pb.s(pb.n) + v.wheelbase + v.front_overhang + 2.0;
    tractrix::figures::draw_road(&mut map, pb, s_a, s_b, &RoadStyles::default());
    let old = &w.original_problem.road;
    let new = &pb.road;
    let stations = tractrix::figures::edge_stations(new, s_a, s_b, 0.25);
    let widened = Style::area(palette::BLUISH_GREEN, 0.5).with_stroke(palette::BLUISH_GREEN, 0.8);
    for left in [true, false] {
        let sign = if left { 1.0 } else { -1.0 };
        let w_old = |s: f64| {
            if left {
                old.left_width(s)
            } else {
                old.right_width(s)
            }
        };
        let w_new = |s: f64| {
            if left {
                new.left_width(s)
            } else {
                new.right_width(s)
            }
        };
        // One polygon per run of stations where the edge moved out: along the new edge,
        // back along the old one.
        let moved = |s: f64| w_new(s) - w_old(s) >= 1e-6;
        let p = |s: f64, wd: f64| {
            let q = old.frame(s).offset(sign * wd);
            (q[0], q[1])
        };
        let mut k = 0;
        while k < stations.len() {
            if !moved(stations[k]) {
                k += 1;
                continue;
            }
            let start = k.saturating_sub(1);
            while k < stations.len() && moved(stations[k]) {
                k += 1;
            }
            let run = &stations[start..k.min(stations.len() - 1) + 1];
            let mut poly: Vec<(f64, f64)> = run.iter().map(|&s| p(s, w_new(s))).collect();
            poly.extend(run.iter().rev().map(|&s| p(s, w_old(s))));
            map.polygon(&poly, widened.clone());
        }
        let line: Vec<(f64, f64)> = stations
            .iter()
            .map(|&s| {
                let q = old.frame(s).offset(sign * w_old(s));
                (q[0], q[1])
            })
            .collect();
        map.polyline(
            &line,
            Style::line(palette::VERMILLION, 1.6).with_dash(&[6.0, 4.0]),
        );
    }
    for (body, name, color) in units(v) {
        let cut = |c: &ProfileColumn| c.cuts[body.0];
        let style = Style::area(color, 0.3).with_stroke(color, 1.0);
        for poly in envelope_polygons(new, &w.outcome.metrics.profile, cut) {
            map.polygon(&poly, style.clone());
        }
        map.legend_patch(&format!("{name} swept envelope (widened road)"), style);
    }
    map.legend_line("New kerb line", RoadStyles::default().edge)
        .legend_line(
            "Old kerb line",
            Style::line(palette::VERMILLION, 1.6).with_dash(&[6.0, 4.0]),
        )
        .legend_patch("Widened area", widened);
    map
}
