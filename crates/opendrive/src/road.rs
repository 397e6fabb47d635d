//! Evaluation of a road: reference line, lane offset, lane borders.

use crate::geometry::RefPose;
use crate::network::{Lane, LaneSection, LaneType, PolyRecord, Road};

/// A lateral coordinate t and its first two derivatives with respect to the
/// road's s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lateral {
    /// t (metres, positive to the left of the reference line).
    pub t: f64,
    /// dt/ds.
    pub dt: f64,
    /// d²t/ds².
    pub ddt: f64,
}

impl Lateral {
    fn add(self, o: Lateral, sign: f64) -> Lateral {
        Lateral {
            t: self.t + sign * o.t,
            dt: self.dt + sign * o.dt,
            ddt: self.ddt + sign * o.ddt,
        }
    }

    /// Mean of two laterals (e.g. the lane centre from its borders).
    pub fn mid(a: Lateral, b: Lateral) -> Lateral {
        Lateral {
            t: 0.5 * (a.t + b.t),
            dt: 0.5 * (a.dt + b.dt),
            ddt: 0.5 * (a.ddt + b.ddt),
        }
    }
}

/// The lateral extent of one lane at some s.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneSpan {
    /// Lane id.
    pub id: i32,
    /// Lane type.
    pub lane_type: LaneType,
    /// Border towards the centre lane.
    pub inner: Lateral,
    /// Border away from the centre lane.
    pub outer: Lateral,
}

impl LaneSpan {
    /// Lateral coordinate of the lane centre.
    pub fn center(&self) -> Lateral {
        Lateral::mid(self.inner, self.outer)
    }

    /// Width of the lane (>= 0).
    pub fn width(&self) -> f64 {
        (self.outer.t - self.inner.t).abs()
    }

    /// The larger t of the two borders (left edge in +s direction).
    pub fn t_left(&self) -> f64 {
        self.inner.t.max(self.outer.t)
    }

    /// The smaller t of the two borders (right edge in +s direction).
    pub fn t_right(&self) -> f64 {
        self.inner.t.min(self.outer.t)
    }
}

/// All lane borders of a road at one s.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneBorders {
    /// Road s.
    pub s: f64,
    /// Index of the lane section used.
    pub section: usize,
    /// Lane offset (t of the centre lane) at s.
    pub offset: Lateral,
    /// Lanes from the leftmost to the rightmost (centre lane excluded).
    pub lanes: Vec<LaneSpan>,
}

impl LaneBorders {
    /// The span of one lane.
    pub fn lane(&self, id: i32) -> Option<&LaneSpan> {
        self.lanes.iter().find(|l| l.id == id)
    }

    /// Position of a lane in [`LaneBorders::lanes`].
    pub fn position(&self, id: i32) -> Option<usize> {
        self.lanes.iter().position(|l| l.id == id)
    }
}

/// Record starts within this distance of the evaluation point count as at it:
/// width and border starts are relative to their lane section, so a route
/// sampling at the absolute s `section.s + start` gets back `start` only to
/// round-off, and would otherwise evaluate the old record at the new one's
/// start (a kink inside a sampling interval instead of at a joint).
const RECORD_EPS: f64 = 1e-9;

/// Evaluates the record in effect at `ds`: the last record with start <= ds,
/// or with `left` (limit from below) the last one with start < ds (both up
/// to [`RECORD_EPS`]).
fn eval_records(records: &[PolyRecord], ds: f64, left: bool) -> Option<Lateral> {
    let i = if left {
        records.partition_point(|r| r.start < ds - RECORD_EPS)
    } else {
        records.partition_point(|r| r.start <= ds + RECORD_EPS)
    };
    let rec = if i == 0 {
        records.first()?
    } else {
        &records[i - 1]
    };
    let x = ds - rec.start;
    let [t, dt, ddt] = rec.poly.eval3(x);
    Some(Lateral { t, dt, ddt })
}

/// Curvature of a curve offset laterally by `t(s)` from a reference curve of
/// curvature `k(s)` (both as functions of the reference arc length s).
///
/// With `P(s) = r(s) + t(s) N(s)`, `a = 1 - k t`:
/// `P' = a T + t' N`, `P'' = (a' - k t') T + (k a + t'') N` with
/// `a' = -(k' t + k t')`, so
///
/// `kappa = (k (a² + 2 t'²) + a t'' + t t' k') / (a² + t'²)^(3/2)`.
///
/// Returns 0 where the offset curve has a cusp (`a = t' = 0`).
pub fn offset_curve_curvature(k: f64, dk: f64, t: f64, dt: f64, ddt: f64) -> f64 {
    let a = 1.0 - k * t;
    let q = a * a + dt * dt;
    if q < 1e-24 {
        return 0.0;
    }
    (k * (a * a + 2.0 * dt * dt) + a * ddt + t * dt * dk) / (q * q.sqrt())
}

