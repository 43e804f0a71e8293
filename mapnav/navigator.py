"""The decision loop: observe -> ground -> update map -> candidates -> plan -> follow, with fallback.

One `Navigator.run(instruction)` drives the robot of a `SimEnv` until it reaches a goal, refuses, or
fails, and returns an `EpisodeResult`. The loop is closed: while driving it re-observes every
`reground_every_s`, re-grounds the new view into the fused affordance layer, replans when the map
makes the current path invalid, and changes target (recorded) when the current goal becomes
occupied. Multi-peak fallback: when the best candidate cannot be planned to or reached (planner
failure, stuck after recoveries, goal became occupied), the next candidate is tried; every fallback is
recorded with its reason; so is leaving a goal whose peak faded on closer views while another peak
still clears the threshold. Refusal: when the best candidate scores below the policy threshold, the
robot first looks around in place (fusing each view); if the best is still below, but at least
`closer_look_ratio` of the threshold, it drives towards it and grounds again (a closer look), and
refuses only if no view clears the threshold.

Nothing here reads privileged simulator state to decide: the robot pose (localisation is out of
scope), the camera frame and the grounder's heatmap are its only inputs.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from mapnav.control.checkers import GoalChecker, ProgressChecker
from mapnav.control.follower import FollowerConfig, RegulatedPurePursuit
from mapnav.control.recoveries import default_recoveries
from mapnav.geometry import wrap_angle
from mapnav.goals import ACCEPT, LOOK_AROUND, LOOK_CLOSER, GoalCandidate, RefusalPolicy, select_goals
from mapnav.grounding import Grounder, Heatmap
from mapnav.mapping.costmap import INSCRIBED, NO_INFORMATION, CostMap, CostmapConfig
from mapnav.observers import NavObserver

REACHED, REFUSED, FAILED = "reached", "refused", "failed"


@dataclass(frozen=True)
class NavConfig:
    planner: str = "rrtconnect"
    planning_budget_s: float | None = None  # planners.plan's time_budget_s (rrtconnect: a watchdog; None: its default)
    max_time_s: float = 120.0  # simulated seconds for the whole episode
    control_dt: float = 0.1  # s per control step (10 Hz)
    reground_every_s: float = 1.0  # re-observe and re-ground while driving
    map_half_extent_m: float = 32.0  # the costmap is a square of this half-size around the start
    k_candidates: int = 8
    min_separation_m: float = 1.0  # NMS between candidate peaks
    refusal_threshold: float | None = None  # None: the grounder's own (`Grounder.refuse_threshold`)
    look_around_views: int = 6
    closer_look_ratio: float = 0.5  # below threshold after looking around, but >= this x it: drive closer first
    closer_look_m: float = 1.5  # ... until a view clears the threshold or the goal is this near
    goal_tolerance_m: float = 0.15
    refine_within_m: float = 2.5  # re-place the goal from the fused map when this close to it (closer views)
    max_refinements: int = 3  # per candidate (and twice as many re-placements of a goal the map blocked)
    max_fallbacks: int = 10
    fade_ratio: float = 0.6  # leave a goal whose fused score fell below threshold and this x its own (0: never)
    max_recoveries: int = 3  # per candidate, before falling back
    seed: int = 0
    max_wall_s: float | None = 900.0  # wall-clock guard on top of max_time_s (None: off); a hung run fails


@dataclass
class EpisodeResult:
    outcome: str  # reached | refused | failed
    reason: str
    grounder: str
    confidence: float  # the grounder's peak confidence at the decision (max over the views looked at), [0, 1]
    goal_xy: tuple[float, float] | None
    fallbacks: list[dict] = field(default_factory=list)
    path_length: float = 0.0  # metres driven
    planned_length: float = 0.0  # metres of the first successful plan
    collisions: int = 0
    decision_ms: float = 0.0  # first decision: grounding + map update + candidates + plan (wall ms)
    wall_s: float = 0.0
    sim_time_s: float = 0.0
    looked_around: bool = False
    looked_closer: bool = False
    candidates: list[dict] = field(default_factory=list)  # at the first decision
    trajectory: list[tuple[float, float, float, float]] = field(default_factory=list, repr=False)  # (t, x, y, yaw)
    first_peak_uv: tuple[int, int] | None = None  # the first heatmap's peak pixel (grounding_hit)
    events: list[str] = field(default_factory=list)

    @property
    def trajectory_sha256(self) -> str:
        """Hash of the pose sequence (rounded to 0.1 mm / 1e-4 rad): equal runs give equal hashes."""
        arr = np.round(np.asarray(self.trajectory, dtype=np.float64).reshape(-1, 4), 4)
        return hashlib.sha256(arr.tobytes()).hexdigest()

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("trajectory")
        d["trajectory_sha256"] = self.trajectory_sha256
        d["final_pose"] = list(self.trajectory[-1][1:]) if self.trajectory else None
        return d


@dataclass(frozen=True)
class NavDecision:
    """The refusal policy's verdict on the views so far (what `NavObserver.on_decision` gets)."""

    action: str  # goals.ACCEPT | LOOK_AROUND | LOOK_CLOSER | REFUSE
    confidence: float  # the best view confidence it was made on, [0, 1]
    threshold: float
    candidates: tuple[GoalCandidate, ...]  # ranked, best first
    reason: str | None = None  # the refusal's reason


