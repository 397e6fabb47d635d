//! Draws the two reference figures: a map of a U-turn road with a
//! tractor-semitrailer's swept envelopes, and a 4-panel profile chart.
//!
//! ```text
//! cargo run -p tractrix-svgplot --example uturn -- OUT_DIR
//! ```
//! writes `OUT_DIR/uturn_map.svg` and `OUT_DIR/uturn_profiles.svg`
//! (OUT_DIR defaults to the current directory).

use std::f64::consts::PI;
use std::path::PathBuf;

use tractrix_svgplot::{palette, Chart, MapFigure, Style, TextStyle, VAlign};

const STRAIGHT: f64 = 43.0;
const RADIUS: f64 = 15.4;
const HALF_WIDTH: f64 = 10.0;
const ARC: f64 = PI * RADIUS;
const TOTAL: f64 = 2.0 * STRAIGHT + ARC;

/// Road centre line at arc length `s`: point and heading.
fn centre(s: f64) -> ((f64, f64), f64) {
    if s < STRAIGHT {
        ((s, 0.0), 0.0)
    } else if s < STRAIGHT + ARC {
        let a = (s - STRAIGHT) / RADIUS;
        ((STRAIGHT + RADIUS * a.sin(), RADIUS - RADIUS * a.cos()), a)
    } else {
        let u = s - STRAIGHT - ARC;
        ((STRAIGHT - u, 2.0 * RADIUS), PI)
    }
}

/// Road frame (s, d; d positive to the left) to world.
fn world(s: f64, d: f64) -> (f64, f64) {
    let (p, h) = centre(s);
    (p.0 - d * h.sin(), p.1 + d * h.cos())
}

/// World to road frame.
fn project(p: (f64, f64)) -> (f64, f64) {
    if p.0 > STRAIGHT {
        let (dx, dy) = (p.0 - STRAIGHT, RADIUS - p.1);
        let a = dx.atan2(dy);
        (STRAIGHT + a * RADIUS, RADIUS - dx.hypot(dy))
    } else if p.1 < RADIUS {
        (p.0, p.1)
    } else {
        (STRAIGHT + ARC + (STRAIGHT - p.0), 2.0 * RADIUS - p.1)
    }
}

/// Planned lateral offset of the tractor's rear axle: right lane, swinging
/// out through the curve so the trailer stays in its lane.
fn planned_offset(s: f64) -> f64 {
    let u = ((s - STRAIGHT) / ARC).clamp(0.0, 1.0);
    -5.0 - 2.6 * (PI * u).sin().powi(2)
}

/// A rectangle along heading `h`, from `back` to `front` metres along the
/// axis through `p`, `half` metres to each side.
fn body(p: (f64, f64), h: f64, back: f64, front: f64, half: f64) -> Vec<(f64, f64)> {
    let (c, s) = (h.cos(), h.sin());
    let at = |u: f64, v: f64| (p.0 + u * c - v * s, p.1 + u * s + v * c);
    vec![
        at(front, half),
        at(back, half),
        at(back, -half),
        at(front, -half),
    ]
}

/// Points along the rectangle's outline, every `step` metres.
fn outline_samples(corners: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 0..corners.len() {
        let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / step).ceil().max(1.0) as usize;
        for k in 0..n {
            let t = k as f64 / n as f64;
            out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }
    out
}

/// Swept envelope, in the road frame binned by arc length.
struct Envelope {
    bin: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    s0: f64,
}

impl Envelope {
    fn new(s0: f64, s1: f64, bin: f64) -> Self {
        let n = ((s1 - s0) / bin).ceil() as usize + 1;
        Envelope {
            bin,
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::NEG_INFINITY; n],
            s0,
        }
    }

    fn add(&mut self, p: (f64, f64)) {
        let (s, d) = project(p);
        let i = ((s - self.s0) / self.bin).round();
        if i >= 0.0 && (i as usize) < self.lo.len() {
            let i = i as usize;
            self.lo[i] = self.lo[i].min(d);
            self.hi[i] = self.hi[i].max(d);
        }
    }

    fn polygon(&self) -> Vec<(f64, f64)> {
        let used: Vec<usize> = (0..self.lo.len())
            .filter(|&i| self.lo[i] <= self.hi[i])
            .collect();
        let s = |i: usize| self.s0 + i as f64 * self.bin;
        let mut poly: Vec<(f64, f64)> = used.iter().map(|&i| world(s(i), self.hi[i])).collect();
        poly.extend(used.iter().rev().map(|&i| world(s(i), self.lo[i])));
        poly
    }
}

struct Sim {
    s: Vec<f64>,
    e_y: Vec<f64>,
    trailer_e_y: Vec<f64>,
    beta_deg: Vec<f64>,
    kappa: Vec<f64>,
    tractor_path: Vec<(f64, f64)>,
    trailer_path: Vec<(f64, f64)>,
    tractor_env: Envelope,
    trailer_env: Envelope,
    outlines: Vec<Vec<(f64, f64)>>,
}

