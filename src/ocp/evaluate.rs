//! Nonlinear evaluation of an iterate: exact rollout of the curvature sequence, the lateral
//! offsets of the trailer axle and of every body point at their own foot points (with
//! gradients), the objective, and the violation of the corridor.

use super::{Corridor, Objective, Problem};
use crate::body::{BodyPoint, VehicleFrame, TRAILER_AXLE};
use crate::model::{Model, State, StepJacobian};

/// One body point at one sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointRecord {
    /// Arc length of its foot point.
    pub s: f64,
    /// Signed lateral offset.
    pub e: f64,
    /// Gradient of `e` with respect to `(e_y, e_psi, beta)` of its sample.
    pub grad: [f64; 3],
    /// Corridor bounds at its foot point (margin included).
    pub lower: f64,
    /// Upper corridor bound.
    pub upper: f64,
    /// Gradient of the upper-bound constraint `e - upper(s)` with respect to the state.
    pub grad_upper: [f64; 3],
    /// Gradient of the lower-bound constraint `lower(s) - e`.
    pub grad_lower: [f64; 3],
}

impl PointRecord {
    /// How far the point lies outside its corridor (0 inside).
    pub fn violation(&self) -> f64 {
        (self.e - self.upper).max(self.lower - self.e).max(0.0)
    }
}

/// Everything the SQP needs to know about one iterate. Buffers are reused across iterations.
#[derive(Debug, Clone, Default)]
pub struct Evaluation {
    /// Inputs `kappa_0 .. kappa_{N-1}`.
    pub kappas: Vec<f64>,
    /// States `z_0 .. z_N`.
    pub states: Vec<State>,
    /// Trailer-axle lateral offsets at samples `0..=N`.
    pub trailer_e: Vec<f64>,
    /// Their gradients.
    pub trailer_grad: Vec<[f64; 3]>,
    /// Body points, `points[(i - 1) * P + p]` for sample `i = 1..=N` and point `p`.
    pub points: Vec<PointRecord>,
    /// Step Jacobians `d z_{i+1} / d (z_i, kappa_i)`, `i = 0..N-1` (filled when linearising).
    pub jacobians: Vec<StepJacobian>,
    /// `J_e` (for epigraph objectives: the maximum itself).
    pub j_e: f64,
    /// `J_kappa`.
    pub j_kappa: f64,
    /// Sum of corridor violations over all points and samples, m.
    pub violation_sum: f64,
    /// Largest single violation, m.
    pub violation_max: f64,
    /// False when some point could not be projected (the iterate left the road's frame).
    pub valid: bool,
}

impl Evaluation {
    /// Objective value `J_e + J_kappa`.
    pub fn cost(&self) -> f64 {
        self.j_e + self.j_kappa
    }
}

/// Evaluates iterates of one problem.
#[derive(Debug, Clone)]
pub struct Evaluator<'a> {
    /// The problem.
    pub problem: &'a Problem,
    /// Its corridor.
    pub corridor: Corridor,
    /// Body points (constraints and j5).
    pub points: Vec<BodyPoint>,
    model: Model,
}

