//! Dependency-free SVG figures for the tractrix planner.
//!
//! Two kinds of figure, both written as plain SVG text:
//!
//! * [`MapFigure`]: a top-down map in world coordinates (metres, x right,
//!   y up) with equal aspect, auto-fitted to its content. Layers (polylines,
//!   polygons with holes, circles, text, arrows) are drawn in insertion
//!   order; a legend, a scale bar, a title with subtitles and a light metre
//!   grid can be added.
//! * [`Chart`]: line charts in vertically stacked panels sharing the x axis,
//!   with reference (limit) lines, shaded bands, nice ticks and legends.
//!
//! Coordinates are transformed to pixels by the library, so stroke widths
//! and dash lengths are pixels at any world scale, and numbers are written
//! with at most two decimals.
//!
//! ```
//! use tractrix_svgplot::{palette, MapFigure, Style};
//! let mut map = MapFigure::new();
//! map.set_title("Lane")
//!     .polygon(
//!         &[(0.0, -2.0), (50.0, -2.0), (50.0, 2.0), (0.0, 2.0)],
//!         Style::area(palette::PALE_GREY, 1.0),
//!     )
//!     .polyline(&[(0.0, 0.0), (50.0, 0.0)], Style::line(palette::DARK_GREY, 1.5).dashed());
//! let svg = map.to_svg();
//! assert!(svg.contains("<path"));
//! ```
#![warn(missing_docs)]

mod chart;
mod color;
mod geom;
mod legend;
mod map;
mod style;
mod svg;
mod ticks;

pub use chart::{Chart, Panel};
pub use color::{palette, Color};
pub use legend::{LegendEntry, LegendPosition};
pub use map::{MapFigure, MapTransform};
pub use style::{Anchor, Style, TextStyle, VAlign};
pub use svg::escape_xml;
pub use ticks::{format_tick, nice_step, nice_ticks};

/// The font stack written on every figure.
pub const FONT_FAMILY: &str = "DejaVu Sans, Arial, Helvetica, sans-serif";
