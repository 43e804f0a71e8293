"""Planners by name, with what each optimises and whether it is repeatable.

Objective per planner (see planners.objective for J):
- `rrtconnect`: none during search (feasibility, stops at the first path); J via post-hoc shortcutting
  (planners.shortcut), best of RRTCONNECT_BEST_OF restarts with seeds derived from plan()'s seed.
- `rrtstar`, `informed_rrtstar`, `bitstar`: J during search (Python CostmapObjective), anytime: they
  use the whole time budget, then J-aware shortcutting.
- `prmstar`: C++ path length during search (PRM* deadlocks on the GIL with any Python objective),
  then J-aware shortcutting, so cost enters only post hoc. Refuses `dubins` (asymmetric: a roadmap
  edge checked one way is not the curve driven the other way).
- In curved spaces (reeds_shepp, dubins) every planner searches on OMPL's C++ curve length and J
  enters only through the shortcutting (a Python curve-cost objective was too slow for RRT* and
  crashed BIT* in OMPL 2.0.1).

Determinism with a fixed seed: `rrtconnect` (each restart stops at its first solution, so the number
of samples does not depend on the clock; only a restart cut off by the time budget would). The anytime planners refine until the time budget ends, so their
result depends on how many iterations fit; `prmstar` also grows its roadmap in a second thread.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planners.errors import PlannerInputError

OBJECTIVE_COSTMAP = "costmap"  # J = length + weighted integrated cost, during search
OBJECTIVE_PATH_LENGTH = "path_length"  # OMPL's C++ path length during search
OBJECTIVE_NONE = "none"  # feasibility only


RRTCONNECT_BEST_OF = 3  # 20x20 m box map: worst length/A* 1.31 -> 1.13 at K = 3; K = 4-6 gained < 1 %


@dataclass(frozen=True)
class PlannerSpec:
    name: str
    factory: Callable[[object], object]  # si -> ob.Planner
    objective: str
    anytime: bool  # keeps improving until the time budget ends
    deterministic: bool  # same seed and inputs -> same path
    description: str
    needs_symmetric_space: bool = False  # undirected roadmap: edges are traversed both ways
    best_of: int = 1  # independent restarts (seeds derived from plan()'s seed); the lowest-J path is kept


def _rrtconnect(si):
    import ompl.geometric as og
    return og.RRTConnect(si)


def _rrtstar(si):
    import ompl.geometric as og
    return og.RRTstar(si)


def _informed_rrtstar(si):
    import ompl.geometric as og
    return og.InformedRRTstar(si)


def _bitstar(si):
    import ompl.geometric as og
    return og.BITstar(si)


def _prmstar(si):
    import ompl.geometric as og
    return og.PRMstar(si)


PLANNERS: dict[str, PlannerSpec] = {
    p.name: p for p in (
        PlannerSpec("rrtconnect", _rrtconnect, OBJECTIVE_NONE, False, True,
                    "bidirectional RRT, first solution, then cost-aware shortcutting (fast)", best_of=RRTCONNECT_BEST_OF),
        PlannerSpec("rrtstar", _rrtstar, OBJECTIVE_COSTMAP, True, False, "asymptotically optimal RRT*"),
        PlannerSpec("informed_rrtstar", _informed_rrtstar, OBJECTIVE_COSTMAP, True, False,
                    "RRT* sampling the informed set once a solution exists"),
        PlannerSpec("bitstar", _bitstar, OBJECTIVE_COSTMAP, True, False, "batch informed trees"),
        PlannerSpec("prmstar", _prmstar, OBJECTIVE_PATH_LENGTH, True, False,
                    "PRM* roadmap (path length during search; cost only post hoc)", needs_symmetric_space=True),
    )
}

DEFAULT_PLANNER = "rrtconnect"


def get_planner_spec(name: str) -> PlannerSpec:
    try:
        return PLANNERS[name]
    except KeyError:
        raise PlannerInputError(f"unknown planner {name!r}; valid: {', '.join(PLANNERS)}") from None
