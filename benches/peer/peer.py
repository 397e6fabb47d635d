"""Independent peer of tractrix's optimal-control problem: CasADi + IPOPT.

The model follows /work/shared/DESIGN.md (frames, signs, spatial model, discretisation,
objectives) and the paper (Oliveira et al., IFAC 2020), written from the contract only:
the road geometry, the integrator, the trailer projection and the NLP are all implemented
here, none of them calls tractrix.

OCP (tractrix's, matched):
  decision variables  kappa_1 .. kappa_{N-1}  (kappa_0 fixed to the initial curvature)
                      z_i = (e_y, e_psi, beta), i = 1..N  (z_0 fixed)
                      sf_i, i = 1..N: arc length of the trailer axle's own foot point
                      (only for objectives that use the trailer, and for the corner
                      constraints: one foot-point variable per corner and stage)
  dynamics            z_{i+1} = RK4 of the spatial model over [s_i, s_i + ds] with kappa_i
                      held, in sub-steps <= 0.1 m, split at every curvature joint
  foot point          (p2 - c(sf)) . t(sf) = 0,  trailer_e_y = (p2 - c(sf)) . n(sf)
  objective           J_e + sum_{i=1}^{N-1} (kappa_i - kappa_{i-1})^2
  constraints         |kappa_i| <= max_curvature, |kappa_i - kappa_{i-1}| <= rate * ds,
                      optionally the 4 corners of both bodies inside the road edges minus
                      the margin (off by default: inactive on the paper scenarios).

Usage as a library: see compare.py. As a script:
  python peer.py SCENARIO.toml [--objective j1|j2|j3] [--corners]
"""

from __future__ import annotations

import argparse
import bisect
import math
import time
import tomllib
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

# ---------------------------------------------------------------------------------------------
# Vehicle presets (DESIGN's table = the paper's Tables 1 and 2).

PRESETS = {
    "scania-24m": dict(wheelbase=3.78, front_overhang=1.46, rear_overhang=1.64,
                       hitch_offset=-0.30, width=2.54, trailer_length=13.97,
                       trailer_rear_overhang=4.50, max_curvature=0.1, max_curvature_rate=0.1),
    "cebon-17m": dict(wheelbase=3.47, front_overhang=1.16, rear_overhang=1.34,
                      hitch_offset=-0.30, width=2.54, trailer_length=9.40,
                      trailer_rear_overhang=3.03, max_curvature=0.1, max_curvature_rate=0.1),
}

MAX_SUBSTEP = 0.1  # longest RK4 sub-step, m
MARGIN = 0.05  # lateral safety margin of the body constraints, m

# Gauss-Legendre, 8 points on [-1, 1] (for clothoids).
GL_X, GL_W = np.polynomial.legendre.leggauss(8)
CLOTHOID_PANEL = 1.0  # longest quadrature panel along a clothoid, m


# ---------------------------------------------------------------------------------------------
# Road geometry.

@dataclass
class Piece:
    """A line (k0 = k1 = 0), arc (k0 = k1) or clothoid (k0 != k1) of the reference line."""
    s0: float
    length: float
    x0: float
    y0: float
    th0: float
    k0: float
    k1: float

    @property
    def sharp(self) -> float:
        return (self.k1 - self.k0) / self.length

    def theta(self, u):
        return self.th0 + self.k0 * u + 0.5 * self.sharp * u * u

    def kappa(self, u):
        return self.k0 + self.sharp * u

    def xy(self, u: float) -> tuple[float, float]:
        """Position at local arc length u (numeric)."""
        if self.k0 == 0.0 and self.k1 == 0.0:
            return self.x0 + u * math.cos(self.th0), self.y0 + u * math.sin(self.th0)
        if self.k0 == self.k1:
            k = self.k0
            th = self.th0 + k * u
            return (self.x0 + (math.sin(th) - math.sin(self.th0)) / k,
                    self.y0 - (math.cos(th) - math.cos(self.th0)) / k)
        # Clothoid: composite Gauss-Legendre from the start over panels <= 1 m.
        m = max(1, math.ceil(abs(u) / CLOTHOID_PANEL))
        h = u / m
        t = (np.arange(m)[:, None] + 0.5 * (GL_X[None, :] + 1.0)) * h
        th = self.theta(t)
        w = 0.5 * h * GL_W[None, :]
        return self.x0 + float(np.sum(w * np.cos(th))), self.y0 + float(np.sum(w * np.sin(th)))

    def xy_sym(self, u):
        """Position at symbolic local arc length u (CasADi)."""
        if self.k0 == 0.0 and self.k1 == 0.0:
            return self.x0 + u * math.cos(self.th0), self.y0 + u * math.sin(self.th0)
        if self.k0 == self.k1:
            k = self.k0
            th = self.th0 + k * u
            return (self.x0 + (ca.sin(th) - math.sin(self.th0)) / k,
                    self.y0 - (ca.cos(th) - math.cos(self.th0)) / k)
        # Clothoid: fixed number of panels spanning [0, u] (u stays within ~the piece).
        m = max(1, math.ceil(self.length / CLOTHOID_PANEL))
        h = u / m
        sx, sy = 0, 0
        for j in range(m):
            for xg, wg in zip(GL_X, GL_W):
                th = self.theta((j + 0.5 * (xg + 1.0)) * h)
                sx = sx + 0.5 * wg * ca.cos(th)
                sy = sy + 0.5 * wg * ca.sin(th)
        return self.x0 + h * sx, self.y0 + h * sy


