//! Legends: entries, placement, measurement and drawing.

use crate::color::{palette, Color};
use crate::geom::Rect;
use crate::style::{Style, TextStyle, VAlign};
use crate::svg::{text_width, PathData, Svg};

/// One legend entry: a sample of how something is drawn, and its label.
#[derive(Clone, Debug, PartialEq)]
pub enum LegendEntry {
    /// A short line drawn with the style's stroke (for polylines, series).
    Line {
        /// The label.
        label: String,
        /// The style of the sample.
        style: Style,
    },
    /// A small rectangle drawn with the style's fill and stroke (for areas).
    Patch {
        /// The label.
        label: String,
        /// The style of the sample.
        style: Style,
    },
    /// A small circle drawn with the style (for points, circles).
    Marker {
        /// The label.
        label: String,
        /// The style of the sample.
        style: Style,
    },
}

impl LegendEntry {
    /// A line sample.
    pub fn line(label: &str, style: Style) -> Self {
        LegendEntry::Line {
            label: label.to_string(),
            style,
        }
    }

    /// A filled patch sample.
    pub fn patch(label: &str, style: Style) -> Self {
        LegendEntry::Patch {
            label: label.to_string(),
            style,
        }
    }

    /// A circle marker sample.
    pub fn marker(label: &str, style: Style) -> Self {
        LegendEntry::Marker {
            label: label.to_string(),
            style,
        }
    }

    /// The entry's label.
    pub fn label(&self) -> &str {
        match self {
            LegendEntry::Line { label, .. }
            | LegendEntry::Patch { label, .. }
            | LegendEntry::Marker { label, .. } => label,
        }
    }
}

/// Where a legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Chosen automatically so that the legend does not cover data. Maps try
    /// the inside corners (top-left first) and otherwise go outside to the
    /// right; charts prefer the panel's heading row, then a free inside
    /// corner, then outside to the right.
    #[default]
    Auto,
    /// Inside the plot, top-left corner.
    TopLeft,
    /// Inside the plot, top-right corner.
    TopRight,
    /// Inside the plot, bottom-left corner.
    BottomLeft,
    /// Inside the plot, bottom-right corner.
    BottomRight,
    /// Outside the plot, to its right.
    OutsideRight,
    /// Above the plot, as rows of entries (maps: under the title; charts: in
    /// the panel's heading row).
    Above,
    /// No legend.
    Hidden,
}

impl LegendPosition {
    pub(crate) const CORNERS: [LegendPosition; 4] = [
        LegendPosition::TopLeft,
        LegendPosition::TopRight,
        LegendPosition::BottomLeft,
        LegendPosition::BottomRight,
    ];

    pub(crate) fn is_corner(self) -> bool {
        Self::CORNERS.contains(&self)
    }

    /// The rectangle of a `w` x `h` box in this corner of `plot`, `inset` px in.
    pub(crate) fn corner_rect(self, plot: Rect, w: f64, h: f64, inset: f64) -> Rect {
        let left = plot.x + inset;
        let right = plot.right() - inset - w;
        let top = plot.y + inset;
        let bottom = plot.bottom() - inset - h;
        match self {
            LegendPosition::TopRight => Rect::new(right, top, w, h),
            LegendPosition::BottomLeft => Rect::new(left, bottom, w, h),
            LegendPosition::BottomRight => Rect::new(right, bottom, w, h),
            _ => Rect::new(left, top, w, h),
        }
    }
}

pub(crate) const FONT: f64 = 13.0;
const ROW_H: f64 = 21.0;
const SAMPLE_W: f64 = 30.0;
const SAMPLE_GAP: f64 = 8.0;
const PAD: f64 = 9.0;
const ENTRY_GAP: f64 = 22.0;

/// A measured legend: which entries go on which row, and the total size.
#[derive(Clone, Debug)]
pub(crate) struct Block {
    pub(crate) w: f64,
    pub(crate) h: f64,
    rows: Vec<Vec<usize>>,
    boxed: bool,
}

fn entry_width(e: &LegendEntry) -> f64 {
    SAMPLE_W + SAMPLE_GAP + text_width(e.label(), FONT, false)
}

/// One entry per row, in a white box.
pub(crate) fn column(entries: &[LegendEntry]) -> Block {
    let w = entries.iter().map(entry_width).fold(0.0, f64::max);
    Block {
        w: w + 2.0 * PAD,
        h: entries.len() as f64 * ROW_H + 2.0 * PAD - 4.0,
        rows: (0..entries.len()).map(|i| vec![i]).collect(),
        boxed: true,
    }
}

/// Entries flowed left to right into rows no wider than `max_w`, unboxed.
pub(crate) fn rows(entries: &[LegendEntry], max_w: f64) -> Block {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut widths: Vec<f64> = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let ew = entry_width(e);
        match (rows.last_mut(), widths.last_mut()) {
            (Some(row), Some(w)) if *w + ENTRY_GAP + ew <= max_w => {
                row.push(i);
                *w += ENTRY_GAP + ew;
            }
            _ => {
                rows.push(vec![i]);
                widths.push(ew);
            }
        }
    }
    Block {
        w: widths.iter().copied().fold(0.0, f64::max),
        h: rows.len() as f64 * ROW_H,
        rows,
        boxed: false,
    }
}

/// Draws the legend with its top-left corner at `(x, y)`.
pub(crate) fn draw(svg: &mut Svg, entries: &[LegendEntry], block: &Block, x: f64, y: f64) {
    svg.group("legend", None);
    let pad = if block.boxed {
        let frame = Style::line(palette::LIGHT_GREY, 1.0).with_fill(palette::WHITE, 0.92);
        svg.rect(Rect::new(x, y, block.w, block.h), &frame, 3.0);
        PAD
    } else {
        0.0
    };
    let label_style = TextStyle::new(FONT)
        .with_color(Color::rgb(34, 34, 34))
        .with_valign(VAlign::Middle);
    for (r, row) in block.rows.iter().enumerate() {
        let cy = y + pad + ROW_H * (r as f64 + 0.5) - if block.boxed { 2.0 } else { 0.0 };
        let mut cx = x + pad;
        for &i in row {
            let e = &entries[i];
            draw_sample(svg, e, cx, cy);
            svg.text((cx + SAMPLE_W + SAMPLE_GAP, cy), e.label(), &label_style);
            cx += entry_width(e) + ENTRY_GAP;
        }
    }
    svg.end_group();
}

fn draw_sample(svg: &mut Svg, e: &LegendEntry, x: f64, cy: f64) {
    match e {
        LegendEntry::Line { style, .. } => {
            let mut s = style.clone();
            s.stroke_width = s.stroke_width.min(6.0);
            let mut d = PathData::default();
            d.move_to((x, cy));
            d.line_to((x + SAMPLE_W, cy));
            svg.path(&d, &s, false, false);
        }
        LegendEntry::Patch { style, .. } => {
            let mut s = style.clone();
            s.stroke_width = s.stroke_width.min(3.0);
            svg.rect(Rect::new(x + 1.0, cy - 7.0, SAMPLE_W - 2.0, 14.0), &s, 0.0);
        }
        LegendEntry::Marker { style, .. } => {
            let mut s = style.clone();
            s.stroke_width = s.stroke_width.min(3.0);
            svg.circle((x + 0.5 * SAMPLE_W, cy), 5.5, &s);
        }
    }
}
