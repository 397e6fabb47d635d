//! Top-down maps in world coordinates (metres, x right, y up).

use std::io;
use std::path::Path;

use crate::color::{palette, Color};
use crate::geom::{self, valid, Occupancy, Rect, P};
use crate::legend::{self, LegendEntry, LegendPosition};
use crate::style::{Anchor, Style, TextStyle, VAlign};
use crate::svg::{text_width, PathData, Svg};
use crate::ticks::{format_tick, Step};

const PAD: f64 = 16.0;
/// How far outside the plot (px) geometry is kept before clipping.
const CLIP_SLACK: f64 = 60.0;
const INSET: f64 = 10.0;
const GRID_LABEL: f64 = 12.0;

#[derive(Clone, Debug)]
enum Layer {
    Polyline {
        pts: Vec<P>,
        style: Style,
    },
    Polygon {
        rings: Vec<Vec<P>>,
        style: Style,
    },
    Circle {
        c: P,
        r: f64,
        style: Style,
    },
    Text {
        pos: P,
        text: String,
        style: TextStyle,
    },
    Arrow {
        from: P,
        to: P,
        style: Style,
    },
}

/// The mapping from world coordinates (metres, y up) to figure pixels (y
/// down) chosen by a [`MapFigure`]: equal scale on both axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapTransform {
    scale: f64,
    plot: Rect,
    x_min: f64,
    y_max: f64,
    width: f64,
    height: f64,
}

impl MapTransform {
    /// World point to pixel point.
    pub fn to_px(&self, p: (f64, f64)) -> (f64, f64) {
        (
            self.plot.x + (p.0 - self.x_min) * self.scale,
            self.plot.y + (self.y_max - p.1) * self.scale,
        )
    }

    /// Pixel point to world point.
    pub fn to_world(&self, q: (f64, f64)) -> (f64, f64) {
        (
            self.x_min + (q.0 - self.plot.x) / self.scale,
            self.y_max - (q.1 - self.plot.y) / self.scale,
        )
    }

    /// Pixels per metre, the same along x and y.
    pub fn px_per_metre(&self) -> f64 {
        self.scale
    }

    /// The plot area in pixels: `(x, y, width, height)`, y down.
    pub fn plot_area(&self) -> (f64, f64, f64, f64) {
        (self.plot.x, self.plot.y, self.plot.w, self.plot.h)
    }

    /// The world rectangle shown in the plot area: `(x_min, y_min, x_max, y_max)`.
    pub fn visible_world(&self) -> (f64, f64, f64, f64) {
        (
            self.x_min,
            self.y_max - self.plot.h / self.scale,
            self.x_min + self.plot.w / self.scale,
            self.y_max,
        )
    }

    /// The whole figure's size in pixels: `(width, height)`.
    pub fn size(&self) -> (f64, f64) {
        (self.width, self.height)
    }
}

/// A top-down map figure: layers of world-coordinate geometry drawn in
/// insertion order, auto-fitted with equal aspect, with optional legend,
/// scale bar, grid, title and subtitles.
///
/// ```
/// use tractrix_svgplot::{palette, MapFigure, Style};
/// let mut map = MapFigure::new();
/// map.set_title("Road")
///     .polyline(&[(0.0, 0.0), (40.0, 0.0)], Style::line(palette::DARK_GREY, 2.0))
///     .legend_line("Road edge", Style::line(palette::DARK_GREY, 2.0));
/// let svg = map.to_svg();
/// assert!(svg.starts_with("<?xml"));
/// ```
#[derive(Clone, Debug)]
pub struct MapFigure {
    width: f64,
    max_height: f64,
    min_plot_height: f64,
    margin: f64,
    title: Option<String>,
    subtitles: Vec<String>,
    layers: Vec<Layer>,
    legend: Vec<LegendEntry>,
    legend_position: LegendPosition,
    scale_bar: bool,
    grid: bool,
    view: Option<(f64, f64, f64, f64)>,
    decimate_px: f64,
}

impl Default for MapFigure {
    fn default() -> Self {
        Self::new()
    }
}

struct GridSpec {
    xs: Vec<(f64, String)>,
    ys: Vec<(f64, String)>,
    y_label_w: f64,
}

struct ScaleBar {
    rect: Rect,
    len_px: f64,
    label: String,
}

