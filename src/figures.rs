//! SVG figures of a plan: the top-down map (`plan.svg`) and the state profiles
//! (`profiles.svg`).

use crate::drive::Drive;
use crate::metrics::ProfileColumn;
use crate::ocp::Problem;
use crate::pipeline::Outcome;
use crate::road::Road;
use crate::vehicle::{body_corners, Body, Vehicle};
use tractrix_svgplot::{palette, Anchor, Chart, Color, MapFigure, Style, TextStyle};

/// Styles shared by the plan and comparison figures.
pub struct RoadStyles {
    /// Road surface.
    pub surface: Style,
    /// Road edges.
    pub edge: Style,
    /// Reference line.
    pub reference: Style,
    /// Obstacles.
    pub obstacle: Style,
}

impl Default for RoadStyles {
    fn default() -> Self {
        RoadStyles {
            surface: Style::area(palette::PALE_GREY, 1.0),
            edge: Style::line(palette::DARK_GREY, 2.0),
            reference: Style::line(palette::GREY, 1.3).with_dash(&[10.0, 7.0]),
            obstacle: Style::area(palette::GREY, 0.85).with_stroke(palette::DARK_GREY, 1.2),
        }
    }
}

/// Draws the road surface, edges, reference line and obstacles over `[s_a, s_b]`.
pub fn draw_road(map: &mut MapFigure, problem: &Problem, s_a: f64, s_b: f64, st: &RoadStyles) {
    let road = &problem.road;
    let stations = edge_stations(road, s_a, s_b, 0.25);
    let edge = |sign: f64, width: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        stations
            .iter()
            .map(|&s| {
                let p = road.frame(s).offset(sign * width(s));
                (p[0], p[1])
            })
            .collect()
    };
    let left = edge(1.0, &|s| road.left_width(s));
    let right = edge(-1.0, &|s| road.right_width(s));
    // The surface is drawn as quads so that a road overlapping itself is filled correctly.
    for k in 0..left.len().saturating_sub(1) {
        map.polygon(
            &[left[k], left[k + 1], right[k + 1], right[k]],
            st.surface.clone().with_stroke(palette::PALE_GREY, 0.6),
        );
    }
    map.polyline(&left, st.edge.clone())
        .polyline(&right, st.edge.clone());
    let centre = sample_line(road, s_a, s_b, 0.0);
    map.polyline(&centre, st.reference.clone());
    for (j, ob) in problem.obstacles.iter().enumerate() {
        let pts: Vec<(f64, f64)> = ob.polygon.iter().map(|p| (p[0], p[1])).collect();
        map.polygon(&pts, st.obstacle.clone());
        let (cx, cy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let n = pts.len() as f64;
        map.text(
            (cx / n, cy / n),
            &format!("obstacle {j}"),
            TextStyle::new(12.0)
                .with_color(palette::BLACK)
                .with_halo(true)
                .centered(),
        );
    }
}

/// Arc lengths at which to draw the road edges over `[s_a, s_b]`: every `step` and at every
/// width station inside, so that the kinks of tabulated widths are drawn where they are.
pub fn edge_stations(road: &Road, s_a: f64, s_b: f64, step: f64) -> Vec<f64> {
    let n = ((s_b - s_a) / step).ceil().max(1.0) as usize;
    let mut s: Vec<f64> = (0..=n)
        .map(|j| s_a + (s_b - s_a) * j as f64 / n as f64)
        .collect();
    if let crate::road::Widths::Table { s: st, .. } = &road.widths {
        s.extend(st.iter().copied().filter(|x| *x > s_a && *x < s_b));
        s.sort_by(f64::total_cmp);
    }
    s
}

fn sample_line(road: &Road, s_a: f64, s_b: f64, e: f64) -> Vec<(f64, f64)> {
    let n = ((s_b - s_a) / 0.25).ceil().max(1.0) as usize;
    (0..=n)
        .map(|j| {
            let s = s_a + (s_b - s_a) * j as f64 / n as f64;
            let p = road.frame(s).offset(e);
            (p[0], p[1])
        })
        .collect()
}

