"""plan(): one OMPL planning call over a GridCostmap, returning plain floats.

Order of work, and why:
1. Validate inputs and check start and goal cells in Python *before* OMPL (OMPL segfaults when set
   up without a goal; an occupied goal is reported, never moved).
2. Build every OMPL object inside `_solve` so none outlives the call (nanobind reports instances
   alive at interpreter exit as leaks); results leave as numpy floats.
3. Seed OMPL's RNG (`ompl.util.RNG.setSeed(seed + 1)`, OMPL rejects 0) right before the objects
   are made: each OMPL RNG draws its seed from that generator on construction, so a fixed seed gives
   a fixed sample sequence. OMPL's log is silenced during the call (it would print "random
   generation already started" on every reseed, and planner chatter).
4. Search with a fixed amount of work: each restart ends after `iterations` turns of the planner's
   loop (rrtconnect: or at its first exact solution), never because time ran out, so the same
   problem and seed give the same path on an idle and on a loaded machine. Only an exact solution
   counts. The wall clock is a watchdog: search time beyond `time_budget_s` (summed over restarts)
   fails the call with status "budget_exceeded" instead of returning whatever path fitted. (The
   anytime planners spend `time_budget_s` unless given iterations; see planners.registry.)
5. Shortcut, outside any budget. se2: our deterministic J-respecting string pulling
   (planners.shortcut; OMPL's partialShortcutPath tried only a handful of random, short-range
   shortcuts on RRTConnect's 3-5 state paths and left a 38.9 m detour to a goal 2.9 m away in plain
   sight), then vertex relaxation into cheaper cells. Curved spaces: `PathSimplifier(si, goal,
   CostmapObjective).partialShortcutPath`, which respects the objective (`simplifySolution()`
   would ignore it).
6. Planners with `best_of` > 1 (rrtconnect) always run all their restarts, with seeds derived from
   `seed`, and keep the path of lowest J after PRESELECT_ROUNDS pulling rounds: the restarts find
   other homotopy classes (around an obstacle on the other side), which no shortcutting can. A
   restart that spends all its iterations without a solution ends the search (the goal is almost
   surely cut off; the others would spend as long to find nothing).
7. Densify to about one cell spacing and re-validate the dense path cell by cell.
"""

from __future__ import annotations

import math
import time

import numpy as np

from planners.costmap import GridCostmap
from planners.errors import PlannerInputError
from planners.registry import (DEFAULT_PLANNER, OBJECTIVE_COSTMAP, OBJECTIVE_PATH_LENGTH, PlannerSpec,
                               get_planner_spec)
from planners.result import (BUDGET_EXCEEDED, INVALID_GOAL, INVALID_PATH, INVALID_START, NO_SOLUTION, SOLVED,
                              PlanResult)
from planners.shortcut import relax_vertices, shortcut_path
from planners.spaces import SpaceSpec, get_space_spec, make_space
from planners.traversal import polyline_cost, polyline_is_free, segment_is_free

DEFAULT_GOAL_TOLERANCE = 0.05  # state-space distance (metres; se2 adds 0.5 * |yaw error|)
FREE_YAW_HEADINGS = 8  # curved spaces, goal yaw None: goal states at this many headings
SHORTCUT_ROUNDS = 6  # curved spaces: partialShortcutPath rounds (stops early once a round changes nothing)
PRESELECT_ROUNDS = 2  # se2 restarts: string-pull rounds before comparing J (the winner gets the full pass)
DEFAULT_WATCHDOG_S = 5.0  # search bounded by iterations: seconds before "budget_exceeded" (idle: ~20 ms)
DEFAULT_SEARCH_S = 0.5  # search bounded by time (anytime planners without iterations): its length


