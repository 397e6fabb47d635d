//! A planned path: one row per sample with the road-aligned state, the Cartesian poses of
//! both bodies and the trailer-axle offset — the content of `path.csv`.

use crate::body::{VehicleFrame, TRAILER_AXLE};
use crate::model::State;
use crate::road::ReferenceLine;
use crate::vehicle::{Pose, Vehicle};

/// One sample of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSample {
    /// Reference arc length.
    pub s: f64,
    /// Input applied on `[s, s + ds]` (the last sample repeats the last input).
    pub kappa: f64,
    /// `(e_y, e_psi, beta)`.
    pub z: State,
    /// Tractor rear-axle pose.
    pub tractor: Pose,
    /// Trailer-axle pose.
    pub trailer: Pose,
    /// Lateral offset of the trailer axle at its own foot point.
    pub trailer_e_y: f64,
}

impl PlanSample {
    /// The row's values in the column order of `path.csv` (`output::PATH_HEADER`).
    pub fn csv_values(&self) -> [f64; 12] {
        [
            self.s,
            self.tractor.x,
            self.tractor.y,
            self.tractor.theta,
            self.kappa,
            self.z[0],
            self.z[1],
            self.z[2],
            self.trailer.x,
            self.trailer.y,
            self.trailer.theta,
            self.trailer_e_y,
        ]
    }
}

/// A plan: samples `0..=N` at spacing `ds`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Sampling distance.
    pub ds: f64,
    /// The samples.
    pub samples: Vec<PlanSample>,
}

impl Plan {
    /// Builds the rows from an input sequence and its exact rollout.
    pub fn new(
        line: &ReferenceLine,
        vehicle: &Vehicle,
        s0: f64,
        ds: f64,
        kappas: &[f64],
        states: &[State],
    ) -> Plan {
        let mut samples = Vec::with_capacity(states.len());
        for (i, z) in states.iter().enumerate() {
            let s = s0 + i as f64 * ds;
            let fr = VehicleFrame::new(line, vehicle, s, z);
            let te = fr
                .lateral(line, &TRAILER_AXLE, None)
                .map(|(p, _)| p.e)
                .unwrap_or(f64::NAN);
            let kappa = kappas.get(i).or(kappas.last()).copied().unwrap_or(0.0);
            samples.push(PlanSample {
                s,
                kappa,
                z: *z,
                tractor: fr.tractor,
                trailer: fr.trailer,
                trailer_e_y: te,
            });
        }
        Plan { ds, samples }
    }

    /// The applied inputs `kappa_0 .. kappa_{N-1}`.
    pub fn inputs(&self) -> Vec<f64> {
        let n = self.samples.len().saturating_sub(1);
        self.samples[..n].iter().map(|p| p.kappa).collect()
    }

    /// Number of intervals N.
    pub fn n(&self) -> usize {
        self.samples.len().saturating_sub(1)
    }
}