/// The Cartesian outline of a swept envelope from its `(s, e)` column cuts. Returns one
/// polygon per run of consecutive columns.
pub fn envelope_polygons(
    road: &Road,
    profile: &[ProfileColumn],
    cut: impl Fn(&ProfileColumn) -> Option<(f64, f64)>,
) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut upper: Vec<(f64, f64)> = Vec::new();
    let mut lower: Vec<(f64, f64)> = Vec::new();
    let mut last_s = f64::NEG_INFINITY;
    let mut flush = |upper: &mut Vec<(f64, f64)>, lower: &mut Vec<(f64, f64)>| {
        if upper.len() > 1 {
            let mut poly = std::mem::take(upper);
            poly.extend(lower.iter().rev());
            out.push(poly);
        }
        upper.clear();
        lower.clear();
    };
    for col in profile {
        let Some((lo, hi)) = cut(col) else {
            flush(&mut upper, &mut lower);
            continue;
        };
        if col.s - last_s > 0.5 {
            flush(&mut upper, &mut lower);
        }
        last_s = col.s;
        let f = road.frame(col.s);
        let a = f.offset(hi);
        let b = f.offset(lo);
        upper.push((a[0], a[1]));
        lower.push((b[0], b[1]));
    }
    flush(&mut upper, &mut lower);
    out
}

/// Colour of the tractor in all figures.
pub const TRACTOR: Color = palette::BLUE;
/// Colour of the trailer in all figures.
pub const TRAILER: Color = palette::ORANGE;
/// Colour of violated constraints in all figures.
pub const VIOLATION: Color = Color::rgb(204, 0, 0);

/// Colours of the units between the first and the last.
const MIDDLE_UNITS: [Color; 2] = [palette::BLUISH_GREEN, palette::REDDISH_PURPLE];

/// The units of the vehicle as the figures draw them: body, name (capitalised), colour; unit
/// 1 in [`TRACTOR`], the last unit in [`TRAILER`].
pub fn units(v: &Vehicle) -> Vec<(Body, String, Color)> {
    v.bodies()
        .map(|b| {
            let color = if b == Body::LEAD {
                TRACTOR
            } else if b == v.last() {
                TRAILER
            } else {
                MIDDLE_UNITS[(b.0 - 1) % MIDDLE_UNITS.len()]
            };
            let name = v.unit_name(b);
            let mut chars = name.chars();
            let cap = chars
                .next()
                .map(|c| c.to_uppercase().chain(chars).collect())
                .unwrap_or_default();
            (b, cap, color)
        })
        .collect()
}

/// Opacity of a unit's envelope: the later units drawn more opaque (front units on top).
fn envelope_opacity(k: usize, units: usize) -> f64 {
    0.25 + 0.10 * k as f64 / units.saturating_sub(1).max(1) as f64
}

/// Options of the plan figure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanFigureOptions {
    /// Arc lengths at which to draw the road width as a dimension line.
    pub dimensions: Vec<f64>,
    /// Subtitle lines instead of [`plan_subtitles`] (when not empty).
    pub subtitles: Vec<String>,
}

/// The subtitle lines of a plan figure: what was planned and what came out (results only,
/// no timings, so that a figure changes only when the plan does).
pub fn plan_subtitles(problem: &Problem, o: &Outcome) -> [String; 2] {
    let m = &o.metrics;
    [
        format!(
            "{} ({}{}), ds = {} m, N = {}: status {}, {}",
            problem.objective.name(),
            problem.objective.alias(),
            if problem.objective == crate::ocp::Objective::WeightedCentering {
                format!(", K = {}", problem.k)
            } else {
                String::new()
            },
            problem.ds,
            problem.n,
            o.checked.status,
            if o.checked.verified {
                "verified"
            } else {
                "NOT verified"
            },
        ),
        format!(
            "max left {:.2} m, max right {:.2} m, a_L - a_R = {:.1} m² (s-e plane), min clearance {:.3} m",
            m.max_left, m.max_right, m.area_left_minus_right, o.checked.check.min_clearance
        ),
    ]
}

