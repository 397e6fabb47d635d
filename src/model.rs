//! The road-aligned spatial model of a chain of units (DESIGN "Spatial model" and "Vehicles of
//! more units"), its integration over one sampling interval with the input held, and the
//! exact Jacobian of that discrete step.
//!
//! State `z = (e_y, e_psi, beta_1 .. beta_{m-1})`, input `kappa` (unit 1's curvature),
//! independent variable the reference arc length `s`. Each joint rate follows from the speed
//! and yaw rate of the unit ahead, unit by unit. The step integrates with classical RK4, split at every curvature
//! joint of the reference line inside the interval (the road curvature jumps there) and in
//! sub-steps of at most [`MAX_SUBSTEP`]. The Jacobian is the derivative of exactly that
//! arithmetic (RK4 differentiated stage by stage), so it matches finite differences of
//! [`Model::step`] to round-off.

use crate::road::ReferenceLine;
use crate::vehicle::{Links, Vehicle, MAX_UNITS};

/// Largest state dimension: `(e_y, e_psi)` and one joint angle per towed unit.
pub const MAX_NZ: usize = MAX_UNITS + 1;

/// Road-aligned state `(e_y, e_psi, beta_1 .. beta_{m-1})` in the first [`Model::nz`]
/// entries; the rest stay zero.
pub type State = [f64; MAX_NZ];

/// Jacobian of one step: rows are the state at the end, columns the state at the start
/// followed by `kappa` (column [`Model::nz`]). Entries outside `nz x (nz + 1)` stay zero.
pub type StepJacobian = [[f64; MAX_NZ + 1]; MAX_NZ];

/// Longest RK4 sub-step, m. At 0.1 m the local error on the paper's roads is below 1e-11.
pub const MAX_SUBSTEP: f64 = 0.1;

/// A state from its components (the rest zero).
pub fn state(components: &[f64]) -> State {
    let mut z = [0.0; MAX_NZ];
    z[..components.len()].copy_from_slice(components);
    z
}

/// Parameters of the spatial model (the only vehicle quantities the kinematics use).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Per joint `j`: the hitch offset `M_j` on unit `j` and the length `L_{j+1}` of the
    /// unit hanging on it.
    links: Links,
}

impl Model {
    /// The model of a vehicle.
    pub fn new(v: &Vehicle) -> Model {
        Model { links: v.links() }
    }

    /// State dimension.
    pub fn nz(&self) -> usize {
        self.links.as_slice().len() + 2
    }

    /// Right-hand side `dz/ds` at road curvature `kg`.
    #[inline]
    pub fn rhs(&self, z: &State, kappa: f64, kg: f64) -> State {
        let d = 1.0 - z[0] * kg;
        let (sp, cp) = z[1].sin_cos();
        let r = d / cp;
        let mut f = [0.0; MAX_NZ];
        f[0] = d * sp / cp;
        f[1] = r * kappa - kg;
        // Speed and yaw rate of each unit's axle per metre driven by unit 1's axle.
        let (mut v, mut w) = (1.0, kappa);
        for (j, &(m, l)) in self.links.as_slice().iter().enumerate() {
            let (sb, cb) = z[2 + j].sin_cos();
            let a = v * sb / l;
            let b = (m / l) * cb * w;
            f[2 + j] = r * (w - a - b);
            let v_next = v * cb - m * w * sb;
            w = a + b;
            v = v_next;
        }
        f
    }

