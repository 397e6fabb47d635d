//! `nice_ticks`: ascending, evenly spaced, 1/2/5 x 10^k, covering the range.

use tractrix_svgplot::{format_tick, nice_step, nice_ticks};

/// Whether `step` is 1, 2 or 5 times a power of ten, up to `rel` relative error.
fn is_nice(step: f64, rel: f64) -> bool {
    let e = step.log10().floor();
    let m = step / 10f64.powf(e);
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|n| (m - n).abs() < rel * n)
}

fn check(min: f64, max: f64, target: usize) -> Vec<f64> {
    let t = nice_ticks(min, max, target);
    let (lo, hi) = (min.min(max), min.max(max));
    assert!(t.len() >= 2, "{min} {max} {target}: {t:?}");
    assert!(
        t.len() <= 2 * target.max(1) + 3,
        "{min} {max} {target}: {} ticks",
        t.len()
    );
    let step = t[1] - t[0];
    assert!(step > 0.0);
    // Differences of large tick values carry their rounding error.
    let mag = t[0].abs().max(t[t.len() - 1].abs());
    let rel = 1e-9 + 8.0 * f64::EPSILON * mag / step;
    assert!(is_nice(step, rel), "{min} {max}: step {step}");
    for w in t.windows(2) {
        assert!(w[1] > w[0], "not ascending: {t:?}");
        assert!(((w[1] - w[0]) - step).abs() <= rel * step, "uneven: {t:?}");
    }
    let tol = 1e-9 * step;
    assert!(
        t[0] <= lo + tol && *t.last().unwrap() >= hi - tol,
        "{lo}..{hi} not covered by {t:?}"
    );
    // Covering without waste: the outer ticks are within one step of the range.
    if hi > lo {
        assert!(
            t[0] > lo - step - tol && *t.last().unwrap() < hi + step + tol,
            "{t:?}"
        );
    }
    t
}

#[test]
fn simple_ranges() {
    assert_eq!(
        nice_ticks(0.0, 10.0, 5),
        vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    );
    assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    assert_eq!(nice_ticks(-0.3, 0.3, 3), vec![-0.4, -0.2, 0.0, 0.2, 0.4]);
    assert_eq!(
        nice_ticks(0.0, 134.4, 6),
        vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0]
    );
    check(-8.72, 8.72, 5);
    check(0.0, 0.0833, 4);
}

#[test]
fn many_ranges() {
    // A small deterministic generator over many magnitudes.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..5000 {
        let scale = 10f64.powf(next() * 24.0 - 12.0);
        let a = (next() - 0.5) * scale;
        let b = a + next() * scale;
        let target = 1 + (next() * 12.0) as usize;
        check(a, b, target);
    }
}

#[test]
fn degenerate_ranges() {
    for v in [0.0, 1.0, -3.5, 1e-12, 1e12] {
        check(v, v, 5);
    }
    assert!(nice_ticks(f64::NAN, 1.0, 5).is_empty());
    assert!(nice_ticks(0.0, f64::INFINITY, 5).is_empty());
    // Reversed input is accepted.
    assert_eq!(nice_ticks(10.0, 0.0, 5), nice_ticks(0.0, 10.0, 5));
    check(0.0, 1.0, 0);
    check(0.0, 1.0, 100_000);
    check(1e6, 1e6 + 1e-6, 5);
}

#[test]
fn steps() {
    assert_eq!(nice_step(10.0, 5), 2.0);
    assert_eq!(nice_step(1.0, 4), 0.2);
    assert_eq!(nice_step(70.0, 1), 100.0);
    assert_eq!(nice_step(0.0, 5), 1.0);
}

#[test]
fn tick_labels() {
    assert_eq!(format_tick(0.30000000000000004, 0.1), "0.3");
    assert_eq!(format_tick(-5.0, 5.0), "\u{2212}5");
    assert_eq!(format_tick(0.05, 0.05), "0.05");
    assert_eq!(format_tick(-1e-17, 0.1), "0.0");
    assert_eq!(format_tick(120.0, 20.0), "120");
    assert_eq!(format_tick(2.5e-7, 5e-8), "2.5e-7");
    assert_eq!(format_tick(3e9, 1e9), "3e9");
    assert_eq!(format_tick(f64::NAN, 1.0), "");
}