/// `plan.svg`: road, obstacles, swept envelope of each body, axle paths, outlines every few
/// metres, scale bar and legend.
pub fn plan_figure(title: &str, problem: &Problem, o: &Outcome) -> MapFigure {
    plan_figure_with(title, problem, o, &PlanFigureOptions::default())
}

/// [`plan_figure`] with options: driving direction, start and end, the smallest clearance,
/// violated stretches in red, and dimension lines at chosen `s`.
pub fn plan_figure_with(
    title: &str,
    problem: &Problem,
    o: &Outcome,
    options: &PlanFigureOptions,
) -> MapFigure {
    let mut map = MapFigure::new();
    let st = RoadStyles::default();
    let v = &problem.vehicle;
    map.set_title(title);
    let subtitles = if options.subtitles.is_empty() {
        plan_subtitles(problem, o).to_vec()
    } else {
        options.subtitles.clone()
    };
    for line in subtitles {
        map.add_subtitle(&line);
    }
    let s_a = (problem.s0 - v.overall_length() - 2.0).min(0.0);
    let s_b =
        (problem.s(problem.n) + v.wheelbase + v.front_overhang + 2.0).max(problem.road.length());
    draw_road(&mut map, problem, s_a, s_b, &st);
    let envelopes = draw_envelopes(&mut map, problem, o);
    let violated = draw_violations(&mut map, problem, o);
    let paths = draw_axle_paths(&mut map, &problem.vehicle, o);
    let every = draw_outlines(&mut map, problem, o);
    draw_direction(&mut map, o, marker_radius(problem));
    for &s in &options.dimensions {
        draw_dimension(&mut map, &problem.road, s);
    }
    let mid_x = {
        let (l, r) = problem.road.edges(s_a, s_b, 1.0);
        let xs = l.iter().chain(&r).map(|p| p[0]);
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| {
            (a.0.min(x), a.1.max(x))
        });
        0.5 * (lo + hi)
    };
    let marker = draw_min_clearance(&mut map, o, marker_radius(problem), mid_x);
    map.legend_patch("Road surface", st.surface.clone())
        .legend_line("Road edge", st.edge.clone())
        .legend_line("Reference line (lane centre)", st.reference.clone());
    for (label, style) in envelopes {
        map.legend_patch(&label, style);
    }
    for (label, style) in paths {
        map.legend_line(&label, style);
    }
    for (_, name, color) in units(&problem.vehicle) {
        map.legend_patch(
            &format!("{name} outline every {:.0} m", every),
            outline_style(color),
        );
    }
    map.legend_marker("Start (rear axle), then driving direction", start_style());
    if let Some(style) = marker {
        map.legend_marker("Smallest clearance", style);
    }
    if violated {
        map.legend_patch(
            "Violation (outside the road or on an obstacle)",
            violation_style(),
        );
    }
    if !problem.obstacles.is_empty() {
        map.legend_patch("Obstacle", st.obstacle);
    }
    map
}

/// Radius of the point markers, m: a fixed share of the drawn road's extent.
fn marker_radius(problem: &Problem) -> f64 {
    (problem.road.length() / 250.0).clamp(0.2, 1.2)
}

fn envelope_style(color: Color, opacity: f64) -> Style {
    Style::area(color, opacity).with_stroke(color, 1.2)
}

fn outline_style(color: Color) -> Style {
    Style::line(color.mix(palette::BLACK, 0.45), 1.2)
}

fn start_style() -> Style {
    Style::area(palette::WHITE, 1.0).with_stroke(palette::BLACK, 1.6)
}

fn violation_style() -> Style {
    Style::area(VIOLATION, 0.75).with_stroke(VIOLATION, 2.0)
}

