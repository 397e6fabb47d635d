//! Figures with awkward content, for looking at layout decisions:
//! a gridded map, a very elongated road, a map whose legend has to go
//! outside, and a chart with gaps, constant and empty panels.
//!
//! ```text
//! cargo run -p tractrix-svgplot --example edge_cases -- OUT_DIR
//! ```

use std::path::PathBuf;

use tractrix_svgplot::{palette, Chart, LegendPosition, MapFigure, Style, TextStyle, VAlign};

fn lane_map(length: f64, grid: bool) -> MapFigure {
    let n = 4000;
    let centre: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let x = length * i as f64 / n as f64;
            (x, 6.0 * (x / length * std::f64::consts::TAU).sin())
        })
        .collect();
    let offset = |d: f64| -> Vec<(f64, f64)> { centre.iter().map(|p| (p.0, p.1 + d)).collect() };
    let mut surface = offset(3.5);
    surface.extend(offset(-3.5).into_iter().rev());
    let mut m = MapFigure::new();
    m.set_title(&format!("Lane change over {length} m"))
        .add_subtitle("Elongated content keeps equal aspect")
        .set_grid(grid)
        .polygon(&surface, Style::area(palette::PALE_GREY, 1.0))
        .polyline(&offset(3.5), Style::line(palette::DARK_GREY, 2.0))
        .polyline(&offset(-3.5), Style::line(palette::DARK_GREY, 2.0))
        .polyline(&centre, Style::line(palette::BLUE, 2.0))
        .legend_line("Planned path", Style::line(palette::BLUE, 2.0))
        .legend_line("Lane edge", Style::line(palette::DARK_GREY, 2.0));
    m
}

fn crowded_map() -> MapFigure {
    let mut m = MapFigure::new();
    m.set_title("Yard full of obstacles")
        .add_subtitle("No free corner: the legend goes outside, to the right")
        .set_grid(true);
    for i in 0..12 {
        for j in 0..8 {
            let (x, y) = (i as f64 * 8.0, j as f64 * 6.0);
            m.polygon(
                &[(x, y), (x + 5.0, y), (x + 5.0, y + 3.5), (x, y + 3.5)],
                Style::area(palette::GREY, 0.8).with_stroke(palette::DARK_GREY, 1.0),
            );
        }
    }
    m.circle(
        (45.0, 24.0),
        9.0,
        Style::line(palette::VERMILLION, 2.5).dashed(),
    )
    .text(
        (45.0, 24.0),
        "turning circle R = 9 m",
        TextStyle::new(14.0).centered().with_halo(true),
    )
    .legend_patch(
        "Parked trailer",
        Style::area(palette::GREY, 0.8).with_stroke(palette::DARK_GREY, 1.0),
    )
    .legend_line(
        "Turning circle",
        Style::line(palette::VERMILLION, 2.5).dashed(),
    )
    .legend_marker("Dock", Style::area(palette::BLUISH_GREEN, 1.0));
    m
}

fn awkward_chart() -> Chart {
    let s: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.1).collect();
    let gappy: Vec<f64> = s
        .iter()
        .map(|&v| {
            if (60.0..80.0).contains(&v) {
                f64::NAN
            } else {
                (v / 15.0).sin() * 0.4
            }
        })
        .collect();
    let constant: Vec<f64> = s.iter().map(|_| 2.5).collect();
    let mut c = Chart::new();
    c.set_title("Awkward profiles")
        .add_subtitle("A gap of NaN values, a constant series, an empty panel, many legend entries")
        .set_x_label("s [m]")
        .add_x_marker(100.0, "junction", Style::line(palette::GREY, 1.2).dashed());
    c.add_panel("Gappy e_y [m]")
        .add_series(
            "e_y (NaN for 60–80 m)",
            &s,
            &gappy,
            Style::line(palette::BLUE, 2.0),
        )
        .add_band(
            -0.25,
            0.25,
            "comfort band",
            Style::area(palette::BLUISH_GREEN, 0.15),
        )
        .add_limits(0.5, "0.5 m", Style::line(palette::VERMILLION, 1.4).dashed());
    c.add_panel("Constant speed v [m/s]").add_series(
        "v",
        &s,
        &constant,
        Style::line(palette::BLACK, 2.0),
    );
    c.add_panel("Nothing to show [-]");
    let p = c.add_panel("Many series [-]");
    for k in 0..7 {
        let ys: Vec<f64> = s
            .iter()
            .map(|&v| ((v + 10.0 * k as f64) / 20.0).cos() * (k + 1) as f64)
            .collect();
        p.add_series(
            &format!("series number {k}"),
            &s,
            &ys,
            Style::line(palette::series(k), 1.6),
        );
    }
    c
}

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    lane_map(120.0, true).save(dir.join("grid_map.svg"))?;
    lane_map(600.0, false).save(dir.join("long_map.svg"))?;
    let mut tall = lane_map(600.0, true);
    tall.set_width(700.0)
        .set_legend_position(LegendPosition::Above);
    tall.text(
        (300.0, 10.0),
        "above-legend variant",
        TextStyle::new(12.0).with_valign(VAlign::Bottom),
    );
    tall.save(dir.join("narrow_map.svg"))?;
    crowded_map().save(dir.join("crowded_map.svg"))?;
    awkward_chart().save(dir.join("awkward_chart.svg"))?;
    Ok(())
}
