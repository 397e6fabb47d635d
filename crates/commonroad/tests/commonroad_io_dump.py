"""Dumps what commonroad-io reads from a CommonRoad file as JSON (for tests/commonroad_io.rs):
lanelets (centre, left and right vertices), static obstacles (occupancy at time 0: its kind,
vertices and, where it has them, centre, length, width, orientation, radius) and the
planning problems' initial states."""

import json
import sys

import numpy as np
from commonroad.common.file_reader import CommonRoadFileReader


def plain(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if hasattr(v, "x") and hasattr(v, "y"):  # a point object
        return [plain(v.x), plain(v.y)]
    return v


def shapes(occ):
    """One entry per shape (a shape group gives several)."""
    members = getattr(occ, "shapes", None)
    if members is not None:
        return [s for m in members for s in shapes(m)]
    out = {"kind": type(occ).__name__}
    if hasattr(occ, "vertices"):
        out["vertices"] = plain(np.asarray(occ.vertices))
    for attr in ("center", "length", "width", "orientation", "radius"):
        if hasattr(occ, attr):
            out[attr] = plain(getattr(occ, attr))
    return [out]


scenario, problems = CommonRoadFileReader(sys.argv[1]).open()
json.dump(
    {
        "lanelets": [
            {
                "id": l.lanelet_id,
                "centre": plain(l.center_vertices),
                "left": plain(l.left_vertices),
                "right": plain(l.right_vertices),
            }
            for l in scenario.lanelet_network.lanelets
        ],
        "static_obstacles": [
            {"id": o.obstacle_id, "shapes": shapes(o.occupancy_at_time(0))}
            for o in scenario.static_obstacles
        ],
        "dynamic_obstacles": [o.obstacle_id for o in scenario.dynamic_obstacles],
        "planning_problems": [
            {
                "id": p.planning_problem_id,
                "position": plain(p.initial_state.position),
                "orientation": plain(p.initial_state.orientation),
            }
            for p in problems.planning_problem_dict.values()
        ],
    },
    sys.stdout,
)