/// The envelopes of the units, drawn back to front, with the legend entries: one per unit
/// and one for where they overlap (the colours composited as drawn).
fn draw_envelopes(map: &mut MapFigure, problem: &Problem, o: &Outcome) -> Vec<(String, Style)> {
    let profile = &o.metrics.profile;
    let mut legend = Vec::new();
    let mut overlap = palette::PALE_GREY;
    let all = units(&problem.vehicle);
    for (k, (body, name, color)) in all.iter().enumerate().rev() {
        let opacity = envelope_opacity(k, all.len());
        let style = envelope_style(*color, opacity);
        let cut = |c: &ProfileColumn| c.cuts[body.0];
        for poly in envelope_polygons(&problem.road, profile, cut) {
            map.polygon(&poly, style.clone());
        }
        overlap = overlap.mix(*color, opacity);
        legend.push((format!("{name} swept envelope"), style));
    }
    legend.reverse();
    let overlap_label = if all.len() == 2 {
        "Both envelopes (overlap)".to_string()
    } else {
        "Envelopes overlapping".to_string()
    };
    legend.push((
        overlap_label,
        Style::area(overlap, 1.0).with_stroke(TRACTOR, 1.2),
    ));
    legend
}

/// Red where the swept envelope leaves the road (between the edge and the envelope) and
/// around obstacles a body touches; true when anything was drawn.
fn draw_violations(map: &mut MapFigure, problem: &Problem, o: &Outcome) -> bool {
    let road = &problem.road;
    let style = violation_style();
    let mut any = false;
    let outside = |c: &ProfileColumn, left: bool| -> Option<(f64, f64)> {
        if left {
            let w = road.left_width(c.s);
            (c.e_max > w + 1e-6).then_some((w, c.e_max))
        } else {
            let w = -road.right_width(c.s);
            (c.e_min < w - 1e-6).then_some((c.e_min, w))
        }
    };
    for left in [true, false] {
        for poly in envelope_polygons(road, &o.metrics.profile, |c| outside(c, left)) {
            map.polygon(&poly, style.clone());
            any = true;
        }
    }
    for (j, ob) in problem.obstacles.iter().enumerate() {
        let name = format!("obstacle:{j}");
        if o.checked
            .check
            .failures
            .iter()
            .any(|f| f.constraint == name)
        {
            let pts: Vec<(f64, f64)> = ob.polygon.iter().map(|p| (p[0], p[1])).collect();
            map.polygon(&pts, Style::line(VIOLATION, 3.0));
            any = true;
        }
    }
    any
}

/// The axle paths with their legend entries.
fn draw_axle_paths(map: &mut MapFigure, v: &Vehicle, o: &Outcome) -> Vec<(String, Style)> {
    let tractor: Vec<(f64, f64)> = o
        .checked
        .plan
        .samples
        .iter()
        .map(|p| (p.tractor().x, p.tractor().y))
        .collect();
    let trailer: Vec<(f64, f64)> = o
        .checked
        .plan
        .samples
        .iter()
        .map(|p| (p.trailer().x, p.trailer().y))
        .collect();
    let tractor_line = Style::line(TRACTOR, 1.6);
    let trailer_line = Style::line(palette::VERMILLION, 1.6).with_dash(&[5.0, 3.0]);
    let names = units(v);
    let mut legend = vec![(
        format!("{} rear-axle path", names[0].1),
        tractor_line.clone(),
    )];
    if v.units() > 1 {
        map.polyline(&trailer, trailer_line.clone());
        legend.push((
            format!("{} axle path", names[v.units() - 1].1),
            trailer_line,
        ));
    }
    map.polyline(&tractor, tractor_line);
    legend
}

/// The outline of every unit every ~12 m (and at the end), each unit in its colour; returns
/// the spacing in metres.
fn draw_outlines(map: &mut MapFigure, problem: &Problem, o: &Outcome) -> f64 {
    let every = (12.0 / problem.ds).round().max(1.0) as usize;
    let last = o.checked.plan.samples.len() - 1;
    for (i, smp) in o.checked.plan.samples.iter().enumerate() {
        if i % every != 0 && i != last {
            continue;
        }
        for (body, _, color) in units(&problem.vehicle) {
            let c = body_corners(&problem.vehicle, body, smp.pose(body));
            let pts: Vec<(f64, f64)> = c.iter().map(|p| (p[0], p[1])).collect();
            map.polygon(&pts, outline_style(color));
        }
    }
    every as f64 * problem.ds
}

