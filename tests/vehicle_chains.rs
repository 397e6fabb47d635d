//! The spatial model of a chain of 1 to 4 units (DESIGN "Vehicles of more units") against
//! computations made here, independently of the library's kinematics:
//!
//! - a Cartesian no-slip simulation of every unit (positions and headings in the plane, the
//!   towed headings from the velocity of the hitch each unit hangs on), driven by the same
//!   piecewise-constant curvature, on a road whose geometry and projection this file
//!   evaluates in closed form;
//! - the steady-state radii of every axle on a circle, `R_{j+1}^2 = R_j^2 + M_j^2 - L_{j+1}^2`;
//! - central finite differences of the step, of body points and of their lateral offsets;
//! - for two units, the paper's single-trailer equation written out.
//!
//! Vehicles: built by hand (a rigid truck, a hitch ahead of the axle, a drawbar dolly whose
//! hitch sits on its axle, a 4-unit train with both signs) and every 3- and 4-unit preset.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::f64::consts::PI;
use tractrix::body::{outline_points, BodyPoint, VehicleFrame};
use tractrix::model::{state, Model, State, MAX_NZ};
use tractrix::road::{ReferenceLine, SegmentSpec};
use tractrix::vehicle::{Trailer, Vehicle};

// Vehicles.

fn towed(name: &str, hitch_offset: f64, length: f64, rear_overhang: f64, front: f64) -> Trailer {
    Trailer {
        name: name.to_string(),
        hitch_offset,
        length,
        rear_overhang,
        front,
        width: 2.5,
    }
}

fn lead(name: &str, wheelbase: f64, trailers: Vec<Trailer>) -> Vehicle {
    Vehicle {
        name: name.to_string(),
        wheelbase,
        front_overhang: 1.4,
        rear_overhang: 1.2,
        width: 2.55,
        max_curvature: 0.15,
        max_curvature_rate: 0.1,
        trailers,
    }
}

/// Vehicles of 1, 2, 3 and 4 units written as struct literals: hitches behind the axle,
/// ahead of it (positive offsets) and on it (a dolly's drawbar eye over its axle).
fn hand_built() -> Vec<Vehicle> {
    vec![
        lead("truck", 5.2, vec![]),
        lead(
            "tractor",
            3.8,
            vec![towed("semitrailer", 0.6, 9.0, 3.0, 9.0)],
        ),
        lead(
            "truck",
            4.6,
            vec![
                towed("dolly", -2.2, 3.4, 0.5, 3.4),
                towed("trailer", 0.0, 6.0, 2.0, 1.5),
            ],
        ),
        lead(
            "tractor",
            3.6,
            vec![
                towed("semitrailer 1", 0.5, 7.5, 3.0, 1.5),
                towed("dolly", -3.8, 3.2, 0.5, 3.2),
                towed("semitrailer 2", 0.0, 7.0, 2.5, 1.5),
            ],
        ),
        lead(
            "bus",
            5.0,
            vec![
                towed("section 2", 0.8, 6.0, 1.0, 6.0),
                towed("section 3", 0.4, 5.0, 1.0, 5.0),
                towed("section 4", -1.5, 4.0, 1.5, 4.0),
            ],
        ),
    ]
}

/// Every preset of 3 or 4 units (the test fails if there are none of either).
fn long_presets() -> Vec<Vehicle> {
    let names = [
        "truck-full-trailer-18m",
        "general-2-trailer",
        "b-double-25m",
        "a-double-32m",
        "a-double-25m",
    ];
    let out: Vec<Vehicle> = names
        .iter()
        .map(|n| Vehicle::preset(n).unwrap_or_else(|| panic!("preset {n}")))
        .collect();
    assert!(out.iter().any(|v| v.units() == 3));
    assert!(out.iter().any(|v| v.units() == 4));
    out
}

fn all_vehicles() -> Vec<Vehicle> {
    let mut v = hand_built();
    v.extend(long_presets());
    v
}

/// Per link: the hitch offset on the unit ahead and the length of the unit behind, read
/// from the struct fields (not from the library's accessors).
fn links(v: &Vehicle) -> Vec<(f64, f64)> {
    v.trailers
        .iter()
        .map(|t| (t.hitch_offset, t.length))
        .collect()
}

fn label(v: &Vehicle) -> String {
    let mut s = format!("{} units ({}", v.units(), v.name);
    for t in &v.trailers {
        s += &format!(", {} M {} L {}", t.name, t.hitch_offset, t.length);
    }
    s + ")"
}