// Tractor: rear axle origin, bumper 4.7 m ahead and 1.0 m behind; kingpin
// 0.3 m ahead of the rear axle. Trailer: 10 m kingpin to axle, body 1.6 m
// ahead of the kingpin to 12 m behind it. Both 2.55 m wide.
const HALF_BODY: f64 = 1.275;
const KINGPIN: f64 = 0.3;
const TRAILER_L: f64 = 10.0;

fn simulate() -> Sim {
    let (s0, s1, ds) = (13.0, TOTAL - 5.0, 0.05);
    let path = |s: f64| world(s, planned_offset(s));
    let n = ((s1 - s0) / ds) as usize;
    let mut sim = Sim {
        s: Vec::new(),
        e_y: Vec::new(),
        trailer_e_y: Vec::new(),
        beta_deg: Vec::new(),
        kappa: Vec::new(),
        tractor_path: Vec::new(),
        trailer_path: Vec::new(),
        tractor_env: Envelope::new(-5.0, TOTAL + 5.0, 0.5),
        trailer_env: Envelope::new(-5.0, TOTAL + 5.0, 0.5),
        outlines: Vec::new(),
    };
    let mut theta2 = 0.0f64;
    let mut prev_kingpin: Option<(f64, f64)> = None;
    let mut prev_heading: Option<f64> = None;
    let snapshots = [22.0, 60.0, 80.0, 100.0, 124.0];
    for k in 0..=n {
        let s = s0 + k as f64 * ds;
        let p = path(s);
        let (a, b) = (path(s - ds), path(s + ds));
        let theta1 = (b.1 - a.1).atan2(b.0 - a.0);
        let kingpin = (p.0 + KINGPIN * theta1.cos(), p.1 + KINGPIN * theta1.sin());
        if let Some(h) = prev_kingpin {
            let (dx, dy) = (kingpin.0 - h.0, kingpin.1 - h.1);
            theta2 += (-theta2.sin() * dx + theta2.cos() * dy) / TRAILER_L;
        }
        prev_kingpin = Some(kingpin);
        let axle = (
            kingpin.0 - TRAILER_L * theta2.cos(),
            kingpin.1 - TRAILER_L * theta2.sin(),
        );
        let step = (b.0 - p.0).hypot(b.1 - p.1);
        let kappa = match prev_heading {
            Some(h0) => {
                let mut dh = theta1 - h0;
                dh = (dh + PI).rem_euclid(2.0 * PI) - PI;
                dh / step
            }
            None => 0.0,
        };
        prev_heading = Some(theta1);
        let mut beta = theta1 - theta2;
        beta = (beta + PI).rem_euclid(2.0 * PI) - PI;

        sim.s.push(s);
        sim.e_y.push(planned_offset(s));
        sim.trailer_e_y.push(project(axle).1);
        sim.beta_deg.push(beta.to_degrees());
        sim.kappa.push(if k == 0 { f64::NAN } else { kappa });
        sim.tractor_path.push(p);
        sim.trailer_path.push(axle);

        let tractor = body(p, theta1, -1.0, 4.7, HALF_BODY);
        let trailer = body(kingpin, theta2, -12.0, 1.6, HALF_BODY);
        if k % 2 == 0 {
            for q in outline_samples(&tractor, 0.25) {
                sim.tractor_env.add(q);
            }
            for q in outline_samples(&trailer, 0.25) {
                sim.trailer_env.add(q);
            }
        }
        if snapshots.iter().any(|&t| (s - t).abs() < 0.5 * ds) {
            sim.outlines.push(tractor);
            sim.outlines.push(trailer);
        }
    }
    sim
}

