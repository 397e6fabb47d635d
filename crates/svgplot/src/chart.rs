//! Line charts with vertically stacked panels sharing the x axis.

use std::io;
use std::path::Path;

use crate::color::{palette, Color};
use crate::geom::{self, Occupancy, Rect, P};
use crate::legend::{self, LegendEntry, LegendPosition};
use crate::style::{Anchor, Style, TextStyle, VAlign};
use crate::svg::{text_width, PathData, Svg};
use crate::ticks::{self, format_tick, Step};

const PAD: f64 = 16.0;
const HEADING: f64 = 14.0;
const HEADING_ROW: f64 = 26.0;
const PANEL_GAP: f64 = 16.0;
const TICK_FONT: f64 = 12.5;
const INSET: f64 = 8.0;

#[derive(Clone, Debug)]
struct Series {
    label: String,
    pts: Vec<P>,
    style: Style,
}

#[derive(Clone, Debug)]
struct RefLine {
    value: f64,
    label: String,
    style: Style,
}

#[derive(Clone, Debug)]
struct Band {
    lo: f64,
    hi: f64,
    label: String,
    style: Style,
}

/// One panel of a [`Chart`]: its own y axis, series, reference lines and bands.
#[derive(Clone, Debug)]
pub struct Panel {
    y_label: String,
    series: Vec<Series>,
    ref_lines: Vec<RefLine>,
    bands: Vec<Band>,
    y_range: Option<(f64, f64)>,
    height: Option<f64>,
}

impl Panel {
    fn new(y_label: &str) -> Panel {
        Panel {
            y_label: y_label.to_string(),
            series: Vec::new(),
            ref_lines: Vec::new(),
            bands: Vec::new(),
            y_range: None,
            height: None,
        }
    }

    /// Adds a series from parallel x and y slices (the shorter length wins).
    /// Points with a non-finite coordinate leave a gap in the line. An empty
    /// label keeps the series out of the legend.
    pub fn add_series(&mut self, label: &str, xs: &[f64], ys: &[f64], style: Style) -> &mut Self {
        let pts = xs.iter().copied().zip(ys.iter().copied()).collect();
        self.add_series_points(label, pts, style)
    }

    /// Adds a series from `(x, y)` points.
    pub fn add_series_points(
        &mut self,
        label: &str,
        points: Vec<(f64, f64)>,
        style: Style,
    ) -> &mut Self {
        self.series.push(Series {
            label: label.to_string(),
            pts: points,
            style,
        });
        self
    }

    /// Adds a horizontal reference line (for example a dashed limit) labelled
    /// at its right end.
    pub fn add_ref_line(&mut self, y: f64, label: &str, style: Style) -> &mut Self {
        self.ref_lines.push(RefLine {
            value: y,
            label: label.to_string(),
            style,
        });
        self
    }

    /// Adds a pair of limit lines at `+limit` and `-limit`, labelled
    /// `+label` and `−label`, in `style`.
    pub fn add_limits(&mut self, limit: f64, label: &str, style: Style) -> &mut Self {
        let l = limit.abs();
        self.add_ref_line(l, &format!("+{label}"), style.clone());
        self.add_ref_line(-l, &format!("\u{2212}{label}"), style)
    }

    /// Adds a shaded horizontal band from `y0` to `y1` (use the fill of
    /// `style`); a non-empty label adds a legend entry.
    pub fn add_band(&mut self, y0: f64, y1: f64, label: &str, style: Style) -> &mut Self {
        self.bands.push(Band {
            lo: y0.min(y1),
            hi: y0.max(y1),
            label: label.to_string(),
            style,
        });
        self
    }

    /// Fixes the y range instead of fitting it to the data.
    pub fn set_y_range(&mut self, min: f64, max: f64) -> &mut Self {
        self.y_range = Some((min, max));
        self
    }