def plan(costmap: GridCostmap, start: tuple[float, float, float], goal: tuple[float, float, float | None],
         planner: str = DEFAULT_PLANNER, space: str = "se2", time_budget_s: float | None = None,
         seed: int = 0, goal_tolerance: float = DEFAULT_GOAL_TOLERANCE, cost_weight: float = 1.0,
         turning_radius_m: float = 0.5, simplify: bool = True, iterations: int | None = None) -> PlanResult:
    """Plan from start (x, y, yaw) to goal (x, y, yaw or None = any heading) over `costmap`.

    `iterations` (default: the planner's own; rrtconnect's) bounds each restart's search, and then
    `time_budget_s` (default DEFAULT_WATCHDOG_S) is only the wall-clock watchdog over the whole
    search; without iterations (the anytime planners' default) time_budget_s (default
    DEFAULT_SEARCH_S) is the search's length. Returns a PlanResult;
    success is False (with status and reason) for an invalid start or goal, no exact solution
    (status "no_solution"), the watchdog firing ("budget_exceeded"), or a final path that fails
    dense re-validation. Raises PlannerInputError for malformed arguments (unknown planner/space,
    non-finite numbers).
    """
    t0 = time.perf_counter()
    spec = get_planner_spec(planner)
    space_spec = get_space_spec(space)
    if spec.needs_symmetric_space and not space_spec.symmetric:
        raise PlannerInputError(f"{spec.name} builds an undirected roadmap and needs a symmetric space; "
                                f"{space_spec.name} is not (use rrtconnect, rrtstar, informed_rrtstar or bitstar)")
    sx, sy, syaw = _pose(start, "start", yaw_optional=False)
    gx, gy, gyaw = _pose(goal, "goal", yaw_optional=True)
    if iterations is None:
        iterations = spec.iterations
    elif not spec.counts_iterations:
        raise PlannerInputError(f"{spec.name} can only be bounded by wall time (time_budget_s), not by iterations")
    elif not isinstance(iterations, int) or isinstance(iterations, bool) or iterations < 1:
        raise PlannerInputError(f"iterations must be a positive integer, got {iterations!r}")
    if time_budget_s is None:
        time_budget_s = DEFAULT_SEARCH_S if iterations is None else DEFAULT_WATCHDOG_S
    for name, value, ok in (("time_budget_s", time_budget_s, time_budget_s > 0),
                            ("goal_tolerance", goal_tolerance, goal_tolerance > 0),
                            ("cost_weight", cost_weight, cost_weight >= 0)):
        if not (math.isfinite(value) and ok):
            raise PlannerInputError(f"{name} must be a finite positive number, got {value}")
    if not isinstance(seed, int) or not 0 <= seed < 2**32 - 1:
        raise PlannerInputError(f"seed must be an integer in [0, 2**32 - 2], got {seed!r}")

    def ms() -> float:
        return (time.perf_counter() - t0) * 1e3

    if not costmap.is_free(sx, sy):
        return PlanResult.failure(INVALID_START, f"start ({sx:.2f}, {sy:.2f}) is in {costmap.describe_cell(sx, sy)}",
                                  ms(), planner)
    if not costmap.is_free(gx, gy):
        return PlanResult.failure(INVALID_GOAL, f"goal ({gx:.2f}, {gy:.2f}) is in {costmap.describe_cell(gx, gy)}",
                                  ms(), planner)

    import ompl.util as ou

    log_level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        xyyaw, ompl_status, failure = _solve(costmap, (sx, sy, syaw), (gx, gy, gyaw), spec, space_spec,
                                             time_budget_s, iterations, seed, goal_tolerance, cost_weight,
                                             turning_radius_m, simplify)
    finally:
        ou.setLogLevel(log_level)
    if xyyaw is None:
        return PlanResult.failure(failure[0], failure[1], ms(), planner)
    xy = xyyaw[:, :2]
    if not polyline_is_free(costmap, xy):
        return PlanResult.failure(INVALID_PATH, "the densified path enters a blocked cell", ms(), planner)
    length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    cost = polyline_cost(costmap, xy, cost_weight)
    return PlanResult(True, xyyaw, length, cost, ms(), SOLVED, ompl_status, planner)


def search_objective_name(spec: PlannerSpec, space_spec: SpaceSpec) -> str:
    """What the planner optimises during search. Curved spaces use OMPL's C++ curve length: the
    Python curve-cost objective made RRT* find no path in 0.5 s and BIT* segfault (OMPL 2.0.1)."""
    if spec.objective == OBJECTIVE_COSTMAP and space_spec.curved:
        return OBJECTIVE_PATH_LENGTH
    return spec.objective