/// Speed factor `|dP/ds| = sqrt((1 - k t)² + t'²)` of an offset curve.
pub fn offset_curve_speed(k: f64, t: f64, dt: f64) -> f64 {
    let a = 1.0 - k * t;
    (a * a + dt * dt).sqrt()
}

impl Road {
    /// Index of the geometry in effect at s (the last one starting at or
    /// before s), `None` if the road has no geometry.
    pub fn geometry_index_at(&self, s: f64) -> Option<usize> {
        self.geometry_index_side(s, false)
    }

    /// Like [`Road::geometry_index_at`]; with `left` the last geometry
    /// starting strictly before s (the limit from below at a boundary).
    pub(crate) fn geometry_index_side(&self, s: f64, left: bool) -> Option<usize> {
        if self.geometries.is_empty() {
            return None;
        }
        let i = if left {
            self.geometries.partition_point(|g| g.s < s)
        } else {
            self.geometries.partition_point(|g| g.s <= s)
        };
        Some(i.saturating_sub(1))
    }

    /// Reference-line pose at s. s is clamped to `[0, length]`; where the
    /// plan view ends before the road length (or has a gap in s), the
    /// geometry in effect is extended along its end circle / line (see
    /// [`crate::Geometry::eval_extended`]). A road without geometry gives
    /// the origin.
    pub fn reference(&self, s: f64) -> RefPose {
        self.reference_side(s, false)
    }

    /// [`Road::reference`] with a choice of side at record boundaries.
    pub(crate) fn reference_side(&self, s: f64, left: bool) -> RefPose {
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length.max(0.0))
        };
        match self.geometry_index_side(s, left) {
            Some(i) => {
                let g = &self.geometries[i];
                g.eval_extended(s - g.s)
            }
            None => RefPose {
                x: 0.0,
                y: 0.0,
                hdg: 0.0,
                curvature: 0.0,
                dcurvature: 0.0,
            },
        }
    }

    /// Lane offset (t of the centre lane) at s and its derivatives; zero
    /// before the first `<laneOffset>` record or if there is none.
    pub fn lane_offset_lateral(&self, s: f64) -> Lateral {
        self.lane_offset_side(s, false)
    }

    pub(crate) fn lane_offset_side(&self, s: f64, left: bool) -> Lateral {
        if self
            .lane_offsets
            .first()
            .is_some_and(|r| s < r.start || (left && s <= r.start))
        {
            return Lateral::default();
        }
        eval_records(&self.lane_offsets, s, left).unwrap_or_default()
    }

    /// Lane offset at s.
    pub fn lane_offset(&self, s: f64) -> f64 {
        self.lane_offset_lateral(s).t
    }

    /// Index of the lane section in effect at s (the last one starting at or
    /// before s; the first one for s before it).
    pub fn section_index_at(&self, s: f64) -> Option<usize> {
        if self.sections.is_empty() {
            return None;
        }
        let i = self.sections.partition_point(|sec| sec.s <= s);
        Some(i.saturating_sub(1))
    }

    /// The `[start, end]` s range of a lane section (end = next section's
    /// start or the road length).
    pub fn section_range(&self, idx: usize) -> (f64, f64) {
        let start = self.sections.get(idx).map_or(0.0, |s| s.s.max(0.0));
        let end = self
            .sections
            .get(idx + 1)
            .map_or(self.length, |s| s.s)
            .min(self.length.max(start));
        (start.min(end), end)
    }

    /// All lane borders at s, using the lane section in effect at s.
    pub fn lane_borders(&self, s: f64) -> Option<LaneBorders> {
        let idx = self.section_index_at(s)?;
        self.lane_borders_in_section(idx, s)
    }

    /// All lane borders at s using a given lane section (useful at section
    /// boundaries). Widths below zero are clamped to zero. `<border>` records
    /// (used for a lane only when it has no `<width>`) give the distance of the
    /// lane's outer border from the centre lane, measured outwards (a right
    /// lane whose first border value is negative is taken as a signed t).
    pub fn lane_borders_in_section(&self, idx: usize, s: f64) -> Option<LaneBorders> {
        self.lane_borders_side(idx, s, false)
    }

    /// [`Road::lane_borders_in_section`] with a choice of side at record
    /// boundaries.
    pub(crate) fn lane_borders_side(&self, idx: usize, s: f64, below: bool) -> Option<LaneBorders> {
        let sec = self.sections.get(idx)?;
        let ds = (s - sec.s).max(0.0);
        let offset = self.lane_offset_side(s, below);
        let mut lanes = Vec::with_capacity(sec.left.len() + sec.right.len());
        let left = side_spans(&sec.left, ds, offset, 1.0, below);
        lanes.extend(left.into_iter().rev());
        lanes.extend(side_spans(&sec.right, ds, offset, -1.0, below));
        Some(LaneBorders {
            s,
            section: idx,
            offset,
            lanes,
        })
    }

    /// Type of a lane at s (`None` if the lane does not exist there).
    pub fn lane_type_at(&self, s: f64, lane: i32) -> Option<&LaneType> {
        let idx = self.section_index_at(s)?;
        self.sections[idx].lane(lane).map(|l| &l.lane_type)
    }

    /// The lane section in effect at s.
    pub fn section_at(&self, s: f64) -> Option<&LaneSection> {
        self.section_index_at(s).map(|i| &self.sections[i])
    }

    /// Point at (s, t): the reference point moved t to the left (t measured
    /// from the reference line, not from the lane offset).
    pub fn point_at(&self, s: f64, t: f64) -> (f64, f64) {
        let p = self.reference(s);
        let (sn, cs) = p.hdg.sin_cos();
        (p.x - t * sn, p.y + t * cs)
    }
}

