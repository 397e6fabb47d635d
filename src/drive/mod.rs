//! The closed loop of DESIGN "Receding horizon: `tractrix drive`": the truth model, its
//! parameter mismatch and the measurement noise.

pub mod mismatch;
pub mod noise;
pub mod truth;

pub use mismatch::{Mismatch, Parameter};
pub use noise::PoseNoise;
pub use truth::{Truth, TruthState};
