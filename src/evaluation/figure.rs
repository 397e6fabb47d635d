//! Figures of the evaluation: the swept envelopes of several objectives overlaid on the road
//! (the paper's figure 4), the same envelopes unrolled into the `(s, e)` plane, and the
//! criteria of the K search against K.

use super::compare::ObjectiveRun;
use super::tune_k::KSearch;
use crate::figures::{draw_road, envelope_polygons, RoadStyles};
use crate::metrics::ProfileColumn;
use crate::ocp::Objective;
use tractrix_svgplot::{palette, Chart, Color, LegendPosition, MapFigure, Style, TextStyle};

/// Colour of an objective in every comparison figure.
pub fn objective_color(o: Objective) -> Color {
    match o {
        Objective::TractorCentering => palette::BLUE,
        Objective::TrailerCentering => palette::VERMILLION,
        Objective::WeightedCentering => palette::BLUISH_GREEN,
        Objective::MaxAxleDeviation => palette::REDDISH_PURPLE,
        Objective::MaxSideDeviation => palette::ORANGE,
    }
}

/// Line style of an objective: solid for the least-squares objectives, dashed for the
/// L-infinity ones (whose envelopes overlap the others the most).
pub fn objective_style(o: Objective, width: f64) -> Style {
    let s = Style::line(objective_color(o), width);
    match o {
        Objective::MaxAxleDeviation => s.with_dash(&[9.0, 5.0]),
        Objective::MaxSideDeviation => s.with_dash(&[3.0, 3.0]),
        _ => s,
    }
}

fn label(run: &ObjectiveRun) -> String {
    let m = &run.outcome.metrics;
    format!(
        "{} {}{}: max left {:.2} m, max right {:.2} m, a_L − a_R {:+.0} m²{}",
        run.objective.alias(),
        run.objective.name(),
        if run.objective == Objective::WeightedCentering {
            format!(" (K = {})", run.problem.k)
        } else {
            String::new()
        },
        m.max_left,
        m.max_right,
        m.area_left_minus_right,
        if run.outcome.checked.status == crate::pipeline::PlanStatus::Optimal {
            String::new()
        } else {
            format!(" [{}]", run.outcome.checked.status)
        }
    )
}

fn extreme_columns(profile: &[ProfileColumn]) -> Option<(&ProfileColumn, &ProfileColumn)> {
    let left = profile.iter().max_by(|a, b| a.e_max.total_cmp(&b.e_max))?;
    let right = profile.iter().min_by(|a, b| a.e_min.total_cmp(&b.e_min))?;
    Some((left, right))
}

/// `comparison.svg`: the outline of the area swept by the whole vehicle under each
/// objective, overlaid on the road, with the points of largest left and right offset marked.
/// `runs` must share one road (those of one [`super::compare()`] call).
pub fn comparison_figure(title: &str, runs: &[ObjectiveRun]) -> MapFigure {
    let mut map = MapFigure::new();
    // The legend's labels are long: above the map it leaves the map the full width.
    map.set_title(title)
        .set_legend_position(LegendPosition::Above)
        .set_max_height(1300.0);
    let Some(first) = runs.first() else {
        return map;
    };
    let problem = &first.problem;
    let road = &problem.road;
    let v = &problem.vehicle;
    map.add_subtitle(&format!(
        "Outline of the area swept by tractor and trailer together, per objective; ds = {} m. Dots: where each envelope reaches furthest left and right of the lane centre.",
        problem.ds
    ));
    let s_a = (problem.s0 - v.overall_length() - 2.0).min(0.0);
    let s_b = (problem.s(problem.n) + v.wheelbase + v.front_overhang + 2.0).max(road.length());
    let st = RoadStyles::default();
    draw_road(&mut map, problem, s_a, s_b, &st);
    for run in runs {
        let style = objective_style(run.objective, 2.0);
        for poly in envelope_polygons(road, &run.outcome.metrics.profile, |c| {
            Some((c.e_min, c.e_max))
        }) {
            map.polygon(&poly, style.clone());
        }
    }
    for run in runs {
        let col = objective_color(run.objective);
        if let Some((l, r)) = extreme_columns(&run.outcome.metrics.profile) {
            for (s, e) in [(l.s, l.e_max), (r.s, r.e_min)] {
                let p = road.frame(s).offset(e);
                map.circle(
                    (p[0], p[1]),
                    0.55,
                    Style::area(col, 1.0).with_stroke(palette::WHITE, 1.0),
                );
            }
        }
    }
    // Which side is which, for readers who have not seen the paper: on the first piece,
    // before anything of interest happens.
    let at_s = 0.35 * road.line.segments()[0].length;
    let f = road.frame(at_s);
    let (lw, rw) = (road.left_width(at_s), road.right_width(at_s));
    let at = |e: f64| {
        let p = f.offset(e);
        (p[0], p[1])
    };
    let txt = TextStyle::new(12.0)
        .with_color(palette::DARK_GREY)
        .with_halo(true)
        .centered();
    map.text(at(0.8 * lw), "left of the lane centre (e > 0)", txt.clone());
    map.text(at(-0.8 * rw), "right of the lane centre (e < 0)", txt);
    map.arrow(
        at(-0.5 * rw),
        {
            let p = road.frame(at_s + 8.0).offset(-0.5 * rw);
            (p[0], p[1])
        },
        Style::line(palette::DARK_GREY, 1.5),
    );
    map.text(
        {
            let p = road.frame(at_s + 4.0).offset(-0.62 * rw);
            (p[0], p[1])
        },
        "driving direction",
        TextStyle::new(11.0)
            .with_color(palette::DARK_GREY)
            .with_halo(true)
            .centered(),
    );
    map.legend_line("Lane centre (reference line)", st.reference.clone())
        .legend_line("Road edge", st.edge.clone());
    for run in runs {
        map.legend_line(&label(run), objective_style(run.objective, 2.0));
    }
    map.legend_marker(
        "Largest left / right offset of an envelope",
        Style::area(palette::DARK_GREY, 1.0),
    );
    map
}

