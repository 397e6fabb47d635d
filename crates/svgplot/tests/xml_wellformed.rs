//! Every figure, however degenerate its content, is well-formed SVG.

mod common;

use common::check_svg;
use tractrix_svgplot::{palette, Chart, LegendPosition, MapFigure, Style, TextStyle};

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

fn line() -> Style {
    Style::line(palette::BLUE, 2.0)
}

fn decorated(map: &mut MapFigure) -> &mut MapFigure {
    map.set_title("Title & <things>")
        .add_subtitle("subtitle \"quoted\" 'single'")
        .legend_line("line", line())
        .legend_patch("patch", Style::area(palette::ORANGE, 0.3))
        .legend_marker("marker", Style::area(palette::BLACK, 1.0))
}

#[test]
fn empty_map() {
    check_svg(&MapFigure::new().to_svg());
    let mut m = MapFigure::new();
    decorated(&mut m).set_grid(true);
    check_svg(&m.to_svg());
}

#[test]
fn single_point_map() {
    let mut m = MapFigure::new();
    decorated(&mut m)
        .set_grid(true)
        .polyline(&[(3.0, 4.0)], line());
    check_svg(&m.to_svg());
    let mut m = MapFigure::new();
    m.circle((1e6, -2e6), 0.0, line())
        .text((1e6, -2e6), "here", TextStyle::default());
    check_svg(&m.to_svg());
}

#[test]
fn nan_and_infinite_coordinates_map() {
    let mut m = MapFigure::new();
    decorated(&mut m)
        .set_grid(true)
        .polyline(
            &[
                (0.0, 0.0),
                (NAN, 1.0),
                (2.0, 2.0),
                (3.0, INF),
                (4.0, 1.0),
                (5.0, 0.0),
            ],
            line(),
        )
        .polygon(
            &[(NAN, NAN), (0.0, 0.0), (1.0, 0.0), (1.0, 1.0)],
            Style::area(palette::GREY, 0.5),
        )
        .polygon(&[(NAN, NAN)], Style::area(palette::GREY, 0.5))
        .circle((NAN, 0.0), 1.0, line())
        .circle((0.0, 0.0), NAN, line())
        .circle((0.0, 0.0), -1.0, line())
        .text((INF, 0.0), "lost", TextStyle::default())
        .arrow((0.0, 0.0), (NAN, 1.0), line())
        .arrow((1.0, 1.0), (1.0, 1.0), line());
    check_svg(&m.to_svg());
    // Nothing valid at all.
    let mut m = MapFigure::new();
    m.polyline(&[(NAN, NAN), (INF, -INF)], line());
    check_svg(&m.to_svg());
}

#[test]
fn huge_and_tiny_ranges_map() {
    for (x0, span) in [
        (0.0, 1e12),
        (-5e11, 1e12),
        (500_000.0, 3.0),
        (5e8, 1e-3),
        (0.0, 1e-9),
        (1e-12, 1e-14),
        (6e6, 1e-12),
    ] {
        for grid in [false, true] {
            let mut m = MapFigure::new();
            decorated(&mut m)
                .set_grid(grid)
                .polyline(&[(x0, x0), (x0 + span, x0 + 0.5 * span)], line())
                .polygon(
                    &[(x0, x0), (x0 + span, x0), (x0 + span, x0 + span)],
                    Style::area(palette::SKY_BLUE, 0.4),
                )
                .circle((x0, x0), 0.1 * span, line())
                .arrow((x0, x0), (x0 + span, x0 + span), line());
            let (w, h) = check_svg(&m.to_svg());
            assert!(w <= 1400.5 && h <= 1000.5, "{x0} {span}: {w} x {h}");
        }
    }
}

