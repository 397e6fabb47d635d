//! The road-aligned spatial model of the tractor-trailer (DESIGN "Spatial model"), its
//! integration over one sampling interval with the input held, and the exact Jacobian of that
//! discrete step.
//!
//! State `z = (e_y, e_psi, beta)`, input `kappa` (tractor curvature), independent variable the
//! reference arc length `s`. The step integrates with classical RK4, split at every curvature
//! joint of the reference line inside the interval (the road curvature jumps there) and in
//! sub-steps of at most [`MAX_SUBSTEP`]. The Jacobian is the derivative of exactly that
//! arithmetic (RK4 differentiated stage by stage), so it matches finite differences of
//! [`Model::step`] to round-off.

use crate::road::ReferenceLine;
use crate::vehicle::Vehicle;

/// Number of state components.
pub const NZ: usize = 3;

/// Road-aligned state `(e_y, e_psi, beta)`.
pub type State = [f64; NZ];

/// Jacobian of one step: rows are `(e_y, e_psi, beta)` at the end, columns
/// `(e_y, e_psi, beta, kappa)` at the start.
pub type StepJacobian = [[f64; 4]; 3];

/// Longest RK4 sub-step, m. At 0.1 m the local error on the paper's roads is below 1e-11.
pub const MAX_SUBSTEP: f64 = 0.1;

/// Parameters of the spatial model (the only vehicle quantities the kinematics use).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Hitch to trailer axle, L2.
    pub l2: f64,
    /// Signed hitch offset M1 (negative behind the rear axle).
    pub m1: f64,
}

impl Model {
    /// The model of a vehicle.
    pub fn new(v: &Vehicle) -> Model {
        Model {
            l2: v.trailer_length,
            m1: v.hitch_offset,
        }
    }

    /// Right-hand side `dz/ds` at road curvature `kg`.
    #[inline]
    pub fn rhs(&self, z: &State, kappa: f64, kg: f64) -> State {
        let d = 1.0 - z[0] * kg;
        let (sp, cp) = z[1].sin_cos();
        let (sb, cb) = z[2].sin_cos();
        let r = d / cp;
        let g = kappa - sb / self.l2 - (self.m1 / self.l2) * cb * kappa;
        [d * sp / cp, r * kappa - kg, r * g]
    }

    /// Right-hand side and its Jacobian with respect to `(z, kappa)`.
    #[inline]
    fn rhs_jac(&self, z: &State, kappa: f64, kg: f64) -> (State, StepJacobian) {
        let d = 1.0 - z[0] * kg;
        let (sp, cp) = z[1].sin_cos();
        let (sb, cb) = z[2].sin_cos();
        let tn = sp / cp;
        let r = d / cp;
        let q = self.m1 / self.l2;
        let g = kappa - sb / self.l2 - q * cb * kappa;
        let f = [d * tn, r * kappa - kg, r * g];
        let j = [
            [-kg * tn, d / (cp * cp), 0.0, 0.0],
            [-kg * kappa / cp, r * kappa * tn, 0.0, r],
            [
                -kg * g / cp,
                r * g * tn,
                r * (q * sb * kappa - cb / self.l2),
                r * (1.0 - q * cb),
            ],
        ];
        (f, j)
    }

    /// Integrates from `s` over `ds` with `kappa` held.
    pub fn step(&self, line: &ReferenceLine, s: f64, ds: f64, z: &State, kappa: f64) -> State {
        let mut z = *z;
        let end = s + ds;
        let mut a = s;
        while a < end {
            let b = line.next_joint(a).min(end);
            let n = ((b - a) / MAX_SUBSTEP).ceil().max(1.0) as usize;
            let h = (b - a) / n as f64;
            let mid = 0.5 * (a + b);
            for k in 0..n {
                let s0 = a + k as f64 * h;
                z = self.rk4(line, s0, h, mid, &z, kappa);
            }
            a = b;
        }
        z
    }

    #[inline]
    fn rk4(&self, line: &ReferenceLine, s0: f64, h: f64, mid: f64, z: &State, u: f64) -> State {
        let kg0 = line.kappa_on_piece(s0, mid);
        let kgm = line.kappa_on_piece(s0 + 0.5 * h, mid);
        let kg1 = line.kappa_on_piece(s0 + h, mid);
        let k1 = self.rhs(z, u, kg0);
        let z2 = add(z, &k1, 0.5 * h);
        let k2 = self.rhs(&z2, u, kgm);
        let z3 = add(z, &k2, 0.5 * h);
        let k3 = self.rhs(&z3, u, kgm);
        let z4 = add(z, &k3, h);
        let k4 = self.rhs(&z4, u, kg1);
        let mut out = *z;
        for i in 0..3 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }

    /// Integrates like [`Model::step`] and returns the exact Jacobian of the step.
    pub fn step_jac(
        &self,
        line: &ReferenceLine,
        s: f64,
        ds: f64,
        z: &State,
        kappa: f64,
    ) -> (State, StepJacobian) {
        let mut z = *z;
        let mut jac: StepJacobian = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ];
        let end = s + ds;
        let mut a = s;
        while a < end {
            let b = line.next_joint(a).min(end);
            let n = ((b - a) / MAX_SUBSTEP).ceil().max(1.0) as usize;
            let h = (b - a) / n as f64;
            let mid = 0.5 * (a + b);
            for k in 0..n {
                let s0 = a + k as f64 * h;
                let kg0 = line.kappa_on_piece(s0, mid);
                let kgm = line.kappa_on_piece(s0 + 0.5 * h, mid);
                let kg1 = line.kappa_on_piece(s0 + h, mid);
                // Stage values and their sensitivities dK = J_z dZ + J_u e_kappa.
                let (k1, j1) = self.rhs_jac(&z, kappa, kg0);
                let d1 = chain(&j1, &jac);
                let z2 = add(&z, &k1, 0.5 * h);
                let s2 = add_mat(&jac, &d1, 0.5 * h);
                let (k2, j2) = self.rhs_jac(&z2, kappa, kgm);
                let d2 = chain(&j2, &s2);
                let z3 = add(&z, &k2, 0.5 * h);
                let s3 = add_mat(&jac, &d2, 0.5 * h);
                let (k3, j3) = self.rhs_jac(&z3, kappa, kgm);
                let d3 = chain(&j3, &s3);
                let z4 = add(&z, &k3, h);
                let s4 = add_mat(&jac, &d3, h);
                let (k4, j4) = self.rhs_jac(&z4, kappa, kg1);
                let d4 = chain(&j4, &s4);
                for i in 0..3 {
                    z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    for c in 0..4 {
                        jac[i][c] +=
                            h / 6.0 * (d1[i][c] + 2.0 * d2[i][c] + 2.0 * d3[i][c] + d4[i][c]);
                    }
                }
            }
            a = b;
        }
        (z, jac)
    }

    /// Rolls a curvature sequence out from `z0`: `states[i]` at `s0 + i ds`, `i = 0..=n`
    /// where `n = kappas.len()`. `states` is overwritten (no allocation when it has capacity).
    pub fn rollout_into(
        &self,
        line: &ReferenceLine,
        s0: f64,
        ds: f64,
        z0: &State,
        kappas: &[f64],
        states: &mut Vec<State>,
    ) {
        states.clear();
        states.push(*z0);
        let mut z = *z0;
        for (i, &k) in kappas.iter().enumerate() {
            z = self.step(line, s0 + i as f64 * ds, ds, &z, k);
            states.push(z);
        }
    }

    /// Allocating form of [`Model::rollout_into`].
    pub fn rollout(
        &self,
        line: &ReferenceLine,
        s0: f64,
        ds: f64,
        z0: &State,
        kappas: &[f64],
    ) -> Vec<State> {
        let mut out = Vec::with_capacity(kappas.len() + 1);
        self.rollout_into(line, s0, ds, z0, kappas, &mut out);
        out
    }
}

#[inline]
fn add(z: &State, k: &State, h: f64) -> State {
    [z[0] + h * k[0], z[1] + h * k[1], z[2] + h * k[2]]
}

#[inline]
fn add_mat(a: &StepJacobian, b: &StepJacobian, h: f64) -> StepJacobian {
    let mut out = *a;
    for i in 0..3 {
        for c in 0..4 {
            out[i][c] += h * b[i][c];
        }
    }
    out
}

/// `J_z * S + [0 | J_u]` where `j = [J_z | J_u]` (3x4) and `S` is 3x4.
#[inline]
fn chain(j: &StepJacobian, s: &StepJacobian) -> StepJacobian {
    let mut out = [[0.0; 4]; 3];
    for i in 0..3 {
        for c in 0..4 {
            out[i][c] = j[i][0] * s[0][c] + j[i][1] * s[1][c] + j[i][2] * s[2][c];
        }
        out[i][3] += j[i][3];
    }
    out
}
