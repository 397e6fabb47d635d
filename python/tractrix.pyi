"""Optimisation-based on-road path planning for articulated vehicles (tractor-trailer).

The conventions, the scenario schema and the output formats are those of tractrix's
DESIGN.md; every function goes through the same library code as the ``tractrix`` command.
"""

import os
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

Scenario = Union[str, "os.PathLike[str]", Dict[str, Any]]
"""A TOML file path, TOML text, or a dict of the scenario schema."""

class Plan:
    """The result of :func:`plan`."""

    @property
    def name(self) -> str:
        """Scenario name."""
    @property
    def status(self) -> str:
        """``"optimal"``, ``"infeasible"``, ``"max_iterations"``, ... (report.json ``status``)."""
    @property
    def verified(self) -> bool:
        """True only when every constraint was re-checked on the returned plan and holds."""
    @property
    def report(self) -> Dict[str, Any]:
        """The report.json content (``output::Report``; ``tractrix plan`` adds only
        ``plan_file``, the name of the file it wrote the plan to)."""
    @property
    def path(self) -> Dict[str, npt.NDArray[np.float64]]:
        """The plan, one array per path.csv column (``s, x, y, heading, kappa, e_y, e_psi,
        beta, trailer_x, trailer_y, trailer_heading, trailer_e_y``)."""
    @property
    def path_csv(self) -> str:
        """The plan as path.csv text, exactly as ``tractrix plan`` writes it."""

def plan(
    scenario: Scenario,
    objective: Optional[str] = None,
    k: Optional[float] = None,
    ds: Optional[float] = None,
) -> Plan:
    """Plans a scenario.

    ``objective`` (a name or alias ``j1`` .. ``j5``), ``k`` and ``ds`` override the
    scenario's ``[planner]`` values. Raises ``ValueError`` on bad input, with the message
    ``tractrix plan`` prints.
    """

def check(scenario: Scenario, path_csv: Union[str, "os.PathLike[str]", Plan]) -> Dict[str, Any]:
    """Checks a plan (a path.csv path, its text, or a :class:`Plan`) independently against
    a scenario, as ``tractrix check``: ``ok``, ``max_position_error``, ``max_heading_error``,
    ``min_clearance``, ``instants``, ``failures`` and ``summary``. Raises ``ValueError``
    when the scenario or the file cannot be read."""

def presets() -> List[str]:
    """The vehicle presets (names for ``[vehicle] preset``)."""

def builtins() -> List[str]:
    """The built-in scenarios (names for :func:`builtin`)."""

def builtin(name: str) -> str:
    """The TOML text of a built-in scenario (as ``tractrix scenarios export``)."""