/// Start and end markers on the rear-axle path and arrows in the driving direction.
fn draw_direction(map: &mut MapFigure, o: &Outcome, radius: f64) {
    let smp = &o.checked.plan.samples;
    let (first, last) = (smp[0].tractor(), smp[smp.len() - 1].tractor());
    let label = TextStyle::new(12.0)
        .with_color(palette::BLACK)
        .with_halo(true)
        .bold()
        .with_offset(8.0, -8.0);
    map.circle((first.x, first.y), radius, start_style())
        .text((first.x, first.y), "start", label.clone())
        .circle(
            (last.x, last.y),
            radius,
            Style::area(palette::BLACK, 1.0).with_stroke(palette::BLACK, 1.6),
        )
        .text((last.x, last.y), "end", label);
    let arrow = Style::line(palette::BLACK, 2.0);
    let n = smp.len();
    for frac in [0.2, 0.5, 0.8] {
        let i = ((n - 1) as f64 * frac) as usize;
        let p = smp[i].tractor();
        let len = 3.0;
        map.arrow(
            (p.x, p.y),
            (p.x + len * p.theta.cos(), p.y + len * p.theta.sin()),
            arrow.clone(),
        );
    }
}

/// A dimension line across the road at `s` with the width written beside it.
fn draw_dimension(map: &mut MapFigure, road: &Road, s: f64) {
    let f = road.frame(s);
    let (lw, rw) = (road.left_width(s), road.right_width(s));
    let a = f.offset(lw);
    let b = f.offset(-rw);
    let mid = f.offset(0.5 * (lw - rw));
    let style = Style::line(palette::BLACK, 1.2);
    map.arrow((mid[0], mid[1]), (a[0], a[1]), style.clone())
        .arrow((mid[0], mid[1]), (b[0], b[1]), style)
        .text(
            (mid[0], mid[1]),
            &format!("{:.2} m at s = {s:.1} m", lw + rw),
            TextStyle::new(11.0)
                .with_color(palette::BLACK)
                .with_halo(true)
                .with_offset(6.0, 0.0),
        );
}

/// The body point of the smallest clearance with its value; its marker style.
/// The label goes towards the middle of the drawing (`mid_x`) so that it stays inside.
fn draw_min_clearance(map: &mut MapFigure, o: &Outcome, radius: f64, mid_x: f64) -> Option<Style> {
    let at = o.checked.check.min_clearance_at.as_ref()?;
    let color = if at.clearance < 0.0 {
        VIOLATION
    } else {
        palette::REDDISH_PURPLE
    };
    let style = Style::area(color, 1.0).with_stroke(palette::BLACK, 1.0);
    map.circle((at.x, at.y), radius, style.clone()).text(
        (at.x, at.y),
        &format!(
            "min clearance {:.3} m ({}, {})",
            at.clearance,
            at.body,
            at.constraint.replace('_', " ")
        ),
        TextStyle::new(12.0)
            .with_color(palette::BLACK)
            .with_halo(true)
            .bold()
            .with_anchor(if at.x > mid_x {
                Anchor::End
            } else {
                Anchor::Start
            })
            .with_offset(if at.x > mid_x { -10.0 } else { 10.0 }, 14.0),
    );
    Some(style)
}

/// The curves of a road as bands along `s` with labels: one band per run of curved pieces
/// turning the same way, labelled with the direction and the radius (the smallest, when
/// the pieces differ).
pub fn curve_bands(road: &Road) -> Vec<(f64, f64, String)> {
    // (start, end, sign, smallest |kappa| ... largest |kappa|)
    let mut runs: Vec<(f64, f64, f64, f64, f64)> = Vec::new();
    for seg in road.line.segments() {
        if !seg.is_curved() {
            continue;
        }
        let sign = if seg.k0 + seg.k1 > 0.0 { 1.0 } else { -1.0 };
        let (lo, hi) = (
            seg.k0.abs().min(seg.k1.abs()),
            seg.k0.abs().max(seg.k1.abs()),
        );
        match runs.last_mut() {
            Some(r) if r.2 == sign && (seg.s0 - r.1).abs() < 1e-6 => {
                r.1 = seg.s_end();
                r.3 = r.3.min(lo);
                r.4 = r.4.max(hi);
            }
            _ => runs.push((seg.s0, seg.s_end(), sign, lo, hi)),
        }
    }
    runs.into_iter()
        .map(|(s0, s1, sign, lo, hi)| {
            let side = if sign > 0.0 { "left" } else { "right" };
            let label = if (hi - lo) <= 1e-9 * hi {
                format!("{side}, R {:.1} m", 1.0 / hi)
            } else {
                format!("{side}, R ≥ {:.1} m", 1.0 / hi)
            };
            (s0, s1, label)
        })
        .collect()
}

