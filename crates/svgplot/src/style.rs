//! Stroke/fill and text styles.

use crate::color::{palette, Color};

/// How a shape is stroked and filled. Widths and dash lengths are in output
/// pixels, whatever the world scale of the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Stroke colour; `None` for no outline.
    pub stroke: Option<Color>,
    /// Stroke width in pixels.
    pub stroke_width: f64,
    /// Stroke opacity in `[0, 1]`.
    pub stroke_opacity: f64,
    /// Dash pattern in pixels (on, off, on, off, ...); empty for a solid line.
    pub dash: Vec<f64>,
    /// Fill colour; `None` for no fill. Ignored for polylines and chart series.
    pub fill: Option<Color>,
    /// Fill opacity in `[0, 1]`.
    pub fill_opacity: f64,
}

impl Default for Style {
    /// A solid black 1.5 px line without fill.
    fn default() -> Self {
        Style::line(palette::BLACK, 1.5)
    }
}

impl Style {
    /// A solid line of `color`, `width` pixels wide, without fill.
    pub fn line(color: Color, width: f64) -> Self {
        Style {
            stroke: Some(color),
            stroke_width: width,
            stroke_opacity: 1.0,
            dash: Vec::new(),
            fill: None,
            fill_opacity: 1.0,
        }
    }

    /// A fill of `color` at `opacity`, without outline.
    pub fn area(color: Color, opacity: f64) -> Self {
        Style {
            stroke: None,
            stroke_width: 0.0,
            stroke_opacity: 1.0,
            dash: Vec::new(),
            fill: Some(color),
            fill_opacity: opacity,
        }
    }

    /// Sets the outline colour and width (pixels).
    pub fn with_stroke(mut self, color: Color, width: f64) -> Self {
        self.stroke = Some(color);
        self.stroke_width = width;
        self
    }

    /// Removes the outline.
    pub fn without_stroke(mut self) -> Self {
        self.stroke = None;
        self
    }

    /// Sets the outline opacity.
    pub fn with_stroke_opacity(mut self, opacity: f64) -> Self {
        self.stroke_opacity = opacity;
        self
    }

    /// Sets the fill colour and opacity.
    pub fn with_fill(mut self, color: Color, opacity: f64) -> Self {
        self.fill = Some(color);
        self.fill_opacity = opacity;
        self
    }

    /// Sets the dash pattern (pixels, alternating on and off lengths).
    pub fn with_dash(mut self, pattern: &[f64]) -> Self {
        self.dash = pattern.to_vec();
        self
    }

    /// A dashed variant: 7 px on, 4 px off.
    pub fn dashed(self) -> Self {
        self.with_dash(&[7.0, 4.0])
    }

    /// A dotted variant: 2 px on, 3 px off.
    pub fn dotted(self) -> Self {
        self.with_dash(&[2.0, 3.0])
    }

    pub(crate) fn has_stroke(&self) -> bool {
        self.stroke.is_some()
            && self.stroke_width.is_finite()
            && self.stroke_width > 0.0
            && self.stroke_opacity > 0.0
    }

    pub(crate) fn has_fill(&self) -> bool {
        self.fill.is_some() && self.fill_opacity > 0.0
    }

    pub(crate) fn width_px(&self) -> f64 {
        if self.has_stroke() {
            self.stroke_width.min(100.0)
        } else {
            0.0
        }
    }
}

/// Horizontal placement of text relative to its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Anchor {
    /// The text starts at the point.
    #[default]
    Start,
    /// The text is centred on the point.
    Middle,
    /// The text ends at the point.
    End,
}

/// Vertical placement of text relative to its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum VAlign {
    /// The point is on the text's baseline.
    #[default]
    Baseline,
    /// The point is at the middle of the capital letters.
    Middle,
    /// The point is at the top of the capital letters.
    Top,
    /// The point is just below the descenders.
    Bottom,
}

/// How text is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct TextStyle {
    /// Font size in pixels.
    pub size: f64,
    /// Text colour.
    pub color: Color,
    /// Horizontal anchor.
    pub anchor: Anchor,
    /// Vertical anchor.
    pub valign: VAlign,
    /// Draw a white halo behind the glyphs so the text stays readable over data.
    pub halo: bool,
    /// Bold weight.
    pub bold: bool,
    /// Rotation in degrees, counter-clockwise.
    pub rotation: f64,
    /// Offset of the text from its anchor point in pixels (x right, y up).
    pub offset: (f64, f64),
}

impl Default for TextStyle {
    /// 13 px dark grey, anchored at the start of the baseline, no halo.
    fn default() -> Self {
        TextStyle::new(13.0)
    }
}

impl TextStyle {
    /// Dark grey text of `size` pixels, anchored at the start of the baseline.
    pub fn new(size: f64) -> Self {
        TextStyle {
            size,
            color: Color::rgb(34, 34, 34),
            anchor: Anchor::Start,
            valign: VAlign::Baseline,
            halo: false,
            bold: false,
            rotation: 0.0,
            offset: (0.0, 0.0),
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: Color) -> Self {
        self.color = color;
        self
    }

    /// Sets the horizontal anchor.
    pub fn with_anchor(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// Sets the vertical anchor.
    pub fn with_valign(mut self, valign: VAlign) -> Self {
        self.valign = valign;
        self
    }

    /// Centres the text on its point, horizontally and vertically.
    pub fn centered(self) -> Self {
        self.with_anchor(Anchor::Middle).with_valign(VAlign::Middle)
    }

    /// Turns the white halo on or off.
    pub fn with_halo(mut self, halo: bool) -> Self {
        self.halo = halo;
        self
    }

    /// Uses the bold weight.
    pub fn bold(mut self) -> Self {
        self.bold = true;
        self
    }

    /// Sets the rotation in degrees, counter-clockwise.
    pub fn with_rotation(mut self, degrees: f64) -> Self {
        self.rotation = degrees;
        self
    }

    /// Sets the pixel offset from the anchor point (x right, y up).
    pub fn with_offset(mut self, dx: f64, dy: f64) -> Self {
        self.offset = (dx, dy);
        self
    }

    pub(crate) fn font_px(&self) -> f64 {
        if self.size.is_finite() && self.size > 0.0 {
            self.size.min(500.0)
        } else {
            13.0
        }
    }
}
