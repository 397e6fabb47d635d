//! Seeded Gaussian measurement noise on the measured pose (`--noise SIGMA --seed N`).

use rand_pcg::rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Standard deviation of each heading's noise per metre of position noise: a pose measured
/// to `sigma` m is measured to `sigma / 10` rad in every heading.
pub const HEADING_PER_POSITION: f64 = 0.1;

/// Noise on a measured pose: `x`, `y` with standard deviation `sigma` m, each heading with
/// `sigma * HEADING_PER_POSITION` rad, all independent, from a PCG generator (`pcg64_fast`)
/// seeded with `seed`, so that a run is repeatable.
#[derive(Debug, Clone)]
pub struct PoseNoise {
    sigma: f64,
    rng: Pcg64Mcg,
}

impl PoseNoise {
    /// Noise of standard deviation `sigma` (0: none) from `seed`.
    pub fn new(sigma: f64, seed: u64) -> PoseNoise {
        PoseNoise {
            sigma,
            rng: Pcg64Mcg::seed_from_u64(seed),
        }
    }

    /// The measured position and headings of a true pose.
    pub fn measure(&mut self, x: f64, y: f64, headings: &[f64]) -> (f64, f64, Vec<f64>) {
        if self.sigma == 0.0 {
            return (x, y, headings.to_vec());
        }
        let s = self.sigma;
        let mx = x + s * self.gaussian();
        let my = y + s * self.gaussian();
        let th = headings
            .iter()
            .map(|t| t + s * HEADING_PER_POSITION * self.gaussian())
            .collect();
        (mx, my, th)
    }

    /// A standard normal number (Box-Muller on two uniforms in (0, 1]).
    fn gaussian(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A uniform number in (0, 1] from the top 53 bits.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }
}
