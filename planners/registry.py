"""Planners by name, with what each optimises and whether it is repeatable.

Objective per planner (see planners.objective for J):
- `rrtconnect`: none during search (feasibility, stops at the first path); J via post-hoc shortcutting
  (planners.shortcut), best of RRTCONNECT_BEST_OF restarts with seeds derived from plan()'s seed.
- `rrtstar`, `informed_rrtstar`, `bitstar`: J during search (Python CostmapObjective), anytime: they
  use their whole search budget, then J-aware shortcutting.
- `prmstar`: C++ path length during search (PRM* deadlocks on the GIL with any Python objective),
  then J-aware shortcutting, so cost enters only post hoc. Refuses `dubins` (asymmetric: a roadmap
  edge checked one way is not the curve driven the other way).
- In curved spaces (reeds_shepp, dubins) every planner searches on OMPL's C++ curve length and J
  enters only through the shortcutting (a Python curve-cost objective was too slow for RRT* and
  crashed BIT* in OMPL 2.0.1).

Load-independent search: rrtconnect (the default) searches each restart until its first exact
solution or `iterations` turns of the planner's loop (evaluations of OMPL's termination condition),
and always runs all `best_of` restarts, so with a fixed seed its path does not depend on how fast the
machine is; plan()'s wall-clock limit is then only a watchdog that fails the call with status
"budget_exceeded". The anytime planners spend a wall-clock budget by default (what they return
depends on the load; 250 RRT* turns did not solve the 6 x 6 m test maze, while one turn on a 24 m
map cost ~20 ms of Python rewiring at load 5: no fixed count suits every map); plan(iterations=N) makes
rrtstar, informed_rrtstar and bitstar repeatable too. prmstar grows its roadmap in a second thread
and deadlocks on the GIL with a Python termination condition (OMPL 2.0.1): wall time only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planners.errors import PlannerInputError

OBJECTIVE_COSTMAP = "costmap"  # J = length + weighted integrated cost, during search
OBJECTIVE_PATH_LENGTH = "path_length"  # OMPL's C++ path length during search
OBJECTIVE_NONE = "none"  # feasibility only


RRTCONNECT_BEST_OF = 3  # 20x20 m box map: worst length/A* 1.31 -> 1.13 at K = 3; K = 4-6 gained < 1 %
# rrtconnect: a reachable goal took 32-232 iterations on a 6 x 6 m maze and a 64 x 64 m map; a
# restart that uses all 5,000 finds nothing (0.34 s on the 64 m map) and ends the search.
RRTCONNECT_ITERATIONS = 5000


@dataclass(frozen=True)
class PlannerSpec:
    name: str
    factory: Callable[[object], object]  # si -> ob.Planner
    objective: str
    anytime: bool  # keeps improving until its search budget (time, or iterations if given) is spent
    deterministic: bool  # same seed and inputs -> same path, whatever the load (with the default bounds)
    description: str
    needs_symmetric_space: bool = False  # undirected roadmap: edges are traversed both ways
    best_of: int = 1  # independent restarts (seeds derived from plan()'s seed); the lowest-J path is kept
    iterations: int | None = None  # search turns per restart; None: plan()'s time budget bounds the search
    counts_iterations: bool = True  # may be bounded by iterations (False: prmstar, see above)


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
                    "bidirectional RRT, first solution, then cost-aware shortcutting (fast)", best_of=RRTCONNECT_BEST_OF,
                    iterations=RRTCONNECT_ITERATIONS),
        PlannerSpec("rrtstar", _rrtstar, OBJECTIVE_COSTMAP, True, False, "asymptotically optimal RRT*"),
        PlannerSpec("informed_rrtstar", _informed_rrtstar, OBJECTIVE_COSTMAP, True, False,
                    "RRT* sampling the informed set once a solution exists"),
        PlannerSpec("bitstar", _bitstar, OBJECTIVE_COSTMAP, True, False, "batch informed trees"),
        PlannerSpec("prmstar", _prmstar, OBJECTIVE_PATH_LENGTH, True, False,
                    "PRM* roadmap (path length during search; cost only post hoc)", needs_symmetric_space=True,
                    counts_iterations=False),
    )
}

DEFAULT_PLANNER = "rrtconnect"


def get_planner_spec(name: str) -> PlannerSpec:
    try:
        return PLANNERS[name]
    except KeyError:
        raise PlannerInputError(f"unknown planner {name!r}; valid: {', '.join(PLANNERS)}") from None