class Road:
    """Reference line of pieces from a start pose, straight tangents beyond both ends, and
    constant road widths."""

    def __init__(self, start, heading, segments, left_width, right_width):
        self.pieces: list[Piece] = []
        x, y, th, s0 = float(start[0]), float(start[1]), float(heading), 0.0
        for seg in segments:
            kind, length = seg["kind"], float(seg["length"])
            if kind == "line":
                k0 = k1 = 0.0
            elif kind == "arc":
                k0 = k1 = float(seg["curvature"])
            elif kind == "clothoid":
                k0, k1 = float(seg["curvature_start"]), float(seg["curvature_end"])
            else:
                raise ValueError(f"unknown segment kind {kind!r}")
            p = Piece(s0, length, x, y, th, k0, k1)
            self.pieces.append(p)
            x, y = p.xy(length)
            th = p.theta(length)
            s0 += length
        self.length = s0
        self.starts = [p.s0 for p in self.pieces]
        self.end = (x, y, th)
        self.left_width = float(left_width)
        self.right_width = float(right_width)

    # --- numeric ---------------------------------------------------------------------------
    def index(self, s: float) -> int:
        """The piece with the largest start <= s (clamped)."""
        return max(0, bisect.bisect_right(self.starts, s) - 1)

    def next_joint(self, s: float) -> float:
        """First arc length > s where the curvature may jump (joints and both ends)."""
        if s < 0.0:
            return 0.0
        if s >= self.length:
            return math.inf
        p = self.pieces[self.index(s)]
        e = p.s0 + p.length
        return e if e > s else self.length

    def kappa(self, s: float) -> float:
        if s < 0.0 or s > self.length:
            return 0.0
        p = self.pieces[self.index(s)]
        return p.kappa(s - p.s0)

    def kappa_on_piece(self, s: float, inside: float) -> float:
        """Curvature at s of the piece (or extension) that contains `inside`."""
        if inside < 0.0 or inside > self.length:
            return 0.0
        p = self.pieces[self.index(inside)]
        return p.kappa(s - p.s0)

    def frame(self, s: float) -> tuple[float, float, float, float]:
        """(x, y, theta, kappa) at arc length s."""
        if s < 0.0:
            p = self.pieces[0]
            return (p.x0 + s * math.cos(p.th0), p.y0 + s * math.sin(p.th0), p.th0, 0.0)
        if s > self.length:
            x, y, th = self.end
            u = s - self.length
            return (x + u * math.cos(th), y + u * math.sin(th), th, 0.0)
        p = self.pieces[self.index(s)]
        u = s - p.s0
        x, y = p.xy(u)
        return (x, y, p.theta(u), p.kappa(u))

    def project(self, q, hint: float, max_travel: float = 12.0) -> tuple[float, float]:
        """Local projection: Newton on g(s) = (q - c(s)) . t(s) from `hint`.
        Returns (s_foot, signed lateral offset)."""
        s = hint
        for _ in range(100):
            x, y, th, k = self.frame(s)
            c, sn = math.cos(th), math.sin(th)
            dx, dy = q[0] - x, q[1] - y
            g = dx * c + dy * sn
            e = -dx * sn + dy * c
            d = 1.0 - e * k
            if d <= 0.0:
                raise ValueError("point beyond the centre of curvature")
            step = max(-2.0, min(2.0, g / d))
            s += step
            if abs(s - hint) > max_travel:
                raise ValueError("projection wandered off its hint")
            if abs(step) < 1e-13:
                break
        x, y, th, k = self.frame(s)
        return s, -(q[0] - x) * math.sin(th) + (q[1] - y) * math.cos(th)

    # --- symbolic --------------------------------------------------------------------------
    def frame_sym(self, s):
        """(x, y, theta) at symbolic arc length s: piecewise closed forms selected by if_else
        (exact; C1 in s, the curvature jumps at the joints)."""
        x, y, th = self.end
        u = s - self.length
        ex, ey, eth = x + u * math.cos(th), y + u * math.sin(th), th + 0 * s
        for p in reversed(self.pieces):
            u = s - p.s0
            px, py = p.xy_sym(u)
            pth = p.theta(u)
            upper = p.s0 + p.length
            ex = ca.if_else(s < upper, px, ex)
            ey = ca.if_else(s < upper, py, ey)
            eth = ca.if_else(s < upper, pth, eth)
        p = self.pieces[0]
        ex = ca.if_else(s < 0, p.x0 + s * math.cos(p.th0), ex)
        ey = ca.if_else(s < 0, p.y0 + s * math.sin(p.th0), ey)
        eth = ca.if_else(s < 0, p.th0, eth)
        return ex, ey, eth


