//! Convex quadratic programs and the backends that solve them.
//!
//! The SQP states each subproblem as a [`StageQp`]: a QP over the stages of the planning
//! horizon, stored as the stages themselves (dynamics, cost blocks, bounds and rows of each
//! stage). Backends implement [`QpBackend`]; [`RiccatiBackend`], the default, solves the stage
//! form directly with an interior-point method whose Newton systems are a Riccati recursion;
//! [`ClarabelBackend`] writes the same QP out as one sparse problem for Clarabel's general
//! method, the reference in tests and an opt-in choice; [`QpChoice`] selects one.

mod clarabel_backend;
mod riccati;
mod sparse;
mod stage;

pub use clarabel_backend::ClarabelBackend;
pub use riccati::{IpmSettings, IpmStats, RiccatiBackend};
pub use stage::{Malformed, Rows, StageQp, StageSolution};

use std::time::Instant;

/// Outcome of a QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    /// Solved to the backend's tolerances.
    Solved,
    /// Solved to reduced tolerances.
    AlmostSolved,
    /// The QP has no feasible point.
    Infeasible,
    /// The deadline passed before the solve finished.
    TimeLimit,
    /// Iteration limit, numerical trouble or a malformed QP.
    Failed,
}

impl QpStatus {
    /// True when the solution may be used (solved, possibly to reduced tolerances).
    pub fn is_usable(self) -> bool {
        matches!(self, QpStatus::Solved | QpStatus::AlmostSolved)
    }
}

/// The QP backends a plan can be run with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QpChoice {
    /// [`ClarabelBackend`], the general sparse reference.
    Clarabel,
    /// [`RiccatiBackend`], the stage-wise interior-point method, the default.
    #[default]
    Riccati,
}

impl QpChoice {
    /// Every choice, in the order of [`QpChoice::name`]'s documentation.
    pub const ALL: [QpChoice; 2] = [QpChoice::Clarabel, QpChoice::Riccati];

    /// `clarabel` or `riccati`.
    pub fn name(self) -> &'static str {
        match self {
            QpChoice::Clarabel => "clarabel",
            QpChoice::Riccati => "riccati",
        }
    }

    /// The choice named `name` (see [`QpChoice::name`]).
    pub fn parse(name: &str) -> Option<QpChoice> {
        QpChoice::ALL.into_iter().find(|c| c.name() == name)
    }

    /// A fresh backend of this kind.
    pub fn backend(self) -> Box<dyn QpBackend + Send> {
        self.backend_with(&IpmSettings::default())
    }

    /// A fresh backend of this kind, the interior-point method with `ipm` (Clarabel keeps
    /// its own settings).
    pub fn backend_with(self, ipm: &IpmSettings) -> Box<dyn QpBackend + Send> {
        match self {
            QpChoice::Clarabel => Box::new(ClarabelBackend::default()),
            QpChoice::Riccati => Box::new(RiccatiBackend::with_settings(ipm.clone())),
        }
    }
}

/// A QP solver.
pub trait QpBackend {
    /// Solves `qp`, writing the solution into `out` (reusing its buffers); stops with
    /// [`QpStatus::TimeLimit`] when `deadline` passes first.
    fn solve(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<Instant>,
    ) -> QpStatus;

    /// A short name for reports.
    fn name(&self) -> &'static str;
}
