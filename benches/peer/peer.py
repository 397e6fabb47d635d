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

ExactPeer: the same OCP with exact body geometry (README "Obstacles"): every outline point of
both bodies inside the road edges minus the margin, and per (pose, body, obstacle) a
separating line between the body rectangle and the convex obstacle polygon with the margin;
objectives j1..j5.

Usage as a library: see compare.py and obstacles.py. As a script:
  python peer.py SCENARIO.toml [--objective j1..j5] [--corners]
  python peer.py SCENARIO.toml --exact [--warm PATH.csv] [--write-path OUT.csv]
(the exact model is used whenever the scenario has obstacles or the objective is j4/j5).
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
EXPAND = False  # ExactPeer: expand the MX graph to SX (faster IPOPT, much slower build)
MAX_WALL_TIME = 600.0  # ExactPeer: IPOPT's wall-time limit per solve, s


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

    def xy_sym_cheb(self, u):
        """Like xy_sym, but a clothoid's displacement from its start is a Chebyshev series on
        [0, length] fitted to the quadrature (see `cheb`), evaluated by Clenshaw's recurrence:
        ~2 x 30 multiplications instead of 16 sines and cosines per metre of clothoid, for
        every foot point of ExactPeer. Outside [0, length] (where frame_sym does not select
        this piece) the argument is clamped, so that no huge powers enter the graph."""
        if self.k0 == self.k1:
            return self.xy_sym(u)
        a, b, cx, cy = self.cheb()
        t = ca.fmin(ca.fmax((2.0 * u - (a + b)) / (b - a), -1.0), 1.0)
        return self.x0 + clenshaw(cx, t), self.y0 + clenshaw(cy, t)

    def cheb(self, tol: float = 1e-12):
        """(a, b, cx, cy): Chebyshev coefficients of x(u) - x0 and y(u) - y0 on [a, b] =
        [0, length], of the lowest degree whose largest error on a fine grid is below tol m
        (checked against the quadrature, not assumed)."""
        if getattr(self, "_cheb", None) is None:
            a, b = 0.0, self.length
            grid = np.linspace(a, b, 400)
            exact = np.array([self.xy(u) for u in grid]) - (self.x0, self.y0)
            tg = (2.0 * grid - (a + b)) / (b - a)
            for deg in range(6, 60, 2):
                nodes = np.cos(np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1))
                uu = 0.5 * (a + b) + 0.5 * (b - a) * nodes
                vals = np.array([self.xy(u) for u in uu]) - (self.x0, self.y0)
                cx = np.polynomial.chebyshev.chebfit(nodes, vals[:, 0], deg)
                cy = np.polynomial.chebyshev.chebfit(nodes, vals[:, 1], deg)
                err = max(np.max(np.abs(np.polynomial.chebyshev.chebval(tg, cx) - exact[:, 0])),
                          np.max(np.abs(np.polynomial.chebyshev.chebval(tg, cy) - exact[:, 1])))
                if err < tol:
                    break
            else:
                raise ValueError(f"clothoid at s = {self.s0}: no Chebyshev fit to {tol} m")
            self._cheb = (a, b, cx, cy)
        return self._cheb


def clenshaw(c, t):
    """sum_k c_k T_k(t) (symbolic t)."""
    b1, b2 = 0.0, 0.0
    for ck in c[:0:-1]:
        b1, b2 = ck + 2.0 * t * b1 - b2, b1
    return c[0] + t * b1 - b2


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
    def frame_sym(self, s, cheb: bool = False):
        """(x, y, theta) at symbolic arc length s: piecewise closed forms selected by if_else
        (exact; C1 in s, the curvature jumps at the joints). cheb: clothoids by their
        Chebyshev series (Piece.xy_sym_cheb, within 1e-12 m of the quadrature)."""
        x, y, th = self.end
        u = s - self.length
        ex, ey, eth = x + u * math.cos(th), y + u * math.sin(th), th + 0 * s
        for p in reversed(self.pieces):
            u = s - p.s0
            px, py = p.xy_sym_cheb(u) if cheb else p.xy_sym(u)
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
    obstacles: list = field(default_factory=list)
    margin: float = MARGIN

    def s(self, i: int) -> float:
        return 0.0 + i * self.ds