# ---------------------------------------------------------------------------------------------
# Scenario.

@dataclass
class Scenario:
    name: str
    road: Road
    veh: dict
    objective: str
    k: float
    ds: float
    n: int
    z0: tuple
    kappa0: float

    def s(self, i: int) -> float:
        return 0.0 + i * self.ds


def load_scenario(path: str, objective: str | None = None) -> Scenario:
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    v = doc.get("vehicle", {})
    veh = dict(PRESETS[v["preset"]]) if "preset" in v else {}
    veh.update({k: float(x) for k, x in v.items() if k != "preset"})
    r = doc["road"]
    road = Road(r.get("start", [0.0, 0.0]), r.get("heading", 0.0), r["segments"],
                r["left_width"], r["right_width"])
    pl = doc.get("planner", {})
    ds = float(pl.get("ds", 0.1))
    horizon = float(pl.get("horizon", road.length))
    n = int(math.floor(horizon / ds + 1e-9))
    ini = pl.get("initial", {})
    obj = objective or pl.get("objective", "j3")
    obj = {"tractor-centering": "j1", "trailer-centering": "j2",
           "weighted-centering": "j3"}.get(obj, obj)
    if obj not in ("j1", "j2", "j3"):
        raise ValueError(f"the peer models j1, j2, j3 only, not {obj}")
    return Scenario(doc.get("name", path), road, veh, obj, float(pl.get("k", 0.5)), ds, n,
                    (float(ini.get("e_y", 0.0)), float(ini.get("e_psi", 0.0)),
                     float(ini.get("beta", 0.0))), float(ini.get("kappa", 0.0)))


# ---------------------------------------------------------------------------------------------
# Spatial model and its discretisation (shared by the numeric rollout and the NLP).

def rhs(z, u, kg, l2, m1, sin, cos):
    d = 1.0 - z[0] * kg
    r = d / cos(z[1])
    g = u - sin(z[2]) / l2 - (m1 / l2) * cos(z[2]) * u
    return [d * sin(z[1]) / cos(z[1]), r * u - kg, r * g]


def rk4(z, u, h, kg0, kgm, kg1, l2, m1, sin, cos):
    k1 = rhs(z, u, kg0, l2, m1, sin, cos)
    k2 = rhs([z[j] + 0.5 * h * k1[j] for j in range(3)], u, kgm, l2, m1, sin, cos)
    k3 = rhs([z[j] + 0.5 * h * k2[j] for j in range(3)], u, kgm, l2, m1, sin, cos)
    k4 = rhs([z[j] + h * k3[j] for j in range(3)], u, kg1, l2, m1, sin, cos)
    return [z[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) for j in range(3)]