/// `profiles.svg`: `e_y`, `trailer_e_y`, `beta` and `kappa` against `s`, with the curvature
/// and curvature-rate limits.
pub fn profiles_figure(title: &str, problem: &Problem, o: &Outcome) -> Chart {
    let s: Vec<f64> = o.checked.plan.samples.iter().map(|p| p.s).collect();
    let ey: Vec<f64> = o.checked.plan.samples.iter().map(|p| p.z[0]).collect();
    let te: Vec<f64> = o
        .checked
        .plan
        .samples
        .iter()
        .map(|p| p.trailer_e_y())
        .collect();
    let n = o.checked.plan.n();
    let sk: Vec<f64> = s[..n].to_vec();
    let kappa: Vec<f64> = o.checked.plan.samples[..n]
        .iter()
        .map(|p| p.kappa)
        .collect();
    let rate: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 {
                f64::NAN
            } else {
                (kappa[i] - kappa[i - 1]) / problem.ds
            }
        })
        .collect();
    let kg: Vec<f64> = sk.iter().map(|&x| problem.road.line.kappa(x)).collect();
    let v = &problem.vehicle;
    let limit = Style::line(palette::VERMILLION, 1.3).dashed();
    let mut chart = Chart::new();
    chart
        .set_title(title)
        .add_subtitle(&format!(
            "{} ({}), status {}{}",
            problem.objective.name(),
            problem.objective.alias(),
            o.checked.status,
            if o.checked.verified {
                ", verified"
            } else {
                ", NOT verified"
            }
        ))
        .set_x_label("arc length along the reference line s [m]");
    for (s0, s1, label) in curve_bands(&problem.road) {
        chart.add_x_band(s0, s1, &label, Style::area(palette::SKY_BLUE, 0.10));
    }
    for d in &o.checked.diagnosis {
        // Widen a single-sample stretch so that it shows.
        let pad = 0.5 * problem.ds;
        chart.add_x_band(
            d.s_start - pad,
            d.s_end + pad,
            &format!("violated: {}", d.constraint.replace('_', " ")),
            Style::area(VIOLATION, 0.18),
        );
    }
    // The road edges: reference lines for constant widths, curves along s for tabulated
    // ones (OpenDRIVE lanes), so that the edges drawn are those at each sample.
    let edge = Style::line(palette::DARK_GREY, 1.0).dashed();
    let constant = matches!(problem.road.widths, crate::road::Widths::Constant { .. });
    let se = edge_stations(&problem.road, s[0], s[s.len() - 1], problem.ds);
    let lw: Vec<f64> = se.iter().map(|&x| problem.road.left_width(x)).collect();
    let rw: Vec<f64> = se.iter().map(|&x| -problem.road.right_width(x)).collect();
    let lead = v.unit_name(Body::LEAD).to_string();
    let last = v.unit_name(v.last()).to_string();
    let mut offsets = vec![(
        format!("{lead} e_y [m]"),
        "e_y (rear axle)".to_string(),
        &ey,
        TRACTOR,
    )];
    if v.units() > 1 {
        offsets.push((
            format!("{last} e_y [m]"),
            format!("{last} axle offset"),
            &te,
            TRAILER,
        ));
    }
    for (label, name, values, color) in offsets {
        let panel = chart
            .add_panel(&label)
            .add_series(&name, &s, values, Style::line(color, 1.8));
        if constant {
            panel
                .add_ref_line(lw[0], "left edge", edge.clone())
                .add_ref_line(rw[0], "right edge", edge.clone());
        } else {
            panel
                .add_series("left edge", &se, &lw, edge.clone())
                .add_series("right edge", &se, &rw, edge.clone());
        }
    }
    if v.units() > 1 {
        let panel = chart.add_panel(if v.units() == 2 {
            "joint angle β [deg]"
        } else {
            "joint angles β [deg]"
        });
        let colors = [palette::BLUISH_GREEN, palette::ORANGE, palette::SKY_BLUE];
        for j in 1..v.units() {
            let beta: Vec<f64> = o
                .checked
                .plan
                .samples
                .iter()
                .map(|p| p.z[1 + j].to_degrees())
                .collect();
            let name = if v.units() == 2 {
                "β = θ1 − θ2".to_string()
            } else {
                format!("β{j} = θ{j} − θ{}", j + 1)
            };
            panel.add_series(&name, &s, &beta, Style::line(colors[(j - 1) % 3], 1.8));
        }
    }
    chart
        .add_panel("curvature κ [1/m]")
        .add_series(
            "tractor κ",
            &sk,
            &kappa,
            Style::line(palette::REDDISH_PURPLE, 1.8),
        )
        .add_series(
            "road κ_g",
            &sk,
            &kg,
            Style::line(palette::GREY, 1.2).dotted(),
        )
        .add_limits(
            v.max_curvature,
            &format!("κ_max = {}", v.max_curvature),
            limit.clone(),
        );
    chart
        .add_panel("curvature rate dκ/ds [1/m²]")
        .add_series("dκ/ds", &sk, &rate, Style::line(palette::BLUE, 1.4))
        .add_limits(
            v.max_curvature_rate,
            &format!("rate limit {} /m", v.max_curvature_rate),
            limit,
        );
    chart
}