// A road of lines and arcs, evaluated in closed form by the test.

/// One line or arc, its formula valid a little beyond its ends.
#[derive(Debug, Clone, Copy)]
struct Piece {
    s0: f64,
    len: f64,
    x0: f64,
    y0: f64,
    th0: f64,
    k: f64,
}

impl Piece {
    fn at(&self, s: f64) -> (f64, f64, f64) {
        let u = s - self.s0;
        let th = self.th0 + self.k * u;
        if self.k == 0.0 {
            (
                self.x0 + u * self.th0.cos(),
                self.y0 + u * self.th0.sin(),
                th,
            )
        } else {
            (
                self.x0 + (th.sin() - self.th0.sin()) / self.k,
                self.y0 - (th.cos() - self.th0.cos()) / self.k,
                th,
            )
        }
    }

    /// Arc length of the foot point of `p` on this piece's line or circle, the branch nearest
    /// `hint`.
    fn foot(&self, p: [f64; 2], hint: f64) -> f64 {
        let (c, s) = (self.th0.cos(), self.th0.sin());
        if self.k == 0.0 {
            return self.s0 + (p[0] - self.x0) * c + (p[1] - self.y0) * s;
        }
        // Centre of the circle; the point at heading th is C + (sin th, -cos th) / k.
        let cx = self.x0 - s / self.k;
        let cy = self.y0 + c / self.k;
        let sg = self.k.signum();
        let raw = (sg * (p[0] - cx)).atan2(-sg * (p[1] - cy));
        let reference = self.th0 + self.k * (hint - self.s0);
        let d = (raw - reference).sin().atan2((raw - reference).cos());
        self.s0 + (reference + d - self.th0) / self.k
    }
}

/// The pieces of a `ReferenceLine` built from the same `(length, curvature)` list, with 200 m
/// straight extensions at both ends.
struct TestRoad {
    pieces: Vec<Piece>,
    specs: Vec<SegmentSpec>,
}

impl TestRoad {
    fn new(heading: f64, parts: &[(f64, f64)]) -> TestRoad {
        let ext = 200.0;
        let mut pieces = vec![Piece {
            s0: -ext,
            len: ext,
            x0: -ext * heading.cos(),
            y0: -ext * heading.sin(),
            th0: heading,
            k: 0.0,
        }];
        let (mut s0, mut pose) = (0.0, (0.0, 0.0, heading));
        for &(len, k) in parts {
            let pc = Piece {
                s0,
                len,
                x0: pose.0,
                y0: pose.1,
                th0: pose.2,
                k,
            };
            pose = pc.at(s0 + len);
            s0 += len;
            pieces.push(pc);
        }
        pieces.push(Piece {
            s0,
            len: ext,
            x0: pose.0,
            y0: pose.1,
            th0: pose.2,
            k: 0.0,
        });
        let specs = parts
            .iter()
            .map(|&(length, curvature)| {
                if curvature == 0.0 {
                    SegmentSpec::Line { length }
                } else {
                    SegmentSpec::Arc { length, curvature }
                }
            })
            .collect();
        TestRoad { pieces, specs }
    }

    fn line(&self) -> ReferenceLine {
        ReferenceLine::new((0.0, 0.0), self.pieces[0].th0, &self.specs)
    }

    fn piece(&self, s: f64) -> &Piece {
        self.pieces
            .iter()
            .rev()
            .find(|p| s >= p.s0)
            .unwrap_or(&self.pieces[0])
    }

    fn kappa(&self, s: f64) -> f64 {
        self.piece(s).k
    }

    /// `(x, y, heading)` of the reference line at `s`.
    fn at(&self, s: f64) -> (f64, f64, f64) {
        self.piece(s).at(s)
    }

    /// Arc length of the foot point of `p` nearest to `hint` (the vehicle stays within a few
    /// metres of the line, far inside every centre of curvature).
    fn project(&self, p: [f64; 2], hint: f64) -> f64 {
        self.pieces
            .iter()
            .map(|pc| pc.foot(p, hint))
            .zip(&self.pieces)
            .filter(|(s, pc)| *s >= pc.s0 - 1e-9 && *s <= pc.s0 + pc.len + 1e-9)
            .map(|(s, _)| s)
            .min_by(|a, b| (a - hint).abs().total_cmp(&(b - hint).abs()))
            .expect("a foot point")
    }
}