struct Layout {
    t: MapTransform,
    header: Vec<(f64, String, TextStyle)>,
    legend: Option<(legend::Block, f64, f64)>,
    grid: Option<GridSpec>,
    scale_bar: Option<ScaleBar>,
}

impl MapFigure {
    /// An empty map, 1400 px wide, at most 1000 px high, with a scale bar and
    /// an automatically placed legend.
    pub fn new() -> Self {
        MapFigure {
            width: 1400.0,
            max_height: 1000.0,
            min_plot_height: 160.0,
            margin: 0.04,
            title: None,
            subtitles: Vec::new(),
            layers: Vec::new(),
            legend: Vec::new(),
            legend_position: LegendPosition::Auto,
            scale_bar: true,
            grid: false,
            view: None,
            decimate_px: 0.3,
        }
    }

    /// Sets the figure width in pixels (default 1400).
    pub fn set_width(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.width = px;
        }
        self
    }

    /// Sets the maximum figure height in pixels (default 1000). Elongated
    /// content keeps equal aspect: the view is widened instead.
    pub fn set_max_height(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.max_height = px;
        }
        self
    }

    /// Sets the empty margin around the content as a fraction of its larger
    /// extent (default 0.04).
    pub fn set_margin(&mut self, fraction: f64) -> &mut Self {
        if fraction.is_finite() && fraction >= 0.0 {
            self.margin = fraction;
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

    /// Turns the light metre grid with border labels on or off (default off).
    pub fn set_grid(&mut self, on: bool) -> &mut Self {
        self.grid = on;
        self
    }

    /// Turns the scale bar on or off (default on).
    pub fn set_scale_bar(&mut self, on: bool) -> &mut Self {
        self.scale_bar = on;
        self
    }

    /// Sets where the legend goes (default [`LegendPosition::Auto`]).
    pub fn set_legend_position(&mut self, position: LegendPosition) -> &mut Self {
        self.legend_position = position;
        self
    }

    /// Shows this world rectangle instead of fitting the content (it is still
    /// widened to the plot's aspect ratio). Content outside is clipped.
    pub fn set_view(&mut self, x_min: f64, y_min: f64, x_max: f64, y_max: f64) -> &mut Self {
        self.view = Some((x_min, y_min, x_max, y_max));
        self
    }

    /// Drops polyline and polygon vertices closer than `px` pixels to the
    /// previous kept vertex (default 0.3; 0 keeps every vertex).
    pub fn set_decimation(&mut self, px: f64) -> &mut Self {
        self.decimate_px = if px.is_finite() { px.max(0.0) } else { 0.0 };
        self
    }

    /// Adds an open polyline (the style's fill is ignored). Non-finite points
    /// break the line.
    pub fn polyline(&mut self, points: &[(f64, f64)], style: Style) -> &mut Self {
        self.layers.push(Layer::Polyline {
            pts: points.to_vec(),
            style,
        });
        self
    }

    /// Adds a closed polygon. Non-finite points are skipped.
    pub fn polygon(&mut self, points: &[(f64, f64)], style: Style) -> &mut Self {
        self.layers.push(Layer::Polygon {
            rings: vec![points.to_vec()],
            style,
        });
        self
    }

    /// Adds a polygon with holes (filled with the even-odd rule).
    pub fn polygon_with_holes<H: AsRef<[(f64, f64)]>>(
        &mut self,
        outer: &[(f64, f64)],
        holes: &[H],
        style: Style,
    ) -> &mut Self {
        let mut rings = vec![outer.to_vec()];
        rings.extend(holes.iter().map(|h| h.as_ref().to_vec()));
        self.layers.push(Layer::Polygon { rings, style });
        self
    }

    /// Adds a circle of radius `r` metres.
    pub fn circle(&mut self, centre: (f64, f64), r: f64, style: Style) -> &mut Self {
        self.layers.push(Layer::Circle {
            c: centre,
            r,
            style,
        });
        self
    }

    /// Adds a text label at a world position.
    pub fn text(&mut self, pos: (f64, f64), text: &str, style: TextStyle) -> &mut Self {
        self.layers.push(Layer::Text {
            pos,
            text: text.to_string(),
            style,
        });
        self
    }

    /// Adds an arrow from `from` to `to`; the head is filled with the stroke colour.
    pub fn arrow(&mut self, from: (f64, f64), to: (f64, f64), style: Style) -> &mut Self {
        self.layers.push(Layer::Arrow { from, to, style });
        self
    }

    /// Adds a legend entry.
    pub fn add_legend_entry(&mut self, entry: LegendEntry) -> &mut Self {
        self.legend.push(entry);
        self
    }

    /// Adds a legend entry with a line sample.
    pub fn legend_line(&mut self, label: &str, style: Style) -> &mut Self {
        self.add_legend_entry(LegendEntry::line(label, style))
    }

    /// Adds a legend entry with a filled patch sample.
    pub fn legend_patch(&mut self, label: &str, style: Style) -> &mut Self {
        self.add_legend_entry(LegendEntry::patch(label, style))
    }

    /// Adds a legend entry with a circle marker sample.
    pub fn legend_marker(&mut self, label: &str, style: Style) -> &mut Self {
        self.add_legend_entry(LegendEntry::marker(label, style))
    }

    /// The world-to-pixel transform the figure will use.
    pub fn transform(&self) -> MapTransform {
        self.layout().t
    }

    /// Writes the figure to a file.
    pub fn save<Q: AsRef<Path>>(&self, path: Q) -> io::Result<()> {
        std::fs::write(path, self.to_svg())
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let lay = self.layout();
        let t = &lay.t;
        let mut svg = Svg::begin(t.width, t.height, self.title.as_deref());
        let clip_id = svg.clip_rect(t.plot);

        if let Some(g) = &lay.grid {
            svg.group("grid", Some(&clip_id));
            let s = Style::line(palette::PALE_GREY, 1.0);
            for (x, _) in &g.xs {
                let px = t.to_px((*x, 0.0)).0;
                svg.line((px, t.plot.y), (px, t.plot.bottom()), &s);
            }
            for (y, _) in &g.ys {
                let py = t.to_px((0.0, *y)).1;
                svg.line((t.plot.x, py), (t.plot.right(), py), &s);
            }
            svg.end_group();
        }

        svg.group("layers", Some(&clip_id));
        for layer in &self.layers {
            self.draw_layer(&mut svg, t, layer);
        }
        svg.end_group();

        svg.rect(t.plot, &Style::line(palette::LIGHT_GREY, 1.0), 0.0);

        if let Some(g) = &lay.grid {
            svg.group("grid-labels", None);
            let ts = TextStyle::new(GRID_LABEL).with_color(palette::DARK_GREY);
            for (x, label) in &g.xs {
                let px = t.to_px((*x, 0.0)).0;
                svg.text(
                    (px, t.plot.bottom() + 6.0),
                    label,
                    &ts.clone()
                        .with_anchor(Anchor::Middle)
                        .with_valign(VAlign::Top),
                );
            }
            for (y, label) in &g.ys {
                let py = t.to_px((0.0, *y)).1;
                svg.text(
                    (t.plot.x - 6.0, py),
                    label,
                    &ts.clone()
                        .with_anchor(Anchor::End)
                        .with_valign(VAlign::Middle),
                );
            }
            let cap = TextStyle::new(13.0).with_color(palette::DARK_GREY);
            svg.text(
                (t.plot.x + 0.5 * t.plot.w, t.plot.bottom() + 38.0),
                "x [m]",
                &cap.clone().with_anchor(Anchor::Middle),
            );
            svg.text(
                (t.plot.x - g.y_label_w - 16.0, t.plot.y + 0.5 * t.plot.h),
                "y [m]",
                &cap.with_anchor(Anchor::Middle).with_rotation(90.0),
            );
            svg.end_group();
        }

        if let Some(sb) = &lay.scale_bar {
            draw_scale_bar(&mut svg, sb);
        }
        if let Some((block, x, y)) = &lay.legend {
            legend::draw(&mut svg, &self.legend, block, *x, *y);
        }
        if !lay.header.is_empty() {
            svg.group("title", None);
            for (y, text, ts) in &lay.header {
                svg.text((t.plot.x, *y), text, ts);
            }
            svg.end_group();
        }
        svg.finish()
    }

    fn content_bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let mut b: Option<(f64, f64, f64, f64)> = None;
        let mut add = |p: P| {
            if valid(p) {
                b = Some(match b {
                    None => (p.0, p.1, p.0, p.1),
                    Some((x0, y0, x1, y1)) => (x0.min(p.0), y0.min(p.1), x1.max(p.0), y1.max(p.1)),
                });
            }
        };
        for layer in &self.layers {
            match layer {
                Layer::Polyline { pts, .. } => pts.iter().for_each(|p| add(*p)),
                Layer::Polygon { rings, .. } => rings.iter().flatten().for_each(|p| add(*p)),
                Layer::Circle { c, r, .. } => {
                    let r = if r.is_finite() && *r > 0.0 { *r } else { 0.0 };
                    add((c.0 - r, c.1 - r));
                    add((c.0 + r, c.1 + r));
                }
                Layer::Text { pos, .. } => add(*pos),
                Layer::Arrow { from, to, .. } => {
                    add(*from);
                    add(*to);
                }
            }
        }
        b
    }

    /// The world rectangle to fit: content or view, widened if degenerate,
    /// plus the margin. Always has positive, finite extents.
    fn world_bounds(&self) -> (f64, f64, f64, f64) {
        let view = self
            .view
            .filter(|v| valid((v.0, v.1)) && valid((v.2, v.3)) && v.2 > v.0 && v.3 > v.1);
        let (x0, y0, x1, y1) = view
            .or_else(|| self.content_bounds())
            .unwrap_or((-1.0, -1.0, 1.0, 1.0));
        let mag = x0.abs().max(x1.abs()).max(y0.abs()).max(y1.abs());
        let eps = (mag * 1e-9).max(1e-200);
        let (wx, wy) = (x1 - x0, y1 - y0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        if wx.max(wy) <= eps {
            return (cx - 1.0, cy - 1.0, cx + 1.0, cy + 1.0);
        }
        let (wx, wy) = (wx.max(eps), wy.max(eps));
        let m = if view.is_some() {
            0.0
        } else {
            self.margin * wx.max(wy)
        };
        (
            cx - 0.5 * wx - m,
            cy - 0.5 * wy - m,
            cx + 0.5 * wx + m,
            cy + 0.5 * wy + m,
        )
    }

    fn fit(&self, world: (f64, f64, f64, f64), margins: [f64; 4], min_plot_h: f64) -> MapTransform {
        let [top, right, bottom, left] = margins;
        let width = self.width.max(200.0);
        let plot_w = (width - left - right).max(60.0);
        let max_plot_h = (self.max_height - top - bottom).max(60.0);
        let min_plot_h = min_plot_h.min(max_plot_h);
        let (wx, wy) = (world.2 - world.0, world.3 - world.1);
        let scale = (plot_w / wx).min(max_plot_h / wy);
        let plot_h = (wy * scale).clamp(min_plot_h, max_plot_h);
        let (cx, cy) = (0.5 * (world.0 + world.2), 0.5 * (world.1 + world.3));
        MapTransform {
            scale,
            plot: Rect::new(left, top, plot_w, plot_h),
            x_min: cx - 0.5 * plot_w / scale,
            y_max: cy + 0.5 * plot_h / scale,
            width,
            height: (top + plot_h + bottom).ceil(),
        }
    }

    fn layout(&self) -> Layout {
        let world = self.world_bounds();
        let position = if self.legend.is_empty() {
            LegendPosition::Hidden
        } else {
            self.legend_position
        };
        let column = legend::column(&self.legend);

        // Header: title, subtitles, and a legend placed above the plot.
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
        let grid_left = 70.0;
        let mut left = if self.grid { grid_left } else { PAD };
        let above = if position == LegendPosition::Above {
            let max_w = self.width.max(200.0) - left - PAD;
            let b = legend::rows(&self.legend, max_w);
            let ly = y + 4.0;
            y += b.h + 6.0;
            Some((b, ly))
        } else {
            None
        };
        let top = if y > PAD { y + 10.0 } else { PAD };
        let bottom = if self.grid { 52.0 } else { PAD };

        let mut outside = position == LegendPosition::OutsideRight;
        let mut attempt = 0;
        loop {
            attempt += 1;
            let right = if outside { column.w + 2.0 * PAD } else { PAD };
            let min_h = if outside {
                self.min_plot_height.max(column.h)
            } else {
                self.min_plot_height
            };
            let mut t = self.fit(world, [top, right, bottom, left], min_h);
            let mut grid = None;
            if self.grid {
                let g = grid_spec(&t);
                let need = g.y_label_w + 34.0;
                if need > left + 0.5 {
                    left = need;
                    t = self.fit(world, [top, right, bottom, left], min_h);
                    grid = Some(grid_spec(&t));
                } else {
                    grid = Some(g);
                }
            }

            let mut occ = Occupancy::new(t.plot, 6.0);
            self.mark_occupancy(&mut occ, &t);
            let mut legend_place = None;
            let mut legend_rect = None;
            if let Some((b, ly)) = &above {
                legend_place = Some((b.clone(), t.plot.x, *ly));
            } else if outside {
                let r = Rect::new(t.plot.right() + PAD, t.plot.y, column.w, column.h);
                legend_place = Some((column.clone(), r.x, r.y));
            } else if position.is_corner() {
                let r = position.corner_rect(t.plot, column.w, column.h, INSET);
                legend_rect = Some(r);
                legend_place = Some((column.clone(), r.x, r.y));
            } else if position == LegendPosition::Auto {
                let fits = column.w + 2.0 * INSET <= t.plot.w && column.h + 2.0 * INSET <= t.plot.h;
                let free = LegendPosition::CORNERS
                    .iter()
                    .map(|c| c.corner_rect(t.plot, column.w, column.h, INSET))
                    .find(|r| fits && occ.count(r.expand(4.0)) == 0);
                match free {
                    Some(r) => {
                        legend_rect = Some(r);
                        legend_place = Some((column.clone(), r.x, r.y));
                    }
                    None if attempt == 1 => {
                        outside = true;
                        continue;
                    }
                    None => {}
                }
            }
            if let Some(r) = legend_rect {
                occ.mark_rect(r);
            }
            let scale_bar = if self.scale_bar {
                Some(scale_bar_spec(&t, &occ))
            } else {
                None
            };
            return Layout {
                t,
                header,
                legend: legend_place,
                grid,
                scale_bar,
            };
        }
    }

    fn mark_occupancy(&self, occ: &mut Occupancy, t: &MapTransform) {
        for layer in &self.layers {
            match layer {
                Layer::Polyline { pts, style } => {
                    let hw = 0.5 * style.width_px() + 1.0;
                    for run in runs(pts) {
                        let px: Vec<P> = run.iter().map(|p| t.to_px(*p)).collect();
                        for w in px.windows(2) {
                            occ.mark_segment(w[0], w[1], hw);
                        }
                    }
                }
                Layer::Polygon { rings, style } => {
                    let px: Vec<Vec<P>> = rings
                        .iter()
                        .map(|r| {
                            r.iter()
                                .filter(|p| valid(**p))
                                .map(|p| t.to_px(*p))
                                .collect()
                        })
                        .collect();
                    if style.has_fill() && style.fill_opacity > 0.05 {
                        occ.fill_rings(&px);
                    }
                    let hw = 0.5 * style.width_px() + 1.0;
                    for ring in &px {
                        if ring.len() > 1 {
                            for i in 0..ring.len() {
                                occ.mark_segment(ring[i], ring[(i + 1) % ring.len()], hw);
                            }
                        }
                    }
                }
                Layer::Circle { c, r, style } => {
                    if valid(*c) && r.is_finite() {
                        let q = t.to_px(*c);
                        let rp = r.abs() * t.scale;
                        if style.has_fill() {
                            occ.mark_rect(Rect::new(q.0 - rp, q.1 - rp, 2.0 * rp, 2.0 * rp));
                        } else {
                            let n = 48;
                            let ring: Vec<P> = (0..=n)
                                .map(|k| {
                                    let a = k as f64 / n as f64 * std::f64::consts::TAU;
                                    (q.0 + rp * a.cos(), q.1 + rp * a.sin())
                                })
                                .collect();
                            for w in ring.windows(2) {
                                occ.mark_segment(w[0], w[1], 0.5 * style.width_px() + 1.0);
                            }
                        }
                    }
                }
                Layer::Text { pos, text, style } => {
                    if valid(*pos) {
                        occ.mark_rect(text_rect(t.to_px(*pos), text, style));
                    }
                }
                Layer::Arrow { from, to, style } => {
                    if valid(*from) && valid(*to) {
                        occ.mark_segment(
                            t.to_px(*from),
                            t.to_px(*to),
                            0.5 * style.width_px() + 4.0,
                        );
                    }
                }
            }
        }
    }

    fn draw_layer(&self, svg: &mut Svg, t: &MapTransform, layer: &Layer) {
        let clip = t.plot.expand(CLIP_SLACK);
        match layer {
            Layer::Polyline { pts, style } => {
                let mut d = PathData::default();
                for run in runs(pts) {
                    let px: Vec<P> = run.iter().map(|p| t.to_px(*p)).collect();
                    if px.len() == 1 {
                        continue;
                    }
                    for piece in geom::clip_polyline(&px, &clip) {
                        d.polyline(&geom::decimate(&piece, self.decimate_px));
                    }
                }
                svg.path(&d, style, false, false);
            }
            Layer::Polygon { rings, style } => {
                let mut d = PathData::default();
                for ring in rings {
                    let px: Vec<P> = ring
                        .iter()
                        .filter(|p| valid(**p))
                        .map(|p| t.to_px(*p))
                        .collect();
                    if px.len() < 2 {
                        continue;
                    }
                    let px = geom::decimate(&px, self.decimate_px);
                    let px = geom::clip_ring(&px, &clip);
                    d.ring(&px);
                }
                svg.path(&d, style, true, rings.len() > 1);
            }
            Layer::Circle { c, r, style } => {
                if valid(*c) && r.is_finite() && *r > 0.0 {
                    let q = t.to_px(*c);
                    let rp = r * t.scale;
                    let near = q.0 + rp >= clip.x
                        && q.0 - rp <= clip.right()
                        && q.1 + rp >= clip.y
                        && q.1 - rp <= clip.bottom();
                    if near && rp < 1e8 {
                        svg.circle(q, rp, style);
                    }
                }
            }
            Layer::Text { pos, text, style } => {
                if valid(*pos) {
                    let q = t.to_px(*pos);
                    if clip.expand(500.0).contains(q) {
                        svg.text(q, text, style);
                    }
                }
            }
            Layer::Arrow { from, to, style } => {
                if valid(*from) && valid(*to) {
                    draw_arrow(svg, t.to_px(*from), t.to_px(*to), style, &clip);
                }
            }
        }
    }
}

/// Maximal runs of valid points.
fn runs(pts: &[P]) -> impl Iterator<Item = &[P]> {
    pts.split(|p| !valid(*p)).filter(|r| !r.is_empty())
}

fn text_rect(q: P, text: &str, ts: &TextStyle) -> Rect {
    let size = ts.font_px();
    let w = text_width(text, size, ts.bold);
    let (x, y) = (q.0 + ts.offset.0, q.1 - ts.offset.1);
    let x0 = match ts.anchor {
        Anchor::Start => x,
        Anchor::Middle => x - 0.5 * w,
        Anchor::End => x - w,
    };
    let base = match ts.valign {
        VAlign::Baseline => y,
        VAlign::Middle => y + 0.36 * size,
        VAlign::Top => y + 0.73 * size,
        VAlign::Bottom => y - 0.24 * size,
    };
    Rect::new(x0 - 2.0, base - 0.8 * size - 2.0, w + 4.0, size + 4.0)
}

fn draw_arrow(svg: &mut Svg, a: P, b: P, style: &Style, clip: &Rect) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len.is_nan() || len <= 1e-6 {
        return;
    }
    let (ux, uy) = (dx / len, dy / len);
    let w = style.width_px().max(1.0);
    let head = (3.5 * w + 7.0).min(0.6 * len);
    let half = 0.45 * head;
    let base = (b.0 - ux * head, b.1 - uy * head);
    let shaft_end = (b.0 - ux * head * 0.7, b.1 - uy * head * 0.7);
    svg.group("arrow", None);
    if let Some((p, q)) = geom::clip_segment(a, shaft_end, clip) {
        svg.line(p, q, style);
    }
    if clip.contains(b) {
        let tri = [
            b,
            (base.0 - uy * half, base.1 + ux * half),
            (base.0 + uy * half, base.1 - ux * half),
        ];
        let mut d = PathData::default();
        d.ring(&tri);
        let colour = style.stroke.unwrap_or(palette::BLACK);
        let mut head_style = Style::area(colour, style.stroke_opacity).with_stroke(colour, 1.0);
        head_style.stroke_opacity = style.stroke_opacity;
        svg.path(&d, &head_style, true, false);
    }
    svg.end_group();
}