def substeps(road: Road, s: float, ds: float) -> list[tuple[float, float, float, float]]:
    """RK4 sub-steps (h, kg_start, kg_mid, kg_end) of the interval [s, s + ds]: split at
    every curvature joint, each piece in equal sub-steps of at most MAX_SUBSTEP, the road
    curvature taken on the piece that holds the sub-interval."""
    out = []
    end = s + ds
    a = s
    while a < end:
        b = min(road.next_joint(a), end)
        n = max(1, math.ceil((b - a) / MAX_SUBSTEP))
        h = (b - a) / n
        mid = 0.5 * (a + b)
        for k in range(n):
            s0 = a + k * h
            out.append((h, road.kappa_on_piece(s0, mid), road.kappa_on_piece(s0 + 0.5 * h, mid),
                        road.kappa_on_piece(s0 + h, mid)))
        a = b
    return out


def rollout(sc: Scenario, kappas) -> np.ndarray:
    """States z_0..z_N under kappa_0..kappa_{N-1}."""
    l2, m1 = sc.veh["trailer_length"], sc.veh["hitch_offset"]
    z = list(sc.z0)
    out = [z]
    for i, u in enumerate(kappas):
        for h, a, b, c in substeps(sc.road, sc.s(i), sc.ds):
            z = rk4(z, float(u), h, a, b, c, l2, m1, math.sin, math.cos)
        out.append(z)
    return np.array(out)


def trailer_axle(sc: Scenario, s: float, z):
    """p2 (numeric) for the state z at arc length s."""
    x, y, th, _ = sc.road.frame(s)
    m1, l2 = sc.veh["hitch_offset"], sc.veh["trailer_length"]
    px, py = x - z[0] * math.sin(th), y + z[0] * math.cos(th)
    th1 = th + z[1]
    th2 = th1 - z[2]
    return (px + m1 * math.cos(th1) - l2 * math.cos(th2),
            py + m1 * math.sin(th1) - l2 * math.sin(th2))


def trailer_offsets(sc: Scenario, states) -> tuple[np.ndarray, np.ndarray]:
    """(foot-point arc lengths, trailer_e_y) at samples 0..N."""
    hint0 = sc.veh["hitch_offset"] - sc.veh["trailer_length"]
    sf, e = [], []
    for i, z in enumerate(states):
        a, b = sc.road.project(trailer_axle(sc, sc.s(i), z), sc.s(i) + hint0)
        sf.append(a)
        e.append(b)
    return np.array(sf), np.array(e)


def evaluate(sc: Scenario, kappas) -> dict:
    """Objective of a curvature sequence kappa_0..kappa_{N-1} on the nonlinear model."""
    kappas = np.asarray(kappas, dtype=float)
    states = rollout(sc, kappas)
    _, te = trailer_offsets(sc, states)
    ey = states[1:, 0]
    te = te[1:]
    if sc.objective == "j1":
        je = float(np.sum(ey ** 2))
    elif sc.objective == "j2":
        je = float(np.sum(te ** 2))
    else:
        je = float(np.sum(((1.0 - sc.k) * ey + sc.k * te) ** 2))
    jk = float(np.sum(np.diff(kappas) ** 2))
    return dict(cost=je + jk, cost_e=je, cost_kappa=jk, states=states)


def initial_guess(sc: Scenario) -> np.ndarray:
    """tractrix's first iterate: the road curvature at mid-interval, rate- and
    magnitude-limited."""
    rate = sc.veh["max_curvature_rate"] * sc.ds
    kmax = sc.veh["max_curvature"]
    out = [sc.kappa0]
    for i in range(1, sc.n):
        target = sc.road.kappa(sc.s(i) + 0.5 * sc.ds)
        lo, hi = max(out[-1] - rate, -kmax), min(out[-1] + rate, kmax)
        out.append(min(max(target, min(lo, hi)), max(lo, hi)))
    return np.array(out)


# ---------------------------------------------------------------------------------------------
# The NLP.

def body_corners(veh: dict):
    """(body, a, b) of the 4 corners of each body (a along its axis from its axle)."""
    h = 0.5 * veh["width"]
    tr = (-veh["rear_overhang"], veh["wheelbase"] + veh["front_overhang"])
    tl = (-veh["trailer_rear_overhang"], veh["trailer_length"])
    return [(body, a, b) for body, (r, f) in (("tractor", tr), ("trailer", tl))
            for a in (r, f) for b in (-h, h)]