class _Fallback(Exception):
    """The current candidate is given up; the reason goes into the result."""

    def __init__(self, reason: str, fate: str = "unreachable") -> None:
        super().__init__(reason)
        self.fate = fate  # the candidate's fate for observers: unreachable | faded


class Navigator:
    """Drives `env`'s robot to where `grounder` says; `observers` (NavObserver) watch the episode."""

    def __init__(self, env, grounder: Grounder, config: NavConfig | None = None,
                 observers: "list[NavObserver] | tuple[NavObserver, ...]" = (), log=None) -> None:
        from mapnav.sim.robot import MAX_OMEGA, MAX_V

        self.env = env
        self.grounder = grounder
        self.config = config or NavConfig()
        self.observers = list(observers)
        self.log = log or (lambda msg: None)
        self.max_v, self.max_omega = MAX_V, MAX_OMEGA
        start = env.pose
        h = self.config.map_half_extent_m
        self.costmap = CostMap((start.x - h, start.y - h), (2 * h, 2 * h), CostmapConfig())
        threshold = self.config.refusal_threshold
        self.refusal_threshold = float(grounder.refuse_threshold if threshold is None else threshold)
        self.policy = RefusalPolicy(self.refusal_threshold, self.config.look_around_views, self.config.closer_look_ratio)
        self.follower = RegulatedPurePursuit(MAX_V, MAX_OMEGA, FollowerConfig())
        self.goal_checker = GoalChecker(self.config.goal_tolerance_m)
        self._instruction = ""
        self._result: EpisodeResult | None = None
        self._last_ground_t = -math.inf
        self._grid = None  # (costmap.frames, planners.GridCostmap) cache
        self._components = None  # (costmap.frames, connected-component labels of traversable cells)
        self._t_wall0 = time.perf_counter()

    # ---- perception ----------------------------------------------------------------------------

    def observe_and_ground(self) -> Heatmap:
        frame = self.env.observe()
        heat = self.grounder.predict(frame, self._instruction)
        for o in self.observers:
            o.on_frame(frame, heat)
        self.costmap.update(frame, heat.values)
        self._last_ground_t = self.env.time
        for o in self.observers:
            o.on_costmap(self.costmap)
        return heat

    def _event(self, text: str, level: str = "INFO") -> None:
        self.log(text)
        self._result.events.append(f"t={self.env.time:.1f}s {text}")
        for o in self.observers:
            o.on_event(self.env.time, text, level)

    def _goal(self, cand: GoalCandidate | None, fate: str) -> None:
        for o in self.observers:
            o.on_goal(self.env.time, cand, fate)

    def _decided(self, decision, cands: list[GoalCandidate]) -> None:
        nd = NavDecision(decision.action, float(decision.best_score), self.refusal_threshold, tuple(cands),
                         None if decision.refusal is None else decision.refusal.reason)
        for o in self.observers:
            o.on_decision(nd)

    def candidates(self, exclude: list[tuple[float, float]] = ()) -> list[GoalCandidate]:
        cands = select_goals(self.costmap, self.env.pose, k=self.config.k_candidates,
                             min_separation_m=self.config.min_separation_m)
        sep = self.config.min_separation_m
        return [c for c in cands if all(math.hypot(c.peak_xy[0] - x, c.peak_xy[1] - y) >= sep for x, y in exclude)]

    def reachable(self, cand: GoalCandidate) -> bool:
        """Whether the candidate's cell connects to the robot's through traversable cells (free,
        inflated or unknown) on the current map: a goal inside a seen enclosure is not worth planning."""
        import cv2

        if self._components is None or self._components[0] != self.costmap.frames:
            cost = self.costmap.cost
            traversable = ((cost < INSCRIBED) | (cost == NO_INFORMATION)).astype(np.uint8)
            self._components = (self.costmap.frames, cv2.connectedComponents(traversable, connectivity=8)[1])
        labels = self._components[1]
        here = self.costmap.world_to_cell(self.env.pose.xy)
        there = self.costmap.world_to_cell((cand.x, cand.y))
        if not (self.costmap.in_bounds(here) and self.costmap.in_bounds(there)):
            return True
        mine = labels[here[0], here[1]]
        return mine == 0 or labels[there[0], there[1]] == mine

    # ---- motion --------------------------------------------------------------------------------

    def _step(self, v: float, omega: float, duration: float | None = None) -> None:
        self.env.step(v, omega, duration or self.config.control_dt)
        p = self.env.pose
        self._result.trajectory.append((round(self.env.time, 4), p.x, p.y, p.yaw))
        for o in self.observers:
            o.on_pose(self.env.time, p.x, p.y, p.yaw, v, omega)

    def _time_left(self) -> float:
        self._check_wall()
        return self.config.max_time_s - self.env.time

    def _check_wall(self) -> None:
        """TimeoutError once the episode has run max_wall_s of wall time (simulated time may stall)."""
        limit = self.config.max_wall_s
        if limit is not None and time.perf_counter() - self._t_wall0 > limit:
            raise TimeoutError(f"wall-clock limit of {limit:.0f} s reached at t={self.env.time:.1f} s simulated")

    def _turn_to(self, yaw: float) -> None:
        """Rotate in place to `yaw` (proportional, saturated), bounded in time."""
        for _ in range(int(2 * math.pi / (self.max_omega * self.config.control_dt)) + 20):
            err = wrap_angle(yaw - self.env.pose.yaw)
            if abs(err) < 0.05 or self._time_left() <= 0:
                break
            self._step(0.0, float(np.clip(2.5 * err, -self.max_omega, self.max_omega)))
        self._step(0.0, 0.0)

    def _planner_grid(self):
        """The planners' view of the costmap, rebuilt only after the map took a new frame."""
        from planners import GridCostmap

        if self._grid is None or self._grid[0] != self.costmap.frames:
            cost, origin, res = self.costmap.planner_grid()
            self._grid = (self.costmap.frames, GridCostmap(cost, origin, res))
        return self._grid[1]

    def plan(self, cand: GoalCandidate):
        """A path from the robot's pose to `cand` on the current map (planners.PlanResult); observers
        see every successful plan."""
        from planners import plan

        p = self.env.pose
        res = plan(self._planner_grid(), (p.x, p.y, p.yaw), (cand.x, cand.y, None),
                   planner=self.config.planner, time_budget_s=self.config.planning_budget_s,
                   seed=self.config.seed)
        if res.success:
            for o in self.observers:
                o.on_plan(cand, res.path)
        return res

    def _path_still_free(self, path: np.ndarray) -> bool:
        from planners.traversal import polyline_is_free

        # Only the part ahead of the robot matters.
        d = np.hypot(path[:, 0] - self.env.pose.x, path[:, 1] - self.env.pose.y)
        ahead = path[int(np.argmin(d)):, :2]
        return polyline_is_free(self._planner_grid(), ahead[:: max(1, len(ahead) // 200)])

    def _refined(self, cand: GoalCandidate, blocked: bool = False) -> GoalCandidate | None:
        """The same peak's goal re-placed on the current map, if it moved by more than 0.1 m.

        Why: a far heatmap's edge pixels land metres apart on the ground, so a goal placed from afar can
        sit on the region's rim; the views taken on the way are closer and weigh more in the fused layer.
        Unless the old goal is `blocked`, the new one must be in straight, free reach of it: a goal on the
        far side of the object is another approach, not a correction (an "at the cone" goal swung
        round the cone three times and the robot clipped it).
        """
        sep = self.config.min_separation_m
        same = [c for c in self.candidates()
                if math.hypot(c.peak_xy[0] - cand.peak_xy[0], c.peak_xy[1] - cand.peak_xy[1]) < sep]
        if not same:
            return None
        new = same[0]
        if math.hypot(new.x - cand.x, new.y - cand.y) <= 0.1 or not self.reachable(new):
            return None
        if not blocked:
            from planners.traversal import polyline_is_free

            if not polyline_is_free(self._planner_grid(), np.array([[cand.x, cand.y], [new.x, new.y]])):
                return None
        return replace(new, rank=cand.rank)  # the same candidate, re-placed: it keeps its rank

    def _faded(self, cand: GoalCandidate, support: float,
               exclude: list[tuple[float, float]]) -> tuple[str | None, float]:
        """(why to leave `cand` for another peak, or None; its peak's fused score now).

        Why: the first view sees most regions from afar, where a heatmap's false peak is as hot as a
        true one; the views taken on the way are closer and weigh more in the fused layer, so a false
        peak cools as the robot nears it. A goal is left when its peak's fused score has fallen below the
        refusal threshold and below `fade_ratio` x `support` (the best score it had), and another peak
        (not given up before) still clears the threshold. With no such peak the robot goes on. The score
        now is the fused layer's best within half the peak separation of the old peak: a peak that only
        drifted within its region has not faded.
        """
        ratio = self.config.fade_ratio
        if ratio <= 0:
            return None, 0.0
        sep = self.config.min_separation_m
        cm = self.costmap
        i, j = cm.world_to_cell(cand.peak_xy)
        r = max(1, int(round(0.5 * sep / cm.resolution)))
        near = cm.affordance_in((slice(max(i - r, 0), i + r + 1), slice(max(j - r, 0), j + r + 1)))
        now = float(near.max()) if near.size else 0.0
        if now >= self.refusal_threshold or now >= ratio * support:
            return None, now
        others = [c for c in self.candidates(exclude=[*exclude, cand.peak_xy]) if c.score >= self.refusal_threshold]
        if not others:
            return None, now
        best = others[0]
        return (f"its peak faded from {support:.2f} to {now:.2f} on closer views, while the peak at "
                f"({best.peak_xy[0]:.2f}, {best.peak_xy[1]:.2f}) scores {best.score:.2f}"), now

    def _drive(self, cand: GoalCandidate, path: np.ndarray, exclude: list[tuple[float, float]] = (),
               until=None) -> GoalCandidate:
        """Follow `path` to `cand`; returns the goal reached (`cand`, or its refinement on a closer map);
        raises _Fallback to give the candidate up. `exclude`: peaks given up before (not fallen back to).
        `until(heat, cand)`: checked after each new view; True stops the drive there (returns `cand`)."""
        cfg = self.config
        support = cand.score
        refinements = moves = 0
        progress = ProgressChecker(required_movement=0.1, time_allowance=5.0)
        recoveries = default_recoveries(self.max_v, self.max_omega)
        n_recoveries = 0
        self.follower.reset()
        while True:
            if self._time_left() <= 0:
                raise TimeoutError(f"time limit of {cfg.max_time_s:.0f} s reached before the goal")
            pose = self.env.pose
            if self.env.tipped:
                raise RuntimeError("the robot tipped over")
            if self.goal_checker.is_reached(pose, (cand.x, cand.y)):
                self._step(0.0, 0.0)
                if cfg.fade_ratio > 0:
                    self.observe_and_ground()  # the closest view of the goal decides whether it still holds
                    faded, _ = self._faded(cand, support, exclude)
                    if faded is not None:
                        raise _Fallback(f"at the goal, {faded}", "faded")
                return cand
            if self.env.time - self._last_ground_t >= cfg.reground_every_s:
                heat = self.observe_and_ground()
                if until is not None and until(heat, cand):
                    self._step(0.0, 0.0)
                    return cand
                faded, now = self._faded(cand, support, exclude)
                if faded is not None:
                    raise _Fallback(faded, "faded")
                support = max(support, now)
                goal_cost = self.costmap.cost_at((cand.x, cand.y))
                blocked = INSCRIBED <= goal_cost < NO_INFORMATION
                near = math.hypot(cand.x - pose.x, cand.y - pose.y) <= cfg.refine_within_m
                if (blocked and moves < 2 * cfg.max_refinements) or (near and refinements < cfg.max_refinements):
                    # A goal the new map puts on an obstacle is re-placed by the same peak before giving up.
                    new = self._refined(cand, blocked=blocked)
                    res = self.plan(new) if new is not None else None
                    if res is not None and res.success:
                        refinements += 0 if blocked else 1
                        moves += 1
                        self._event(f"goal {'re-placed off the obstacle' if blocked else 'refined'} to "
                                    f"({new.x:.2f}, {new.y:.2f}), {math.hypot(new.x - cand.x, new.y - cand.y):.2f} m "
                                    "from the last")
                        self._goal(new, "refined")
                        cand, path = new, res.path
                        self.follower.reset()
                        continue
                    if blocked:
                        raise _Fallback("its goal became occupied in the updated map")
                if not self._path_still_free(path):
                    self._event("the map changed under the path: replanning")
                    res = self.plan(cand)
                    if not res.success:
                        raise _Fallback(f"replanning failed: {res.reason}")
                    path = res.path
                    self.follower.reset()
            if progress.is_stuck(pose, self.env.time):
                if n_recoveries >= cfg.max_recoveries:
                    raise _Fallback(f"stuck after {n_recoveries} recoveries")
                rec = recoveries[n_recoveries % len(recoveries)]
                n_recoveries += 1
                self._event(f"no progress for {progress.time_allowance:.0f} s: recovery {rec.name}", "WARN")
                for v, w, dur in rec.commands:
                    for _ in range(max(1, round(dur / cfg.control_dt))):
                        self._step(v, w)
                progress.reset()
                self.observe_and_ground()
                res = self.plan(cand)
                if not res.success:
                    raise _Fallback(f"replanning after recovery failed: {res.reason}")
                path = res.path
                self.follower.reset()
                continue
            v, w = self.follower.compute_command(pose, path, self.costmap.obstacle_distance((pose.x, pose.y)))
            self._step(v, w)

    def _look_closer(self, cands: list[GoalCandidate], best: float) -> float:
        """Drive towards the best plannable candidate until a view's confidence clears the threshold or
        the goal is `closer_look_m` away; returns the best view confidence seen on the way."""
        seen = 0.0

        def enough(heat: Heatmap, cand: GoalCandidate) -> bool:
            nonlocal seen
            seen = max(seen, heat.confidence)
            near = math.hypot(cand.x - self.env.pose.x, cand.y - self.env.pose.y) <= self.config.closer_look_m
            return seen >= self.refusal_threshold or near

        for cand in cands[:3]:
            if not self.reachable(cand):
                continue
            res = self.plan(cand)
            if not res.success:
                continue
            self._event(f"best match {best:.2f} < {self.refusal_threshold:.2f} after looking around: "
                        f"a closer look at ({cand.x:.2f}, {cand.y:.2f})")
            try:
                self._drive(cand, res.path, until=enough)
            except _Fallback as fb:
                self._event(f"the closer look at ({cand.x:.2f}, {cand.y:.2f}) stopped: {fb}", "WARN")
            if seen < self.refusal_threshold:
                self._turn_to(math.atan2(cand.peak_xy[1] - self.env.pose.y, cand.peak_xy[0] - self.env.pose.x))
                seen = max(seen, self.observe_and_ground().confidence)
            self._event(f"closer look: best view confidence {seen:.2f}")
            break
        return seen

    # ---- the episode ---------------------------------------------------------------------------

    def run(self, instruction: str) -> EpisodeResult:
        from mapnav.grounding import validate_instruction

        self._instruction = validate_instruction(instruction)
        t_wall = self._t_wall0 = time.perf_counter()
        self._result = r = EpisodeResult(outcome=FAILED, reason="", grounder=self.grounder.name, confidence=0.0,
                                         goal_xy=None)
        p = self.env.pose
        r.trajectory.append((round(self.env.time, 4), p.x, p.y, p.yaw))
        try:
            self._run(r)
        except (TimeoutError, RuntimeError) as exc:
            r.outcome, r.reason = FAILED, str(exc)
        r.collisions = self.env.collisions
        traj = np.asarray(r.trajectory)[:, 1:3]
        r.path_length = float(np.hypot(*np.diff(traj, axis=0).T).sum()) if len(traj) > 1 else 0.0
        r.sim_time_s = round(self.env.time, 3)
        r.wall_s = round(time.perf_counter() - t_wall, 3)
        level = "INFO" if r.outcome == REACHED else "WARN"
        self._event(f"{r.outcome}: {r.reason}", level)
        for o in self.observers:
            o.on_end(r)
        return r

    def _run(self, r: EpisodeResult) -> None:
        cfg = self.config
        self.grounder.prepare([self._instruction])  # lazily-loaded parts (the text encoder) before the clock starts
        t0 = time.perf_counter()
        heat = self.observe_and_ground()
        r.first_peak_uv = (heat.peak.u, heat.peak.v)
        # Refusal compares the grounder's own peak confidence (what its threshold was calibrated on) with
        # the threshold; candidates (ranked by fused affordance) must exist for it to count.
        views_peak = heat.confidence
        cands = self.candidates()
        best = views_peak if cands else None
        decision = self.policy.decide(best, looked_around=False)
        self._decided(decision, cands)
        grounding_ms = (time.perf_counter() - t0) * 1000.0
        if decision.action == LOOK_AROUND:
            r.looked_around = True
            self._event(f"best match {decision.best_score:.2f} < {self.refusal_threshold:.2f}: looking around")
            start_yaw = self.env.pose.yaw
            for yaw in self.policy.look_around_yaws(start_yaw):
                self._turn_to(yaw)
                views_peak = max(views_peak, self.observe_and_ground().confidence)
            self._turn_to(start_yaw)
            cands = self.candidates()
            best = views_peak if cands else None
            decision = self.policy.decide(best, looked_around=True)
            self._decided(decision, cands)
        if decision.action == LOOK_CLOSER:
            r.looked_closer = True
            views_peak = max(views_peak, self._look_closer(cands, decision.best_score))
            cands = self.candidates()
            best = views_peak if cands else None
            decision = self.policy.decide(best, looked_around=True, looked_closer=True)
            self._decided(decision, cands)
        r.confidence = round(float(decision.best_score), 4)
        r.candidates = [{"rank": c.rank, "x": round(c.x, 3), "y": round(c.y, 3), "score": round(c.score, 4)}
                        for c in cands]
        if decision.action != ACCEPT:
            self._goal(cands[0] if cands else None, "refused")
            r.outcome, r.reason = REFUSED, decision.refusal.reason
            r.decision_ms = round(grounding_ms, 2)
            return
        self._event(f"{len(cands)} candidate(s); best {cands[0].score:.2f} at ({cands[0].x:.2f}, {cands[0].y:.2f})")

        failed: list[tuple[float, float]] = []
        first_plan = True
        while True:
            self._check_wall()
            if not cands:
                tried = len(r.fallbacks)
                r.outcome = FAILED
                r.reason = (f"no reachable goal: all {tried} candidate(s) failed" if tried
                            else "no candidate goal could be placed on free space")
                return
            cand = cands[0]
            t_plan = time.perf_counter()
            enclosed = not self.reachable(cand)
            res = None if enclosed else self.plan(cand)
            if first_plan:
                r.decision_ms = round(grounding_ms + (time.perf_counter() - t_plan) * 1000.0, 2)
            try:
                if enclosed:
                    raise _Fallback("it is enclosed by obstacles on the map (no traversable connection)")
                if not res.success:
                    raise _Fallback(f"planning failed: {res.reason}")
                if first_plan or r.planned_length == 0.0:
                    r.planned_length = round(float(res.length_m), 3)
                first_plan = False
                r.goal_xy = (round(cand.x, 3), round(cand.y, 3))
                self._event(f"planned {res.length_m:.2f} m to candidate #{cand.rank} "
                            f"({cand.x:.2f}, {cand.y:.2f}) score {cand.score:.2f} in {res.planning_ms:.0f} ms")
                self._goal(cand, "chosen")
                cand = self._drive(cand, res.path, exclude=failed)
                self._goal(cand, "reached")
                r.goal_xy = (round(cand.x, 3), round(cand.y, 3))
                r.outcome = REACHED
                r.reason = f"reached candidate #{cand.rank} (score {cand.score:.2f}) within {cfg.goal_tolerance_m} m"
                return
            except _Fallback as fb:
                first_plan = False
                failed.append(cand.peak_xy)
                r.fallbacks.append({"rank": cand.rank, "goal_xy": [round(cand.x, 3), round(cand.y, 3)],
                                    "score": round(cand.score, 4), "reason": str(fb)})
                self._event(f"fallback: candidate #{cand.rank} given up ({fb})", "WARN")
                self._goal(cand, fb.fate)
                if len(r.fallbacks) > cfg.max_fallbacks:
                    r.outcome, r.reason = FAILED, f"gave up after {len(r.fallbacks)} fallbacks"
                    return
                cands = [c for c in self.candidates(exclude=failed) if c.score >= self.refusal_threshold * 0.5]
