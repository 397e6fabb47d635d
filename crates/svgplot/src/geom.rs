//! Pixel-space geometry helpers: rectangles, clipping, decimation, and a
//! coarse occupancy grid used to keep legends and scale bars off the data.

pub(crate) type P = (f64, f64);

/// Points whose coordinates are not finite, or beyond this magnitude, are
/// ignored like NaN.
pub(crate) const MAX_COORD: f64 = 1e150;

pub(crate) fn valid(p: P) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.0.abs() < MAX_COORD && p.1.abs() < MAX_COORD
}

/// An axis-aligned pixel rectangle (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) w: f64,
    pub(crate) h: f64,
}

impl Rect {
    pub(crate) fn new(x: f64, y: f64, w: f64, h: f64) -> Rect {
        Rect { x, y, w, h }
    }

    pub(crate) fn right(&self) -> f64 {
        self.x + self.w
    }

    pub(crate) fn bottom(&self) -> f64 {
        self.y + self.h
    }

    pub(crate) fn expand(&self, d: f64) -> Rect {
        Rect::new(self.x - d, self.y - d, self.w + 2.0 * d, self.h + 2.0 * d)
    }

    pub(crate) fn contains(&self, p: P) -> bool {
        p.0 >= self.x && p.0 <= self.right() && p.1 >= self.y && p.1 <= self.bottom()
    }
}

/// Liang–Barsky clipping of segment `a`–`b` to `r`.
pub(crate) fn clip_segment(a: P, b: P, r: &Rect) -> Option<(P, P)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r.x),
        (dx, r.right() - a.0),
        (-dy, a.1 - r.y),
        (dy, r.bottom() - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t1 {
                    return None;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return None;
                }
                t1 = t1.min(t);
            }
        }
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Clips an open polyline to `r`, returning the visible pieces.
pub(crate) fn clip_polyline(pts: &[P], r: &Rect) -> Vec<Vec<P>> {
    if pts.iter().all(|p| r.contains(*p)) {
        return if pts.is_empty() {
            Vec::new()
        } else {
            vec![pts.to_vec()]
        };
    }
    let mut out = Vec::new();
    let mut cur: Vec<P> = Vec::new();
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], r) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Sutherland–Hodgman clipping of a closed ring to `r`.
pub(crate) fn clip_ring(ring: &[P], r: &Rect) -> Vec<P> {
    if ring.iter().all(|p| r.contains(*p)) {
        return ring.to_vec();
    }
    let mut poly = ring.to_vec();
    for edge in 0..4 {
        if poly.is_empty() {
            break;
        }
        let input = std::mem::take(&mut poly);
        let inside = |p: P| match edge {
            0 => p.0 >= r.x,
            1 => p.0 <= r.right(),
            2 => p.1 >= r.y,
            _ => p.1 <= r.bottom(),
        };
        let cross = |a: P, b: P| -> P {
            if edge < 2 {
                let x = if edge == 0 { r.x } else { r.right() };
                let t = (x - a.0) / (b.0 - a.0);
                (x, a.1 + t * (b.1 - a.1))
            } else {
                let y = if edge == 2 { r.y } else { r.bottom() };
                let t = (y - a.1) / (b.1 - a.1);
                (a.0 + t * (b.0 - a.0), y)
            }
        };
        let mut prev = input[input.len() - 1];
        for &cur in &input {
            match (inside(prev), inside(cur)) {
                (true, true) => poly.push(cur),
                (false, true) => {
                    poly.push(cross(prev, cur));
                    poly.push(cur);
                }
                (true, false) => poly.push(cross(prev, cur)),
                (false, false) => {}
            }
            prev = cur;
        }
    }
    poly
}

/// Drops points closer than `min_dist` to the previously kept point; the
/// first and last points are always kept.
pub(crate) fn decimate(pts: &[P], min_dist: f64) -> Vec<P> {
    if min_dist.is_nan() || min_dist <= 0.0 || pts.len() < 3 {
        return pts.to_vec();
    }
    let d2 = min_dist * min_dist;
    let dist2 = |a: P, b: P| (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2);
    let mut out = Vec::with_capacity(pts.len());
    out.push(pts[0]);
    for &p in &pts[1..pts.len() - 1] {
        if dist2(out[out.len() - 1], p) >= d2 {
            out.push(p);
        }
    }
    let last = pts[pts.len() - 1];
    if out.len() > 1 && dist2(out[out.len() - 1], last) < d2 {
        out.pop();
    }
    out.push(last);
    out
}