impl<'a> Evaluator<'a> {
    /// An evaluator for `problem`.
    pub fn new(problem: &'a Problem) -> Evaluator<'a> {
        Evaluator {
            problem,
            corridor: Corridor::new(problem),
            points: problem.body_points(),
            model: problem.model(),
        }
    }

    /// Number of body points per sample.
    pub fn n_points(&self) -> usize {
        self.points.len()
    }

    /// Points that enter j5: those on the long sides (corners included).
    pub fn is_side_point(&self, p: usize) -> bool {
        self.points[p].b != 0.0
    }

    /// Evaluates `kappas` into `ev` (rollout, offsets, objective, violation); with
    /// `linearise`, also the step Jacobians.
    pub fn evaluate(&self, kappas: &[f64], linearise: bool, ev: &mut Evaluation) {
        let pb = self.problem;
        let line = &pb.road.line;
        let n = pb.n;
        ev.kappas.clear();
        ev.kappas.extend_from_slice(kappas);
        ev.states.clear();
        ev.states.push(pb.z0);
        ev.jacobians.clear();
        let mut z = pb.z0;
        for (i, &k) in kappas.iter().enumerate() {
            if linearise {
                let (zn, jac) = self.model.step_jac(line, pb.s(i), pb.ds, &z, k);
                ev.jacobians.push(jac);
                z = zn;
            } else {
                z = self.model.step(line, pb.s(i), pb.ds, &z, k);
            }
            ev.states.push(z);
        }
        ev.valid = true;
        ev.trailer_e.clear();
        ev.trailer_grad.clear();
        ev.points.clear();
        ev.violation_sum = 0.0;
        ev.violation_max = 0.0;
        let np = self.points.len();
        for i in 0..=n {
            let s = pb.s(i);
            let fr = VehicleFrame::new(line, &pb.vehicle, s, &ev.states[i]);
            match fr.lateral(line, &TRAILER_AXLE, None) {
                Some((pr, g)) => {
                    ev.trailer_e.push(pr.e);
                    ev.trailer_grad.push(g);
                }
                None => {
                    ev.valid = false;
                    ev.trailer_e.push(f64::NAN);
                    ev.trailer_grad.push([0.0; 3]);
                }
            }
            if i == 0 {
                continue;
            }
            for p in 0..np {
                let rec = match fr.lateral_full(line, &self.points[p], None) {
                    Some((pr, g, gs)) => {
                        let b = self.corridor.bounds(pr.s);
                        let mut gu = [0.0; 3];
                        let mut gl = [0.0; 3];
                        for c in 0..3 {
                            gu[c] = g[c] - b.upper_slope * gs[c];
                            gl[c] = b.lower_slope * gs[c] - g[c];
                        }
                        PointRecord {
                            s: pr.s,
                            e: pr.e,
                            grad: g,
                            lower: b.lower,
                            upper: b.upper,
                            grad_upper: gu,
                            grad_lower: gl,
                        }
                    }
                    None => {
                        ev.valid = false;
                        PointRecord {
                            s: fr.hint(&self.points[p]),
                            e: f64::NAN,
                            grad: [0.0; 3],
                            lower: 0.0,
                            upper: 0.0,
                            grad_upper: [0.0; 3],
                            grad_lower: [0.0; 3],
                        }
                    }
                };
                let v = rec.violation();
                ev.violation_sum += v;
                ev.violation_max = ev.violation_max.max(v);
                ev.points.push(rec);
            }
        }
        debug_assert_eq!(ev.points.len(), n * np);
        // J_kappa over i = 1..N-1.
        ev.j_kappa = kappas.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
        ev.j_e = self.objective_value(ev);
        if !ev.valid {
            ev.j_e = f64::INFINITY;
            ev.violation_sum = f64::INFINITY;
            ev.violation_max = f64::INFINITY;
        }
    }

    /// `J_e` of an evaluated iterate.
    fn objective_value(&self, ev: &Evaluation) -> f64 {
        let pb = self.problem;
        let n = pb.n;
        let ey = |i: usize| ev.states[i][0];
        match pb.objective {
            Objective::TractorCentering => (1..=n).map(|i| ey(i).powi(2)).sum(),
            Objective::TrailerCentering => (1..=n).map(|i| ev.trailer_e[i].powi(2)).sum(),
            Objective::WeightedCentering => (1..=n)
                .map(|i| ((1.0 - pb.k) * ey(i) + pb.k * ev.trailer_e[i]).powi(2))
                .sum(),
            Objective::MaxAxleDeviation => (1..=n)
                .map(|i| ey(i).abs().max(ev.trailer_e[i].abs()))
                .fold(0.0, f64::max),
            Objective::MaxSideDeviation => {
                let np = self.points.len();
                let mut m: f64 = 0.0;
                for i in 1..=n {
                    for p in 0..np {
                        if self.is_side_point(p) {
                            m = m.max(ev.points[(i - 1) * np + p].e.abs());
                        }
                    }
                }
                m
            }
        }
    }
}