// The Cartesian no-slip chain.

/// Unit 1's axle position and every unit's heading.
#[derive(Debug, Clone)]
struct Chain {
    x: f64,
    y: f64,
    th: Vec<f64>,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// d theta_j / dl for every unit, per metre driven by unit 1's axle at curvature `k`.
///
/// Unit 1's axle moves along its heading at unit speed and turns at `k`. The hitch on unit
/// `j`, `h = p_j + M_j t_j`, moves at `p_j' + M_j w_j n_j`; unit `j + 1`'s axle,
/// `p_{j+1} = h - L t_{j+1}`, moves at `h' - L w_{j+1} n_{j+1}`. No slip at that axle (no
/// velocity along `n_{j+1}`) gives `w_{j+1} = (h' . n_{j+1}) / L`, and the axle then moves
/// at `(h' . t_{j+1}) t_{j+1}`.
fn heading_rates(links: &[(f64, f64)], k: f64, th: &[f64]) -> Vec<f64> {
    let t = |a: f64| [a.cos(), a.sin()];
    let n = |a: f64| [-a.sin(), a.cos()];
    let mut rates = vec![k];
    let mut vel = t(th[0]);
    let mut w = k;
    for (j, &(m, l)) in links.iter().enumerate() {
        let nj = n(th[j]);
        let hv = [vel[0] + m * w * nj[0], vel[1] + m * w * nj[1]];
        let (tb, nb) = (t(th[j + 1]), n(th[j + 1]));
        w = dot(hv, nb) / l;
        let along = dot(hv, tb);
        vel = [along * tb[0], along * tb[1]];
        rates.push(w);
    }
    rates
}

impl Chain {
    /// Unit 1's axle after `l` metres on the exact circle of curvature `k`.
    fn lead_after(&self, k: f64, l: f64) -> [f64; 2] {
        let th0 = self.th[0];
        if k == 0.0 {
            [self.x + l * th0.cos(), self.y + l * th0.sin()]
        } else {
            let th = th0 + k * l;
            [
                self.x + (th.sin() - th0.sin()) / k,
                self.y - (th.cos() - th0.cos()) / k,
            ]
        }
    }

