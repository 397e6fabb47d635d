//! Roads written as pieces: `start`, `heading`, `left_width`, `right_width` (numbers or
//! `[s, width]` stations) and `segments`.

use super::{RoadSpec, SourceRoad};
use crate::error::{short, Error, Result};
use crate::road::source::segments::road_from_segments;
use crate::road::{SegmentSpec, Widths};
use crate::scenario::{finite, road_widths};

/// A road of pieces, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Segments {
    /// Start of the reference line.
    pub start: (f64, f64),
    /// Start heading, rad.
    pub heading: f64,
    /// The pieces.
    pub pieces: Vec<SegmentSpec>,
    /// The widths.
    pub widths: Widths,
}

impl Segments {
    /// Validates the fields of a road of pieces; errors name the field.
    pub fn from_spec(r: &RoadSpec) -> Result<Segments> {
        finite("road.start[0]", r.start[0])?;
        finite("road.start[1]", r.start[1])?;
        finite("road.heading", r.heading)?;
        if r.heading.abs() > 2.0 * std::f64::consts::PI {
            return Err(Error::invalid(
                "road.heading",
                format!(
                    "{} rad is more than a full turn; headings are in radians: was it given in degrees ({} deg = {} rad)?",
                    short(r.heading),
                    short(r.heading),
                    short(r.heading.to_radians())
                ),
            ));
        }
        let widths = road_widths(r.left_width.as_ref(), r.right_width.as_ref())?;
        if r.segments.is_empty() {
            return Err(Error::invalid(
                "road.segments",
                "needs at least one segment",
            ));
        }
        let mut pieces = Vec::with_capacity(r.segments.len());
        let mut total = 0.0;
        for (j, seg) in r.segments.iter().enumerate() {
            let spec = seg.spec();
            let len = spec.length();
            if !len.is_finite() || len <= 0.0 {
                return Err(Error::invalid(
                    format!("road.segments[{j}].length"),
                    format!("must be a positive finite length, got {}", short(len)),
                ));
            }
            let (k0, k1) = spec.curvatures();
            for (name, k) in [("curvature", k0), ("curvature_end", k1)] {
                if !k.is_finite() {
                    return Err(Error::invalid(
                        format!("road.segments[{j}].{name}"),
                        format!("must be finite, got {}", short(k)),
                    ));
                }
            }
            // The road-aligned frame is defined only inside the centre of curvature.
            let (lw, rw) = widest_over(&widths, total, total + len);
            for k in [k0, k1] {
                let inner = if k > 0.0 { lw } else { rw };
                if k.abs() * inner >= 1.0 {
                    let side = if k > 0.0 { "left_width" } else { "right_width" };
                    return Err(Error::invalid(
                        format!("road.segments[{j}]"),
                        format!(
                            "curvature {} 1/m (radius {} m) is tighter than the road's {side} {} m: the edge on the inside would pass through the centre of curvature (need |curvature| * width < 1)",
                            short(k),
                            short(1.0 / k.abs()),
                            short(inner)
                        ),
                    ));
                }
            }
            total += len;
            pieces.push(spec);
        }
        if !total.is_finite() {
            return Err(Error::invalid(
                "road.segments",
                "total length is not finite",
            ));
        }
        Ok(Segments {
            start: (r.start[0], r.start[1]),
            heading: r.heading,
            pieces,
            widths,
        })
    }

    /// The road.
    pub fn build(&self) -> SourceRoad {
        SourceRoad {
            road: road_from_segments(self.start, self.heading, &self.pieces, self.widths.clone()),
            obstacles: Vec::new(),
            notes: Vec::new(),
            user_widths: true,
        }
    }
}

/// Largest left and right widths over `[a, b]` (piecewise linear: at the ends or a station).
fn widest_over(widths: &Widths, a: f64, b: f64) -> (f64, f64) {
    let mut w = (
        widths.left(a).max(widths.left(b)),
        widths.right(a).max(widths.right(b)),
    );
    if let Widths::Table { s, left, right } = widths {
        for j in (0..s.len()).filter(|&j| s[j] > a && s[j] < b) {
            w = (w.0.max(left[j]), w.1.max(right[j]));
        }
    }
    w
}