fn grid_spec(t: &MapTransform) -> GridSpec {
    let (x0, y0, x1, y1) = t.visible_world();
    let raw = 110.0 / t.scale;
    let mut step = if raw.is_finite() && raw > 1e-280 && raw < 1e280 {
        Step::nearest(raw)
    } else {
        Step::nearest(1.0)
    };
    for _ in 0..8 {
        let s = step.value();
        let label = |v: f64| (v, format_tick(v, s));
        let xs: Vec<(f64, String)> = step
            .multiples_within(x0, x1)
            .into_iter()
            .map(label)
            .collect();
        let ys: Vec<(f64, String)> = step
            .multiples_within(y0, y1)
            .into_iter()
            .map(label)
            .collect();
        let xw = xs
            .iter()
            .map(|(_, l)| text_width(l, GRID_LABEL, false))
            .fold(0.0, f64::max);
        let yw = ys
            .iter()
            .map(|(_, l)| text_width(l, GRID_LABEL, false))
            .fold(0.0, f64::max);
        if xw + 24.0 <= s * t.scale {
            return GridSpec {
                xs,
                ys,
                y_label_w: yw,
            };
        }
        step = step.next();
    }
    GridSpec {
        xs: Vec::new(),
        ys: Vec::new(),
        y_label_w: 0.0,
    }
}

