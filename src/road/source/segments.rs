//! Roads written as pieces: a reference line of lines, arcs and clothoids chained from a
//! start pose, with widths.

use super::super::{ReferenceLine, Road, SegmentSpec, Widths};

/// The road of `pieces` chained from `start` at `heading`. The pieces must have positive
/// finite lengths (the scenario validates them).
pub fn road_from_segments(
    start: (f64, f64),
    heading: f64,
    pieces: &[SegmentSpec],
    widths: Widths,
) -> Road {
    Road::new(ReferenceLine::new(start, heading, pieces), widths)
}
