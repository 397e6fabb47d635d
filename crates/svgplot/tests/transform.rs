//! The world-to-pixel transform of maps: equal aspect, y up, content inside.

mod common;

use tractrix_svgplot::{palette, MapFigure, Style};

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

fn map_of(pts: &[(f64, f64)]) -> MapFigure {
    let mut m = MapFigure::new();
    m.set_title("t")
        .polyline(pts, Style::line(palette::BLACK, 1.0));
    m
}

#[test]
fn equal_aspect_and_y_up() {
    for pts in [
        vec![(0.0, 0.0), (80.0, 30.0)],
        vec![(0.0, 0.0), (2000.0, 5.0)],
        vec![(0.0, 0.0), (5.0, 2000.0)],
        vec![(-3.0, 7.0), (4.0, 9.0)],
    ] {
        let t = map_of(&pts).transform();
        let o = t.to_px((1.0, 2.0));
        let ex = t.to_px((2.0, 2.0));
        let ey = t.to_px((1.0, 3.0));
        let k = t.px_per_metre();
        assert!((dist(o, ex) - k).abs() < 1e-9 * k);
        assert!((dist(o, ey) - k).abs() < 1e-9 * k);
        // x right, y up (pixels grow downwards).
        assert!(ex.0 > o.0 && (ex.1 - o.1).abs() < 1e-9);
        assert!(ey.1 < o.1 && (ey.0 - o.0).abs() < 1e-9);
        // Inverse.
        let w = t.to_world(t.to_px((12.5, -3.25)));
        assert!(dist(w, (12.5, -3.25)) < 1e-9);
    }
}

#[test]
fn content_inside_plot_and_figure() {
    for pts in [
        vec![(0.0, 0.0), (80.0, 30.0), (40.0, -10.0)],
        vec![(0.0, 0.0), (2000.0, 5.0)],
        vec![(0.0, 0.0), (5.0, 2000.0)],
        vec![(1e6, 1e6), (1e6 + 1.0, 1e6 + 1.0)],
    ] {
        let m = map_of(&pts);
        let t = m.transform();
        let (x, y, w, h) = t.plot_area();
        let (fw, fh) = t.size();
        assert!(x >= 0.0 && y >= 0.0 && x + w <= fw + 1e-9 && y + h <= fh + 1e-9);
        assert!(fw <= 1400.0 + 1e-9 && fh <= 1000.0 + 1e-9, "{fw} x {fh}");
        for p in &pts {
            let q = t.to_px(*p);
            assert!(
                q.0 >= x && q.0 <= x + w && q.1 >= y && q.1 <= y + h,
                "{p:?} -> {q:?}"
            );
        }
        // Also the written path coordinates (rounded to 0.01 px).
        let svg = m.to_svg();
        let (vw, vh) = common::check_svg(&svg);
        for q in common::points_in_group(&svg, "layers") {
            assert!(q.0 >= x - 0.01 && q.0 <= x + w + 0.01, "{q:?}");
            assert!(q.1 >= y - 0.01 && q.1 <= y + h + 0.01, "{q:?}");
            assert!(q.0 <= vw && q.1 <= vh);
        }
    }
}

#[test]
fn fits_width_and_derives_height() {
    let mut m = map_of(&[(0.0, 0.0), (100.0, 50.0)]);
    m.set_width(1000.0).set_max_height(2000.0).set_margin(0.0);
    let t = m.transform();
    let (_, _, w, h) = t.plot_area();
    assert_eq!(t.size().0, 1000.0);
    // The content's aspect (2:1) decides the plot's.
    assert!((w / h - 2.0).abs() < 1e-9, "{w} x {h}");
    assert!((t.px_per_metre() - w / 100.0).abs() < 1e-9);
}

#[test]
fn elongated_content_keeps_equal_aspect() {
    // Very tall: the height is capped, the view widened.
    let mut m = map_of(&[(0.0, 0.0), (10.0, 1000.0)]);
    m.set_max_height(800.0);
    let t = m.transform();
    assert!(t.size().1 <= 800.0);
    let (x0, y0, x1, y1) = t.visible_world();
    let (_, _, w, h) = t.plot_area();
    assert!(((x1 - x0) / (y1 - y0) - w / h).abs() < 1e-9);
    assert!(y0 <= 0.0 && y1 >= 1000.0 && x0 <= 0.0 && x1 >= 10.0);
    // Very flat: a minimum plot height, the view made taller.
    let t = map_of(&[(0.0, 0.0), (1000.0, 1.0)]).transform();
    let (_, _, w, h) = t.plot_area();
    assert!(h >= 150.0);
    let (x0, y0, x1, y1) = t.visible_world();
    assert!(((x1 - x0) / (y1 - y0) - w / h).abs() < 1e-9);
}

#[test]
fn circles_and_text_are_fitted() {
    let mut m = MapFigure::new();
    m.circle((0.0, 0.0), 10.0, Style::line(palette::BLACK, 1.0))
        .text((30.0, 0.0), "label", Default::default());
    let (x0, y0, x1, y1) = m.transform().visible_world();
    assert!(x0 <= -10.0 && y0 <= -10.0 && y1 >= 10.0 && x1 >= 30.0);
}