#[test]
fn view_clips_far_content() {
    let mut m = MapFigure::new();
    m.set_view(0.0, 0.0, 10.0, 10.0)
        .polyline(&[(-1e9, 5.0), (1e9, 5.0)], line())
        .polygon(
            &[(-1e9, -1e9), (1e9, -1e9), (1e9, 1e9), (-1e9, 1e9)],
            Style::area(palette::PALE_GREY, 1.0),
        )
        .circle((5.0, 5.0), 1e12, line())
        .polygon_with_holes(
            &[(1.0, 1.0), (9.0, 1.0), (9.0, 9.0), (1.0, 9.0)],
            &[vec![(3.0, 3.0), (7.0, 3.0), (7.0, 7.0), (3.0, 7.0)]],
            Style::area(palette::BLUE, 0.5),
        );
    let svg = m.to_svg();
    let (w, h) = check_svg(&svg);
    for p in common::points_in_group(&svg, "layers") {
        assert!(
            p.0 >= -100.0 && p.0 <= w + 100.0 && p.1 >= -100.0 && p.1 <= h + 100.0,
            "{p:?}"
        );
    }
}

#[test]
fn every_legend_position_map() {
    for pos in [
        LegendPosition::Auto,
        LegendPosition::TopLeft,
        LegendPosition::TopRight,
        LegendPosition::BottomLeft,
        LegendPosition::BottomRight,
        LegendPosition::OutsideRight,
        LegendPosition::Above,
        LegendPosition::Hidden,
    ] {
        let mut m = MapFigure::new();
        decorated(&mut m).set_legend_position(pos).polygon(
            &[(0.0, 0.0), (100.0, 0.0), (100.0, 60.0), (0.0, 60.0)],
            Style::area(palette::GREY, 1.0),
        );
        let svg = m.to_svg();
        check_svg(&svg);
        let has_legend = svg.contains(r#"class="legend""#);
        assert_eq!(has_legend, pos != LegendPosition::Hidden, "{pos:?}");
    }
}

#[test]
fn fully_covered_map_puts_auto_legend_outside() {
    let mut m = MapFigure::new();
    m.polygon(
        &[(0.0, 0.0), (100.0, 0.0), (100.0, 60.0), (0.0, 60.0)],
        Style::area(palette::GREY, 1.0),
    )
    .set_margin(0.0)
    .legend_patch("everything", Style::area(palette::GREY, 1.0));
    let t = m.transform();
    let (px, _, pw, _) = t.plot_area();
    let (w, _) = t.size();
    assert!(w - (px + pw) > 100.0, "no room was made for the legend");
}

fn chart_with(f: impl Fn(&mut Chart)) -> String {
    let mut c = Chart::new();
    c.set_title("Chart & <co>")
        .add_subtitle("sub")
        .set_x_label("s [m]");
    f(&mut c);
    let svg = c.to_svg();
    check_svg(&svg);
    svg
}

#[test]
fn empty_charts() {
    check_svg(&Chart::new().to_svg());
    chart_with(|_| {});
    chart_with(|c| {
        c.add_panel("nothing [m]");
    });
    chart_with(|c| {
        c.add_panel("empty series [m]")
            .add_series("empty", &[], &[], line());
    });
}

#[test]
fn degenerate_chart_data() {
    chart_with(|c| {
        c.add_panel("single point")
            .add_series("one", &[5.0], &[1.0], line());
        c.add_panel("constant")
            .add_series("flat", &[0.0, 1.0, 2.0], &[3.0, 3.0, 3.0], line());
        c.add_panel("zeros")
            .add_series("zero", &[0.0, 1.0], &[0.0, 0.0], line());
        c.add_panel("all nan")
            .add_series("nan", &[NAN, NAN], &[NAN, NAN], line());
        c.add_panel("some nan")
            .add_series(
                "gappy",
                &[0.0, 1.0, 2.0, 3.0, 4.0],
                &[1.0, NAN, 2.0, INF, 1.0],
                line(),
            )
            .add_ref_line(NAN, "nan limit", line())
            .add_band(NAN, INF, "band", Style::area(palette::GREY, 0.2));
        c.add_panel("same x")
            .add_series("vertical", &[2.0, 2.0], &[0.0, 1.0], line());
    });
    // Only non-finite x values anywhere.
    chart_with(|c| {
        c.add_panel("x nan")
            .add_series("s", &[NAN, INF], &[1.0, 2.0], line());
    });
}

#[test]
fn huge_and_tiny_chart_ranges() {
    for (offset, span) in [
        (0.0, 1e15),
        (1e9, 1.0),
        (0.0, 1e-12),
        (1e6, 1e-6),
        (-1e300, 1e300),
    ] {
        chart_with(|c| {
            let xs: Vec<f64> = (0..50).map(|i| offset + span * i as f64 / 49.0).collect();
            let ys: Vec<f64> = xs.iter().map(|x| (x - offset) * 2.0 + offset).collect();
            c.add_panel("big")
                .add_series("s", &xs, &ys, line())
                .add_limits(offset.abs() + span, "lim", line());
        });
    }
}

#[test]
fn fixed_ranges_clip_data() {
    let svg = chart_with(|c| {
        c.set_x_range(10.0, 20.0);
        c.add_panel("clipped").set_y_range(-1.0, 1.0).add_series(
            "wild",
            &[0.0, 15.0, 30.0],
            &[-1e12, 1e12, 0.0],
            line(),
        );
    });
    let (w, h) = check_svg(&svg);
    for p in common::points_in_group(&svg, "data") {
        assert!(
            p.0 >= -50.0 && p.0 <= w + 50.0 && p.1 >= -50.0 && p.1 <= h + 50.0,
            "{p:?}"
        );
    }
}

#[test]
fn every_legend_position_chart() {
    for pos in [
        LegendPosition::Auto,
        LegendPosition::TopLeft,
        LegendPosition::TopRight,
        LegendPosition::BottomLeft,
        LegendPosition::BottomRight,
        LegendPosition::OutsideRight,
        LegendPosition::Above,
        LegendPosition::Hidden,
    ] {
        let svg = chart_with(|c| {
            c.set_legend_position(pos);
            let xs: Vec<f64> = (0..200).map(f64::from).collect();
            let ys: Vec<f64> = xs.iter().map(|x| (x / 20.0).sin()).collect();
            c.add_panel("a [m]")
                .add_series("sine", &xs, &ys, line())
                .add_band(
                    -0.5,
                    0.5,
                    "comfort",
                    Style::area(palette::BLUISH_GREEN, 0.15),
                );
            c.add_x_marker(50.0, "marker", Style::line(palette::GREY, 1.0).dashed());
        });
        assert_eq!(
            svg.contains(r#"class="legend""#),
            pos != LegendPosition::Hidden,
            "{pos:?}"
        );
    }
}

#[test]
fn long_polylines_stay_small() {
    let pts: Vec<(f64, f64)> = (0..20_000)
        .map(|i| {
            let t = i as f64 * 0.01;
            (t * 10.0, (t * 3.0).sin() * 5.0)
        })
        .collect();
    let mut m = MapFigure::new();
    m.polyline(&pts, line());
    let svg = m.to_svg();
    check_svg(&svg);
    assert!(svg.len() < 120_000, "map is {} bytes", svg.len());
    let kept = common::points_in_group(&svg, "layers").len();
    assert!(kept < 20_000, "decimation kept {kept} points");

    let mut m = MapFigure::new();
    m.set_decimation(0.0).polyline(&pts, line());
    let all = common::points_in_group(&m.to_svg(), "layers").len();
    assert!(all > kept);

    let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let mut c = Chart::new();
    c.add_panel("y").add_series("s", &xs, &ys, line());
    let svg = c.to_svg();
    check_svg(&svg);
    assert!(svg.len() < 120_000, "chart is {} bytes", svg.len());
    let kept = common::points_in_group(&svg, "data").len();
    assert!(kept <= 4 * 1400, "chart kept {kept} points");
}
