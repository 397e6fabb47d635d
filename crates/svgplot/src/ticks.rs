//! "Nice" axis ticks: steps of 1, 2 or 5 times a power of ten.

/// A positive step `m * 10^e` with `m` in {1, 2, 5}.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    m: i64,
    e: i32,
}

impl Step {
    /// The nice step nearest to `raw` (> 0, finite, not subnormal).
    pub(crate) fn nearest(raw: f64) -> Step {
        let e = raw.log10().floor() as i32;
        let f = raw / pow10(e);
        if f < 1.5 {
            Step { m: 1, e }
        } else if f < 3.0 {
            Step { m: 2, e }
        } else if f < 7.0 {
            Step { m: 5, e }
        } else {
            Step { m: 1, e: e + 1 }
        }
    }

    pub(crate) fn value(self) -> f64 {
        self.at(1)
    }

    /// `k * step`, computed so that decimal steps give the nearest double.
    pub(crate) fn at(self, k: i64) -> f64 {
        let n = (k as f64) * (self.m as f64);
        if self.e >= 0 {
            n * pow10(self.e)
        } else {
            n / pow10(-self.e)
        }
    }

    /// The next larger nice step.
    pub(crate) fn next(self) -> Step {
        match self.m {
            1 => Step { m: 2, e: self.e },
            2 => Step { m: 5, e: self.e },
            _ => Step {
                m: 1,
                e: self.e + 1,
            },
        }
    }

    /// Multiples of the step in `[lo, hi]` (a small tolerance keeps the ends).
    pub(crate) fn multiples_within(self, lo: f64, hi: f64) -> Vec<f64> {
        let s = self.value();
        let tol = 1e-9;
        let k0 = (lo / s - tol).ceil();
        let k1 = (hi / s + tol).floor();
        if !(k0.is_finite() && k1.is_finite()) || k1 < k0 || k1 - k0 > 10_000.0 {
            return Vec::new();
        }
        (k0 as i64..=k1 as i64).map(|k| self.at(k)).collect()
    }
}

fn pow10(e: i32) -> f64 {
    10f64.powi(e)
}

fn usable(v: f64) -> bool {
    v.is_finite() && v > 1e-290 && v < 1e290
}

/// The "nice" step (1, 2 or 5 times a power of ten) nearest to
/// `span / target_count`. Returns 1.0 when `span` is not a positive finite
/// number.
pub fn nice_step(span: f64, target_count: usize) -> f64 {
    let raw = span.abs() / target_count.clamp(1, 10_000) as f64;
    if usable(raw) {
        Step::nearest(raw).value()
    } else {
        1.0
    }
}

/// Ticks for an axis from `min` to `max`, about `target_count` intervals.
///
/// The result is ascending, evenly spaced by a step of 1, 2 or 5 times a
/// power of ten, and covers the range: the first tick is `<= min` and the
/// last is `>= max`. An empty or single-valued range is widened around its
/// value; non-finite input gives an empty vector. `min > max` is accepted and
/// treated as `max..min`.
pub fn nice_ticks(min: f64, max: f64, target_count: usize) -> Vec<f64> {
    match ticks_step(min, max, target_count) {
        Some((step, k0, k1)) => (k0..=k1).map(|k| step.at(k)).collect(),
        None => Vec::new(),
    }
}

pub(crate) fn ticks_step(min: f64, max: f64, target_count: usize) -> Option<(Step, i64, i64)> {
    if !min.is_finite() || !max.is_finite() {
        return None;
    }
    let (lo, hi) = widen(min.min(max), min.max(max));
    let target = target_count.clamp(1, 1000) as f64;
    let raw = (hi - lo) / target;
    if !usable(raw) {
        return None;
    }
    let step = Step::nearest(raw);
    let s = step.value();
    let snap = |q: f64, up: bool| {
        if (q - q.round()).abs() < 1e-9 {
            q.round()
        } else if up {
            q.ceil()
        } else {
            q.floor()
        }
    };
    let k0 = snap(lo / s, false);
    let k1 = snap(hi / s, true).max(k0 + 1.0);
    if !(k0.abs() < 9e15 && k1.abs() < 9e15) {
        return None;
    }
    Some((step, k0 as i64, k1 as i64))
}

/// Widens a degenerate range (equal ends, or a span below 1e-12 of the
/// magnitude) around its centre so that ticks can be drawn.
pub(crate) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    let mag = lo.abs().max(hi.abs());
    if hi - lo > mag * 1e-12 && hi - lo > 1e-280 {
        return (lo, hi);
    }
    let c = 0.5 * (lo + hi);
    let h = if c.abs() > 1e-280 { c.abs() * 0.1 } else { 1.0 };
    (c - h, c + h)
}

/// Formats a tick value for an axis whose ticks are `step` apart: as many
/// decimals as the step needs, scientific notation for very large or very
/// small numbers, and a true minus sign.
pub fn format_tick(value: f64, step: f64) -> String {
    if !value.is_finite() {
        return String::new();
    }
    let step = if usable(step.abs()) { step.abs() } else { 1.0 };
    let v = if value.abs() < step * 1e-6 {
        0.0
    } else {
        value
    };
    let s = if v != 0.0 && (v.abs() >= 1e7 || step < 1e-5) {
        let digits = (v.abs().log10().floor() - (step.log10() + 1e-9).floor()).clamp(0.0, 15.0);
        format!("{:.*e}", digits as usize, v)
    } else {
        let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 15.0);
        format!("{:.*}", decimals as usize, v)
    };
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("\u{2212}{rest}"),
        None => s,
    }
}
