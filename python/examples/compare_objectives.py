"""The paper's Table 3 from Python: the five objectives on the 24 m vehicle's U-turn.

    pip install ./python pandas matplotlib
    python python/examples/compare_objectives.py [--out DIR]

Plans the built-in ``paper-uturn`` (Oliveira et al., IFAC 2020: the Scania combination
through a 180-degree turn of radius 15.4 m, ds = 0.1 m) with each objective j1 .. j5,
prints the paper's Table 3 beside tractrix's numbers as a pandas table, and draws the
axle paths and lateral offsets of every objective with matplotlib (DIR/objectives.png).
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import tractrix  # noqa: E402

# %% The paper's Table 3 as printed (max right printed -4.82 for j3 and j4: a magnitude).
PAPER = pd.DataFrame(
    {
        "objective": ["j1", "j2", "j3", "j4", "j5"],
        "paper max left (m)": [8.34, 1.79, 4.79, 4.25, 4.70],
        "paper max right (m)": [2.06, 7.83, 4.82, 4.82, 4.78],
        "paper a_L - a_R (m^2)": [312.0, -302.0, -5.0, -406.0, 4.0],
        "paper CPU time (s)": [7.92, 17.93, 22.03, 13.53, 770.71],
    }
).set_index("objective")

# %% Plan each objective on the same scenario.
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/python", help="directory for the figure")
args = parser.parse_args()
scenario = tractrix.builtin("paper-uturn")
plans = {j: tractrix.plan(scenario, objective=j) for j in PAPER.index}

rows = []
for j, p in plans.items():
    r = p.report
    rows.append(
        {
            "objective": j,
            "name": r["objective"],
            "status": p.status + (", verified" if p.verified else ", NOT verified"),
            "max left (m)": r["max_left"],
            "max right (m)": r["max_right"],
            "a_L - a_R (m^2)": r["area_left_minus_right"],
            "SQP iterations": r["sqp_iterations"],
            "solve time (s)": r["solve_time_s"],
        }
    )
table = pd.DataFrame(rows).set_index("objective").join(PAPER)
pd.set_option("display.width", 200)
print(table.round(2).to_string())

# %% Figure: axle paths on the map, lateral offsets along the road.
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig, (ax_map, ax_e) = plt.subplots(1, 2, figsize=(14, 6))
for j, p in plans.items():
    path = p.path
    line = ax_map.plot(path["x"], path["y"], lw=1.2, label=f"{j} tractor axle")[0]
    ax_map.plot(path["trailer_x"], path["trailer_y"], lw=1.0, ls="--", color=line.get_color(),
                label=f"{j} trailer axle")
    ax_e.plot(path["s"], path["e_y"], color=line.get_color(), lw=1.2, label=f"{j} e_y")
    ax_e.plot(path["s"], path["trailer_e_y"], color=line.get_color(), lw=1.0, ls="--",
              label=f"{j} trailer e_y")
ax_map.set_aspect("equal")
ax_map.set_xlabel("x (m)")
ax_map.set_ylabel("y (m)")
ax_map.set_title("axle paths")
ax_map.legend(fontsize=7, ncol=2)
ax_e.axhline(0.0, color="grey", lw=0.8)
ax_e.set_xlabel("s (m)")
ax_e.set_ylabel("lateral offset (m, left positive)")
ax_e.set_title("tractor (solid) and trailer (dashed) offsets")
ax_e.legend(fontsize=7, ncol=2)
fig.tight_layout()
fig.savefig(out / "objectives.png", dpi=120)
print(f"wrote {out / 'objectives.png'}")

# Maximum offsets of both axles, a quick cross-check of the report against the arrays.
for j, p in plans.items():
    axle = max(np.abs(p.path["e_y"]).max(), np.abs(p.path["trailer_e_y"]).max())
    assert axle <= max(p.report["max_left"], p.report["max_right"]) + 1e-9, j