    /// Right-hand side and, when `JAC` (else it stays zero), its Jacobian with respect to
    /// `(z, kappa)`, for `NZ` states (`NC = NZ + 1` columns, the last one `kappa`'s).
    #[inline]
    fn rhs_jac<const NZ: usize, const NC: usize, const JAC: bool>(
        &self,
        z: &[f64; NZ],
        kappa: f64,
        kg: f64,
    ) -> ([f64; NZ], [[f64; NC]; NZ]) {
        let d = 1.0 - z[0] * kg;
        let (sp, cp) = z[1].sin_cos();
        let tn = sp / cp;
        let r = d / cp;
        let mut f = [0.0; NZ];
        let mut jac = [[0.0; NC]; NZ];
        f[0] = d * tn;
        f[1] = r * kappa - kg;
        if JAC {
            jac[0][0] = -kg * tn;
            jac[0][1] = d / (cp * cp);
            jac[1][0] = -kg * kappa / cp;
            jac[1][1] = r * kappa * tn;
            jac[1][NZ] = r;
        }
        // v, w and their derivatives with respect to (beta_1.., kappa), in state columns.
        let (mut v, mut w) = (1.0, kappa);
        let mut dv = [0.0; NC];
        let mut dw = [0.0; NC];
        dw[NZ] = 1.0;
        for (j, &(m, l)) in self.links.as_slice().iter().enumerate().take(NZ - 2) {
            let col = 2 + j;
            let (sb, cb) = z[col].sin_cos();
            let q = m / l;
            let a = v * sb / l;
            let b = q * cb * w;
            let g = w - a - b;
            f[col] = r * g;
            if JAC {
                jac[col][0] = -kg * g / cp;
                jac[col][1] = r * g * tn;
                let mut da = [0.0; NC];
                let mut db = [0.0; NC];
                for c in 2..NC {
                    da[c] = dv[c] * sb / l;
                    db[c] = q * cb * dw[c];
                }
                da[col] += v * cb / l;
                db[col] -= q * sb * w;
                for c in 2..NC {
                    jac[col][c] = r * (dw[c] - da[c] - db[c]);
                }
                for c in 2..NC {
                    let dvn = dv[c] * cb - m * dw[c] * sb;
                    dw[c] = da[c] + db[c];
                    dv[c] = dvn;
                }
                dv[col] += -v * sb - m * w * cb;
            }
            let v_next = v * cb - m * w * sb;
            w = a + b;
            v = v_next;
        }
        (f, jac)
    }

    /// Integrates from `s` over `ds` with `kappa` held: the state of [`Model::step_jac`], bit
    /// for bit, without the Jacobian.
    pub fn step(&self, line: &ReferenceLine, s: f64, ds: f64, z: &State, kappa: f64) -> State {
        self.step_dispatch::<false>(line, s, ds, z, kappa).0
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
        self.step_dispatch::<true>(line, s, ds, z, kappa)
    }

    /// [`Model::step_sized`] for this model's state dimension: the loops unroll and skip the
    /// padding (the same arithmetic in the same order as for any size, so the results are
    /// too).
    fn step_dispatch<const JAC: bool>(
        &self,
        line: &ReferenceLine,
        s: f64,
        ds: f64,
        z: &State,
        kappa: f64,
    ) -> (State, StepJacobian) {
        match self.nz() {
            2 => self.step_sized::<2, 3, JAC>(line, s, ds, z, kappa),
            3 => self.step_sized::<3, 4, JAC>(line, s, ds, z, kappa),
            4 => self.step_sized::<4, 5, JAC>(line, s, ds, z, kappa),
            _ => self.step_sized::<MAX_NZ, { MAX_NZ + 1 }, JAC>(line, s, ds, z, kappa),
        }
    }