fn side_spans(lanes: &[Lane], ds: f64, offset: Lateral, sign: f64, below: bool) -> Vec<LaneSpan> {
    let mut out = Vec::with_capacity(lanes.len());
    let mut inner = offset;
    for lane in lanes {
        let outer = outer_border(lane, ds, inner, offset, sign, below);
        out.push(LaneSpan {
            id: lane.id,
            lane_type: lane.lane_type.clone(),
            inner,
            outer,
        });
        inner = outer;
    }
    out
}

impl Road {
    /// Inner and outer border of one lane in a given lane section at s
    /// (without allocating); `None` if the section or lane does not exist.
    /// Same conventions as [`Road::lane_borders_in_section`].
    pub fn lane_lateral(&self, section: usize, lane: i32, s: f64) -> Option<(Lateral, Lateral)> {
        self.lane_lateral_side(section, lane, s, false)
    }

    pub(crate) fn lane_lateral_side(
        &self,
        section: usize,
        lane: i32,
        s: f64,
        below: bool,
    ) -> Option<(Lateral, Lateral)> {
        let sec = self.sections.get(section)?;
        let (lanes, sign) = match lane.cmp(&0) {
            std::cmp::Ordering::Greater => (&sec.left, 1.0),
            std::cmp::Ordering::Less => (&sec.right, -1.0),
            std::cmp::Ordering::Equal => return None,
        };
        let pos = lanes.iter().position(|l| l.id == lane)?;
        let ds = (s - sec.s).max(0.0);
        let offset = self.lane_offset_side(s, below);
        let mut inner = offset;
        for (i, l) in lanes.iter().enumerate().take(pos + 1) {
            let outer = outer_border(l, ds, inner, offset, sign, below);
            if i == pos {
                return Some((inner, outer));
            }
            inner = outer;
        }
        None
    }
}

fn outer_border(
    lane: &Lane,
    ds: f64,
    inner: Lateral,
    offset: Lateral,
    sign: f64,
    below: bool,
) -> Lateral {
    if !lane.widths.is_empty() {
        let mut w = eval_records(&lane.widths, ds, below).unwrap_or_default();
        if w.t.is_nan() || w.t < 0.0 {
            w = Lateral::default();
        }
        inner.add(w, sign)
    } else if !lane.borders.is_empty() {
        let b = eval_records(&lane.borders, ds, below).unwrap_or_default();
        let signed = sign < 0.0 && lane.borders[0].poly.a < 0.0;
        if signed {
            offset.add(b, 1.0)
        } else {
            offset.add(b, sign)
        }
    } else {
        inner
    }
}