def _pose(p, what: str, yaw_optional: bool) -> tuple[float, float, float | None]:
    if len(p) == 2 and yaw_optional:
        p = (p[0], p[1], None)
    if len(p) != 3:
        raise PlannerInputError(f"{what} must be (x, y, yaw), got {p!r}")
    x, y, yaw = float(p[0]), float(p[1]), None if p[2] is None else float(p[2])
    if not (math.isfinite(x) and math.isfinite(y)) or (yaw is None and not yaw_optional) or (
            yaw is not None and not math.isfinite(yaw)):
        raise PlannerInputError(f"{what} must be finite (x, y, yaw), got {p!r}")
    return x, y, yaw


def _solve(costmap, start, goal, spec, space_spec, time_budget_s, iterations, seed, goal_tolerance, cost_weight,
           turning_radius_m, simplify) -> tuple[np.ndarray | None, str, tuple[str, str] | None]:
    """All OMPL objects live and die here. Returns (path_xyyaw [N, 3] or None, OMPL status text,
    None or the failure's (status, reason))."""
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.util as ou

    from planners.objective import CostmapObjective
    from planners.validity import install_validity

    ou.RNG.setSeed(attempt_seed(seed, 0))
    curved = space_spec.curved
    space = make_space(space_spec.name, costmap, turning_radius_m)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    install_validity(si, costmap, curved)

    (sx, sy, syaw), (gx, gy, gyaw) = start, goal
    start_state = space.allocState()
    start_state.setXY(sx, sy)
    start_state.setYaw(syaw)
    # A free goal heading becomes several goal states in curved spaces, except for prmstar, which
    # hangs (GIL deadlock) on a multi-state goal: it gets the start->goal bearing. In se2 any
    # nominal yaw will do: the base turns in place at the goal.
    if gyaw is not None or not curved or spec.needs_symmetric_space:
        goal_state = space.allocState()
        goal_state.setXY(gx, gy)
        goal_state.setYaw(gyaw if gyaw is not None else math.atan2(gy - sy, gx - sx))
        ss.setStartAndGoalStates(start_state, goal_state, goal_tolerance)
    else:
        ss.setStartState(start_state)
        goals = ob.GoalStates(si)
        for k in range(FREE_YAW_HEADINGS):
            g = space.allocState()
            g.setXY(gx, gy)
            g.setYaw(-math.pi + 2 * math.pi * k / FREE_YAW_HEADINGS)
            goals.addState(g)
        goals.setThreshold(goal_tolerance)
        ss.setGoal(goals)

    objective = CostmapObjective(si, costmap, cost_weight, space if curved else None)
    search_objective = search_objective_name(spec, space_spec)
    if search_objective == OBJECTIVE_COSTMAP:
        ss.setOptimizationObjective(objective)
    elif search_objective == OBJECTIVE_PATH_LENGTH:
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    best, best_cost, status_text = None, math.inf, ""
    searched_s = 0.0
    for k in range(spec.best_of):
        if k > 0:
            ss.clear()  # drops the previous planner's data and the problem's stored solutions
            ou.RNG.setSeed(attempt_seed(seed, k))
        ss.setPlanner(spec.factory(si))
        t_search = time.perf_counter()
        if iterations is None:
            status = ss.solve(time_budget_s)
            watch = None
        else:
            watch = _SearchLimit(iterations, time_budget_s - searched_s)
            ptc = ob.PlannerTerminationCondition(watch)
            status = ss.solve(ptc)
            del ptc
        searched_s += time.perf_counter() - t_search
        if watch is not None and watch.watchdog_fired:
            return None, str(status), (BUDGET_EXCEEDED, (
                f"planning budget exceeded: the search ran past the {time_budget_s:g} s watchdog "
                f"(restart {k + 1} of {spec.best_of}, after {watch.count} of {iterations} iterations)"))
        if k == 0:
            status_text = str(status)
        if not ss.haveExactSolutionPath():
            if iterations is not None and best is None:
                break  # every iteration spent without a path: the goal is cut off, more restarts find nothing
            continue
        path = ss.getSolutionPath()
        if simplify and curved:  # curved motions are not straight chords: OMPL's J-aware shortcutting
            simplifier = og.PathSimplifier(si, ss.getGoal(), objective)
            for _ in range(SHORTCUT_ROUNDS):
                if not simplifier.partialShortcutPath(path):
                    break
        states = [path.getState(i) for i in range(path.getStateCount())]
        if curved:
            xyyaw = _densify_curve(space, states, costmap.resolution)
            candidate_cost = polyline_cost(costmap, xyyaw[:, :2], cost_weight)
        else:
            xy = np.array([(s.getX(), s.getY()) for s in states], dtype=np.float64)
            if math.hypot(xy[-1, 0] - gx, xy[-1, 1] - gy) > 1e-9 and segment_is_free(costmap, tuple(xy[-1]), (gx, gy)):
                xy = np.vstack([xy, [gx, gy]])  # end exactly on the requested goal (within tolerance already)
            if simplify:
                xy = shortcut_path(costmap, xy, cost_weight, max_rounds=PRESELECT_ROUNDS)
            candidate_cost = polyline_cost(costmap, xy, cost_weight)
            xyyaw = xy
        if candidate_cost < best_cost:
            best, best_cost, status_text = xyyaw, candidate_cost, str(status)
    if best is None:
        bound = f"{time_budget_s:g} s" if iterations is None else f"{iterations} iterations"
        return None, status_text, (NO_SOLUTION, f"no exact solution within {bound} ({status_text})")
    if curved:
        return best, status_text, None
    if simplify:
        best = shortcut_path(costmap, best, cost_weight, first_round=PRESELECT_ROUNDS)
        best = relax_vertices(costmap, best, cost_weight)
    return _densify_se2(best, costmap.resolution, syaw, gyaw), status_text, None


