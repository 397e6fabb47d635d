//! The reference QP backend: the stage QP written out as one sparse QP and solved by
//! Clarabel's general interior-point method. It knows nothing of the stage structure beyond
//! this translation, which makes it an independent check of the Riccati backend.

use super::sparse::{CscMatrix, TripletBuilder};
use super::{QpBackend, QpStatus, StageQp, StageSolution};
use clarabel::algebra::CscMatrix as ClCsc;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use std::time::Instant;

/// Clarabel with settings suited to the SQP subproblems.
#[derive(Debug, Clone)]
pub struct ClarabelBackend {
    /// Interior-point iteration limit.
    pub max_iter: u32,
    /// Gap and feasibility tolerance.
    pub tolerance: f64,
}

impl Default for ClarabelBackend {
    fn default() -> Self {
        ClarabelBackend {
            max_iter: 200,
            tolerance: 1e-9,
        }
    }
}

/// Column positions of the stage QP's variables in the sparse form:
/// `[dz_0 .. dz_{n-1} | u_0 .. u_{n-2} | t | sigma of each elastic row]`.
struct Columns {
    nz: usize,
    u0: usize,
    t: Option<usize>,
    /// Column of each row's slack (`usize::MAX` for hard rows).
    sigma: Vec<usize>,
    total: usize,
}

impl Columns {
    fn new(qp: &StageQp) -> Columns {
        let u0 = qp.n * qp.nz;
        let t = qp.epigraph.then_some(u0 + qp.inputs());
        let mut next = u0 + qp.inputs() + usize::from(qp.epigraph);
        let sigma = qp
            .rows
            .elastic
            .iter()
            .map(|&e| {
                if e {
                    next += 1;
                    next - 1
                } else {
                    usize::MAX
                }
            })
            .collect();
        Columns {
            nz: qp.nz,
            u0,
            t,
            sigma,
            total: next,
        }
    }

    fn dz(&self, i: usize, c: usize) -> usize {
        i * self.nz + c
    }

    fn u(&self, i: usize) -> usize {
        self.u0 + i
    }
}

/// The sparse form `min 1/2 x'Px + q'x  s.t.  A x + s = b, s in {0}^m_eq x R+^m_in`.
struct Sparse {
    p: CscMatrix,
    q: Vec<f64>,
    a: CscMatrix,
    b: Vec<f64>,
    n_eq: usize,
}