fn format_length(m: f64) -> String {
    let (v, unit) = if m >= 1000.0 {
        (m / 1000.0, "km")
    } else if m >= 1.0 {
        (m, "m")
    } else if m >= 0.01 {
        (m * 100.0, "cm")
    } else if m >= 0.001 {
        (m * 1000.0, "mm")
    } else {
        return format!("{m:e} m");
    };
    if v >= 1e7 {
        format!("{v:e} {unit}")
    } else {
        let r = (v * 1000.0).round() / 1000.0;
        format!("{r} {unit}")
    }
}

fn scale_bar_spec(t: &MapTransform, occ: &Occupancy) -> ScaleBar {
    let target = t.plot.w / t.scale / 5.0;
    let len_m = if target.is_finite() && target > 1e-280 && target < 1e280 {
        Step::nearest(target).value()
    } else {
        1.0
    };
    let len_px = len_m * t.scale;
    let label = format_length(len_m);
    let w = len_px.max(text_width(&label, 13.0, true)) + 24.0;
    let h = 44.0;
    let mut candidates: Vec<Rect> = [
        LegendPosition::BottomLeft,
        LegendPosition::BottomRight,
        LegendPosition::TopLeft,
        LegendPosition::TopRight,
    ]
    .iter()
    .map(|c| c.corner_rect(t.plot, w, h, INSET))
    .collect();
    let bottom = candidates[0];
    candidates.push(Rect::new(t.plot.x + 0.5 * (t.plot.w - w), bottom.y, w, h));
    // The first free candidate, else the least covered one.
    let best = candidates
        .iter()
        .find(|r| occ.count(r.expand(3.0)) == 0)
        .or_else(|| candidates.iter().min_by_key(|r| occ.count(**r)))
        .copied()
        .unwrap_or(bottom);
    ScaleBar {
        rect: best,
        len_px,
        label,
    }
}

fn draw_scale_bar(svg: &mut Svg, sb: &ScaleBar) {
    let r = sb.rect;
    svg.group("scale-bar", None);
    let frame = Style::line(palette::LIGHT_GREY, 1.0).with_fill(palette::WHITE, 0.9);
    svg.rect(r, &frame, 3.0);
    let x0 = r.x + 0.5 * (r.w - sb.len_px);
    let bar_y = r.bottom() - 16.0;
    let seg = sb.len_px / 4.0;
    for i in 0..4 {
        let fill = if i % 2 == 0 {
            palette::DARK_GREY
        } else {
            palette::WHITE
        };
        let s = Style::area(fill, 1.0).with_stroke(palette::DARK_GREY, 1.0);
        svg.rect(Rect::new(x0 + seg * i as f64, bar_y, seg, 6.0), &s, 0.0);
    }
    svg.text(
        (r.x + 0.5 * r.w, bar_y - 6.0),
        &sb.label,
        &TextStyle::new(13.0)
            .bold()
            .with_color(palette::DARK_GREY)
            .with_anchor(Anchor::Middle),
    );
    svg.end_group();
}