    /// Sets this panel's plot height in pixels.
    pub fn set_height(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.height = Some(px);
        }
        self
    }

    /// The panel's y-axis label.
    pub fn y_label(&self) -> &str {
        &self.y_label
    }

    fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut v: Vec<LegendEntry> = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| LegendEntry::line(&s.label, s.style.clone()))
            .collect();
        v.extend(
            self.bands
                .iter()
                .filter(|b| !b.label.is_empty())
                .map(|b| LegendEntry::patch(&b.label, b.style.clone())),
        );
        v
    }

    fn y_bounds(&self) -> (f64, f64) {
        if let Some((a, b)) = self.y_range {
            if a.is_finite() && b.is_finite() && a != b {
                return (a.min(b), a.max(b));
            }
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut add = |v: f64| {
            if v.is_finite() && v.abs() < geom::MAX_COORD {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        for s in &self.series {
            for p in &s.pts {
                if p.0.is_finite() {
                    add(p.1);
                }
            }
        }
        self.ref_lines.iter().for_each(|r| add(r.value));
        for b in &self.bands {
            add(b.lo);
            add(b.hi);
        }
        if lo > hi {
            return (0.0, 1.0);
        }
        let (lo, hi) = ticks::widen(lo, hi);
        let pad = 0.06 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

#[derive(Clone, Debug)]
struct XMark {
    lo: f64,
    hi: f64,
    label: String,
    style: Style,
}

/// A line chart of one or more vertically stacked panels sharing one x axis
/// (for example lateral offset, articulation angle and curvature against
/// arc length).
///
/// ```
/// use tractrix_svgplot::{palette, Chart, Style};
/// let s: Vec<f64> = (0..100).map(|i| i as f64).collect();
/// let e: Vec<f64> = s.iter().map(|v| (v / 10.0).sin()).collect();
/// let mut chart = Chart::new();
/// chart.set_title("Profiles").set_x_label("arc length s [m]");
/// chart
///     .add_panel("lateral offset e_y [m]")
///     .add_series("tractor", &s, &e, Style::line(palette::BLUE, 2.0))
///     .add_limits(0.8, "max", Style::line(palette::VERMILLION, 1.5).dashed());
/// assert!(chart.to_svg().contains("</svg>"));
/// ```
#[derive(Clone, Debug)]
pub struct Chart {
    width: f64,
    panel_height: f64,
    title: Option<String>,
    subtitles: Vec<String>,
    x_label: String,
    x_range: Option<(f64, f64)>,
    panels: Vec<Panel>,
    legend_position: LegendPosition,
    x_markers: Vec<XMark>,
    x_bands: Vec<XMark>,
    decimate_px: f64,
}

impl Default for Chart {
    fn default() -> Self {
        Self::new()
    }
}

struct PanelLayout {
    rect: Rect,
    y0: f64,
    y1: f64,
    yticks: Vec<(f64, String)>,
    entries: Vec<LegendEntry>,
    legend: Option<(legend::Block, f64, f64)>,
}

struct Layout {
    width: f64,
    height: f64,
    left: f64,
    plot_w: f64,
    x0: f64,
    x1: f64,
    xticks: Vec<(f64, String)>,
    header: Vec<(f64, String, TextStyle)>,
    panels: Vec<PanelLayout>,
    /// Labels of x markers and x bands in the first panel: rectangle and text.
    mark_labels: Vec<(Rect, String)>,
}

impl Layout {
    fn px_x(&self, x: f64) -> f64 {
        self.left + (x - self.x0) / (self.x1 - self.x0) * self.plot_w
    }
}

fn px_y(p: &PanelLayout, y: f64) -> f64 {
    p.rect.bottom() - (y - p.y0) / (p.y1 - p.y0) * p.rect.h
}

impl Chart {
    /// An empty chart, 1400 px wide, with 190 px high panels.
    pub fn new() -> Self {
        Chart {
            width: 1400.0,
            panel_height: 190.0,
            title: None,
            subtitles: Vec::new(),
            x_label: String::new(),
            x_range: None,
            panels: Vec::new(),
            legend_position: LegendPosition::Auto,
            x_markers: Vec::new(),
            x_bands: Vec::new(),
            decimate_px: 0.3,
        }
    }

    /// Sets the figure width in pixels.
    pub fn set_width(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.width = px;
        }
        self
    }

    /// Sets the default plot height of each panel in pixels.
    pub fn set_panel_height(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.panel_height = px;
        }
        self
    }

    /// Sets the title.
    pub fn set_title(&mut self, title: &str) -> &mut Self {
        self.title = Some(title.to_string());
        self
    }

    /// Adds a subtitle line under the title.
    pub fn add_subtitle(&mut self, line: &str) -> &mut Self {
        self.subtitles.push(line.to_string());
        self
    }

    /// Sets the x-axis label, shown under the bottom panel (include the unit).
    pub fn set_x_label(&mut self, label: &str) -> &mut Self {
        self.x_label = label.to_string();
        self
    }

    /// Fixes the x range instead of fitting it to the data.
    pub fn set_x_range(&mut self, min: f64, max: f64) -> &mut Self {
        self.x_range = Some((min, max));
        self
    }

    /// Sets where each panel's legend goes (default [`LegendPosition::Auto`]).
    pub fn set_legend_position(&mut self, position: LegendPosition) -> &mut Self {
        self.legend_position = position;
        self
    }

    /// Drops series vertices closer than `px` pixels to the previous kept
    /// vertex, and keeps only the first, lowest, highest and last vertex per
    /// pixel column of series whose x never decreases (default 0.3; 0 keeps
    /// every vertex).
    pub fn set_decimation(&mut self, px: f64) -> &mut Self {
        self.decimate_px = if px.is_finite() { px.max(0.0) } else { 0.0 };
        self
    }

    /// Adds a panel below the existing ones, headed by `y_label` (include the
    /// unit, e.g. `"articulation angle β [deg]"`), and returns it for filling.
    pub fn add_panel(&mut self, y_label: &str) -> &mut Panel {
        self.panels.push(Panel::new(y_label));
        let n = self.panels.len();
        &mut self.panels[n - 1]
    }

    /// The `i`-th panel, if any.
    pub fn panel_mut(&mut self, i: usize) -> Option<&mut Panel> {
        self.panels.get_mut(i)
    }

    /// The number of panels.
    pub fn panel_count(&self) -> usize {
        self.panels.len()
    }

    /// Adds a vertical marker line across all panels at `x`, labelled at the
    /// top of the first panel.
    pub fn add_x_marker(&mut self, x: f64, label: &str, style: Style) -> &mut Self {
        self.x_markers.push(XMark {
            lo: x,
            hi: x,
            label: label.to_string(),
            style,
        });
        self
    }

    /// Shades the x interval `[x0, x1]` across all panels (with the fill of
    /// `style`), labelled at the top of the first panel.
    pub fn add_x_band(&mut self, x0: f64, x1: f64, label: &str, style: Style) -> &mut Self {
        self.x_bands.push(XMark {
            lo: x0.min(x1),
            hi: x0.max(x1),
            label: label.to_string(),
            style,
        });
        self
    }

    /// Writes the chart to a file.
    pub fn save<Q: AsRef<Path>>(&self, path: Q) -> io::Result<()> {
        std::fs::write(path, self.to_svg())
    }

    fn x_bounds(&self) -> (f64, f64) {
        if let Some((a, b)) = self.x_range {
            if a.is_finite() && b.is_finite() && a != b {
                return (a.min(b), a.max(b));
            }
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut add = |v: f64| {
            if v.is_finite() && v.abs() < geom::MAX_COORD {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        for p in &self.panels {
            for s in &p.series {
                for q in &s.pts {
                    if q.1.is_finite() {
                        add(q.0);
                    }
                }
            }
        }
        for m in self.x_markers.iter().chain(&self.x_bands) {
            add(m.lo);
            add(m.hi);
        }
        if lo > hi {
            return (0.0, 1.0);
        }
        ticks::widen(lo, hi)
    }

    fn layout(&self) -> Layout {
        let width = self.width.max(300.0);
        let (x0, x1) = self.x_bounds();

        let mut header = Vec::new();
        let mut y = PAD;
        if let Some(title) = &self.title {
            header.push((
                y + 20.0,
                title.clone(),
                TextStyle::new(21.0)
                    .bold()
                    .with_color(Color::rgb(17, 17, 17)),
            ));
            y += 29.0;
        }
        for s in &self.subtitles {
            header.push((
                y + 15.0,
                s.clone(),
                TextStyle::new(14.0).with_color(Color::rgb(85, 85, 85)),
            ));
            y += 20.0;
        }
        let top = if y > PAD { y + 6.0 } else { PAD - 6.0 };

        // Y ranges and tick labels decide the left margin.
        let mut yspecs = Vec::new();
        let mut left: f64 = 50.0;
        for p in &self.panels {
            let (y0, y1) = p.y_bounds();
            let h = p.height.unwrap_or(self.panel_height).max(40.0);
            let target = ((h / 42.0).round() as usize).clamp(2, 10);
            let yt = axis_ticks(y0, y1, target);
            let w = yt
                .iter()
                .map(|(_, l)| text_width(l, TICK_FONT, false))
                .fold(0.0, f64::max);
            left = left.max(w + 20.0);
            yspecs.push((y0, y1, h, yt));
        }

        let columns: Vec<(Vec<LegendEntry>, legend::Block)> = self
            .panels
            .iter()
            .map(|p| {
                let e = p.legend_entries();
                let b = legend::column(&e);
                (e, b)
            })
            .collect();

        let mut outside = self.legend_position == LegendPosition::OutsideRight;
        loop {
            let right = if outside {
                let w = columns
                    .iter()
                    .filter(|(e, _)| !e.is_empty())
                    .map(|(_, b)| b.w)
                    .fold(0.0, f64::max);
                w + 2.0 * PAD
            } else {
                PAD + 8.0
            };
            let plot_w = (width - left - right).max(60.0);
            let xtarget = ((plot_w / 110.0).round() as usize).clamp(2, 20);
            let xticks = axis_ticks(x0, x1, xtarget);
            let mut lay = Layout {
                width,
                height: 0.0,
                left,
                plot_w,
                x0,
                x1,
                xticks,
                header: header.clone(),
                panels: Vec::new(),
                mark_labels: Vec::new(),
            };
            let mut cursor = top;
            let mut needs_outside = false;
            for (i, p) in self.panels.iter().enumerate() {
                let (y0, y1, h, yt) = &yspecs[i];
                let rect = Rect::new(left, cursor + HEADING_ROW, plot_w, *h);
                cursor = rect.bottom() + PANEL_GAP;
                let mut pl = PanelLayout {
                    rect,
                    y0: *y0,
                    y1: *y1,
                    yticks: yt.clone(),
                    entries: columns[i].0.clone(),
                    legend: None,
                };
                if i == 0 {
                    lay.mark_labels = self.place_mark_labels(&lay, &pl, p);
                }
                if !pl.entries.is_empty() {
                    let (placement, overflow) =
                        self.place_legend(&lay, &pl, p, &columns[i].1, i == 0, outside);
                    pl.legend = placement;
                    needs_outside |= overflow;
                }
                lay.panels.push(pl);
            }
            if needs_outside && !outside {
                outside = true;
                continue;
            }
            let bottom = if self.panels.is_empty() {
                cursor
            } else {
                cursor - PANEL_GAP + 24.0 + if self.x_label.is_empty() { 6.0 } else { 26.0 }
            };
            lay.height = (bottom + PAD).ceil();
            return lay;
        }
    }

    /// Chooses a legend placement for one panel; the flag says "only outside
    /// would do".
    fn place_legend(
        &self,
        lay: &Layout,
        pl: &PanelLayout,
        panel: &Panel,
        column: &legend::Block,
        first: bool,
        outside: bool,
    ) -> (Option<(legend::Block, f64, f64)>, bool) {
        let r = pl.rect;
        let heading_w = text_width(&panel.y_label, HEADING, true);
        let row = legend::rows(&pl.entries, f64::INFINITY);
        let above_fits = row.w <= r.w - heading_w - 48.0;
        let above = || {
            (
                Some((row.clone(), r.right() - row.w, r.y - HEADING_ROW + 2.0)),
                false,
            )
        };
        let beside = || (Some((column.clone(), r.right() + PAD, r.y)), !outside);
        let corner_fits = column.w + 2.0 * INSET <= r.w && column.h + 2.0 * INSET <= r.h;
        let corner = |c: LegendPosition| {
            let q = c.corner_rect(r, column.w, column.h, INSET);
            (Some((column.clone(), q.x, q.y)), false)
        };
        match self.legend_position {
            LegendPosition::Hidden => (None, false),
            LegendPosition::Above => {
                let rows = legend::rows(&pl.entries, (r.w - heading_w - 30.0).max(100.0));
                (
                    Some((rows.clone(), r.right() - rows.w, r.y - HEADING_ROW + 2.0)),
                    false,
                )
            }
            LegendPosition::OutsideRight => beside(),
            c if c.is_corner() => corner(c),
            _ => {
                if above_fits {
                    return above();
                }
                if corner_fits {
                    let occ = self.panel_occupancy(lay, pl, panel, first);
                    for c in [
                        LegendPosition::TopRight,
                        LegendPosition::TopLeft,
                        LegendPosition::BottomRight,
                        LegendPosition::BottomLeft,
                    ] {
                        let q = c.corner_rect(r, column.w, column.h, INSET);
                        if occ.count(q.expand(3.0)) == 0 {
                            return corner(c);
                        }
                    }
                }
                beside()
            }
        }
    }

    fn panel_occupancy(
        &self,
        lay: &Layout,
        pl: &PanelLayout,
        panel: &Panel,
        first: bool,
    ) -> Occupancy {
        let mut occ = Occupancy::new(pl.rect, 5.0);
        for s in &panel.series {
            let hw = 0.5 * s.style.width_px() + 1.0;
            for run in s.pts.split(|p| !(geom::valid(*p))) {
                let px: Vec<P> = run.iter().map(|p| (lay.px_x(p.0), px_y(pl, p.1))).collect();
                for w in px.windows(2) {
                    occ.mark_segment(w[0], w[1], hw);
                }
            }
        }
        for r in &panel.ref_lines {
            if r.value.is_finite() {
                let y = px_y(pl, r.value);
                occ.mark_segment((pl.rect.x, y), (pl.rect.right(), y), 2.0);
                if !r.label.is_empty() {
                    occ.mark_rect(ref_label_rect(pl, y, &r.label));
                }
            }
        }
        if first {
            for (q, _) in &lay.mark_labels {
                occ.mark_rect(*q);
            }
        }
        occ
    }

    /// Places the labels of x markers and bands in the first panel, at the
    /// highest position where they cover neither data nor reference lines.
    fn place_mark_labels(
        &self,
        lay: &Layout,
        pl: &PanelLayout,
        panel: &Panel,
    ) -> Vec<(Rect, String)> {
        let mut occ = self.panel_occupancy(lay, pl, panel, false);
        let r = pl.rect;
        let mut out = Vec::new();
        for m in self.x_markers.iter().chain(&self.x_bands) {
            if m.label.is_empty() || !m.lo.is_finite() {
                continue;
            }
            let x = lay.px_x(m.lo);
            if x < r.x - 0.5 || x > r.right() + 0.5 {
                continue;
            }
            let w = text_width(&m.label, 12.0, false) + 6.0;
            let h = 17.0;
            let fits = |y: f64| Rect::new(x + 2.0, y, w, h);
            let mut y = r.y + 3.0;
            let mut chosen = None;
            while y + h <= r.bottom() - 2.0 {
                if occ.count(fits(y)) == 0 {
                    chosen = Some(y);
                    break;
                }
                y += 4.0;
            }
            // A label that cannot be placed without covering another is left out.
            let Some(y) = chosen else {
                continue;
            };
            let q = fits(y);
            occ.mark_rect(q);
            out.push((q, m.label.clone()));
        }
        out
    }

    /// The chart as an SVG document.
    pub fn to_svg(&self) -> String {
        let lay = self.layout();
        let mut svg = Svg::begin(lay.width, lay.height, self.title.as_deref());
        for (i, pl) in lay.panels.iter().enumerate() {
            self.draw_panel(&mut svg, &lay, i, pl, &self.panels[i]);
        }
        if let Some(last) = lay.panels.last() {
            svg.group("x-axis", None);
            let ts = TextStyle::new(TICK_FONT)
                .with_color(palette::DARK_GREY)
                .with_anchor(Anchor::Middle)
                .with_valign(VAlign::Top);
            let tick = Style::line(palette::GREY, 1.0);
            for (x, label) in &lay.xticks {
                let px = lay.px_x(*x);
                svg.line(
                    (px, last.rect.bottom()),
                    (px, last.rect.bottom() + 4.0),
                    &tick,
                );
                svg.text((px, last.rect.bottom() + 7.0), label, &ts);
            }
            if !self.x_label.is_empty() {
                svg.text(
                    (lay.left + 0.5 * lay.plot_w, last.rect.bottom() + 44.0),
                    &self.x_label,
                    &TextStyle::new(14.0)
                        .with_color(Color::rgb(34, 34, 34))
                        .with_anchor(Anchor::Middle),
                );
            }
            svg.end_group();
        }
        if !lay.header.is_empty() {
            svg.group("title", None);
            for (y, text, ts) in &lay.header {
                svg.text((lay.left, *y), text, ts);
            }
            svg.end_group();
        }
        svg.finish()
    }

    fn draw_panel(&self, svg: &mut Svg, lay: &Layout, i: usize, pl: &PanelLayout, panel: &Panel) {
        let r = pl.rect;
        let clip_id = svg.clip_rect(r);
        svg.group("panel", None);

        // Background layers: x bands, y bands, grid.
        svg.group("background", Some(&clip_id));
        for b in &self.x_bands {
            if b.lo.is_finite() && b.hi.is_finite() {
                let (a, c) = (
                    lay.px_x(b.lo).max(r.x - 5.0),
                    lay.px_x(b.hi).min(r.right() + 5.0),
                );
                if c > a {
                    svg.rect(Rect::new(a, r.y, c - a, r.h), &b.style, 0.0);
                }
            }
        }
        for b in &panel.bands {
            let lo = if b.lo.is_finite() {
                b.lo
            } else {
                pl.y0 - (pl.y1 - pl.y0)
            };
            let hi = if b.hi.is_finite() {
                b.hi
            } else {
                pl.y1 + (pl.y1 - pl.y0)
            };
            let (top, bot) = (
                px_y(pl, hi).max(r.y - 5.0),
                px_y(pl, lo).min(r.bottom() + 5.0),
            );
            if bot > top {
                svg.rect(
                    Rect::new(r.x - 1.0, top, r.w + 2.0, bot - top),
                    &b.style,
                    0.0,
                );
            }
        }
        let grid = Style::line(palette::PALE_GREY, 1.0);
        for (x, _) in &lay.xticks {
            let px = lay.px_x(*x);
            svg.line((px, r.y), (px, r.bottom()), &grid);
        }
        for (y, _) in &pl.yticks {
            let py = px_y(pl, *y);
            let s = if *y == 0.0 {
                Style::line(palette::LIGHT_GREY, 1.2)
            } else {
                grid.clone()
            };
            svg.line((r.x, py), (r.right(), py), &s);
        }
        svg.end_group();

        // Data.
        svg.group("data", Some(&clip_id));
        for m in &self.x_markers {
            if m.lo.is_finite() {
                let px = lay.px_x(m.lo);
                svg.line((px, r.y), (px, r.bottom()), &m.style);
            }
        }
        for rl in &panel.ref_lines {
            if rl.value.is_finite() {
                let py = px_y(pl, rl.value);
                svg.line((r.x, py), (r.right(), py), &rl.style);
            }
        }
        let clip = r.expand(20.0);
        for s in &panel.series {
            let mut d = PathData::default();
            for run in s.pts.split(|p| !geom::valid(*p)) {
                if run.len() < 2 {
                    continue;
                }
                let px: Vec<P> = run.iter().map(|p| (lay.px_x(p.0), px_y(pl, p.1))).collect();
                for piece in geom::clip_polyline(&px, &clip) {
                    let piece = if self.decimate_px > 0.0 {
                        geom::reduce_columns(&piece)
                    } else {
                        piece
                    };
                    d.polyline(&geom::decimate(&piece, self.decimate_px));
                }
            }
            svg.path(&d, &s.style, false, false);
        }
        svg.end_group();

        // Frame, y tick labels, labels of reference lines and x markers.
        svg.rect(r, &Style::line(palette::LIGHT_GREY, 1.0), 0.0);
        let has_data = panel
            .series
            .iter()
            .any(|s| s.pts.iter().any(|p| geom::valid(*p)));
        if !has_data {
            svg.text(
                (r.x + 0.5 * r.w, r.y + 0.5 * r.h),
                "no data",
                &TextStyle::new(14.0).with_color(palette::GREY).centered(),
            );
        }
        let ts = TextStyle::new(TICK_FONT)
            .with_color(palette::DARK_GREY)
            .with_anchor(Anchor::End)
            .with_valign(VAlign::Middle);
        let tick = Style::line(palette::GREY, 1.0);
        for (y, label) in &pl.yticks {
            let py = px_y(pl, *y);
            svg.line((r.x - 4.0, py), (r.x, py), &tick);
            svg.text((r.x - 7.0, py), label, &ts);
        }
        for rl in &panel.ref_lines {
            if rl.value.is_finite() && !rl.label.is_empty() {
                let py = px_y(pl, rl.value);
                if py >= r.y - 0.5 && py <= r.bottom() + 0.5 {
                    let q = ref_label_rect(pl, py, &rl.label);
                    let colour = rl.style.stroke.unwrap_or(palette::DARK_GREY);
                    svg.text(
                        (q.right() - 2.0, q.bottom() - 4.0),
                        &rl.label,
                        &TextStyle::new(12.0)
                            .with_color(colour)
                            .with_anchor(Anchor::End)
                            .with_halo(true),
                    );
                }
            }
        }
        if i == 0 {
            for (q, label) in &lay.mark_labels {
                svg.text(
                    (q.x + 3.0, q.y + 3.0),
                    label,
                    &TextStyle::new(12.0)
                        .with_color(palette::DARK_GREY)
                        .with_valign(VAlign::Top)
                        .with_halo(true),
                );
            }
        }
        svg.text(
            (r.x, r.y - 9.0),
            &panel.y_label,
            &TextStyle::new(HEADING)
                .bold()
                .with_color(Color::rgb(34, 34, 34)),
        );
        if let Some((block, x, y)) = &pl.legend {
            legend::draw(svg, &pl.entries, block, *x, *y);
        }
        svg.end_group();
    }
}

/// Where a reference line's label goes: at the right end, above the line,
/// or below it when the line is near the top of the panel.
fn ref_label_rect(pl: &PanelLayout, py: f64, label: &str) -> Rect {
    let w = text_width(label, 12.0, false) + 4.0;
    let h = 16.0;
    let x = pl.rect.right() - 6.0 - w;
    if py - h - 2.0 < pl.rect.y {
        Rect::new(x, py + 2.0, w, h)
    } else {
        Rect::new(x, py - h - 1.0, w, h)
    }
}

/// Ticks inside `[lo, hi]` with their labels.
fn axis_ticks(lo: f64, hi: f64, target: usize) -> Vec<(f64, String)> {
    let Some((step, _, _)) = ticks::ticks_step(lo, hi, target) else {
        return Vec::new();
    };
    let s: Step = step;
    let span = hi - lo;
    s.multiples_within(lo - span * 1e-9, hi + span * 1e-9)
        .into_iter()
        .map(|v| (v, format_tick(v, s.value())))
        .collect()
}
