//! SVG figures of a plan: the top-down map (`plan.svg`) and the state profiles
//! (`profiles.svg`).

use crate::metrics::ProfileColumn;
use crate::ocp::Problem;
use crate::pipeline::Outcome;
use crate::road::Road;
use crate::vehicle::{body_corners, Body};
use tractrix_svgplot::{palette, Chart, Color, MapFigure, Style, TextStyle};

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

/// `plan.svg`: road, obstacles, swept envelope of each body, axle paths, outlines every few
/// metres, scale bar and legend.
pub fn plan_figure(title: &str, problem: &Problem, o: &Outcome) -> MapFigure {
    let mut map = MapFigure::new();
    let st = RoadStyles::default();
    let m = &o.metrics;
    let v = &problem.vehicle;
    map.set_title(title).add_subtitle(&format!(
        "{} ({}{}), ds = {} m, N = {}: status {}, {}; {} SQP iterations, {:.3} s",
        problem.objective.name(),
        problem.objective.alias(),
        if problem.objective == crate::ocp::Objective::WeightedCentering {
            format!(", K = {}", problem.k)
        } else {
            String::new()
        },
        problem.ds,
        problem.n,
        o.status,
        if o.verified {
            "verified"
        } else {
            "NOT verified"
        },
        o.solution.iterations,
        o.solution.solve_time_s
    ));
    map.add_subtitle(&format!(
        "max left {:.2} m, max right {:.2} m, a_L - a_R = {:.1} m² (s-e plane), min clearance {:.2} m",
        m.max_left, m.max_right, m.area_left_minus_right, m.min_clearance
    ));
    let s_a = (problem.s0 - v.overall_length() - 2.0).min(0.0);
    let s_b =
        (problem.s(problem.n) + v.wheelbase + v.front_overhang + 2.0).max(problem.road.length());
    draw_road(&mut map, problem, s_a, s_b, &st);
    let trailer_env = Style::area(TRAILER, 0.35).with_stroke(TRAILER, 1.2);
    let tractor_env = Style::area(TRACTOR, 0.25).with_stroke(TRACTOR, 1.2);
    for poly in envelope_polygons(&problem.road, &m.profile, |c| c.trailer) {
        map.polygon(&poly, trailer_env.clone());
    }
    for poly in envelope_polygons(&problem.road, &m.profile, |c| c.tractor) {
        map.polygon(&poly, tractor_env.clone());
    }
    let tractor_path: Vec<(f64, f64)> = o
        .plan
        .samples
        .iter()
        .map(|p| (p.tractor.x, p.tractor.y))
        .collect();
    let trailer_path: Vec<(f64, f64)> = o
        .plan
        .samples
        .iter()
        .map(|p| (p.trailer.x, p.trailer.y))
        .collect();
    let tractor_line = Style::line(TRACTOR, 1.6);
    let trailer_line = Style::line(palette::VERMILLION, 1.6).with_dash(&[5.0, 3.0]);
    map.polyline(&trailer_path, trailer_line.clone())
        .polyline(&tractor_path, tractor_line.clone());
    let outline = Style::line(palette::BLACK, 1.1);
    let every = (12.0 / problem.ds).round().max(1.0) as usize;
    for (i, smp) in o.plan.samples.iter().enumerate() {
        if i % every != 0 && i != o.plan.samples.len() - 1 {
            continue;
        }
        for (body, pose) in [(Body::Tractor, smp.tractor), (Body::Trailer, smp.trailer)] {
            let c = body_corners(v, body, pose);
            let pts: Vec<(f64, f64)> = c.iter().map(|p| (p[0], p[1])).collect();
            map.polygon(&pts, outline.clone());
        }
    }
    map.legend_patch("Road surface", st.surface.clone())
        .legend_line("Road edge", st.edge.clone())
        .legend_line("Reference line (lane centre)", st.reference.clone())
        .legend_patch("Tractor swept envelope", tractor_env)
        .legend_patch("Trailer swept envelope", trailer_env)
        .legend_line("Tractor rear-axle path", tractor_line)
        .legend_line("Trailer axle path", trailer_line)
        .legend_patch(
            &format!("Vehicle every {:.0} m", every as f64 * problem.ds),
            outline,
        );
    if !problem.obstacles.is_empty() {
        map.legend_patch("Obstacle", st.obstacle);
    }
    map
}

/// `profiles.svg`: `e_y`, `trailer_e_y`, `beta` and `kappa` against `s`, with the curvature
/// and curvature-rate limits.
pub fn profiles_figure(title: &str, problem: &Problem, o: &Outcome) -> Chart {
    let s: Vec<f64> = o.plan.samples.iter().map(|p| p.s).collect();
    let ey: Vec<f64> = o.plan.samples.iter().map(|p| p.z[0]).collect();
    let te: Vec<f64> = o.plan.samples.iter().map(|p| p.trailer_e_y).collect();
    let beta: Vec<f64> = o.plan.samples.iter().map(|p| p.z[2].to_degrees()).collect();
    let n = o.plan.n();
    let sk: Vec<f64> = s[..n].to_vec();
    let kappa: Vec<f64> = o.plan.samples[..n].iter().map(|p| p.kappa).collect();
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
            o.status,
            if o.verified {
                ", verified"
            } else {
                ", NOT verified"
            }
        ))
        .set_x_label("arc length along the reference line s [m]");
    // Shade the curves of the reference line.
    for seg in problem.road.line.segments() {
        if seg.is_curved() {
            chart.add_x_band(
                seg.s0,
                seg.s0 + seg.length,
                &format!("curve, κ = {:.3}", seg.k0.abs().max(seg.k1.abs())),
                Style::area(palette::SKY_BLUE, 0.10),
            );
        }
    }
    // The road edges: reference lines for constant widths, curves along s for tabulated
    // ones (OpenDRIVE lanes), so that the edges drawn are those at each sample.
    let edge = Style::line(palette::DARK_GREY, 1.0).dashed();
    let constant = matches!(problem.road.widths, crate::road::Widths::Constant { .. });
    let se = edge_stations(&problem.road, s[0], s[s.len() - 1], problem.ds);
    let lw: Vec<f64> = se.iter().map(|&x| problem.road.left_width(x)).collect();
    let rw: Vec<f64> = se.iter().map(|&x| -problem.road.right_width(x)).collect();
    for (label, values) in [("tractor e_y [m]", &ey), ("trailer e_y [m]", &te)] {
        let (name, color) = if label.starts_with("tractor") {
            ("e_y (rear axle)", TRACTOR)
        } else {
            ("trailer axle offset", TRAILER)
        };
        let panel = chart
            .add_panel(label)
            .add_series(name, &s, values, Style::line(color, 1.8));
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
    chart.add_panel("joint angle β [deg]").add_series(
        "β = θ1 − θ2",
        &s,
        &beta,
        Style::line(palette::BLUISH_GREEN, 1.8),
    );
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