fn sparse_form(qp: &StageQp, col: &Columns) -> Sparse {
    let (n, nz) = (qp.n, qp.nz);
    let mut p = TripletBuilder::default();
    let mut q = vec![0.0; col.total];
    for i in 0..n {
        for r in 0..nz {
            q[col.dz(i, r)] = qp.qz[i * nz + r];
            for c in r..nz {
                let v = qp.hzz[i * nz * nz + r * nz + c];
                if v != 0.0 {
                    p.push(col.dz(i, r), col.dz(i, c), v);
                }
            }
        }
        if i + 1 < n {
            q[col.u(i)] = qp.qu[i];
            p.push(col.u(i), col.u(i), qp.huu[i]);
            if i > 0 {
                p.push(col.u(i - 1), col.u(i), qp.hup[i]);
                p.push(col.u(i - 1), col.u(i - 1), qp.hpp[i]);
            }
            for c in 0..nz {
                let v = qp.hzu[i * nz + c];
                if v != 0.0 {
                    p.push(col.dz(i, c), col.u(i), v);
                }
            }
        }
    }
    if let Some(t) = col.t {
        q[t] = qp.qt;
    }
    for (j, &c) in col.sigma.iter().enumerate() {
        if c != usize::MAX && qp.rows.elastic[j] {
            q[c] = qp.penalty;
        }
    }
    let mut a = TripletBuilder::default();
    let mut b = Vec::new();
    let mut row = 0;
    // dz_0 = 0, then the dynamics.
    for c in 0..nz {
        a.push(row, col.dz(0, c), 1.0);
        b.push(0.0);
        row += 1;
    }
    for i in 0..n - 1 {
        let am = qp.a_of(i);
        for r in 0..nz {
            a.push(row, col.dz(i + 1, r), 1.0);
            for c in 0..nz {
                if am[r * nz + c] != 0.0 {
                    a.push(row, col.dz(i, c), -am[r * nz + c]);
                }
            }
            a.push(row, col.u(i), -qp.b[i * nz + r]);
            b.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    for i in 0..n {
        for j in qp.rows.of_stage(i) {
            for c in 0..nz {
                let g = qp.rows.g[j * nz + c];
                if g != 0.0 {
                    a.push(row, col.dz(i, c), g);
                }
            }
            if qp.rows.gu[j] != 0.0 {
                a.push(row, col.u(i), qp.rows.gu[j]);
            }
            if let (Some(t), true) = (col.t, qp.rows.ct[j] != 0.0) {
                a.push(row, t, qp.rows.ct[j]);
            }
            if qp.rows.elastic[j] {
                a.push(row, col.sigma[j], -1.0);
            }
            b.push(qp.rows.h[j]);
            row += 1;
        }
    }
    for &c in &col.sigma {
        if c != usize::MAX {
            a.push(row, c, -1.0);
            b.push(0.0);
            row += 1;
        }
    }
    for i in 0..n - 1 {
        for (sign, rhs) in [(1.0, qp.u_hi[i]), (-1.0, -qp.u_lo[i])] {
            a.push(row, col.u(i), sign);
            b.push(rhs);
            row += 1;
        }
        for (sign, rhs) in [(1.0, qp.r_hi[i]), (-1.0, -qp.r_lo[i])] {
            a.push(row, col.u(i), sign);
            if i > 0 {
                a.push(row, col.u(i - 1), -sign);
            }
            b.push(rhs);
            row += 1;
        }
    }
    let mut pm = CscMatrix::default();
    p.compress_into(col.total, col.total, &mut pm);
    let mut am = CscMatrix::default();
    a.compress_into(row, col.total, &mut am);
    Sparse {
        p: pm,
        q,
        a: am,
        b,
        n_eq,
    }
}

fn to_clarabel(m: &CscMatrix) -> ClCsc<f64> {
    ClCsc::new(
        m.m,
        m.n,
        m.colptr.clone(),
        m.rowval.clone(),
        m.nzval.clone(),
    )
}

impl QpBackend for ClarabelBackend {
    fn solve(
        &mut self,
        qp: &StageQp,
        out: &mut StageSolution,
        deadline: Option<Instant>,
    ) -> QpStatus {
        out.reset_for(qp);
        // Clarabel asserts on malformed matrices; a QP that is not well formed is a failure
        // to report, not a reason to abort.
        if qp.check().is_err() {
            return QpStatus::Failed;
        }
        let col = Columns::new(qp);
        let sp = sparse_form(qp, &col);
        let n_in = sp.a.m - sp.n_eq;
        let cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(sp.n_eq), NonnegativeConeT(n_in)];
        let time_limit = deadline.map_or(f64::INFINITY, |d| {
            d.saturating_duration_since(Instant::now()).as_secs_f64()
        });
        let settings = DefaultSettings::<f64> {
            verbose: false,
            max_iter: self.max_iter,
            tol_gap_abs: self.tolerance,
            tol_gap_rel: self.tolerance,
            tol_feas: self.tolerance,
            time_limit,
            ..DefaultSettings::default()
        };
        let (p, a) = (to_clarabel(&sp.p), to_clarabel(&sp.a));
        let mut solver = match DefaultSolver::new(&p, &sp.q, &a, &sp.b, &cones, settings) {
            Ok(s) => s,
            Err(_) => return QpStatus::Failed,
        };
        solver.solve();
        let sol = &solver.solution;
        let nz = qp.nz;
        out.dz.copy_from_slice(&sol.x[..qp.n * nz]);
        out.u.copy_from_slice(&sol.x[col.u0..col.u0 + qp.inputs()]);
        out.t = col.t.map_or(0.0, |t| sol.x[t]);
        for (j, &c) in col.sigma.iter().enumerate() {
            out.sigma[j] = if c == usize::MAX { 0.0 } else { sol.x[c] };
            out.row_dual[j] = sol.z[sp.n_eq + j];
        }
        out.iterations = sol.iterations;
        match sol.status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            SolverStatus::MaxTime => QpStatus::TimeLimit,
            _ => QpStatus::Failed,
        }
    }

    fn name(&self) -> &'static str {
        "clarabel"
    }
}
