//! SVG overview drawing of a network.

use std::fmt::Write;

use crate::network::{LaneType, Network};

/// Sample spacing along the reference line for drawing (metres).
const DRAW_STEP: f64 = 1.0;
/// Cap on samples per lane section.
const MAX_PTS: usize = 4000;

fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// Draws every road: lane borders (thin grey, including the centre lane),
/// centres of driving lanes (thin dashed blue), the road id at each road's
/// mid-point, and a scale bar. Equal aspect ratio, y pointing up (the y axis
/// is flipped for SVG), in network local coordinates (1 user unit = 1 m).
pub fn network_svg(net: &Network) -> String {
    struct Line {
        pts: Vec<(f64, f64)>,
        dashed: bool,
    }
    let mut lines: Vec<Line> = Vec::new();
    let mut labels: Vec<(f64, f64, String)> = Vec::new();
    for road in &net.roads {
        for i in 0..road.sections.len() {
            let (a, b) = road.section_range(i);
            let n = (((b - a) / DRAW_STEP).ceil().max(1.0) as usize).min(MAX_PTS);
            let mut border_lines: Vec<Vec<(f64, f64)>> = Vec::new();
            let mut center_lines: Vec<Vec<(f64, f64)>> = Vec::new();
            for k in 0..=n {
                let s = a + (b - a) * k as f64 / n as f64;
                let Some(bd) = road.lane_borders_in_section(i, s) else {
                    continue;
                };
                let nl = bd.lanes.len();
                if border_lines.is_empty() {
                    border_lines = vec![Vec::new(); nl + 1];
                    center_lines = vec![Vec::new(); nl];
                }
                border_lines[0].push(road.point_at(s, bd.offset.t));
                for (j, l) in bd.lanes.iter().enumerate().take(nl) {
                    if let Some(v) = border_lines.get_mut(j + 1) {
                        v.push(road.point_at(s, l.outer.t));
                    }
                    if l.lane_type == LaneType::Driving {
                        if let Some(v) = center_lines.get_mut(j) {
                            v.push(road.point_at(s, l.center().t));
                        }
                    }
                }
            }
            lines.extend(
                border_lines
                    .into_iter()
                    .map(|pts| Line { pts, dashed: false }),
            );
            lines.extend(
                center_lines
                    .into_iter()
                    .map(|pts| Line { pts, dashed: true }),
            );
        }
        if road.sections.is_empty() && !road.geometries.is_empty() {
            let n = ((road.length / DRAW_STEP).ceil().max(1.0) as usize).min(MAX_PTS);
            let pts = (0..=n)
                .map(|k| road.point_at(road.length * k as f64 / n as f64, 0.0))
                .collect();
            lines.push(Line { pts, dashed: false });
        }
        let sm = 0.5 * road.length;
        let (x, y) = road.point_at(sm, road.lane_offset(sm));
        labels.push((x, y, road.id.clone()));
    }
    let mut minx = f64::INFINITY;
    let mut miny = f64::INFINITY;
    let mut maxx = f64::NEG_INFINITY;
    let mut maxy = f64::NEG_INFINITY;
    for (x, y) in lines
        .iter()
        .flat_map(|l| l.pts.iter().copied())
        .chain(labels.iter().map(|l| (l.0, l.1)))
    {
        if x.is_finite() && y.is_finite() {
            minx = minx.min(x);
            maxx = maxx.max(x);
            miny = miny.min(y);
            maxy = maxy.max(y);
        }
    }
    if !minx.is_finite() {
        (minx, miny, maxx, maxy) = (0.0, 0.0, 1.0, 1.0);
    }
    let span = (maxx - minx).max(maxy - miny).max(1.0);
    let margin = 0.05 * span;
    let w = (maxx - minx) + 2.0 * margin;
    let h = (maxy - miny) + 2.0 * margin + 0.06 * span;
    let tx = |x: f64| x - minx + margin;
    let ty = |y: f64| maxy - y + margin;
    let stroke = span / 2000.0;
    let font = span / 120.0;
    let px_w = 1200.0;
    let px_h = px_w * h / w;
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{px_w:.0}" height="{px_h:.0}" viewBox="0 0 {w:.3} {h:.3}">"#
    );
    let _ = writeln!(
        o,
        r#"<rect x="0" y="0" width="{w:.3}" height="{h:.3}" fill="white"/>"#
    );
    let _ = writeln!(
        o,
        r##"<g fill="none" stroke="#888888" stroke-width="{stroke:.4}" stroke-linejoin="round">"##
    );
    for l in lines.iter().filter(|l| !l.dashed && l.pts.len() >= 2) {
        let _ = write!(o, r#"<polyline points=""#);
        for &(x, y) in &l.pts {
            let _ = write!(o, "{:.3},{:.3} ", tx(x), ty(y));
        }
        let _ = writeln!(o, r#""/>"#);
    }
    let _ = writeln!(o, "</g>");
    let _ = writeln!(
        o,
        r##"<g fill="none" stroke="#3060c0" stroke-width="{:.4}" stroke-dasharray="{:.3} {:.3}">"##,
        stroke,
        6.0 * stroke,
        4.0 * stroke
    );
    for l in lines.iter().filter(|l| l.dashed && l.pts.len() >= 2) {
        let _ = write!(o, r#"<polyline points=""#);
        for &(x, y) in &l.pts {
            let _ = write!(o, "{:.3},{:.3} ", tx(x), ty(y));
        }
        let _ = writeln!(o, r#""/>"#);
    }
    let _ = writeln!(o, "</g>");
    let _ = writeln!(
        o,
        r##"<g font-family="sans-serif" font-size="{font:.3}" fill="#b02020" text-anchor="middle">"##
    );
    for (x, y, id) in &labels {
        if x.is_finite() && y.is_finite() {
            let _ = writeln!(
                o,
                r#"<text x="{:.3}" y="{:.3}">{}</text>"#,
                tx(*x),
                ty(*y),
                escape(id)
            );
        }
    }
    let _ = writeln!(o, "</g>");
    // Scale bar: a round length of about a fifth of the drawing width.
    let target = (maxx - minx).max(1.0) / 5.0;
    let p = 10f64.powf(target.log10().floor());
    let bar = [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * p)
        .find(|&v| v <= target)
        .unwrap_or(p);
    let bx = margin;
    let by = h - 0.5 * margin;
    let _ = writeln!(
        o,
        r#"<g stroke="black" stroke-width="{:.4}"><line x1="{bx:.3}" y1="{by:.3}" x2="{:.3}" y2="{by:.3}"/><line x1="{bx:.3}" y1="{:.3}" x2="{bx:.3}" y2="{by:.3}"/><line x1="{:.3}" y1="{:.3}" x2="{:.3}" y2="{by:.3}"/></g>"#,
        3.0 * stroke,
        bx + bar,
        by - font * 0.5,
        bx + bar,
        by - font * 0.5,
        bx + bar
    );
    let _ = writeln!(
        o,
        r#"<text x="{:.3}" y="{:.3}" font-family="sans-serif" font-size="{font:.3}" text-anchor="middle">{} m</text>"#,
        bx + 0.5 * bar,
        by - font * 0.7,
        bar
    );
    let _ = writeln!(o, "</svg>");
    o
}