    /// The step for `NZ` states, with its Jacobian (`NC = NZ + 1` columns) when `JAC`. The
    /// state's arithmetic is the same either way, so [`Model::step`] and
    /// [`Model::step_jac`] agree bit for bit (an SQP may evaluate a trial step without its
    /// Jacobian and still accept exactly the iterate it would have had with it); without
    /// `JAC` the sensitivity arithmetic is left out.
    fn step_sized<const NZ: usize, const NC: usize, const JAC: bool>(
        &self,
        line: &ReferenceLine,
        s: f64,
        ds: f64,
        z0: &State,
        kappa: f64,
    ) -> (State, StepJacobian) {
        let mut z = [0.0; NZ];
        z.copy_from_slice(&z0[..NZ]);
        let mut jac = [[0.0; NC]; NZ];
        for (i, row) in jac.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        let end = s + ds;
        let mut a = s;
        while a < end {
            let b = line.next_joint(a).min(end);
            let n = ((b - a) / MAX_SUBSTEP).ceil().max(1.0) as usize;
            let h = (b - a) / n as f64;
            let kappa_g = line.piece_curvature(0.5 * (a + b));
            for k in 0..n {
                let s0 = a + k as f64 * h;
                let kg0 = kappa_g.at(s0);
                let kgm = kappa_g.at(s0 + 0.5 * h);
                let kg1 = kappa_g.at(s0 + h);
                // Stage values and their sensitivities dK = J_z dZ + J_u e_kappa.
                let (k1, j1) = self.rhs_jac::<NZ, NC, JAC>(&z, kappa, kg0);
                let z2 = add(&z, &k1, 0.5 * h);
                let (k2, j2) = self.rhs_jac::<NZ, NC, JAC>(&z2, kappa, kgm);
                let z3 = add(&z, &k2, 0.5 * h);
                let (k3, j3) = self.rhs_jac::<NZ, NC, JAC>(&z3, kappa, kgm);
                let z4 = add(&z, &k3, h);
                let (k4, j4) = self.rhs_jac::<NZ, NC, JAC>(&z4, kappa, kg1);
                if JAC {
                    let d1 = chain(&j1, &jac);
                    let d2 = chain(&j2, &add_mat(&jac, &d1, 0.5 * h));
                    let d3 = chain(&j3, &add_mat(&jac, &d2, 0.5 * h));
                    let d4 = chain(&j4, &add_mat(&jac, &d3, h));
                    for i in 0..NZ {
                        for c in 0..NC {
                            jac[i][c] +=
                                h / 6.0 * (d1[i][c] + 2.0 * d2[i][c] + 2.0 * d3[i][c] + d4[i][c]);
                        }
                    }
                }
                for i in 0..NZ {
                    z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            a = b;
        }
        let mut out_z = [0.0; MAX_NZ];
        out_z[..NZ].copy_from_slice(&z);
        let mut out_jac: StepJacobian = [[0.0; MAX_NZ + 1]; MAX_NZ];
        for (row, r) in out_jac.iter_mut().zip(&jac) {
            row[..NC].copy_from_slice(r);
        }
        (out_z, out_jac)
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

/// `z + h k`.
#[inline]
fn add<const N: usize>(z: &[f64; N], k: &[f64; N], h: f64) -> [f64; N] {
    let mut out = *z;
    for (o, k) in out.iter_mut().zip(k) {
        *o += h * k;
    }
    out
}

/// `a + h b`.
#[inline]
fn add_mat<const NZ: usize, const NC: usize>(
    a: &[[f64; NC]; NZ],
    b: &[[f64; NC]; NZ],
    h: f64,
) -> [[f64; NC]; NZ] {
    let mut out = *a;
    for (o, b) in out.iter_mut().zip(b) {
        for (o, b) in o.iter_mut().zip(b) {
            *o += h * b;
        }
    }
    out
}

/// `J_z * S + [0 | J_u]` where `j = [J_z | J_u]` and `S` are `NZ x (NZ + 1)`.
#[inline]
fn chain<const NZ: usize, const NC: usize>(
    j: &[[f64; NC]; NZ],
    s: &[[f64; NC]; NZ],
) -> [[f64; NC]; NZ] {
    let mut out = [[0.0; NC]; NZ];
    for i in 0..NZ {
        for c in 0..NC {
            let mut acc = j[i][0] * s[0][c];
            for k in 1..NZ {
                acc += j[i][k] * s[k][c];
            }
            out[i][c] = acc;
        }
        out[i][NZ] += j[i][NZ];
    }
    out
}