/// `cycles.svg` of `tractrix drive`: each cycle's planning time and SQP iterations against
/// its station, the deadline when there is one, the cycles whose plan was not used shaded,
/// and where the number of obstacles the planner knows changes.
pub fn cycles_figure(title: &str, drive: &Drive, step: f64, max_time: Option<f64>) -> Chart {
    let s: Vec<f64> = drive.cycles.iter().map(|c| c.s).collect();
    let ms: Vec<f64> = drive.cycles.iter().map(|c| 1e3 * c.solve_time_s).collect();
    let it: Vec<f64> = drive
        .cycles
        .iter()
        .map(|c| c.sqp_iterations as f64)
        .collect();
    let mut chart = Chart::new();
    chart
        .set_title(title)
        .add_subtitle(&format!(
            "{} cycles: start {:.1} ms; on the move median {:.2} ms, p99 {:.2} ms, max {:.2} ms; {} deadline misses",
            drive.cycles.len(),
            1e3 * drive.start_time(),
            1e3 * drive.cycle_time_median(),
            1e3 * drive.cycle_time_p99(),
            1e3 * drive.cycle_time_max(),
            drive.deadline_misses()
        ))
        .set_x_label("cycle station s along the reference line [m]");
    if !drive.truth_problem.obstacles.is_empty() {
        let mut known = None;
        for c in &drive.cycles {
            if known != Some(c.known_obstacles) {
                known = Some(c.known_obstacles);
                chart.add_x_marker(
                    c.s,
                    &format!("{} known", c.known_obstacles),
                    Style::line(palette::DARK_GREY, 1.0).dotted(),
                );
            }
        }
    }
    let mut labelled = false;
    for c in drive.cycles.iter().filter(|c| !c.used) {
        let label = if labelled { "" } else { "plan not used" };
        labelled = true;
        chart.add_x_band(c.s, c.s + step, label, Style::area(VIOLATION, 0.18));
    }
    let panel = chart.add_panel("planning time per cycle [ms]").add_series(
        "obstacles + replan (incl. its check)",
        &s,
        &ms,
        Style::line(palette::BLUE, 1.6),
    );
    if let Some(t) = max_time {
        panel.add_ref_line(
            1e3 * t,
            &format!("deadline {} ms", 1e3 * t),
            Style::line(palette::VERMILLION, 1.3).dashed(),
        );
    }
    chart.add_panel("SQP iterations").add_series(
        "iterations",
        &s,
        &it,
        Style::line(palette::REDDISH_PURPLE, 1.6),
    );
    chart
}
