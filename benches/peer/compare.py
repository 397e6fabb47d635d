"""Benchmark tractrix against the CasADi + IPOPT peer (benches/peer/peer.py).

For each case (paper-uturn j1, j2, j3; paper-roundabout j3) it runs `tractrix plan`, builds
and solves the peer NLP from the same first iterate, rolls BOTH curvature sequences out with
the peer's own integrator, evaluates both objectives with the peer's own trailer projection,
and prints a markdown table: times (tractrix `solve_time_s` vs IPOPT wall time, medians),
their ratio, both objective values and their relative difference.

  python benches/peer/compare.py [--tractrix PATH] [--repeats 3] [--corners] [--case ...]

The tractrix binary: --tractrix PATH, else $TRACTRIX, else `cargo run --release --` in the
repository root.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peer  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
CASES = [("paper-uturn", "j1"), ("paper-uturn", "j2"), ("paper-uturn", "j3"),
         ("paper-roundabout", "j3")]


def tractrix_cmd(arg: str | None) -> list[str]:
    if arg:
        return [arg]
    if os.environ.get("TRACTRIX"):
        return shlex.split(os.environ["TRACTRIX"])
    return ["cargo", "run", "--quiet", "--release", "--"]


def run(cmd: list[str]) -> None:
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}{r.stderr}")


def run_tractrix(cmd, scenario, objective, out: Path, repeats: int):
    times = []
    for _ in range(repeats):
        run(cmd + ["plan", "--builtin", scenario, "--objective", objective, "--out", str(out),
                   "--quiet"])
        rep = json.loads((out / "report.json").read_text())
        times.append(rep["solve_time_s"])
    data = np.genfromtxt(out / "path.csv", delimiter=",", names=True)
    return rep, data, statistics.median(times)


def limit_violation(sc, kappas) -> float:
    """Largest violation of the curvature and curvature-rate limits, 1/m."""
    v = sc.veh
    k = np.asarray(kappas)
    return max(0.0, float(np.max(np.abs(k[1:]) - v["max_curvature"])),
               float(np.max(np.abs(np.diff(k)) - v["max_curvature_rate"] * sc.ds)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tractrix", help="tractrix binary (default: $TRACTRIX or cargo run)")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each solver (median)")
    ap.add_argument("--corners", action="store_true",
                    help="peer also constrains the 4 corners of each body to the road")
    ap.add_argument("--case", action="append", metavar="SCENARIO:OBJ",
                    help="a subset of the cases, e.g. paper-uturn:j2 (repeatable)")
    ap.add_argument("--keep", metavar="DIR", help="keep scenarios and plans in DIR")
    a = ap.parse_args()
    cmd = tractrix_cmd(a.tractrix)
    cases = [tuple(c.split(":")) for c in a.case] if a.case else CASES
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="tractrix-peer-"))
    work.mkdir(parents=True, exist_ok=True)
    run(cmd + ["scenarios", "export", str(work / "scenarios")])

    rows, details, notes = [], [], []
    for name, obj in cases:
        sc = peer.load_scenario(str(work / "scenarios" / f"{name}.toml"), obj)
        rep, data, t_tx = run_tractrix(cmd, name, obj, work / f"{name}-{obj}", a.repeats)
        if rep["n_samples"] != sc.n + 1:
            sys.exit(f"{name}: tractrix has {rep['n_samples']} samples, the peer {sc.n + 1}")
        k_tx = data["kappa"][: sc.n]
        ev_tx = peer.evaluate(sc, k_tx)
        z_err = float(np.max(np.abs(ev_tx["states"] - np.c_[data["e_y"], data["e_psi"],
                                                            data["beta"]])))

        model = peer.Peer(sc, corners=a.corners)
        x0 = model.warm_start(peer.initial_guess(sc))
        t_ip = []
        for _ in range(a.repeats):
            k_peer = model.solve(x0)
            t_ip.append(model.stats["ipopt_wall_s"])
        st = model.stats
        t_ip = statistics.median(t_ip)
        ev_peer = peer.evaluate(sc, k_peer)
        jt, jp = ev_tx["cost"], ev_peer["cost"]
        rel = (jt - jp) / abs(jp)
        rows.append(f"| {name} {obj} | {t_tx:.3f} | {t_ip:.3f} | {t_ip / t_tx:.1f}x | "
                    f"{jt:.10g} | {jp:.10g} | {100 * rel:+.2e} % |")
        details.append(
            f"| {name} {obj} | {sc.n} | {rep['status']}{' verified' if rep['verified'] else ''},"
            f" {rep['sqp_iterations']} SQP it. | {st['status']}, {st['iterations']} it. | "
            f"{model.nw} / {model.ng} | {model.build_time_s:.1f} | {rep['cost']:.10g} | "
            f"{z_err:.1e} | {limit_violation(sc, k_tx):.1e} / {limit_violation(sc, k_peer):.1e}"
            f" | {rep.get('min_clearance_road', float('nan')):.2f} |")
        if not st["success"]:
            notes.append(f"IPOPT did not converge on {name} {obj}: {st['status']}")
        print(f"done {name} {obj}", file=sys.stderr, flush=True)

    print(f"Peer: CasADi {peer.ca.__version__} + IPOPT (MUMPS), tol 1e-8, "
          f"{'4 corners per body constrained' if a.corners else 'no body constraints'}; "
          f"times are medians of {a.repeats} runs; objectives are both evaluated by the "
          f"peer's own rollout and trailer projection.\n")
    print("| case | tractrix solve_time_s | IPOPT wall s | ratio IPOPT/tractrix | "
          "J tractrix (nonlinear) | J peer (nonlinear) | rel. diff (tractrix - peer) / peer |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print("\n| case | N | tractrix | IPOPT | peer vars / constraints | CasADi build s | "
          "tractrix own cost | state rollout error vs path.csv | limit violation tractrix / "
          "peer | tractrix min_clearance_road m |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(details))
    for n in notes:
        print(f"\n{n}")


if __name__ == "__main__":
    main()