@dataclass
class Obstacle:
    """A convex obstacle polygon, vertices counter-clockwise."""
    index: int
    vertices: np.ndarray  # (m, 2)
    pass_side: str | None  # "left": the vehicle passes to the LEFT of it; None: automatic

    @staticmethod
    def from_toml(index: int, doc: dict) -> "Obstacle":
        v = np.array(doc["polygon"], dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError(f"obstacles[{index}].polygon: needs at least 3 [x, y] vertices")
        if np.allclose(v[0], v[-1]):
            v = v[:-1]
        # Convexity: every turn along the outline has the same sign. The separating-
        # hyperplane model below is exact for convex polygons only.
        d = np.roll(v, -1, axis=0) - v
        cross = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
        if not (np.all(cross > 0) or np.all(cross < 0)):
            raise ValueError(f"obstacles[{index}]: the peer models convex polygons only "
                             "(this one is non-convex or has collinear/repeated vertices)")
        if cross[0] < 0:
            v = v[::-1].copy()
        side = doc.get("pass")
        if side not in (None, "left", "right"):
            raise ValueError(f"obstacles[{index}].pass: \"left\" or \"right\", not {side!r}")
        return Obstacle(index, v, side)


def load_scenario(path: str, objective: str | None = None) -> Scenario:
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    v = doc.get("vehicle", {})
    if "trailers" in v:
        raise ValueError("the peer models a tractor and one semitrailer only")
    veh = dict(PRESETS[v["preset"]]) if "preset" in v else {}
    veh.update({k: float(x) for k, x in v.items() if k != "preset"})
    r = doc["road"]
    for side in ("left_width", "right_width"):
        if not isinstance(r.get(side), (int, float)):
            raise ValueError(f"road.{side}: the peer models constant widths only")
    road = Road(r.get("start", [0.0, 0.0]), r.get("heading", 0.0), r["segments"],
                r["left_width"], r["right_width"])
    pl = doc.get("planner", {})
    ds = float(pl.get("ds", 0.1))
    horizon = float(pl.get("horizon", road.length))
    n = int(math.floor(horizon / ds + 1e-9))
    ini = pl.get("initial", {})
    obj = objective or pl.get("objective", "j3")
    obj = {"tractor-centering": "j1", "trailer-centering": "j2", "weighted-centering": "j3",
           "max-axle-deviation": "j4", "max-side-deviation": "j5"}.get(obj, obj)
    if obj not in ("j1", "j2", "j3", "j4", "j5"):
        raise ValueError(f"unknown objective {obj}")
    obstacles = [Obstacle.from_toml(j, o) for j, o in enumerate(doc.get("obstacles", []))]
    return Scenario(doc.get("name", path), road, veh, obj, float(pl.get("k", 0.5)), ds, n,
                    (float(ini.get("e_y", 0.0)), float(ini.get("e_psi", 0.0)),
                     float(ini.get("beta", 0.0))), float(ini.get("kappa", 0.0)),
                    obstacles, float(pl.get("margin", MARGIN)))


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
    elif sc.objective == "j3":
        je = float(np.sum(((1.0 - sc.k) * ey + sc.k * te) ** 2))
    elif sc.objective == "j4":
        je = float(max(np.max(np.abs(ey)), np.max(np.abs(te))))
    else:  # j5: every point along both long sides (tractrix's outline, see outline_points)
        pts = [p for p in outline_points(sc.veh, point_spacing(sc)) if p[2] != 0.0]
        je = max(abs(sc.road.project(q, hint)[1]) for i in range(1, sc.n + 1)
                 for q, hint in body_points_at(sc, sc.s(i), states[i], pts))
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
        if sc.objective not in ("j1", "j2", "j3"):
            raise ValueError("Peer models j1, j2, j3; ExactPeer models j1..j5")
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


# ---------------------------------------------------------------------------------------------
# Exact body geometry: body outline points against the road edges, body rectangles against
# convex obstacle polygons.

def point_spacing(sc: Scenario) -> float:
    """tractrix's spacing of body points along a long side (DESIGN: at most 1 m; tighter on
    tight curves): a chord of length d between two points on an edge of radius R bulges
    d^2 / (8 R) over it; that must stay within half the margin on the tightest inner edge."""
    r_min = math.inf
    for p in sc.road.pieces:
        for k in (p.k0, p.k1):
            if abs(k) > 1e-9:
                inner = sc.road.left_width if k > 0.0 else sc.road.right_width
                r_min = min(r_min, max(1.0 / abs(k) - inner, 0.5))
    d = math.sqrt(4.0 * r_min * sc.margin) if math.isfinite(r_min) else math.inf
    return min(max(d, 0.2), 1.0)


def body_extent(veh: dict, body: str) -> tuple[float, float]:
    """(rear, front) of a body along its axis, measured from its axle (DESIGN "Bodies")."""
    if body == "tractor":
        return -veh["rear_overhang"], veh["wheelbase"] + veh["front_overhang"]
    return -veh["trailer_rear_overhang"], veh["trailer_length"]


def outline_points(veh: dict, spacing: float) -> list[tuple[str, float, float]]:
    """(body, a, b) of the points tractrix constrains to the road: both long sides of each
    body in equal steps of at most `spacing` (corners included) and the mid-points of the
    short sides (on a curve a short side's middle can reach further than its corners)."""
    h = 0.5 * veh["width"]
    out = []
    for body in ("tractor", "trailer"):
        r, f = body_extent(veh, body)
        m = max(1, math.ceil((f - r) / spacing))
        out += [(body, r + (f - r) * j / m, b) for b in (-h, h) for j in range(m + 1)]
        out += [(body, r, 0.0), (body, f, 0.0)]
    return out


def poses(sc: Scenario, s: float, z) -> tuple[tuple, float, tuple, float]:
    """(p1, theta1, p2, theta2) for the state z at reference arc length s."""
    x, y, th, _ = sc.road.frame(s)
    m1, l2 = sc.veh["hitch_offset"], sc.veh["trailer_length"]
    p1 = (x - z[0] * math.sin(th), y + z[0] * math.cos(th))
    th1 = th + z[1]
    th2 = th1 - z[2]
    p2 = (p1[0] + m1 * math.cos(th1) - l2 * math.cos(th2),
          p1[1] + m1 * math.sin(th1) - l2 * math.sin(th2))
    return p1, th1, p2, th2


def body_points_at(sc: Scenario, s: float, z, pts):
    """[(q, projection hint)] of body points (body, a, b) for the state z at s. The hint is
    the point's arc length along the vehicle, as tractrix's local projection uses."""
    p1, th1, p2, th2 = poses(sc, s, z)
    m1, l2 = sc.veh["hitch_offset"], sc.veh["trailer_length"]
    out = []
    for body, a, b in pts:
        o, t, hint = (p1, th1, s + a) if body == "tractor" else (p2, th2, s + m1 - l2 + a)
        out.append(((o[0] + a * math.cos(t) - b * math.sin(t),
                     o[1] + a * math.sin(t) + b * math.cos(t)), hint))
    return out


def body_rect(sc: Scenario, s: float, z, body: str) -> np.ndarray:
    """The 4 corners (counter-clockwise) of a body's rectangle, shape (4, 2)."""
    r, f = body_extent(sc.veh, body)
    h = 0.5 * sc.veh["width"]
    pts = [(body, r, -h), (body, f, -h), (body, f, h), (body, r, h)]
    return np.array([q for q, _ in body_points_at(sc, s, z, pts)])


def _edge_normals(poly: np.ndarray) -> np.ndarray:
    """Outward unit normals of a counter-clockwise convex polygon's edges."""
    d = np.roll(poly, -1, axis=0) - poly
    nrm = np.c_[d[:, 1], -d[:, 0]]
    return nrm / np.linalg.norm(nrm, axis=1)[:, None]


def separating_axis(body: np.ndarray, obst: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit n (pointing from the body to the obstacle) that maximises the gap
    min_obst n.q - max_body n.p over the edge normals of both polygons, and that gap. For
    two convex polygons the gap is positive exactly when they are disjoint (it's a lower
    bound of their distance), and its most negative value is the penetration depth."""
    cand = np.r_[_edge_normals(body), -_edge_normals(obst)]
    gaps = np.min(obst @ cand.T, axis=0) - np.max(body @ cand.T, axis=0)
    j = int(np.argmax(gaps))
    return cand[j], float(gaps[j])


def _point_segment(p, a, b) -> float:
    ab = b - a
    t = min(1.0, max(0.0, float(np.dot(p - a, ab) / np.dot(ab, ab))))
    return float(np.linalg.norm(p - (a + t * ab)))


def polygon_distance(pa: np.ndarray, pb: np.ndarray) -> float:
    """Distance between two convex polygons; minus the penetration depth if they overlap."""
    _, gap = separating_axis(pa, pb)
    if gap <= 0.0:
        return gap
    d = math.inf
    for p, q in ((pa, pb), (pb, pa)):
        for v in p:
            for k in range(len(q)):
                d = min(d, _point_segment(v, q[k], q[(k + 1) % len(q)]))
    return d


def nearest_station(road: Road, q) -> float:
    """Arc length of the reference line nearest to q: a coarse global search (0.5 m grid,
    over the road and 20 m of its extensions) refined by the local projection. Used only to
    place an obstacle, never for a body point (those use local hints)."""
    grid = np.arange(-20.0, road.length + 20.0, 0.5)
    xy = np.array([road.frame(s)[:2] for s in grid])
    s0 = float(grid[int(np.argmin(np.hypot(xy[:, 0] - q[0], xy[:, 1] - q[1])))])
    return road.project(q, s0, max_travel=2.0)[0]


def obstacle_side(sc: Scenario, ob: Obstacle) -> tuple[str, float]:
    """(side the vehicle passes the obstacle on, arc length of its centre). Automatic as in
    tractrix: the side with the wider free gap between the obstacle and the road edge."""
    c = ob.vertices.mean(axis=0)
    s_c = nearest_station(sc.road, c)
    if ob.pass_side:
        return ob.pass_side, s_c
    e = [sc.road.project(v, s_c, max_travel=40.0)[1] for v in ob.vertices]
    gap_left = sc.road.left_width - max(e)
    gap_right = min(e) + sc.road.right_width
    return ("left" if gap_left >= gap_right else "right"), s_c


def partial_substeps(sc: Scenario, i: int, j: int, between: int):
    """RK4 sub-steps from s_{i-1} to pose (i, j): s_{i-1} + j ds / (between + 1)."""
    return substeps(sc.road, sc.s(i - 1), j * sc.ds / (between + 1))


def motion_poses(sc: Scenario, kappas, states, between: int) -> dict:
    """{(i, j): (s, z)} for i = 1..N and j = 1..between+1: the vehicle's state at
    s_{i-1} + j ds / (between + 1) under kappa_{i-1} (j = between + 1 is sample i). The
    obstacle rows hold at all of them: a body corner that passes an obstacle corner cuts
    in between two samples (by ~0.015 m at ds = 0.2 on paper-obstacles)."""
    l2, m1 = sc.veh["trailer_length"], sc.veh["hitch_offset"]
    out = {}
    for i in range(1, sc.n + 1):
        for j in range(1, between + 1):
            z = list(states[i - 1])
            for h, a, b, c in partial_substeps(sc, i, j, between):
                z = rk4(z, float(kappas[i - 1]), h, a, b, c, l2, m1, math.sin, math.cos)
            out[(i, j)] = (sc.s(i - 1) + j * sc.ds / (between + 1), z)
        out[(i, between + 1)] = (sc.s(i), states[i])
    return out


def obstacle_pairs(sc: Scenario, poses_: dict, screen: float) -> dict:
    """{(i, j, body, obstacle index): distance lower bound} of the pairs whose bounding boxes
    are within `screen` metres of each other at the poses of `motion_poses`. A bounding-box
    distance is a lower bound of the true distance, so every pair left out is provably
    farther than `screen` at these states."""
    out = {}
    if not sc.obstacles:
        return out
    boxes = [(ob.vertices.min(axis=0), ob.vertices.max(axis=0)) for ob in sc.obstacles]
    for (i, j), (s, z) in poses_.items():
        for body in ("tractor", "trailer"):
            rect = body_rect(sc, s, z, body)
            lo, hi = rect.min(axis=0), rect.max(axis=0)
            for ob, (olo, ohi) in zip(sc.obstacles, boxes):
                gap = np.maximum(np.maximum(olo - hi, lo - ohi), 0.0)
                d = float(np.hypot(gap[0], gap[1]))
                if d <= screen:
                    out[(i, j, body, ob.index)] = d
    return out


def path_rows(sc: Scenario, kappas) -> list[list[float]]:
    """DESIGN's path.csv rows (s, x, y, heading, kappa, e_y, e_psi, beta, trailer_x,
    trailer_y, trailer_heading, trailer_e_y) of the exact rollout of kappa_0..kappa_{N-1};
    the last row's kappa repeats the last input."""
    states = rollout(sc, kappas)
    _, te = trailer_offsets(sc, states)
    rows = []
    for i, z in enumerate(states):
        p1, th1, p2, th2 = poses(sc, sc.s(i), z)
        k = float(kappas[min(i, sc.n - 1)])
        rows.append([sc.s(i), p1[0], p1[1], th1, k, z[0], z[1], z[2], p2[0], p2[1], th2,
                     float(te[i])])
    return rows


PATH_HEADER = "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y"


def write_path_csv(sc: Scenario, kappas, path) -> None:
    with open(path, "w") as f:
        f.write(PATH_HEADER + "\n")
        for r in path_rows(sc, kappas):
            f.write(",".join(repr(float(v)) for v in r) + "\n")


class ExactPeer:
    """tractrix's OCP with exact body geometry, as one IPOPT NLP.

    Variables: kappa_1..kappa_{N-1}; z_1..z_N (multiple shooting); one foot-point arc length
    per body point and stage (the trailer axle for j2..j4, and every outline point of
    `outline_points`); per kept (stage, body, obstacle) pair a separating line
    n = (cos phi, sin phi), offset c; for j4/j5 an epigraph variable t.
    Rows: dynamics; curvature rate; foot points (p - c(sf)) . t(sf) = 0 and road edges
    -right_width + margin <= (p - c(sf)) . n(sf) <= left_width - margin; per pair the 4 body
    corners n . p <= c and every obstacle vertex n . q >= c + margin. For a convex obstacle
    that is exactly "distance(body rectangle, obstacle) >= margin" at the sample, so the
    model needs no body points against obstacles and no dilation. j4/j5: |e| <= t.

    The NLP is a CasADi MX graph of SX functions mapped over stages, foot points and pairs
    (one Function per kind instead of ~10^5 inlined copies: the graph builds in seconds).
    """

    def __init__(self, sc: Scenario, warm_kappas, screen: float = 5.0, between: int = 3,
                 pairs=()):
        self.sc = sc
        self.screen = screen
        self.between = between
        t0 = time.perf_counter()
        warm_kappas = np.asarray(warm_kappas, dtype=float)
        states = rollout(sc, warm_kappas)
        warm_poses = motion_poses(sc, warm_kappas, states, between) if sc.obstacles else {}
        self.sides = {ob.index: obstacle_side(sc, ob) for ob in sc.obstacles}
        # Pairs near the warm start, plus any the caller carries over from a previous solve;
        # sample poses first, then the poses between samples.
        last = between + 1
        self.pairs = sorted(set(obstacle_pairs(sc, warm_poses, screen)) | set(pairs),
                            key=lambda p: (p[1] != last, p))
        self._build()
        self.x0 = self._warm_start(warm_kappas, states, warm_poses)
        self.build_time_s = time.perf_counter() - t0
        self.stats = {}

    # --- NLP --------------------------------------------------------------------------------
    def _build(self):
        sc, veh = self.sc, self.sc.veh
        n = sc.n
        l2, m1 = veh["trailer_length"], veh["hitch_offset"]
        obj = sc.objective
        axle = [("trailer", 0.0, 0.0)] if obj in ("j2", "j3", "j4") else []
        self.outline = outline_points(veh, point_spacing(sc))
        self.pts = axle + self.outline
        self.n_axle = len(axle)
        npt = len(self.pts)
        npair = len(self.pairs)
        epi = obj in ("j4", "j5")

        K = ca.MX.sym("kappa", n - 1)
        Z = ca.MX.sym("z", 3, n)
        SF = ca.MX.sym("sf", npt, n)
        PHI = ca.MX.sym("phi", npair)
        CC = ca.MX.sym("c", npair)
        T = ca.MX.sym("t", 1 if epi else 0)
        kap = ca.vertcat(sc.kappa0, K)

        # Dynamics: one interval = its RK4 sub-steps (h, kg0, kgm, kg1) from a table padded
        # with h = 0 steps (the identity), so that one Function maps over all intervals.
        subs = [substeps(sc.road, sc.s(i), sc.ds) for i in range(n)]
        msub = max(len(x) for x in subs)
        tab = np.zeros((4, msub * n))
        for i, x in enumerate(subs):
            tab[:, i * msub: i * msub + len(x)] = np.array(x).T
        zs, us, ps = ca.SX.sym("z", 3), ca.SX.sym("u"), ca.SX.sym("p", 4, msub)
        zz = [zs[0], zs[1], zs[2]]
        for j in range(msub):
            zz = rk4(zz, us, ps[0, j], ps[1, j], ps[2, j], ps[3, j], l2, m1, ca.sin, ca.cos)
        f_int = ca.Function("interval", [zs, us, ps], [ca.vertcat(*zz)])
        zprev = ca.horzcat(ca.DM(sc.z0), Z[:, : n - 1])
        g = [ca.vec(Z - f_int.map(n)(zprev, kap.T, ca.DM(tab)))]
        lbg, ubg = [np.zeros(3 * n)], [np.zeros(3 * n)]

        rate = veh["max_curvature_rate"] * sc.ds
        g.append(kap[1:] - kap[:-1])
        lbg.append(-rate * np.ones(n - 1))
        ubg.append(rate * np.ones(n - 1))

        # Body points at a stage, from the state and the reference frame (x, y, theta_g).
        zq, c0 = ca.SX.sym("z", 3), ca.SX.sym("c", 3)
        p1x, p1y = c0[0] - zq[0] * ca.sin(c0[2]), c0[1] + zq[0] * ca.cos(c0[2])
        th1 = c0[2] + zq[1]
        th2 = th1 - zq[2]
        p2x = p1x + m1 * ca.cos(th1) - l2 * ca.cos(th2)
        p2y = p1y + m1 * ca.sin(th1) - l2 * ca.sin(th2)
        cols = []
        for body, a, b in self.pts:
            ox, oy, th = (p1x, p1y, th1) if body == "tractor" else (p2x, p2y, th2)
            cols.append(ca.vertcat(ox + a * ca.cos(th) - b * ca.sin(th),
                                   oy + a * ca.sin(th) + b * ca.cos(th)))
        f_pts = ca.Function("points", [zq, c0], [ca.horzcat(*cols)])
        frames = np.array([sc.road.frame(sc.s(i))[:3] for i in range(1, n + 1)]).T
        self.frames = frames
        q_all = f_pts.map(n)(Z, ca.DM(frames))  # 2 x (npt n), stage-major

        # Foot points: residual and lateral offset at the point's own foot point.
        qs, sfs = ca.SX.sym("q", 2), ca.SX.sym("sf")
        fx, fy, fth = sc.road.frame_sym(sfs, cheb=True)
        dx, dy = qs[0] - fx, qs[1] - fy
        f_foot = ca.Function("foot", [qs, sfs],
                             [ca.vertcat(dx * ca.cos(fth) + dy * ca.sin(fth),
                                         -dx * ca.sin(fth) + dy * ca.cos(fth))])
        re = f_foot.map(npt * n)(q_all, ca.reshape(SF, 1, npt * n))
        g.append(re[0, :].T)
        lbg.append(np.zeros(npt * n))
        ubg.append(np.zeros(npt * n))
        e = ca.reshape(re[1, :], npt, n)  # e[j, i-1]: lateral offset of point j at stage i
        na = self.n_axle
        g.append(ca.vec(e[na:, :]))
        nout = (npt - na) * n
        lbg.append((-sc.road.right_width + sc.margin) * np.ones(nout))
        ubg.append((sc.road.left_width - sc.margin) * np.ones(nout))

        # Obstacles: separating line per pair. Vertices padded by repeating the first (the
        # same row twice changes nothing), so one Function serves every polygon.
        if npair:
            nv = max(len(ob.vertices) for ob in sc.obstacles)
            zq2, c02 = ca.SX.sym("z", 3), ca.SX.sym("c", 3)
            phi, cc = ca.SX.sym("phi"), ca.SX.sym("cc")
            V, bp = ca.SX.sym("V", 2, nv), ca.SX.sym("bp", 4)  # bp = (is_trailer, r, f, h)
            q1x, q1y = c02[0] - zq2[0] * ca.sin(c02[2]), c02[1] + zq2[0] * ca.cos(c02[2])
            t1 = c02[2] + zq2[1]
            t2 = t1 - zq2[2]
            q2x = q1x + m1 * ca.cos(t1) - l2 * ca.cos(t2)
            q2y = q1y + m1 * ca.sin(t1) - l2 * ca.sin(t2)
            # bp[0] is exactly 0 or 1: selects the tractor's or the trailer's axle pose.
            ox = (1 - bp[0]) * q1x + bp[0] * q2x
            oy = (1 - bp[0]) * q1y + bp[0] * q2y
            th = (1 - bp[0]) * t1 + bp[0] * t2
            nx, ny = ca.cos(phi), ca.sin(phi)
            rows = []
            for a in (bp[1], bp[2]):
                for b in (-bp[3], bp[3]):
                    px = ox + a * ca.cos(th) - b * ca.sin(th)
                    py = oy + a * ca.sin(th) + b * ca.cos(th)
                    rows.append(nx * px + ny * py - cc)  # body corner on its side: <= 0
            for k in range(nv):
                rows.append(cc + sc.margin - (nx * V[0, k] + ny * V[1, k]))  # <= 0
            f_sep = ca.Function("separate", [zq2, c02, phi, cc, V, bp], [ca.vertcat(*rows)])
            vt = np.zeros((2, nv * npair))
            bpt = np.zeros((4, npair))
            by_index = {ob.index: ob for ob in sc.obstacles}
            last = self.between + 1
            at_sample = [i - 1 for i, j, _, _ in self.pairs if j == last]
            inner = [(i, j) for i, j, _, _ in self.pairs if j != last]
            zpair = [Z[:, at_sample]]
            pose_frames = [frames[:, at_sample]]
            if inner:
                # States between samples: RK4 from z_{i-1} under kappa_{i-1} over the
                # partial interval (a function of the variables, no new ones).
                subs_p = [partial_substeps(sc, i, j, self.between) for i, j in inner]
                mp = max(len(x) for x in subs_p)
                tab_p = np.zeros((4, mp * len(inner)))
                for k, x in enumerate(subs_p):
                    tab_p[:, k * mp: k * mp + len(x)] = np.array(x).T
                ps2 = ca.SX.sym("p", 4, mp)
                zz = [zs[0], zs[1], zs[2]]
                for k in range(mp):
                    zz = rk4(zz, us, ps2[0, k], ps2[1, k], ps2[2, k], ps2[3, k], l2, m1,
                             ca.sin, ca.cos)
                f_part = ca.Function("partial", [zs, us, ps2], [ca.vertcat(*zz)])
                iprev = [i - 1 for i, _ in inner]
                zpair.append(f_part.map(len(inner))(zprev[:, iprev], kap[iprev].T,
                                                    ca.DM(tab_p)))
                pose_frames.append(np.array([
                    sc.road.frame(sc.s(i - 1) + j * sc.ds / last)[:3] for i, j in inner]).T)
            for k, (i, j, body, oi) in enumerate(self.pairs):
                v = by_index[oi].vertices
                v = np.r_[v, np.repeat(v[:1], nv - len(v), axis=0)]
                vt[:, k * nv: (k + 1) * nv] = v.T
                r, f = body_extent(veh, body)
                bpt[:, k] = (0.0 if body == "tractor" else 1.0, r, f, 0.5 * veh["width"])
            sep = f_sep.map(npair)(ca.horzcat(*zpair), ca.DM(np.hstack(pose_frames)), PHI.T,
                                   CC.T, ca.DM(vt), ca.DM(bpt))
            g.append(ca.vec(sep))
            lbg.append(-np.inf * np.ones((4 + nv) * npair))
            ubg.append(np.zeros((4 + nv) * npair))

        ey = Z[0, :].T
        te = e[0, :].T if na else None
        if obj == "j1":
            je = ca.sumsqr(ey)
        elif obj == "j2":
            je = ca.sumsqr(te)
        elif obj == "j3":
            je = ca.sumsqr((1.0 - sc.k) * ey + sc.k * te)
        else:
            if obj == "j4":
                dev = ca.vertcat(ey, te)
            else:  # j5: the points on the long sides (corners included)
                side = [j for j, p in enumerate(self.pts) if p[2] != 0.0]
                dev = ca.vec(e[side, :])
            # t >= |dev|: two linear rows per deviation.
            g.append(ca.vertcat(T - dev, T + dev))
            lbg.append(np.zeros(2 * dev.shape[0]))
            ubg.append(np.inf * np.ones(2 * dev.shape[0]))
            je = T
        jk = ca.sumsqr(kap[1:] - kap[:-1])

        w = ca.vertcat(K, ca.vec(Z), ca.vec(SF), PHI, CC, T)
        self.nw = w.shape[0]
        gg = ca.vertcat(*g)
        self.ng = gg.shape[0]
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        kmax = veh["max_curvature"]
        self.lbx = -np.inf * np.ones(self.nw)
        self.ubx = np.inf * np.ones(self.nw)
        self.lbx[: n - 1], self.ubx[: n - 1] = -kmax, kmax
        self.layout = dict(n=n, npt=npt, npair=npair, epi=epi)
        self.solver = ca.nlpsol("exact_peer", "ipopt", {"x": w, "f": je + jk, "g": gg}, {
            "expand": EXPAND,
            # tractrix's checker holds the curvature limits to 1e-12: no relaxed bounds.
            "ipopt.bound_relax_factor": 0.0,
            "ipopt.max_wall_time": MAX_WALL_TIME,
            "ipopt.tol": 1e-8,
            "ipopt.linear_solver": "mumps",
            "ipopt.max_iter": 3000,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
        })

    # --- warm start -------------------------------------------------------------------------
    def _warm_start(self, kappas, states, warm_poses) -> np.ndarray:
        """Primal start: kappa and the rolled-out states; foot points by projecting the body
        points; each separating line from the warm start's own geometry (the best separating
        axis of rectangle and polygon, offset half-way into the gap); t from the deviations."""
        sc = self.sc
        n, npt = sc.n, len(self.pts)
        sf = np.zeros((npt, n))
        e = np.zeros((npt, n))
        for i in range(1, n + 1):
            for j, (q, hint) in enumerate(body_points_at(sc, sc.s(i), states[i], self.pts)):
                sf[j, i - 1], e[j, i - 1] = sc.road.project(q, hint)
        phi = np.zeros(len(self.pairs))
        cc = np.zeros(len(self.pairs))
        by_index = {ob.index: ob for ob in sc.obstacles}
        for k, (i, jp, body, oi) in enumerate(self.pairs):
            rect = body_rect(sc, *warm_poses[(i, jp)], body)
            poly = by_index[oi].vertices
            nrm, gap = separating_axis(rect, poly)
            if gap <= 0.0:
                # They overlap at the warm start (possible from the first-iterate start): put
                # the line across the road, so that IPOPT pushes the body to the side the
                # vehicle passes the obstacle on (tractrix's choice, or `pass`).
                side, s_c = self.sides[oi]
                th = sc.road.frame(s_c)[2]
                left = np.array([-math.sin(th), math.cos(th)])
                nrm = -left if side == "left" else left
            hi = float(np.max(rect @ nrm))
            lo = float(np.min(poly @ nrm))
            phi[k] = math.atan2(nrm[1], nrm[0])
            cc[k] = 0.5 * (hi + lo - sc.margin)
        t = []
        if self.layout["epi"]:
            if sc.objective == "j4":
                t = [max(np.max(np.abs(states[1:, 0])), np.max(np.abs(e[0])))]
            else:
                side = [j for j, p in enumerate(self.pts) if p[2] != 0.0]
                t = [float(np.max(np.abs(e[side])))]
        return np.concatenate([kappas[1:], states[1:].reshape(-1), sf.reshape(-1, order="F"),
                               phi, cc, t])

    def solve(self) -> np.ndarray:
        """Solves from the warm start; returns kappa_0..kappa_{N-1}."""
        t0 = time.perf_counter()
        res = self.solver(x0=self.x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = self.solver.stats()
        self.stats = dict(status=st["return_status"], success=bool(st["success"]),
                          iterations=int(st["iter_count"]), wall_s=wall,
                          ipopt_wall_s=float(st.get("t_wall_total", wall)),
                          objective=float(res["f"]))
        self.x = np.array(res["x"]).ravel()
        return np.r_[self.sc.kappa0, self.x[: self.sc.n - 1]]


def solve_exact(sc: Scenario, warm_kappas, screen: float = 5.0, between: int = 3,
                rounds: int = 3, log=None):
    """Builds and solves ExactPeer; if the optimum brings a body within `screen` of an
    obstacle in a pair that the warm start's screening left out, and that pair is closer
    than screen / 2 (so it could matter), solves again with those pairs added, from the
    optimum. Returns (kappas, model, info) with `info` the rounds, total IPOPT time and the
    smallest exact distance of any pair NOT in the final model (inf if none)."""
    pairs, kap, t_ip, t_build = set(), np.asarray(warm_kappas, dtype=float), 0.0, 0.0
    for rnd in range(1, rounds + 1):
        model = ExactPeer(sc, kap, screen, between, pairs)
        t_build += model.build_time_s
        kap = model.solve()
        t_ip += model.stats["ipopt_wall_s"]
        if log:
            log(f"  round {rnd}: {len(model.pairs)} pairs, {model.nw} variables, "
                f"{model.ng} rows, built in {model.build_time_s:.1f} s; IPOPT "
                f"{model.stats['status']}, {model.stats['iterations']} it., "
                f"{model.stats['ipopt_wall_s']:.2f} s")
        states = rollout(sc, kap)
        poses_ = motion_poses(sc, kap, states, between) if sc.obstacles else {}
        near = obstacle_pairs(sc, poses_, screen)
        kept = set(model.pairs)
        by_index = {ob.index: ob for ob in sc.obstacles}
        missing = {p: polygon_distance(body_rect(sc, *poses_[p[:2]], p[2]),
                                       by_index[p[3]].vertices)
                   for p in near if p not in kept}
        d_left_out = min(missing.values(), default=math.inf)
        if d_left_out >= 0.5 * screen:
            break
        pairs = kept | set(missing)
    return kap, model, dict(rounds=rnd, ipopt_wall_s=t_ip, build_time_s=t_build,
                            min_distance_left_out=d_left_out)


def read_path_kappas(path, n: int) -> np.ndarray:
    """kappa_0..kappa_{N-1} from a path.csv (its last row repeats the last input)."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    if len(data) != n + 1:
        raise ValueError(f"{path}: {len(data)} rows, the scenario has {n + 1} samples")
    return np.asarray(data["kappa"][:n], dtype=float)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--objective", choices=["j1", "j2", "j3", "j4", "j5"])
    ap.add_argument("--corners", action="store_true",
                    help="(simple model) add the road-edge constraints of the 4 corners of "
                         "each body")
    ap.add_argument("--exact", action="store_true",
                    help="exact body geometry: outline points against the road edges, body "
                         "rectangles against obstacles (implied by obstacles, j4, j5, --warm)")
    ap.add_argument("--warm", metavar="PATH.csv",
                    help="(exact model) warm start from this plan's kappa column, e.g. "
                         "tractrix's path.csv; default: tractrix's first iterate")
    ap.add_argument("--screen", type=float, default=5.0,
                    help="(exact model) body/obstacle pairs whose bounding boxes are farther "
                         "apart than this at the warm start get no rows, m")
    ap.add_argument("--between", type=int, default=3,
                    help="(exact model) obstacle rows also at this many poses between two "
                         "samples (0: at the samples only)")
    ap.add_argument("--write-path", metavar="PATH.csv",
                    help="(exact model) write the solution as a DESIGN path.csv")
    a = ap.parse_args()
    sc = load_scenario(a.scenario, a.objective)
    if a.exact or a.warm or sc.obstacles or sc.objective in ("j4", "j5") or a.write_path:
        warm = read_path_kappas(a.warm, sc.n) if a.warm else initial_guess(sc)
        kap, model, info = solve_exact(sc, warm, a.screen, a.between, log=print)
        print(f"{sc.name} {sc.objective}: N = {sc.n}, IPOPT {model.stats['status']} in "
              f"{info['rounds']} round(s), {info['ipopt_wall_s']:.3f} s; objective (NLP) "
              f"{model.stats['objective']:.10g}, on the rollout {evaluate(sc, kap)['cost']:.10g};"
              f" closest pair left out: {info['min_distance_left_out']:.2f} m")
        if a.write_path:
            write_path_csv(sc, kap, a.write_path)
        return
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
