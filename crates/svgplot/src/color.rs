//! Colours and a colour-blind-safe palette.

use std::fmt;

/// An opaque sRGB colour, written to SVG as `#rrggbb`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Color {
    /// Red channel.
    pub r: u8,
    /// Green channel.
    pub g: u8,
    /// Blue channel.
    pub b: u8,
}

impl Color {
    /// A colour from its red, green and blue channels.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b }
    }

    /// Parses `#rrggbb` (the `#` is optional). Returns `None` for anything else.
    pub fn from_hex(s: &str) -> Option<Self> {
        let h = s.strip_prefix('#').unwrap_or(s);
        if h.len() != 6 || !h.is_ascii() {
            return None;
        }
        let p = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Self::rgb(p(0)?, p(2)?, p(4)?))
    }

    /// The colour as `#rrggbb`.
    pub fn to_hex(self) -> String {
        self.to_string()
    }

    /// Linear blend towards `other`: `t = 0` gives `self`, `t = 1` gives `other`.
    pub fn mix(self, other: Color, t: f64) -> Color {
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let m = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
        Color::rgb(m(self.r, other.r), m(self.g, other.g), m(self.b, other.b))
    }

    /// The colour blended towards white by `t` (0 = unchanged, 1 = white).
    pub fn lighten(self, t: f64) -> Color {
        self.mix(palette::WHITE, t)
    }
}

impl fmt::Display for Color {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// Named colours. The eight Okabe–Ito colours are distinguishable with the
/// common forms of colour-vision deficiency; the greys are for roads, grids
/// and obstacles.
pub mod palette {
    use super::Color;

    /// Okabe–Ito black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// Okabe–Ito orange.
    pub const ORANGE: Color = Color::rgb(230, 159, 0);
    /// Okabe–Ito sky blue.
    pub const SKY_BLUE: Color = Color::rgb(86, 180, 233);
    /// Okabe–Ito bluish green.
    pub const BLUISH_GREEN: Color = Color::rgb(0, 158, 115);
    /// Okabe–Ito yellow (low contrast on white: use for fills, not thin lines).
    pub const YELLOW: Color = Color::rgb(240, 228, 66);
    /// Okabe–Ito blue.
    pub const BLUE: Color = Color::rgb(0, 114, 178);
    /// Okabe–Ito vermillion (the palette's red: limits, violations).
    pub const VERMILLION: Color = Color::rgb(213, 94, 0);
    /// Okabe–Ito reddish purple.
    pub const REDDISH_PURPLE: Color = Color::rgb(204, 121, 167);
    /// White.
    pub const WHITE: Color = Color::rgb(255, 255, 255);
    /// Dark grey, for text and road edges.
    pub const DARK_GREY: Color = Color::rgb(68, 68, 68);
    /// Mid grey, for obstacles and secondary lines.
    pub const GREY: Color = Color::rgb(128, 128, 128);
    /// Light grey, for frames and subtle fills.
    pub const LIGHT_GREY: Color = Color::rgb(200, 200, 200);
    /// Very light grey, for road surfaces and grids.
    pub const PALE_GREY: Color = Color::rgb(232, 232, 232);

    /// The eight Okabe–Ito colours in their customary order.
    pub const OKABE_ITO: [Color; 8] = [
        BLACK,
        ORANGE,
        SKY_BLUE,
        BLUISH_GREEN,
        YELLOW,
        BLUE,
        VERMILLION,
        REDDISH_PURPLE,
    ];

    const SERIES: [Color; 7] = [
        BLUE,
        VERMILLION,
        BLUISH_GREEN,
        ORANGE,
        REDDISH_PURPLE,
        SKY_BLUE,
        BLACK,
    ];

    /// A colour for the `i`-th data series: cycles through the Okabe–Ito
    /// colours that read well as thin lines on white (yellow is skipped).
    pub fn series(i: usize) -> Color {
        SERIES[i % SERIES.len()]
    }
}
