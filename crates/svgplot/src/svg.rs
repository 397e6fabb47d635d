//! Low-level SVG text output: escaping, compact numbers, path data, elements.

use std::fmt::{self, Write};

use crate::geom::{Rect, P};
use crate::style::{Anchor, Style, TextStyle, VAlign};
use crate::FONT_FAMILY;

/// Escapes text for use in XML character data and attribute values:
/// `&`, `<`, `>`, `"` and `'` become entities, and characters that XML 1.0
/// forbids (control characters other than tab, newline and carriage return,
/// U+FFFE, U+FFFF) are dropped.
pub fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 => {}
            '\u{FFFE}' | '\u{FFFF}' => {}
            c => out.push(c),
        }
    }
    out
}

/// A number written with at most two decimals and no trailing zeros.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_centi(f, centi(self.0))
    }
}

/// The value in hundredths, clamped to a range every renderer accepts.
pub(crate) fn centi(v: f64) -> i64 {
    if v.is_finite() {
        (v.clamp(-1e9, 1e9) * 100.0).round() as i64
    } else {
        0
    }
}

fn write_centi<W: Write>(w: &mut W, c: i64) -> fmt::Result {
    if c < 0 {
        w.write_char('-')?;
    }
    let a = c.unsigned_abs();
    write!(w, "{}", a / 100)?;
    let frac = a % 100;
    if frac == 0 {
        Ok(())
    } else if frac.is_multiple_of(10) {
        write!(w, ".{}", frac / 10)
    } else {
        write!(w, ".{frac:02}")
    }
}

/// Compact path data: absolute move-to, then relative line-to offsets
/// computed from coordinates rounded to 0.01 px (so rounding never drifts).
#[derive(Default)]
pub(crate) struct PathData {
    d: String,
    cur: (i64, i64),
    start: (i64, i64),
    in_line: bool,
    need_sep: bool,
}

impl PathData {
    pub(crate) fn move_to(&mut self, p: P) {
        let q = (centi(p.0), centi(p.1));
        self.d.push('M');
        self.need_sep = false;
        self.num(q.0);
        self.num(q.1);
        self.cur = q;
        self.start = q;
        self.in_line = false;
    }

    pub(crate) fn line_to(&mut self, p: P) {
        let q = (centi(p.0), centi(p.1));
        let (dx, dy) = (q.0 - self.cur.0, q.1 - self.cur.1);
        if dx == 0 && dy == 0 {
            return;
        }
        if !self.in_line {
            self.d.push('l');
            self.need_sep = false;
            self.in_line = true;
        }
        self.num(dx);
        self.num(dy);
        self.cur = q;
    }

    pub(crate) fn close(&mut self) {
        self.d.push('z');
        self.cur = self.start;
        self.in_line = false;
        self.need_sep = false;
    }

    /// An open polyline as one subpath.
    pub(crate) fn polyline(&mut self, pts: &[P]) {
        if let Some((first, rest)) = pts.split_first() {
            self.move_to(*first);
            for p in rest {
                self.line_to(*p);
            }
        }
    }