@dataclass
class Peer:
    sc: Scenario
    corners: bool = False
    build_time_s: float = 0.0
    stats: dict = field(default_factory=dict)

    def __post_init__(self):
        t0 = time.perf_counter()
        self._build()
        self.build_time_s = time.perf_counter() - t0

    def _build(self):
        sc, veh = self.sc, self.sc.veh
        n = sc.n
        l2, m1 = veh["trailer_length"], veh["hitch_offset"]
        use_trailer = sc.objective in ("j2", "j3")
        pts = [("trailer", 0.0, 0.0)] if use_trailer else []
        if self.corners:
            pts += body_corners(veh)
        self.pts = pts
        npt = len(pts)

        K = ca.SX.sym("kappa", n - 1)  # kappa_1..kappa_{N-1}
        Z = ca.SX.sym("z", 3, n)  # z_1..z_N
        SF = ca.SX.sym("sf", npt, n) if npt else ca.SX(0, n)  # foot points, stages 1..N
        kap = [sc.kappa0] + [K[i] for i in range(n - 1)]

        # One RK4 sub-step as a Function (inlined into the SX graph when called).
        zs, us, hs, kg = ca.SX.sym("z", 3), ca.SX.sym("u"), ca.SX.sym("h"), ca.SX.sym("kg", 3)
        step = ca.Function("rk4", [zs, us, hs, kg],
                           [ca.vertcat(*rk4([zs[0], zs[1], zs[2]], us, hs, kg[0], kg[1], kg[2],
                                            l2, m1, ca.sin, ca.cos))])
        # Foot-point residual and offset of a point q for a foot-point arc length sf.
        qs, sfs = ca.SX.sym("q", 2), ca.SX.sym("sf")
        fx, fy, fth = sc.road.frame_sym(sfs)
        dx, dy = qs[0] - fx, qs[1] - fy
        foot = ca.Function("foot", [qs, sfs], [dx * ca.cos(fth) + dy * ca.sin(fth),
                                               -dx * ca.sin(fth) + dy * ca.cos(fth)])
        # Body point positions from (s-frame constants, state).
        zq, c0 = ca.SX.sym("z", 3), ca.SX.sym("c", 3)  # c0 = (x, y, theta_g) at s_i
        p1x = c0[0] - zq[0] * ca.sin(c0[2])
        p1y = c0[1] + zq[0] * ca.cos(c0[2])
        th1 = c0[2] + zq[1]
        th2 = th1 - zq[2]
        hx, hy = p1x + m1 * ca.cos(th1), p1y + m1 * ca.sin(th1)
        p2x, p2y = hx - l2 * ca.cos(th2), hy - l2 * ca.sin(th2)
        outs = []
        for body, a, b in pts:
            if body == "tractor":
                x0, y0, th = p1x, p1y, th1
            else:
                x0, y0, th = p2x, p2y, th2
            outs.append(ca.vertcat(x0 + a * ca.cos(th) - b * ca.sin(th),
                                   y0 + a * ca.sin(th) + b * ca.cos(th)))
        bodypts = ca.Function("pts", [zq, c0], outs) if pts else None

        g, lbg, ubg = [], [], []
        # Dynamics.
        z = ca.SX(ca.DM(sc.z0))
        for i in range(n):
            zn = z
            for h, a, b, c in substeps(sc.road, sc.s(i), sc.ds):
                zn = step(zn, kap[i], h, ca.DM([a, b, c]))
            g.append(Z[:, i] - zn)
            lbg += [0.0] * 3
            ubg += [0.0] * 3
            z = Z[:, i]
        # Curvature rate, i = 1..N-1.
        rate = veh["max_curvature_rate"] * sc.ds
        for i in range(1, n):
            g.append(kap[i] - kap[i - 1])
            lbg.append(-rate)
            ubg.append(rate)
        # Foot points, offsets, corner constraints.
        te = []
        for i in range(1, n + 1):
            if not pts:
                break
            x, y, th, _ = sc.road.frame(sc.s(i))
            q = bodypts(Z[:, i - 1], ca.DM([x, y, th]))
            q = q if isinstance(q, (list, tuple)) else [q]
            for j, (body, a, b) in enumerate(pts):
                r, e = foot(q[j], SF[j, i - 1])
                g.append(r)
                lbg.append(0.0)
                ubg.append(0.0)
                if body == "trailer" and a == 0.0 and b == 0.0 and j == 0 and use_trailer:
                    te.append(e)
                else:
                    g.append(e)
                    lbg.append(-sc.road.right_width + MARGIN)
                    ubg.append(sc.road.left_width - MARGIN)
        ey = [Z[0, i] for i in range(n)]
        if sc.objective == "j1":
            je = ca.sumsqr(ca.vertcat(*ey))
        elif sc.objective == "j2":
            je = ca.sumsqr(ca.vertcat(*te))
        else:
            je = ca.sumsqr((1.0 - sc.k) * ca.vertcat(*ey) + sc.k * ca.vertcat(*te))
        jk = ca.sumsqr(ca.vertcat(*[kap[i] - kap[i - 1] for i in range(1, n)]))
        w = ca.vertcat(K, ca.vec(Z), ca.vec(SF))
        self.nw = w.shape[0]
        self.ng = sum(x.shape[0] for x in g)
        self.nlp = {"x": w, "f": je + jk, "g": ca.vertcat(*g)}
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        kmax = veh["max_curvature"]
        self.lbx = np.r_[-kmax * np.ones(n - 1), -np.inf * np.ones(self.nw - (n - 1))]
        self.ubx = np.r_[kmax * np.ones(n - 1), np.inf * np.ones(self.nw - (n - 1))]
        self.solver = ca.nlpsol("peer", "ipopt", self.nlp, {
            "ipopt.tol": 1e-8,
            "ipopt.linear_solver": "mumps",
            "ipopt.max_iter": 3000,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
        })

    def warm_start(self, kappas) -> np.ndarray:
        """Primal start from a curvature sequence kappa_0..kappa_{N-1}: states by rollout,
        foot points by projecting the rolled-out body points."""
        sc = self.sc
        states = rollout(sc, kappas)
        cols = [np.asarray(kappas[1:], dtype=float), states[1:].reshape(-1)]
        if self.pts:
            sf = np.zeros((len(self.pts), sc.n))
            m1, l2 = sc.veh["hitch_offset"], sc.veh["trailer_length"]
            for i in range(1, sc.n + 1):
                s = sc.s(i)
                x, y, th, _ = sc.road.frame(s)
                z = states[i]
                p1 = (x - z[0] * math.sin(th), y + z[0] * math.cos(th))
                th1 = th + z[1]
                th2 = th1 - z[2]
                p2 = (p1[0] + m1 * math.cos(th1) - l2 * math.cos(th2),
                      p1[1] + m1 * math.sin(th1) - l2 * math.sin(th2))
                for j, (body, a, b) in enumerate(self.pts):
                    o, t, hint = (p1, th1, s + a) if body == "tractor" else \
                        (p2, th2, s + m1 - l2 + a)
                    q = (o[0] + a * math.cos(t) - b * math.sin(t),
                         o[1] + a * math.sin(t) + b * math.cos(t))
                    sf[j, i - 1] = sc.road.project(q, hint)[0]
            cols.append(sf.reshape(-1, order="F"))
        return np.concatenate(cols)

    def solve(self, x0) -> np.ndarray:
        """Solves from the primal start x0; returns kappa_0..kappa_{N-1}."""
        t0 = time.perf_counter()
        res = self.solver(x0=x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = self.solver.stats()
        self.stats = dict(status=st["return_status"], success=bool(st["success"]),
                          iterations=int(st["iter_count"]), wall_s=wall,
                          ipopt_wall_s=float(st.get("t_wall_total", wall)),
                          objective=float(res["f"]))
        x = np.array(res["x"]).ravel()
        return np.r_[self.sc.kappa0, x[: self.sc.n - 1]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--objective", choices=["j1", "j2", "j3"])
    ap.add_argument("--corners", action="store_true",
                    help="add the road-edge constraints of the 4 corners of each body")
    a = ap.parse_args()
    sc = load_scenario(a.scenario, a.objective)
    peer = Peer(sc, corners=a.corners)
    print(f"{sc.name} {sc.objective}: N = {sc.n}, {peer.nw} variables, {peer.ng} constraints, "
          f"built in {peer.build_time_s:.2f} s")
    kap = peer.solve(peer.warm_start(initial_guess(sc)))
    ev = evaluate(sc, kap)
    print(f"IPOPT {peer.stats['status']} in {peer.stats['iterations']} iterations, "
          f"{peer.stats['ipopt_wall_s']:.3f} s; objective (NLP) {peer.stats['objective']:.10g}, "
          f"on the rollout {ev['cost']:.10g}")


if __name__ == "__main__":
    main()