    /// Drives `l` metres at curvature `k`: unit 1 on its circle in closed form, the towed
    /// headings by RK4 in 200 steps.
    fn drive(&mut self, links: &[(f64, f64)], k: f64, l: f64) {
        let n = 200;
        let h = l / n as f64;
        let mut th = self.th.clone();
        let shift = |a: &[f64], d: &[f64], f: f64| -> Vec<f64> {
            a.iter().zip(d).map(|(x, y)| x + f * y).collect()
        };
        for _ in 0..n {
            let k1 = heading_rates(links, k, &th);
            let k2 = heading_rates(links, k, &shift(&th, &k1, 0.5 * h));
            let k3 = heading_rates(links, k, &shift(&th, &k2, 0.5 * h));
            let k4 = heading_rates(links, k, &shift(&th, &k3, h));
            for i in 0..th.len() {
                th[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        let p = self.lead_after(k, l);
        th[0] = self.th[0] + k * l;
        self.x = p[0];
        self.y = p[1];
        self.th = th;
    }

    /// `(x, y, heading)` of every unit's axle, from the hitch geometry.
    fn poses(&self, links: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
        let mut out = vec![(self.x, self.y, self.th[0])];
        for (j, &(m, l)) in links.iter().enumerate() {
            let (x, y, a) = out[j];
            let b = self.th[j + 1];
            let hx = x + m * a.cos();
            let hy = y + m * a.sin();
            out.push((hx - l * b.cos(), hy - l * b.sin(), b));
        }
        out
    }
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b).sin().atan2((a - b).cos()).abs()
}

/// Road for the Cartesian comparison: left and right curves, joints between the samples.
fn winding_road() -> TestRoad {
    TestRoad::new(
        0.3,
        &[
            (12.04, 0.0),
            (25.13, 1.0 / 22.0),
            (6.07, 0.0),
            (30.11, -1.0 / 28.0),
            (15.02, 1.0 / 40.0),
            (12.0, 0.0),
        ],
    )
}

/// Rolls the model of `v` out along `road` and drives the Cartesian chain of `sim` (the same
/// vehicle, except in the test that shows the comparison can fail) the same way: each
/// interval's curvature for the distance that brings unit 1's axle to the next sample's foot
/// point. Returns the worst position and heading differences over every unit and sample, and
/// the largest joint angle reached.
fn model_vs_cartesian(v: &Vehicle, sim: &Vehicle, road: &TestRoad, z0: &State) -> (f64, f64, f64) {
    let line = road.line();
    let model = Model::new(v);
    let lk = links(sim);
    let ds = 0.1;
    let length: f64 = road.specs.iter().map(|s| s.length()).sum();
    let n = (length / ds + 1e-9).floor() as usize;
    // Follow the road with a little state feedback, a slow weave and a square wave (the
    // feedback only shapes the sequence; both sides then drive the same numbers).
    let mut kappas = Vec::with_capacity(n);
    let mut z = *z0;
    for i in 0..n {
        let s = i as f64 * ds;
        let square = if (i / 37) % 2 == 0 { 0.004 } else { -0.004 };
        let k = road.kappa(s) - 0.05 * z[0] - 0.5 * z[1] + 0.006 * (0.13 * s).sin() + square;
        kappas.push(k);
        z = model.step(&line, s, ds, &z, k);
    }
    let states = model.rollout(&line, 0.0, ds, z0, &kappas);
    assert_eq!(states.len(), n + 1);

    // Initial Cartesian poses from the road-aligned state, with the test's own geometry.
    let (cx, cy, ct) = road.at(0.0);
    let mut th = vec![ct + z0[1]];
    for j in 0..sim.trailers.len() {
        th.push(th[j] - z0[2 + j]);
    }
    let mut car = Chain {
        x: cx - z0[0] * ct.sin(),
        y: cy + z0[0] * ct.cos(),
        th,
    };
    let (mut worst_p, mut worst_h) = (0.0f64, 0.0f64);
    for (i, &k) in kappas.iter().enumerate() {
        let target = (i + 1) as f64 * ds;
        let (mut lo, mut hi) = (0.0, 3.0 * ds);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if road.project(car.lead_after(k, mid), target) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        car.drive(&lk, k, 0.5 * (lo + hi));
        let fr = VehicleFrame::new(&line, v, target, &states[i + 1]);
        for (j, &(x, y, h)) in car.poses(&lk).iter().enumerate() {
            let p = fr.poses[j];
            worst_p = worst_p.max((p.x - x).hypot(p.y - y));
            worst_h = worst_h.max(angle_diff(p.theta, h));
        }
        // The comparison is meant near the road.
        assert!(
            states[i + 1][0].abs() < 3.0,
            "{}: e_y {} at s = {target}",
            label(v),
            states[i + 1][0]
        );
    }
    let beta_max = states
        .iter()
        .flat_map(|z| z[2..].iter().map(|b| b.abs()))
        .fold(0.0, f64::max);
    (worst_p, worst_h, beta_max)
}

#[test]
fn chain_model_matches_cartesian_no_slip_simulation() {
    let road = winding_road();
    let z_full = [0.4, 0.015, 0.05, -0.08, 0.06];
    for v in all_vehicles() {
        let z0 = state(&z_full[..v.state_dim()]);
        let (ep, eh, beta) = model_vs_cartesian(&v, &v, &road, &z0);
        println!(
            "{}: worst position {ep:.2e} m, heading {eh:.2e} rad (joint angles up to {beta:.2} rad)",
            label(&v)
        );
        assert!(ep < 1e-6, "{}: poses differ by {ep} m", label(&v));
        assert!(eh < 1e-7, "{}: headings differ by {eh} rad", label(&v));
    }
}

#[test]
fn cartesian_comparison_detects_a_mirrored_hitch() {
    // The comparison can fail: the simulation of a vehicle whose first hitch is mirrored to
    // the other side of the axle (the paper's sign slip) parts from the model by about a metre.
    let v = hand_built().remove(3);
    let mut mirrored = v.clone();
    mirrored.trailers[0].hitch_offset = -v.trailers[0].hitch_offset;
    let z0 = state(&[0.4, 0.015, 0.05, -0.08, 0.06]);
    let (ep, eh, _) = model_vs_cartesian(&v, &mirrored, &winding_road(), &z0);
    println!("mirrored hitch: position {ep:.2e} m, heading {eh:.2e} rad");
    assert!(ep > 0.05 && eh > 1e-3, "only {ep} m, {eh} rad apart");
}

// Steady state on a circle.

/// Axle radii by DESIGN's recursion from unit 1's radius.
fn recursion_radii(v: &Vehicle, r1: f64) -> Vec<f64> {
    let mut r = vec![r1];
    for (m, l) in links(v) {
        let last = *r.last().unwrap();
        let sq = last * last + m * m - l * l;
        assert!(sq > 0.0, "{}: no steady state at R = {r1}", label(v));
        r.push(sq.sqrt());
    }
    r
}

#[test]
fn steady_state_axle_radii_follow_the_recursion() {
    for v in all_vehicles() {
        for radius in [16.0f64, -25.0] {
            // A circle of radius |radius| starting at the origin heading +x: centre (0, radius).
            let laps = 7.0;
            let line = ReferenceLine::new(
                (0.0, 0.0),
                0.0,
                &[SegmentSpec::Arc {
                    length: laps * 2.0 * PI * radius.abs(),
                    curvature: 1.0 / radius,
                }],
            );
            let model = Model::new(&v);
            let ds = 0.1;
            let n = (line.length() / ds) as usize - 1;
            let mut z = state(&[]);
            let mut before = z;
            for i in 0..n {
                if i + 100 == n {
                    before = z;
                }
                z = model.step(&line, i as f64 * ds, ds, &z, 1.0 / radius);
            }
            let settled = (2..v.state_dim())
                .map(|c| (z[c] - before[c]).abs())
                .fold(0.0, f64::max);
            assert!(settled < 1e-10, "{}: still moving by {settled}", label(&v));
            let fr = VehicleFrame::new(&line, &v, n as f64 * ds, &z);
            let expected = recursion_radii(&v, radius.abs());
            let mut worst = 0.0f64;
            for (j, r) in expected.iter().enumerate() {
                let p = fr.poses[j];
                let got = p.x.hypot(p.y - radius);
                worst = worst.max((got - r).abs());
                assert!(
                    (got - r).abs() < 1e-9,
                    "{}, R = {radius}: unit {} axle radius {got} vs recursion {r}",
                    label(&v),
                    j + 1
                );
            }
            println!(
                "{}, R = {radius}: worst radius error {worst:.2e} m",
                label(&v)
            );
            // Unit 1 stays on the circle.
            assert!(z[0].abs() < 1e-9 && z[1].abs() < 1e-9);
        }
    }
}

// Derivatives.

/// A road with a clothoid, joints inside sampling intervals and the end extension.
fn curvy_line() -> ReferenceLine {
    ReferenceLine::new(
        (0.0, 0.0),
        0.3,
        &[
            SegmentSpec::Line { length: 5.05 },
            SegmentSpec::Clothoid {
                length: 3.0,
                curvature_start: 0.0,
                curvature_end: -0.07,
            },
            SegmentSpec::Arc {
                length: 10.0,
                curvature: -0.07,
            },
            SegmentSpec::Clothoid {
                length: 4.0,
                curvature_start: -0.07,
                curvature_end: 0.05,
            },
            SegmentSpec::Arc {
                length: 10.03,
                curvature: 0.05,
            },
        ],
    )
}

/// Worst error of `step_jac` against central differences of `step`, relative to
/// `1 + |fd|`; also checks that the two give the same state and that the padding of the state
/// and of the Jacobian stays zero.
fn step_jac_error(model: &Model, line: &ReferenceLine, s: f64, ds: f64, z: &State, u: f64) -> f64 {
    let nz = model.nz();
    let (z1, jac) = model.step_jac(line, s, ds, z, u);
    let plain = model.step(line, s, ds, z, u);
    for r in 0..MAX_NZ {
        // Bit for bit: the SQP evaluates a step it will not linearise around without the
        // Jacobian and must find the same iterate.
        assert_eq!(z1[r], plain[r], "step_jac's state differs from step's");
        if r >= nz {
            assert_eq!(z1[r], 0.0, "padding of the state");
            assert!(jac[r].iter().all(|&x| x == 0.0), "padding row {r}");
        } else {
            assert!(
                jac[r][nz + 1..].iter().all(|&x| x == 0.0),
                "padding of row {r}"
            );
        }
    }
    let h = 1e-6;
    let mut worst = 0.0f64;
    for c in 0..=nz {
        let (mut zp, mut zm, mut up, mut um) = (*z, *z, u, u);
        if c < nz {
            zp[c] += h;
            zm[c] -= h;
        } else {
            up += h;
            um -= h;
        }
        let fp = model.step(line, s, ds, &zp, up);
        let fm = model.step(line, s, ds, &zm, um);
        for r in 0..nz {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            let err = (fd - jac[r][c]).abs() / (1.0 + fd.abs());
            assert!(
                err < 1e-8,
                "nz {nz}, s = {s}, ds = {ds}: d z{r} / d x{c} analytic {} vs fd {fd}",
                jac[r][c]
            );
            worst = worst.max(err);
        }
    }
    worst
}

#[test]
fn step_jacobians_match_central_differences() {
    let line = curvy_line();
    let states = [[0.8, -0.12, 0.25, -0.3, 0.4], [-1.5, 0.2, -0.5, 0.35, -0.2]];
    // Joints at 5.05, 8.05, 18.05, 22.05 and the end 32.08 inside these intervals.
    let intervals = [
        (5.0, 0.1),
        (7.98, 0.1),
        (1.0, 0.2),
        (12.0, 0.1),
        (17.9, 0.25),
        (22.0, 0.1),
        (32.03, 0.1),
    ];
    for v in all_vehicles() {
        let model = Model::new(&v);
        assert_eq!(model.nz(), v.units() + 1);
        let mut worst = 0.0f64;
        for zs in &states {
            let z = state(&zs[..model.nz()]);
            for &(s, ds) in &intervals {
                for u in [0.04, -0.06] {
                    worst = worst.max(step_jac_error(&model, &line, s, ds, &z, u));
                }
            }
        }
        println!("{}: worst step Jacobian error {worst:.2e}", label(&v));
    }
}

/// Points on every unit: the outline, each axle, and one point inside each body.
fn test_points(v: &Vehicle) -> Vec<BodyPoint> {
    let mut pts = outline_points(v, 2.0);
    for body in v.bodies() {
        pts.push(BodyPoint::axle(body));
        let (r, f) = v.body_extent(body);
        pts.push(BodyPoint {
            body,
            a: 0.3 * r + 0.7 * f,
            b: 0.2,
        });
    }
    for body in v.bodies() {
        assert!(pts.iter().any(|p| p.body == body));
    }
    pts
}

/// `(a, b)` on unit `j` placed with the test's own geometry from the state.
fn own_point(v: &Vehicle, line: &ReferenceLine, s: f64, z: &State, p: &BodyPoint) -> [f64; 2] {
    let f = line.frame(s);
    let mut x = f.x - z[0] * f.theta.sin();
    let mut y = f.y + z[0] * f.theta.cos();
    let mut th = f.theta + z[1];
    for (j, (m, l)) in links(v).into_iter().enumerate().take(p.body.0) {
        let next = th - z[2 + j];
        x += m * th.cos() - l * next.cos();
        y += m * th.sin() - l * next.sin();
        th = next;
    }
    [
        x + p.a * th.cos() - p.b * th.sin(),
        y + p.a * th.sin() + p.b * th.cos(),
    ]
}

#[test]
fn body_point_jacobians_and_lateral_gradients_match_finite_differences() {
    let line = curvy_line();
    let samples = [
        (30.0, [0.4, 0.05, 0.1, -0.2, 0.15]),
        (26.0, [-1.0, -0.12, 0.3, 0.1, -0.25]),
        (33.0, [1.2, 0.1, -0.35, 0.3, 0.2]),
    ];
    for v in all_vehicles() {
        let nz = v.state_dim();
        let (mut worst_j, mut worst_e, mut worst_s) = (0.0f64, 0.0f64, 0.0f64);
        for &(s, zs) in &samples {
            let z = state(&zs[..nz]);
            let fr = VehicleFrame::new(&line, &v, s, &z);
            let frame_at = |z: &State| VehicleFrame::new(&line, &v, s, z);
            for p in &test_points(&v) {
                let q = fr.point(p);
                let own = own_point(&v, &line, s, &z, p);
                assert!(
                    (q[0] - own[0]).hypot(q[1] - own[1]) < 1e-9,
                    "{}: {p:?} at {q:?}, geometry says {own:?}",
                    label(&v)
                );
                let pj = fr.point_jacobian(p);
                let (pr, ge, gs) = fr.lateral_full(&line, p, None).expect("projects");
                for col in &pj[nz..] {
                    assert_eq!(*col, [0.0, 0.0], "padding of the point Jacobian");
                }
                assert!(ge[nz..].iter().chain(&gs[nz..]).all(|&g| g == 0.0));
                // Points lie up to 40 m from the origin: a step of 1e-5 balances round-off
                // and truncation for the point itself; the offsets use 1e-6 as elsewhere.
                let (hp, h) = (1e-5, 1e-6);
                for c in 0..nz {
                    let (mut zp, mut zm) = (z, z);
                    zp[c] += hp;
                    zm[c] -= hp;
                    let (qp, qm) = (frame_at(&zp).point(p), frame_at(&zm).point(p));
                    for k in 0..2 {
                        let fd = (qp[k] - qm[k]) / (2.0 * hp);
                        let err = (fd - pj[c][k]).abs() / (1.0 + fd.abs());
                        assert!(
                            err < 1e-8,
                            "{}: d{p:?}[{k}]/dz{c} analytic {} vs fd {fd}",
                            label(&v),
                            pj[c][k]
                        );
                        worst_j = worst_j.max(err);
                    }
                    let (mut zp, mut zm) = (z, z);
                    zp[c] += h;
                    zm[c] -= h;
                    let (fp, fm) = (frame_at(&zp), frame_at(&zm));
                    let (pp, _) = fp.lateral(&line, p, Some(pr.s)).expect("projects");
                    let (pm, _) = fm.lateral(&line, p, Some(pr.s)).expect("projects");
                    let fd = (pp.e - pm.e) / (2.0 * h);
                    let err = (fd - ge[c]).abs() / (1.0 + fd.abs());
                    assert!(
                        err < 1e-7,
                        "{}: de/dz{c} of {p:?} at s = {s}: analytic {} vs fd {fd}",
                        label(&v),
                        ge[c]
                    );
                    worst_e = worst_e.max(err);
                    let fds = (pp.s - pm.s) / (2.0 * h);
                    let err = (fds - gs[c]).abs() / (1.0 + fds.abs());
                    assert!(
                        err < 1e-7,
                        "{}: ds/dz{c} of {p:?} at s = {s}: analytic {} vs fd {fds}",
                        label(&v),
                        gs[c]
                    );
                    worst_s = worst_s.max(err);
                }
            }
        }
        println!(
            "{}: worst point Jacobian {worst_j:.1e}, lateral {worst_e:.1e}, foot s {worst_s:.1e}",
            label(&v)
        );
    }
}

// Two units: the paper's equation.

#[test]
fn two_units_follow_the_single_trailer_equation() {
    let vehicles = [
        Vehicle::scania_24m(),
        Vehicle::cebon_17m(),
        hand_built().remove(1),
    ];
    let grid_ey = [-2.0, 0.0, 1.5];
    let grid_epsi = [-0.3, 0.0, 0.2];
    let grid_beta = [-0.7, 0.0, 0.4];
    let grid_kappa = [-0.1, 0.0, 0.07];
    let grid_kg = [-0.05, 0.0, 0.065];
    let mut worst = 0.0f64;
    for v in &vehicles {
        assert_eq!(v.units(), 2);
        let model = Model::new(v);
        let (m1, l2) = (v.trailers[0].hitch_offset, v.trailers[0].length);
        for &ey in &grid_ey {
            for &epsi in &grid_epsi {
                for &beta in &grid_beta {
                    for &k in &grid_kappa {
                        for &kg in &grid_kg {
                            let f = model.rhs(&state(&[ey, epsi, beta]), k, kg);
                            let d = 1.0 - ey * kg;
                            let paper = [
                                d * epsi.tan(),
                                d / epsi.cos() * k - kg,
                                d / epsi.cos() * (k - beta.sin() / l2 - (m1 / l2) * beta.cos() * k),
                            ];
                            for r in 0..3 {
                                let err = (f[r] - paper[r]).abs();
                                assert!(
                                    err < 1e-12,
                                    "{}: component {r} at {:?}: {} vs paper {}",
                                    label(v),
                                    (ey, epsi, beta, k, kg),
                                    f[r],
                                    paper[r]
                                );
                                worst = worst.max(err);
                            }
                            assert!(f[3..].iter().all(|&x| x == 0.0));
                        }
                    }
                }
            }
        }
    }
    // A rigid vehicle: the first two equations alone.
    let rigid = Model::new(&hand_built().remove(0));
    assert_eq!(rigid.nz(), 2);
    let f = rigid.rhs(&state(&[0.7, -0.2]), 0.05, 0.03);
    let d = 1.0 - 0.7 * 0.03;
    assert!((f[0] - d * (-0.2f64).tan()).abs() < 1e-12);
    assert!((f[1] - (d / (-0.2f64).cos() * 0.05 - 0.03)).abs() < 1e-12);
    assert!(f[2..].iter().all(|&x| x == 0.0));
    println!("worst difference from the paper's equation: {worst:.1e}");
}

// Random chains.

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 48,
        rng_seed: RngSeed::Fixed(20_261_218),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A random chain of 1 to 4 units: lengths 1-12 m, hitch offsets of either sign and on the
/// axle, always shorter than the unit hanging on them.
fn random_vehicle() -> impl Strategy<Value = Vehicle> {
    let link = (1.0..12.0f64, -0.9..0.6f64, 0..4u8).prop_map(|(l, frac, kind)| {
        let m = if kind == 0 { 0.0 } else { frac * l.min(4.0) };
        towed("unit", m, l, 1.0, l)
    });
    (2.0..7.0f64, prop::collection::vec(link, 0..4))
        .prop_map(|(wb, trailers)| lead("lead", wb, trailers))
}

proptest! {
    #![proptest_config(config())]

    /// The rates of the units ahead do not depend on the units behind, the first joint's
    /// rate is the paper's equation whatever hangs behind, and each further joint obeys the
    /// no-slip rates of the Cartesian chain (transformed to the road frame).
    #[test]
    fn random_chain_rates_match_the_cartesian_kinematics(
        v in random_vehicle(),
        zs in prop::array::uniform5(-0.5..0.5f64),
        k in -0.1..0.1f64,
        kg in -0.06..0.06f64,
    ) {
        let model = Model::new(&v);
        let nz = model.nz();
        let z = state(&zs[..nz]);
        let f = model.rhs(&z, k, kg);
        // Joint rates per metre driven: from the Cartesian heading rates.
        let mut th = vec![0.3];
        for j in 0..v.trailers.len() {
            th.push(th[j] - z[2 + j]);
        }
        let rates = heading_rates(&links(&v), k, &th);
        let scale = (1.0 - z[0] * kg) / z[1].cos();
        prop_assert!((f[0] - (1.0 - z[0] * kg) * z[1].tan()).abs() < 1e-12);
        prop_assert!((f[1] - (scale * k - kg)).abs() < 1e-12);
        for j in 0..v.trailers.len() {
            let expect = scale * (rates[j] - rates[j + 1]);
            prop_assert!(
                (f[2 + j] - expect).abs() < 1e-12 * (1.0 + expect.abs()),
                "{}: joint {} rate {} vs Cartesian {}", label(&v), j + 1, f[2 + j], expect
            );
        }
        prop_assert!(f[nz..].iter().all(|&x| x == 0.0), "padding {:?}", f);
        // Truncating the chain leaves the rates ahead unchanged.
        if !v.trailers.is_empty() {
            let mut short = v.clone();
            short.trailers.pop();
            let g = Model::new(&short).rhs(&state(&zs[..nz - 1]), k, kg);
            for r in 0..nz - 1 {
                prop_assert_eq!(f[r], g[r]);
            }
        }
    }

    /// Step Jacobians and body-point gradients of random chains against finite differences.
    #[test]
    fn random_chain_derivatives_match_finite_differences(
        v in random_vehicle(),
        zs in prop::array::uniform5(-0.4..0.4f64),
        s in 3.0..30.0f64,
        u in -0.08..0.08f64,
    ) {
        let line = curvy_line();
        let model = Model::new(&v);
        let z = state(&zs[..model.nz()]);
        step_jac_error(&model, &line, s, 0.1, &z, u);
        let fr = VehicleFrame::new(&line, &v, s, &z);
        for body in v.bodies() {
            let (r, f) = v.body_extent(body);
            let p = BodyPoint { body, a: 0.5 * (r + f), b: -1.0 };
            let pj = fr.point_jacobian(&p);
            let h = 1e-5;
            for c in 0..model.nz() {
                let (mut zp, mut zm) = (z, z);
                zp[c] += h;
                zm[c] -= h;
                let qp = VehicleFrame::new(&line, &v, s, &zp).point(&p);
                let qm = VehicleFrame::new(&line, &v, s, &zm).point(&p);
                for k in 0..2 {
                    let fd = (qp[k] - qm[k]) / (2.0 * h);
                    prop_assert!(
                        (fd - pj[c][k]).abs() < 1e-8 * (1.0 + fd.abs()),
                        "{}: d{:?}[{}]/dz{} analytic {} vs fd {}", label(&v), p, k, c, pj[c][k], fd
                    );
                }
            }
        }
    }
}