    /// A closed ring as one subpath.
    pub(crate) fn ring(&mut self, pts: &[P]) {
        if pts.len() >= 2 {
            self.polyline(pts);
            self.close();
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.d.is_empty()
    }

    pub(crate) fn as_str(&self) -> &str {
        &self.d
    }

    fn num(&mut self, c: i64) {
        if c >= 0 && self.need_sep {
            self.d.push(' ');
        }
        let _ = write_centi(&mut self.d, c);
        self.need_sep = true;
    }
}

/// Rough advance width of `text` in DejaVu Sans at `size` px, for layout.
pub(crate) fn text_width(text: &str, size: f64, bold: bool) -> f64 {
    let em: f64 = text
        .chars()
        .map(|c| match c {
            'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'I' => 0.30,
            ' ' => 0.32,
            'f' | 't' | 'r' | '(' | ')' | '[' | ']' | '-' | '/' => 0.40,
            'm' | 'w' | '\u{2014}' => 0.95,
            'M' | 'W' => 0.90,
            '0'..='9' | '+' | '=' | '<' | '>' | '\u{2212}' | '_' | '~' => 0.64,
            'A'..='Z' => 0.72,
            c if c.is_ascii() => 0.60,
            _ => 0.70,
        })
        .sum();
    em * size * if bold { 1.08 } else { 1.0 }
}

/// An SVG document being written.
pub(crate) struct Svg {
    pub(crate) out: String,
}

impl Svg {
    /// Opens the document, writes the accessible title and a white background.
    pub(crate) fn begin(width: f64, height: f64, title: Option<&str>) -> Svg {
        let mut out = String::with_capacity(32 * 1024);
        let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}">"#,
            w = Num(width),
            h = Num(height)
        );
        if let Some(t) = title {
            let _ = writeln!(out, "<title>{}</title>", escape_xml(t));
        }
        let _ = writeln!(
            out,
            r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
            Num(width),
            Num(height)
        );
        Svg { out }
    }

    pub(crate) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }

    pub(crate) fn group(&mut self, class: &str, clip_id: Option<&str>) {
        let _ = write!(self.out, r#"<g class="{}""#, escape_xml(class));
        if let Some(id) = clip_id {
            let _ = write!(self.out, r#" clip-path="url(#{id})""#);
        }
        self.out.push_str(">\n");
    }

    pub(crate) fn end_group(&mut self) {
        self.out.push_str("</g>\n");
    }

    /// Defines a rectangular clip path and returns its id. The id is derived
    /// from the rectangle, so several figures inlined in one HTML page can
    /// only share an id when their clip rectangles are identical.
    pub(crate) fn clip_rect(&mut self, r: Rect) -> String {
        let part = |v: f64| {
            let c = centi(v);
            if c < 0 {
                format!("m{}", c.unsigned_abs())
            } else {
                c.to_string()
            }
        };
        let id = format!(
            "tractrix-clip-{}-{}-{}-{}",
            part(r.x),
            part(r.y),
            part(r.w),
            part(r.h)
        );
        let _ = writeln!(
            self.out,
            r#"<defs><clipPath id="{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
            Num(r.x),
            Num(r.y),
            Num(r.w.max(0.0)),
            Num(r.h.max(0.0))
        );
        id
    }

    pub(crate) fn style_attrs(&mut self, s: &Style, allow_fill: bool) {
        let out = &mut self.out;
        match s.fill {
            Some(c) if allow_fill && s.has_fill() => {
                let _ = write!(out, r#" fill="{c}""#);
                let o = clamp01(s.fill_opacity);
                if o < 1.0 {
                    let _ = write!(out, r#" fill-opacity="{}""#, Num(o));
                }
            }
            _ => out.push_str(r#" fill="none""#),
        }
        match s.stroke {
            Some(c) if s.has_stroke() => {
                let _ = write!(out, r#" stroke="{c}" stroke-width="{}""#, Num(s.width_px()));
                let o = clamp01(s.stroke_opacity);
                if o < 1.0 {
                    let _ = write!(out, r#" stroke-opacity="{}""#, Num(o));
                }
                let dashed = !s.dash.is_empty()
                    && s.dash.iter().all(|d| d.is_finite() && *d >= 0.0)
                    && s.dash.iter().any(|d| *d > 0.0);
                if dashed {
                    out.push_str(r#" stroke-dasharray=""#);
                    for (i, d) in s.dash.iter().enumerate() {
                        if i > 0 {
                            out.push(' ');
                        }
                        let _ = write!(out, "{}", Num(*d));
                    }
                    out.push_str(r#"" stroke-linecap="butt""#);
                } else {
                    out.push_str(r#" stroke-linecap="round""#);
                }
                out.push_str(r#" stroke-linejoin="round""#);
            }
            _ => out.push_str(r#" stroke="none""#),
        }
    }

    pub(crate) fn path(&mut self, d: &PathData, s: &Style, allow_fill: bool, evenodd: bool) {
        if d.is_empty() {
            return;
        }
        let _ = write!(self.out, r#"<path d="{}""#, d.as_str());
        self.style_attrs(s, allow_fill);
        if evenodd {
            self.out.push_str(r#" fill-rule="evenodd""#);
        }
        self.out.push_str("/>\n");
    }

    pub(crate) fn line(&mut self, a: P, b: P, s: &Style) {
        let mut d = PathData::default();
        d.move_to(a);
        d.line_to(b);
        self.path(&d, s, false, false);
    }

    pub(crate) fn rect(&mut self, r: Rect, s: &Style, rx: f64) {
        let _ = write!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}""#,
            Num(r.x),
            Num(r.y),
            Num(r.w.max(0.0)),
            Num(r.h.max(0.0))
        );
        if rx > 0.0 {
            let _ = write!(self.out, r#" rx="{}""#, Num(rx));
        }
        self.style_attrs(s, true);
        self.out.push_str("/>\n");
    }

    pub(crate) fn circle(&mut self, c: P, r: f64, s: &Style) {
        let _ = write!(
            self.out,
            r#"<circle cx="{}" cy="{}" r="{}""#,
            Num(c.0),
            Num(c.1),
            Num(r.max(0.0))
        );
        self.style_attrs(s, true);
        self.out.push_str("/>\n");
    }

    /// Text at pixel position `p` (y down); `ts.offset` is applied with y up.
    pub(crate) fn text(&mut self, p: P, text: &str, ts: &TextStyle) {
        if text.is_empty() {
            return;
        }
        let size = ts.font_px();
        let (ox, oy) = ts.offset;
        let (ox, oy) = (finite_or0(ox), finite_or0(oy));
        let (x, y) = (p.0 + ox, p.1 - oy);
        let dy = match ts.valign {
            VAlign::Baseline => 0.0,
            VAlign::Middle => 0.36 * size,
            VAlign::Top => 0.73 * size,
            VAlign::Bottom => -0.24 * size,
        };
        let rot = finite_or0(ts.rotation);
        let mut attrs = String::new();
        if rot != 0.0 {
            let _ = write!(
                attrs,
                r#"transform="translate({} {}) rotate({})" x="0" y="{}""#,
                Num(x),
                Num(y),
                Num(-rot),
                Num(dy)
            );
        } else {
            let _ = write!(attrs, r#"x="{}" y="{}""#, Num(x), Num(y + dy));
        }
        let _ = write!(attrs, r#" font-size="{}""#, Num(size));
        match ts.anchor {
            Anchor::Start => {}
            Anchor::Middle => attrs.push_str(r#" text-anchor="middle""#),
            Anchor::End => attrs.push_str(r#" text-anchor="end""#),
        }
        if ts.bold {
            attrs.push_str(r#" font-weight="bold""#);
        }
        let body = escape_xml(text);
        if ts.halo {
            let _ = writeln!(
                self.out,
                r##"<text {attrs} fill="#ffffff" stroke="#ffffff" stroke-width="{}" stroke-linejoin="round" stroke-opacity="0.9">{body}</text>"##,
                Num((size * 0.28).max(2.5))
            );
        }
        let _ = writeln!(
            self.out,
            r#"<text {attrs} fill="{}">{body}</text>"#,
            ts.color
        );
    }
}

fn clamp01(v: f64) -> f64 {
    if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

fn finite_or0(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}