/// Min/max-per-column reduction ("M4") of a polyline whose x never
/// decreases: for each pixel column keeps the first, lowest, highest and last
/// points, which draws the same picture at one-pixel resolution. Other input
/// is returned unchanged.
pub(crate) fn reduce_columns(pts: &[P]) -> Vec<P> {
    if pts.len() < 8 || pts.windows(2).any(|w| w[1].0 < w[0].0) {
        return pts.to_vec();
    }
    let mut out = Vec::with_capacity(pts.len().min(4096));
    let mut i = 0;
    while i < pts.len() {
        let col = pts[i].0.floor();
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < pts.len() && pts[j].0.floor() == col {
            if pts[j].1 < pts[lo].1 {
                lo = j;
            }
            if pts[j].1 > pts[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let last = j - 1;
        let mut keep = [i, lo, hi, last];
        keep.sort_unstable();
        let mut prev = usize::MAX;
        for k in keep {
            if k != prev {
                out.push(pts[k]);
                prev = k;
            }
        }
        i = j;
    }
    out
}

/// A coarse grid over a pixel area that records where something is drawn.
pub(crate) struct Occupancy {
    area: Rect,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<bool>,
}

impl Occupancy {
    pub(crate) fn new(area: Rect, cell: f64) -> Occupancy {
        let nx = ((area.w / cell).ceil().max(1.0) as usize).min(4000);
        let ny = ((area.h / cell).ceil().max(1.0) as usize).min(4000);
        Occupancy {
            area,
            cell,
            nx,
            ny,
            cells: vec![false; nx * ny],
        }
    }

    fn cell_range(&self, lo: f64, hi: f64, origin: f64, n: usize) -> Option<(usize, usize)> {
        let a = ((lo - origin) / self.cell).floor();
        let b = ((hi - origin) / self.cell).floor();
        if !(a.is_finite() && b.is_finite()) || b < 0.0 || a >= n as f64 {
            return None;
        }
        Some((a.max(0.0) as usize, (b as usize).min(n - 1)))
    }

    /// Marks every cell touching the rectangle.
    pub(crate) fn mark_rect(&mut self, r: Rect) {
        let (Some((i0, i1)), Some((j0, j1))) = (
            self.cell_range(r.x, r.right(), self.area.x, self.nx),
            self.cell_range(r.y, r.bottom(), self.area.y, self.ny),
        ) else {
            return;
        };
        for j in j0..=j1 {
            for i in i0..=i1 {
                self.cells[j * self.nx + i] = true;
            }
        }
    }

    /// Marks the cells along a segment, widened by `half_width` pixels.
    pub(crate) fn mark_segment(&mut self, a: P, b: P, half_width: f64) {
        let Some((a, b)) = clip_segment(a, b, &self.area.expand(half_width + self.cell)) else {
            return;
        };
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let steps = ((len / (0.5 * self.cell)).ceil() as usize).min(100_000);
        let hw = half_width.max(0.5);
        for k in 0..=steps {
            let t = if steps == 0 {
                0.0
            } else {
                k as f64 / steps as f64
            };
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            self.mark_rect(Rect::new(p.0 - hw, p.1 - hw, 2.0 * hw, 2.0 * hw));
        }
    }

    /// Marks the cells inside the rings (even-odd rule), by scanlines.
    pub(crate) fn fill_rings(&mut self, rings: &[Vec<P>]) {
        let mut xs: Vec<f64> = Vec::new();
        for j in 0..self.ny {
            let yc = self.area.y + (j as f64 + 0.5) * self.cell;
            xs.clear();
            for ring in rings {
                if ring.len() < 3 {
                    continue;
                }
                let mut prev = ring[ring.len() - 1];
                for &cur in ring {
                    if (prev.1 <= yc) != (cur.1 <= yc) {
                        let t = (yc - prev.1) / (cur.1 - prev.1);
                        xs.push(prev.0 + t * (cur.0 - prev.0));
                    }
                    prev = cur;
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                if let Some((i0, i1)) = self.cell_range(pair[0], pair[1], self.area.x, self.nx) {
                    for i in i0..=i1 {
                        self.cells[j * self.nx + i] = true;
                    }
                }
            }
        }
    }

    /// The number of marked cells touching `r`.
    pub(crate) fn count(&self, r: Rect) -> usize {
        let (Some((i0, i1)), Some((j0, j1))) = (
            self.cell_range(r.x, r.right(), self.area.x, self.nx),
            self.cell_range(r.y, r.bottom(), self.area.y, self.ny),
        ) else {
            return 0;
        };
        let mut n = 0;
        for j in j0..=j1 {
            for i in i0..=i1 {
                n += usize::from(self.cells[j * self.nx + i]);
            }
        }
        n
    }
}