fn road_map(sim: &Sim) -> MapFigure {
    let samples: Vec<f64> = (0..=2000).map(|i| TOTAL * i as f64 / 2000.0).collect();
    let left: Vec<(f64, f64)> = samples.iter().map(|&s| world(s, HALF_WIDTH)).collect();
    let right: Vec<(f64, f64)> = samples.iter().map(|&s| world(s, -HALF_WIDTH)).collect();
    let centre_line: Vec<(f64, f64)> = samples.iter().map(|&s| world(s, 0.0)).collect();
    let mut surface = left.clone();
    surface.extend(right.iter().rev());

    let edge = Style::line(palette::DARK_GREY, 2.2);
    let centre_style = Style::line(palette::GREY, 1.5).with_dash(&[10.0, 7.0]);
    let road = Style::area(palette::PALE_GREY, 1.0);
    let tractor_env = Style::area(palette::BLUE, 0.18).with_stroke(palette::BLUE, 1.4);
    let trailer_env = Style::area(palette::ORANGE, 0.35).with_stroke(palette::ORANGE, 1.4);
    let outline = Style::line(palette::BLACK, 1.3);
    let obstacle = Style::area(palette::GREY, 0.85).with_stroke(palette::DARK_GREY, 1.2);
    let tractor_path = Style::line(palette::BLUE, 1.6);
    let trailer_path = Style::line(palette::VERMILLION, 1.6).with_dash(&[5.0, 3.0]);

    let mut map = MapFigure::new();
    map.set_title("U-turn: swept envelopes of a tractor-semitrailer")
        .add_subtitle(&format!(
            "Two {STRAIGHT} m straights joined by a 180° curve of radius {RADIUS} m; road edges {HALF_WIDTH} m either side of the centre line"
        ))
        .add_subtitle("Tractor 5.7 m, semitrailer 13.6 m (kingpin to axle 10 m), width 2.55 m; driving in the right lane");
    map.polygon(&surface, road.clone())
        .polyline(&left, edge.clone())
        .polyline(&right, edge.clone())
        .polyline(&centre_line, centre_style.clone());
    for (x0, y0, x1, y1) in [(16.0, -9.6, 22.0, -7.4), (24.0, 21.8, 30.0, 24.3)] {
        map.polygon(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)], obstacle.clone());
    }
    map.polygon(&sim.trailer_env.polygon(), trailer_env.clone())
        .polygon(&sim.tractor_env.polygon(), tractor_env.clone())
        .polyline(&sim.trailer_path, trailer_path.clone())
        .polyline(&sim.tractor_path, tractor_path.clone());
    for o in &sim.outlines {
        map.polygon(o, outline.clone());
    }
    let label = TextStyle::new(13.0)
        .with_color(palette::DARK_GREY)
        .with_halo(true);
    map.arrow(
        (1.0, -13.5),
        (12.0, -13.5),
        Style::line(palette::DARK_GREY, 1.6),
    )
    .text(
        (13.5, -13.5),
        "direction of travel",
        label.clone().with_valign(VAlign::Middle),
    )
    .arrow(
        (STRAIGHT, RADIUS),
        (
            STRAIGHT + RADIUS * 0.8f64.cos(),
            RADIUS + RADIUS * 0.8f64.sin(),
        ),
        Style::line(palette::DARK_GREY, 1.2),
    )
    .circle(
        (STRAIGHT, RADIUS),
        0.35,
        Style::area(palette::DARK_GREY, 1.0),
    )
    .text(
        (STRAIGHT + 1.0, RADIUS - 0.8),
        &format!("R = {RADIUS} m"),
        label.clone().with_valign(VAlign::Top),
    )
    .text((19.0, -8.5), "parked car", label.clone().centered())
    .text((27.0, 23.05), "roadworks", label.centered());

    map.legend_patch("Road surface", road)
        .legend_line("Road edge", edge)
        .legend_line("Centre line", centre_style)
        .legend_patch("Tractor swept envelope", tractor_env)
        .legend_patch("Trailer swept envelope", trailer_env)
        .legend_line("Tractor rear-axle path", tractor_path)
        .legend_line("Trailer axle path", trailer_path)
        .legend_patch("Vehicle outline", outline)
        .legend_patch("Obstacle", obstacle);
    map
}

fn profiles(sim: &Sim) -> Chart {
    let limit = Style::line(palette::VERMILLION, 1.4).dashed();
    let mut chart = Chart::new();
    chart
        .set_title("U-turn: state profiles along the road")
        .add_subtitle("Planned tractor rear-axle offset and the resulting semitrailer motion; dashed red lines are limits")
        .set_x_label("arc length along the road centre line s [m]")
        .add_x_band(
            STRAIGHT,
            STRAIGHT + ARC,
            "180° curve, R = 15.4 m",
            Style::area(palette::SKY_BLUE, 0.12),
        );
    let lane: Vec<f64> = sim.s.iter().map(|_| -5.0).collect();
    let edge_limit = HALF_WIDTH - HALF_BODY;
    chart
        .add_panel("Tractor lateral offset e_y [m]")
        .add_series("planned", &sim.s, &sim.e_y, Style::line(palette::BLUE, 2.0))
        .add_series(
            "lane centre",
            &sim.s,
            &lane,
            Style::line(palette::GREY, 1.4).dotted(),
        )
        .add_limits(
            edge_limit,
            &format!("{edge_limit:.2} m (road edge)"),
            limit.clone(),
        );
    chart
        .add_panel("Trailer axle lateral offset e_y,trailer [m]")
        .add_series(
            "trailer axle",
            &sim.s,
            &sim.trailer_e_y,
            Style::line(palette::ORANGE, 2.0),
        )
        .add_limits(
            edge_limit,
            &format!("{edge_limit:.2} m (road edge)"),
            limit.clone(),
        );
    chart
        .add_panel("Articulation angle β [deg]")
        .add_series(
            "β = θ_tractor − θ_trailer",
            &sim.s,
            &sim.beta_deg,
            Style::line(palette::BLUISH_GREEN, 2.0),
        )
        .add_limits(30.0, "30°", limit.clone());
    let k_max = 1.0 / 12.0;
    chart
        .add_panel("Tractor path curvature κ [1/m]")
        .add_series(
            "κ",
            &sim.s,
            &sim.kappa,
            Style::line(palette::REDDISH_PURPLE, 2.0),
        )
        .add_limits(k_max, "κ_max (R = 12 m)", limit);
    chart
}

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    let sim = simulate();
    let map_path = dir.join("uturn_map.svg");
    let chart_path = dir.join("uturn_profiles.svg");
    road_map(&sim).save(&map_path)?;
    profiles(&sim).save(&chart_path)?;
    println!("wrote {} and {}", map_path.display(), chart_path.display());
    Ok(())
}
