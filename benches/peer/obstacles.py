"""tractrix against the exact-geometry CasADi + IPOPT peer on scenarios with obstacles.

For each scenario and objective it runs `tractrix plan`, warm-starts the peer
(`peer.ExactPeer`: body rectangles against obstacle polygons by separating lines, body
outline points against the road edges) from tractrix's plan, writes the peer's optimum as a
path.csv, has ONE independent checker (`tractrix check SCENARIO PLAN --json`) measure both
plans, evaluates both objectives with the peer's own rollout and projection, and prints a
markdown table.

  python benches/peer/obstacles.py [--tractrix PATH] [--dir DIR] [--limit N]
                                   [--objectives j1,j3,j5] [--warm tractrix|init] [--keep DIR]
                                   [--obstacle-model dilated|exact] [--peer-from DIR]

Scenarios: the built-in `paper-obstacles` (from `tractrix scenarios export`; `--no-builtin`
skips it) and every `*.toml` in `--dir` (sorted by name, at most `--limit`), e.g. the output of
`cargo run --release --example obstacle_scenarios -- DIR COUNT`. The tractrix binary:
--tractrix PATH, else $TRACTRIX, else `cargo run --release --` in the repository root. `--peer-from DIR` takes the peer's plans
from an earlier run's `--keep DIR` instead of solving again (tractrix plans afresh), to
measure a change to tractrix against the same peer optima in seconds.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peer  # noqa: E402
from compare import REPO, limit_violation, run, tractrix_cmd  # noqa: E402


def check(cmd, scenario: Path, plan: Path) -> dict:
    """`tractrix check --json` of a plan; exit status 1 means "a check failed", and the JSON
    still says which."""
    r = subprocess.run(cmd + ["check", str(scenario), str(plan), "--json"], cwd=REPO,
                       capture_output=True, text=True)
    try:
        return json.loads(r.stdout)
    except json.JSONDecodeError:
        sys.exit(f"tractrix check {scenario} {plan} printed no JSON (exit {r.returncode}):\n"
                 f"{r.stdout}{r.stderr}")


def failures(rep: dict) -> str:
    """'ok', or the failing constraints with their count."""
    if rep.get("ok"):
        return "ok"
    kinds: dict[str, int] = {}
    for f in rep.get("failures", []):
        kinds[f["constraint"]] = kinds.get(f["constraint"], 0) + 1
    return "FAIL " + ", ".join(f"{k} x{v}" for k, v in sorted(kinds.items())) \
        if kinds else "FAIL"


def fmt(x: float, spec: str = ".3f") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, spec)


def run_case(cmd, toml: Path, obj: str, out: Path, a) -> tuple[str, str]:
    """One (scenario, objective): returns its main-table row and its detail row."""
    sc = peer.load_scenario(str(toml), obj)  # raises ValueError for what the peer can't model
    name = sc.name
    tx_dir = out / "tractrix"
    # Exit 1 is "no optimal plan" (the plan and report are still written): not an error here.
    subprocess.run(cmd + ["plan", str(toml), "--objective", obj, "--out", str(tx_dir),
                          "--obstacle-model", a.obstacle_model, "--quiet"],
                   cwd=REPO, capture_output=True, text=True)
    rep = json.loads((tx_dir / "report.json").read_text())
    tx_path = tx_dir / "path.csv"
    have_tx = tx_path.exists() and rep.get("n_samples") == sc.n + 1
    k_tx = peer.read_path_kappas(tx_path, sc.n) if have_tx else None

    if a.peer_from:
        kept = Path(a.peer_from) / "runs" / out.name / "peer-path.csv"
        k_peer = peer.read_path_kappas(kept, sc.n)
        pairs, st = "kept", {"status": f"kept from {kept.parent}", "iterations": "-"}
        info = dict(rounds="-", ipopt_wall_s=math.nan, build_time_s=math.nan,
                    min_distance_left_out=math.nan)
    else:
        warm = k_tx if (a.warm == "tractrix" and have_tx) else peer.initial_guess(sc)
        k_peer, model, info = peer.solve_exact(sc, warm, a.screen, a.between,
                                               log=lambda m: print(m, file=sys.stderr))
        pairs, st = len(model.pairs), model.stats
    peer_path = out / "peer-path.csv"
    peer.write_path_csv(sc, k_peer, peer_path)

    ch_peer = check(cmd, toml, peer_path)
    ch_tx = check(cmd, toml, tx_path) if have_tx else {}
    ev_peer = peer.evaluate(sc, k_peer)
    jp = ev_peer["cost"]
    if have_tx:
        ev_tx = peer.evaluate(sc, k_tx)
        jt = ev_tx["cost"]
        data = np.genfromtxt(tx_path, delimiter=",", names=True)
        z_err = float(np.max(np.abs(ev_tx["states"] - np.c_[data["e_y"], data["e_psi"],
                                                            data["beta"]])))
        rel = (jt - jp) / abs(jp)
    else:
        jt = z_err = rel = math.nan
    row = (f"| {name} | {obj} | {fmt(jt, '.10g')} | {fmt(jp, '.10g')} | "
           f"{fmt(100 * rel, '+.3f')} % | "
           f"{fmt(ch_tx.get('min_clearance_obstacle', math.nan), '.4f')} | "
           f"{fmt(ch_peer.get('min_clearance_obstacle', math.nan), '.4f')} | "
           f"{failures(ch_tx) if have_tx else 'no plan'} / {failures(ch_peer)} | "
           f"{fmt(rep.get('solve_time_s', math.nan))} | {fmt(info['ipopt_wall_s'])} |")
    detail = (f"| {name} | {obj} | {sc.n} | {len(sc.obstacles)} | "
              f"{rep.get('status')}{' verified' if rep.get('verified') else ''}, "
              f"{rep.get('sqp_iterations')} SQP it. | "
              f"{st['status']}, {st['iterations']} it., {info['rounds']} round(s) | "
              f"{pairs} | {fmt(info['min_distance_left_out'], '.2f')} | "
              f"{fmt(ch_tx.get('min_clearance_road', math.nan), '.4f')} / "
              f"{fmt(ch_peer.get('min_clearance_road', math.nan), '.4f')} | "
              f"{fmt(rep.get('cost', math.nan), '.10g')} | {fmt(z_err, '.1e')} | "
              f"{fmt(limit_violation(sc, k_tx) if have_tx else math.nan, '.1e')} / "
              f"{fmt(limit_violation(sc, k_peer), '.1e')} | {fmt(info['build_time_s'], '.1f')} |")
    return row, detail


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tractrix", help="tractrix binary (default: $TRACTRIX or cargo run)")
    ap.add_argument("--dir", help="also every *.toml in DIR (generated obstacle scenarios)")
    ap.add_argument("--limit", type=int, help="at most this many scenarios from --dir")
    ap.add_argument("--no-builtin", action="store_true", help="skip paper-obstacles")
    ap.add_argument("--objectives", default="j1,j3,j5",
                    help="comma-separated objectives run on every scenario (default j1,j3,j5)")
    ap.add_argument("--warm", choices=["tractrix", "init"], default="tractrix",
                    help="peer's start: tractrix's plan (default) or tractrix's first iterate")
    ap.add_argument("--screen", type=float, default=5.0,
                    help="body/obstacle pairs farther apart than this (bounding boxes, m) at "
                         "the warm start get no rows (default 5)")
    ap.add_argument("--between", type=int, default=3,
                    help="peer's obstacle rows also at this many poses between two samples "
                         "(default 3)")
    ap.add_argument("--expand", action="store_true",
                    help="expand the peer's NLP to CasADi SX: IPOPT runs ~2.5x faster, the "
                         "build takes ~10x longer")
    ap.add_argument("--max-time", type=float, default=600.0,
                    help="IPOPT's wall-time limit per solve, s (default 600)")
    ap.add_argument("--keep", metavar="DIR", help="keep scenarios and plans in DIR")
    ap.add_argument("--obstacle-model", choices=["dilated", "exact"], default="dilated",
                    help="tractrix's obstacle model (`tractrix plan --obstacle-model`; "
                         "default dilated, tractrix's default)")
    ap.add_argument("--peer-from", metavar="DIR",
                    help="the peer's plans from an earlier run's --keep DIR (no IPOPT solve)")
    a = ap.parse_args()
    peer.EXPAND = a.expand
    peer.MAX_WALL_TIME = a.max_time
    cmd = tractrix_cmd(a.tractrix)
    objectives = [o.strip() for o in a.objectives.split(",") if o.strip()]
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="tractrix-obstacles-"))
    work.mkdir(parents=True, exist_ok=True)
    tomls = []
    if not a.no_builtin:
        run(cmd + ["scenarios", "export", str(work / "scenarios")])
        tomls.append((work / "scenarios" / "paper-obstacles.toml").resolve())
    if a.dir:
        tomls += sorted(Path(a.dir).resolve().glob("*.toml"))[: a.limit]

    rows, details, notes = [], [], []
    t0 = time.perf_counter()
    for toml in tomls:
        for obj in objectives:
            out = work / "runs" / f"{toml.stem}-{obj}"
            out.mkdir(parents=True, exist_ok=True)
            print(f"{toml.stem} {obj} ...", file=sys.stderr, flush=True)
            try:
                row, detail = run_case(cmd, toml, obj, out, a)
            except ValueError as e:  # outside the peer's model (widths, units, non-convex)
                notes.append(f"skipped {toml.name} {obj}: {e}")
                print(f"  skipped: {e}", file=sys.stderr)
                continue
            rows.append(row)
            details.append(detail)

    print(f"Peer: CasADi {peer.ca.__version__} + IPOPT (MUMPS), tol 1e-8, exact geometry "
          f"(separating line per body/obstacle pair at every sample and {a.between} poses "
          f"between samples; outline points against the road edges), warm start: {a.warm}. "
          f"J = both plans evaluated by the peer's own rollout; clearances and checks by "
          f"`tractrix check --json` on both path.csv files; tractrix's obstacle model: "
          f"{a.obstacle_model}. Work dir: {work}; "
          f"{time.perf_counter() - t0:.0f} s in all.\n")
    print("| scenario | objective | J tractrix | J peer | (J_tractrix - J_peer) / J_peer | "
          "obstacle clearance tractrix m | obstacle clearance peer m | check tractrix / peer |"
          " tractrix solve_time_s | IPOPT wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print("\n| scenario | objective | N | obstacles | tractrix | IPOPT | pairs | closest pair "
          "left out m | road clearance tractrix / peer m | tractrix own cost | state rollout "
          "error vs path.csv | limit violation tractrix / peer | peer build s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(details))
    for n in notes:
        print(f"\n{n}")


if __name__ == "__main__":
    main()