/// `comparison_se.svg`: the same envelopes in the road-aligned plane — the left and right
/// edge of the swept region against arc length — and the swept width w(s).
pub fn comparison_se_chart(title: &str, runs: &[ObjectiveRun]) -> Chart {
    let mut chart = Chart::new();
    chart
        .set_title(title)
        .add_subtitle("Swept region of tractor and trailer in road-aligned coordinates: upper curve = left edge of the swept area, lower curve = right edge")
        .set_x_label("arc length along the lane centre s [m]");
    let Some(first) = runs.first() else {
        return chart;
    };
    let road = &first.problem.road;
    for seg in road.line.segments() {
        if seg.is_curved() {
            chart.add_x_band(
                seg.s0,
                seg.s0 + seg.length,
                &format!(
                    "curve ({}, κ = {:.3} 1/m)",
                    if seg.k0 + seg.k1 > 0.0 {
                        "left"
                    } else {
                        "right"
                    },
                    seg.k0.abs().max(seg.k1.abs())
                ),
                Style::area(palette::SKY_BLUE, 0.10),
            );
        }
    }
    {
        let panel = chart.add_panel("lateral offset e [m] (left > 0)");
        panel.add_ref_line(0.0, "lane centre", Style::line(palette::GREY, 1.0).dashed());
        for run in runs {
            let p = &run.outcome.metrics.profile;
            let s: Vec<f64> = p.iter().map(|c| c.s).collect();
            let hi: Vec<f64> = p.iter().map(|c| c.e_max).collect();
            let lo: Vec<f64> = p.iter().map(|c| c.e_min).collect();
            let style = objective_style(run.objective, 1.8);
            panel.add_series(
                &format!("{} {}", run.objective.alias(), run.objective.name()),
                &s,
                &hi,
                style.clone(),
            );
            panel.add_series("", &s, &lo, style);
        }
    }
    {
        let panel = chart.add_panel("swept width w(s) [m]");
        for run in runs {
            let p = &run.outcome.metrics.profile;
            let s: Vec<f64> = p.iter().map(|c| c.s).collect();
            let w: Vec<f64> = p.iter().map(|c| c.width).collect();
            panel.add_series("", &s, &w, objective_style(run.objective, 1.5));
        }
        panel.add_ref_line(
            first.problem.vehicle.width,
            "vehicle width",
            Style::line(palette::GREY, 1.0).dotted(),
        );
    }
    chart
}

/// Splits `uturn-0.065-left` into (`uturn-0.065`, right?).
fn road_family(name: &str) -> (&str, bool) {
    if let Some(b) = name.strip_suffix("-right") {
        (b, true)
    } else if let Some(b) = name.strip_suffix("-left") {
        (b, false)
    } else {
        (name, false)
    }
}

/// The K search figure: `|a_L - a_R|` and `|max_left - max_right|` against K for every road
/// (one colour per road shape, dashed for right turns), with the best K and the paper's K
/// marked. Plans that are not verified optima leave gaps.
pub fn k_search_chart(title: &str, search: &KSearch, paper_k: Option<f64>) -> Chart {
    let mut chart = Chart::new();
    chart
        .set_title(title)
        .set_x_label("K of weighted-centering (0 = centre the tractor, 1 = centre the trailer)");
    let best = search.best_overall();
    if let Some(b) = &best {
        chart.add_subtitle(&format!(
            "Best K across the {} roads (smallest sum of |a_L − a_R|): {}{}. Right turns (dashed) mirror the left turns.",
            b.roads,
            b.k,
            paper_k.map_or(String::new(), |k| format!("; the paper chose {k}"))
        ));
        let failed = search.failed_roads();
        if !failed.is_empty() {
            chart.add_subtitle(&format!(
                "No verified plan at any K (left out): {}",
                failed
                    .iter()
                    .map(|(r, st)| format!("{r} ({})", crate::pipeline::PlanStatus::list(st)))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
    }
    let mut families: Vec<&str> = Vec::new();
    for r in &search.roads {
        let f = road_family(r).0;
        if !families.contains(&f) {
            families.push(f);
        }
    }
    let style_of = |r: usize| {
        let (f, right) = road_family(&search.roads[r]);
        let i = families.iter().position(|x| *x == f).unwrap_or(0);
        let s = Style::line(palette::series(i), 1.8);
        if right {
            s.with_dash(&[6.0, 4.0])
        } else {
            s
        }
    };
    type Crit = fn(&super::tune_k::KPoint) -> f64;
    let panels: [(&str, Crit); 2] = [
        ("|a_L − a_R| [m²] (criterion)", |p| p.area_imbalance()),
        ("|max left − max right| [m]", |p| p.max_imbalance()),
    ];
    for (label, f) in panels {
        let panel = chart.add_panel(label);
        for r in 0..search.roads.len() {
            let ys: Vec<f64> = (0..search.ks.len())
                .map(|j| {
                    let p = search.point(r, j);
                    if p.ok() {
                        f(p)
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            panel.add_series(&search.roads[r], &search.ks, &ys, style_of(r));
        }
    }
    if let Some(b) = &best {
        chart.add_x_marker(
            b.k,
            &format!("best K = {}", b.k),
            Style::line(palette::BLACK, 1.4),
        );
    }
    if let Some(k) = paper_k {
        chart.add_x_marker(
            k,
            &format!("paper K = {k}"),
            Style::line(palette::GREY, 1.4).dashed(),
        );
    }
    chart
}