class _SearchLimit:
    """OMPL's termination condition for one restart, as a callable: true after `iterations`
    evaluations (the planner evaluates it once per loop turn, so the count is fixed by the seed, not
    the clock), or once `watchdog_s` of wall time has passed (then `watchdog_fired` is set)."""

    def __init__(self, iterations: int, watchdog_s: float) -> None:
        self.iterations = iterations
        self.deadline = time.perf_counter() + watchdog_s
        self.count = 0
        self.watchdog_fired = watchdog_s <= 0

    def __call__(self) -> bool:
        self.count += 1
        if self.count > self.iterations:
            return True
        if self.watchdog_fired or time.perf_counter() > self.deadline:
            self.watchdog_fired = True
            return True
        return False


def attempt_seed(seed: int, k: int) -> int:
    """OMPL seed (>= 1) of restart k for a plan() seed; k = 0 gives seed + 1 (one attempt = as before)."""
    return 1 + (seed + k * 1_000_003) % (2**32 - 1)


def _densify_curve(space, states: list, step_m: float) -> np.ndarray:
    """Curve waypoints -> path_xyyaw [N, 3] sampled along each curve piece at <= step_m arc length."""
    tmp = space.allocState()
    rows = [(states[0].getX(), states[0].getY(), states[0].getYaw())]
    for a, b in zip(states[:-1], states[1:]):
        n = max(1, math.ceil(space.distance(a, b) / step_m))
        for k in range(1, n + 1):
            space.interpolate(a, b, k / n, tmp)
            rows.append((tmp.getX(), tmp.getY(), tmp.getYaw()))
    return np.array(rows, dtype=np.float64)


def _densify_se2(xy: np.ndarray, step_m: float, start_yaw: float, goal_yaw: float | None) -> np.ndarray:
    """Waypoints xy [M, 2] -> path_xyyaw [N, 3] at <= step_m spacing; yaw = travel heading, with the
    start's yaw first and the goal's yaw (when given) last: the base turns in place at both ends."""
    pieces = []
    for a, b in zip(xy[:-1], xy[1:]):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / step_m))
        t = np.arange(n)[:, None] / n
        pts = a + t * (b - a)
        yaw = np.full((n, 1), math.atan2(b[1] - a[1], b[0] - a[0]))
        pieces.append(np.hstack([pts, yaw]))
    last_yaw = goal_yaw if goal_yaw is not None else (pieces[-1][-1, 2] if pieces else start_yaw)
    pieces.append(np.array([[xy[-1, 0], xy[-1, 1], last_yaw]]))
    out = np.vstack(pieces)
    out[0, 2] = start_yaw
    return out
