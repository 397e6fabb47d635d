//! Distances from the reference line to the road edges, constant or varying with `s`.

/// Left and right road widths as functions of arc length. Beyond the tabulated range the end
/// values continue (the reference line continues as tangent lines there too).
#[derive(Debug, Clone, PartialEq)]
pub enum Widths {
    /// The same widths everywhere.
    Constant {
        /// Reference line to left edge, m.
        left: f64,
        /// Reference line to right edge, m.
        right: f64,
    },
    /// Piecewise-linear in `s` between the tabulated stations (ascending `s`).
    Table {
        /// Stations, ascending.
        s: Vec<f64>,
        /// Left width at each station.
        left: Vec<f64>,
        /// Right width at each station.
        right: Vec<f64>,
    },
}

impl Widths {
    /// Left width at `s`.
    pub fn left(&self, s: f64) -> f64 {
        match self {
            Widths::Constant { left, .. } => *left,
            Widths::Table { s: st, left, .. } => interpolate(st, left, s),
        }
    }

    /// Right width at `s`.
    pub fn right(&self, s: f64) -> f64 {
        match self {
            Widths::Constant { right, .. } => *right,
            Widths::Table { s: st, right, .. } => interpolate(st, right, s),
        }
    }

    /// Largest left and right widths anywhere.
    pub fn max(&self) -> (f64, f64) {
        match self {
            Widths::Constant { left, right } => (*left, *right),
            Widths::Table { left, right, .. } => (
                left.iter().cloned().fold(0.0, f64::max),
                right.iter().cloned().fold(0.0, f64::max),
            ),
        }
    }
}

fn interpolate(st: &[f64], v: &[f64], s: f64) -> f64 {
    if st.is_empty() {
        return 0.0;
    }
    if s <= st[0] {
        return v[0];
    }
    let last = st.len() - 1;
    if s >= st[last] {
        return v[last];
    }
    let j = st
        .partition_point(|&x| x <= s)
        .saturating_sub(1)
        .min(last - 1);
    let t = (s - st[j]) / (st[j + 1] - st[j]).max(1e-12);
    v[j] + t * (v[j + 1] - v[j])
}
