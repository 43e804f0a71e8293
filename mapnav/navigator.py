"""The decision loop: observe -> ground -> update map -> candidates -> plan -> follow, with fallback.

One `Navigator.run(instruction)` drives the robot of a `SimEnv` until it reaches a goal, refuses, or
fails, and returns an `EpisodeResult`. An episode is a short sequence:
1. decide (mapnav.nav.decision): ground the first view; when the best candidate scores below the
   refusal threshold, look around in place (fusing each view); if the best is still below, but at
   least `closer_look_ratio` of the threshold, drive towards it and ground again (a closer look);
   still below, explore up to `explorations` times (2 by default): drive `explore_m` towards the view
   that matched best and look around again, while half the episode's time is left; refuse only if no
   view clears the threshold;
2. pursue the candidates best first: plan to one and drive (mapnav.nav.drive); when it cannot be
   planned to or reached (planner failure, stuck after recoveries, goal became occupied, its peak
   faded on closer views), fall back to the next; every fallback is recorded with its reason;
3. the result (mapnav.nav.result).
The loop is closed: while driving it re-observes every `reground_every_s`, re-grounds the new view
into the fused affordance layer, refines the goal, and replans when the map makes the path invalid.
Observers (mapnav.observers.NavObserver) see frames, decisions, plans, poses, events and goal fates.

Nothing here reads privileged simulator state to decide: the robot pose (localisation is out of
scope), the camera frame and the grounder's heatmap are its only inputs.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from mapnav.control.checkers import GoalChecker, ProgressChecker
from mapnav.control.follower import RegulatedPurePursuit
from mapnav.control.recoveries import default_recoveries
from mapnav.geometry import wrap_angle
from mapnav.goals import (ACCEPT, EXPLORE, FIND, LOOK_AROUND, LOOK_CLOSER, Decision, GoalCandidate, between_goals,
                          exploration_goals, instance_goal, select_goals, side_boxes, side_goal, side_snap)
from mapnav.grounding import Grounder, Heatmap
from mapnav.mapping.costmap import CostMap
from mapnav.nav.config import NavConfig
from mapnav.nav.decision import (OBJECT_RELATIONS, REFERENT_RELATIONS, SIDE_RELATIONS, NavDecision, bearing,
                                 best_view_score,
                                 closer_look_done, referent_relation, view_relative_relation)
from mapnav.nav.drive import Fallback, Leg, fade_reason, goal_blocked, is_fading, moved_m, should_refine
from mapnav.nav.result import (FAILED, REACHED, REFUSED, EpisodeResult, candidate_rows, driven_length,
                               fallback_row, no_goal_reason)
from mapnav.observers import NavObserver
from mapnav.tasks.spec import RELATIONS

__all__ = ["FAILED", "REACHED", "REFUSED", "EpisodeResult", "NavConfig", "NavDecision", "Navigator"]

TURN_STALL_S, TURN_STALL_RAD = 2.0, 0.05  # a turn in place that gains less than this in that long has stalled
EXPLORE_TIME_FRACTION = 0.5  # explore only while at least this fraction of the episode's time is left
REPLAN_WATCHDOG_S = 60.0  # wall seconds of search before the longer replan gives up (50,000 iterations: ~3.4 s idle)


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
        self.costmap = CostMap((start.x - h, start.y - h), (2 * h, 2 * h), self.config.costmap)
        self.policy = self.config.refusal.resolved(grounder.refuse_threshold)
        self.refusal_threshold = float(self.policy.threshold)
        self.follower = RegulatedPurePursuit(MAX_V, MAX_OMEGA, self.config.follower)
        self.goal_checker = GoalChecker(self.config.goal_tolerance_m)
        self._instruction = ""
        self._result: EpisodeResult | None = None
        self._last_ground_t = -math.inf
        self._grid = None  # (costmap.frames, planners.GridCostmap) cache
        self._t_wall0 = time.perf_counter()
        self._view_relative: str | None = None  # the instruction's relation when it is view-relative
        self._anchor_view: tuple[float, float, np.ndarray | None] = (-1.0, 0.0, None)  # (confidence, t, support)
        self._left_start = False  # the robot drove off before the goal was chosen (a closer look)
        self._referent: tuple[str, tuple[str, ...]] | None = None  # (between | nearest | farthest, categories)
        self._gaps_at: tuple | None = None  # (map updates, pose) the cached gaps were placed for
        self._gaps_cached: list[GoalCandidate] = []
        self.referents = None  # mapping.referents.ReferentLayer of those categories
        # the map of the named solid objects a goal is placed by (OBJECT_RELATIONS), that the refusal policy's
        # find_named waits for: `referents` when it maps them, else a layer of its own; None when not asked
        self.named_objects = None
        self._start = env.pose
        self._along_m: float | None = None  # the distance of "d m along the path"
        self._view_confidence = 0.0  # of the last view grounded
        self._views_here: list[tuple[float, float]] = []  # (confidence, yaw) of the last look around's views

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
            self._episode(r)
        except (TimeoutError, RuntimeError) as exc:
            r.outcome, r.reason = FAILED, str(exc)
        r.collisions = self.env.collisions
        r.path_length = driven_length(r.trajectory)
        r.sim_time_s = round(self.env.time, 3)
        r.wall_s = round(time.perf_counter() - t_wall, 3)
        self._event(f"{r.outcome}: {r.reason}", "INFO" if r.outcome == REACHED else "WARN")
        for o in self.observers:
            o.on_end(r)
        return r

    def begin(self, instruction: str) -> None:
        """What the navigator reads in an instruction before its first view: the grounder's lazily-loaded
        parts, whether the goal is view-relative, and which named objects it maps (`update_map`)."""
        from mapnav.grounding import validate_instruction

        self._instruction = validate_instruction(instruction)
        self.grounder.prepare([self._instruction])  # lazily-loaded parts (the text encoder) before the clock starts
        self._view_relative = view_relative_relation(self.grounder, self._instruction)
        if self._view_relative is not None and RELATIONS[self._view_relative].heading_relative:
            # "ahead" is where the robot faces: a confident first view is the one that means it
            self.policy = replace(self.policy, look_around_first=False)
        self._start = self.env.pose
        if self._view_relative == "along":
            from mapnav.tasks.phrasings import understood_spec

            spec = understood_spec(self.grounder, self._instruction)
            self._along_m = spec.distance if spec is not None and spec.relation == "along" and spec.distance else None
        if self.config.goals.goals_from_referents:
            g = self.config.goals
            sides = SIDE_RELATIONS if g.side_from_map or g.side_snap_m > 0 else ()
            self._referent = referent_relation(self.grounder, self._instruction, REFERENT_RELATIONS + sides)
        if self._referent is not None:
            from mapnav.mapping.referents import ReferentLayer

            self.referents = ReferentLayer(self.costmap, self._referent[1])
        self.named_objects = self._named_objects_layer()

    def _named_objects_layer(self):
        """The layer `named_objects` holds for this instruction (None: nothing to wait for)."""
        from mapnav.mapping.referents import ReferentLayer
        from mapnav.sim.categories import CATEGORIES

        if not (self.policy.find_named and self.grounder.sees_objects):
            return None
        named = referent_relation(self.grounder, self._instruction, OBJECT_RELATIONS)
        if named is None or any(CATEGORIES[c].flat for c in named[1]):  # a rug or lawn is floor, not an object cell
            return None
        if self.referents is not None and set(named[1]) <= set(self.referents.categories):
            return self.referents
        return ReferentLayer(self.costmap, named[1])

    def _episode(self, r: EpisodeResult) -> None:
        self.begin(self._instruction)
        cands, decision, grounding_ms = self._decide(r)
        r.confidence = round(float(decision.best_score), 4)
        r.candidates = candidate_rows(cands)
        if decision.action != ACCEPT:
            self._goal(cands[0] if cands else None, "refused")
            r.outcome, r.reason = REFUSED, decision.refusal.reason
            r.decision_ms = round(grounding_ms, 2)
            return
        cands = self._anchor(cands)
        self._event(f"{len(cands)} candidate(s); best {cands[0].score:.2f} at ({cands[0].x:.2f}, {cands[0].y:.2f})")
        self._pursue(r, cands, grounding_ms)

    def _anchor(self, cands: list[GoalCandidate]) -> list[GoalCandidate]:
        """For a view-relative instruction, confine the goal to the region its anchor view found (the most
        confident view of the decision): later views, seen from elsewhere, would call another place
        "left of" or "4 m along". Returns the candidates on the anchored map (unchanged otherwise)."""
        conf, t, support = self._anchor_view
        band = self._along_band()
        if not self._view_relative or (support is None and band is None):
            return cands
        self.costmap.anchor(support, self.config.anchor_margin_m, within=band)
        anchored = self.candidates()
        if not anchored:  # the fused peaks all lie outside the anchor view's region: keep the map as it was
            self.costmap.anchor(None, 0.0)
            return cands
        frozen = "; later views only reveal obstacles" if self._view_relative in self.config.anchor_frozen else ""
        if band is not None:
            lo, hi = (f * self._along_m for f in (self.config.along_band_min, self.config.along_band_max))
            frozen += f"; {lo:.1f}-{hi:.1f} m from where it was told ({self._along_m:g} m along)"
        self._event(f"{self._view_relative} is view-relative: the goal is anchored to the view at t={t:.1f}s "
                    f"(confidence {conf:.2f}){frozen}")
        return anchored

    def _along_band(self) -> np.ndarray | None:
        """For "d m along the path": the cells between along_band_min and along_band_max x d from where the
        instruction was given (None for any other instruction, or one without a distance)."""
        if self._along_m is None:
            return None
        cfg = self.config
        return self.costmap.ring(self._start.xy, cfg.along_band_min * self._along_m, cfg.along_band_max * self._along_m)

    # ---- 1. the decision -----------------------------------------------------------------------

    def _decide(self, r: EpisodeResult) -> tuple[list[GoalCandidate], Decision, float]:
        """(candidates, the policy's final decision, wall ms of the first grounding and decision)."""
        t0 = time.perf_counter()
        heat = self.observe_and_ground()
        r.first_peak_uv = (heat.peak.u, heat.peak.v)
        views_peak = heat.confidence
        cands = self.candidates()
        decision = self._verdict(views_peak, cands, looked_around=False)
        grounding_ms = (time.perf_counter() - t0) * 1000.0
        if decision.action == LOOK_AROUND:
            r.looked_around = True
            views_peak = max(views_peak, self._look_around(decision.best_score))
            cands = self.candidates()
            decision = self._verdict(views_peak, cands, looked_around=True)
        while decision.action in (LOOK_CLOSER, EXPLORE, FIND):
            if decision.action == LOOK_CLOSER:
                r.looked_closer = True
                views_peak = max(views_peak, self._look_closer(cands, decision.best_score))
            elif decision.action == FIND:
                r.explored += 1
                if not self._find_named(decision.best_score):
                    break  # nowhere to drive: the goal is chosen from the map as it is
            else:
                r.explored += 1
                seen = self._explore(decision.best_score)
                if seen < self.refusal_threshold:
                    seen = max(seen, self._look_around(seen))
                views_peak = max(views_peak, seen)
            cands = self.candidates()
            decision = self._verdict(views_peak, cands, looked_around=True, looked_closer=r.looked_closer,
                                     explored=r.explored)
        if decision.action == FIND:
            decision = Decision(ACCEPT, decision.best_score)
        return cands, decision, grounding_ms

    def _verdict(self, views_peak: float, cands: list[GoalCandidate], looked_around: bool,
                 looked_closer: bool = False, explored: int = 0) -> Decision:
        may_explore = self._time_left() >= EXPLORE_TIME_FRACTION * self.config.max_time_s
        decision = self.policy.decide(best_view_score(views_peak, cands), looked_around, looked_closer,
                                      explored, may_explore, self._named_mapped())
        nd = NavDecision.of(decision, self.refusal_threshold, cands)
        for o in self.observers:
            o.on_decision(nd)
        return decision

    def _look_around(self, best: float) -> float:
        """Turn in place through the policy's views, grounding each; returns their best confidence."""
        if best < self.refusal_threshold:
            self._event(f"best match {best:.2f} < {self.refusal_threshold:.2f}: looking around")
        else:
            self._event(f"best match {best:.2f}: looking around before choosing a goal")
        seen = 0.0
        start_yaw = self.env.pose.yaw
        self._views_here = [(self._view_confidence, start_yaw)]
        for yaw in self.policy.look_around_yaws(start_yaw):
            if not self._turn_to(yaw):
                self._event("looking around stopped: the base does not turn or the time is up", "WARN")
                return seen
            seen = max(seen, self.observe_and_ground().confidence)
            self._views_here.append((self._view_confidence, self.env.pose.yaw))
        self._turn_to(start_yaw)
        return seen

    def _explore(self, best: float) -> float:
        """Drive up to `explore_m` towards the view of the last look around that matched best, until a
        view clears the threshold; returns the best view confidence seen on the way."""
        seen = 0.0

        def enough(heat: Heatmap, cand: GoalCandidate) -> bool:
            nonlocal seen
            seen = max(seen, heat.confidence)
            return seen >= self.refusal_threshold

        if self._drive_towards_best_view(enough, f"best match {best:.2f} < {self.refusal_threshold:.2f}"):
            self._event(f"explored: best view confidence {seen:.2f}")
        return seen

    def _drive_towards_best_view(self, until, why: str, nowhere: str = "") -> bool:
        """Drive up to `explore_m` towards the view of the last look around that matched best, grounding on
        the way until `until(heat, cand)`; `why` opens the announcement, `nowhere` the warning when no
        drive could be planned. False when there was nowhere to drive."""
        conf, yaw = max(self._views_here, key=lambda v: v[0])
        goals = exploration_goals(self.costmap, self.env.pose, yaw, self.policy.explore_m, self.config.goals.max_goal_cost)
        driven = self._drive_to_look(
            goals, until, "exploring towards",
            lambda cand, res: f"{why}: exploring {res.length_m:.1f} m towards the view that matched best "
                              f"(confidence {conf:.2f}) to ({cand.x:.2f}, {cand.y:.2f})")
        if driven is None:
            self._event(f"{nowhere}nowhere to explore towards the view that matched best", "WARN")
            return False
        return True

    def _named_mapped(self) -> bool:
        """Whether the map holds an instance of every named object the goal is placed by (True: none to wait for)."""
        layer, g = self.named_objects, self.config.goals
        return layer is None or all(layer.instances(c, g.referent_min_evidence, g.referent_min_cells)
                                    for c in layer.categories)

    def _find_named(self, best: float) -> bool:
        """Drive up to `explore_m` towards the view of the last look around that matched best until the
        map holds the named objects, and look around there if it still does not; False when there was
        nowhere to drive."""
        names = " and ".join(dict.fromkeys(c.replace("_", " ") for c in self.named_objects.categories))
        if not self._drive_towards_best_view(lambda heat, cand: self._named_mapped(),
                                             f"best match {best:.2f}, but no {names} is on the map",
                                             nowhere=f"no {names} on the map and "):
            return False
        mapped = self._named_mapped()
        if not mapped:
            self._look_around(best)
            mapped = self._named_mapped()
        self._event(f"explored: the map {'holds' if mapped else 'still holds no'} {names}")
        return True

    def _look_closer(self, cands: list[GoalCandidate], best: float) -> float:
        """Drive towards the best plannable candidate until a view's confidence clears the threshold or
        the goal is `closer_look_m` away; returns the best view confidence seen on the way."""
        seen = 0.0

        def enough(heat: Heatmap, cand: GoalCandidate) -> bool:
            nonlocal seen
            seen = max(seen, heat.confidence)
            to_goal = math.hypot(cand.x - self.env.pose.x, cand.y - self.env.pose.y)
            return closer_look_done(seen, self.refusal_threshold, to_goal, self.policy.closer_look_m)

        cand = self._drive_to_look(
            cands[:3], enough, "the closer look at",
            lambda cand, res: f"best match {best:.2f} < {self.refusal_threshold:.2f} after looking around: "
                              f"a closer look at ({cand.x:.2f}, {cand.y:.2f})")
        if cand is None:
            return seen
        if seen < self.refusal_threshold:
            self._turn_to(bearing(self.env.pose.xy, cand.peak_xy))
            seen = max(seen, self.observe_and_ground().confidence)
        self._event(f"closer look: best view confidence {seen:.2f}")
        return seen

    def _drive_to_look(self, cands, until, what: str, announce) -> GoalCandidate | None:
        """Before a goal is chosen, drive to the first of `cands` the map connects and a plan reaches,
        grounding on the way until `until(heat, cand)`; a Fallback only ends the drive. `announce(cand,
        plan)` words the start, `what` the stop ("WHAT (x, y) stopped: ..."). Returns the candidate driven
        towards, None when none could be planned to."""
        for cand in cands:
            if not self.reachable(cand):
                continue
            res = self.plan(cand)
            if not res.success:
                continue
            self._event(announce(cand, res))
            self._left_start = True
            try:
                self._drive(cand, res.path, until=until)
            except Fallback as fb:
                self._event(f"{what} ({cand.x:.2f}, {cand.y:.2f}) stopped: {fb}", "WARN")
            return cand
        return None

    # ---- 2. pursuing the candidates --------------------------------------------------------------

    def _pursue(self, r: EpisodeResult, cands: list[GoalCandidate], grounding_ms: float) -> None:
        """Plan to and drive to the best candidate; fall back to the next until one is reached."""
        failed: list[tuple[float, float]] = []  # peaks given up
        first_plan = True
        while True:
            self._check_wall()
            if not cands:
                r.outcome, r.reason = FAILED, no_goal_reason(len(r.fallbacks))
                return
            cand = cands[0]
            t_plan = time.perf_counter()
            enclosed = not self.reachable(cand)
            res = None if enclosed else self.plan(cand)
            plain = self._unsnapped(cand) if enclosed or not res.success else None
            if plain is not None:  # the side box's cell is beyond what the map lets the robot reach
                self._event(f"the side box's goal ({cand.x:.2f}, {cand.y:.2f}) cannot be planned to: "
                            f"the peak's own goal ({plain.x:.2f}, {plain.y:.2f})", "WARN")
                cand = plain
                enclosed = not self.reachable(cand)
                res = None if enclosed else self.plan(cand)
            if first_plan:
                r.decision_ms = round(grounding_ms + (time.perf_counter() - t_plan) * 1000.0, 2)
                first_plan = False
            try:
                if enclosed:
                    raise Fallback("it is enclosed by obstacles on the map (no traversable connection)")
                if not res.success:
                    raise Fallback(f"planning failed: {res.reason}")
                if r.planned_length == 0.0:
                    r.planned_length = round(float(res.length_m), 3)
                r.goal_xy = (round(cand.x, 3), round(cand.y, 3))
                gap = {"gap": ", the gap of two objects on the map", "instance": ", beside the instance on the map",
                       "side": ", in the side box of an instance on the map"}.get(
                    cand.source, "")
                self._event(f"planned {res.length_m:.2f} m to candidate #{cand.rank} "
                            f"({cand.x:.2f}, {cand.y:.2f}){gap} score {cand.score:.2f} in {res.planning_ms:.0f} ms")
                self._goal(cand, "chosen")
                cand = self._drive(cand, res.path, exclude=failed)
            except Fallback as fb:
                failed.append(cand.peak_xy)
                r.fallbacks.append(fallback_row(cand, str(fb)))
                self._event(f"fallback: candidate #{cand.rank} given up ({fb})", "WARN")
                self._goal(cand, fb.fate)
                if len(r.fallbacks) > self.config.max_fallbacks:
                    r.outcome, r.reason = FAILED, f"gave up after {len(r.fallbacks)} fallbacks"
                    return
                cands = [c for c in self.candidates(exclude=failed) if c.score >= self.refusal_threshold * 0.5]
                continue
            self._goal(cand, "reached")
            r.goal_xy = (round(cand.x, 3), round(cand.y, 3))
            r.outcome = REACHED
            r.reason = f"reached candidate #{cand.rank} (score {cand.score:.2f}) within {self.config.goal_tolerance_m} m"
            return

    def _drive(self, cand: GoalCandidate, path: np.ndarray, exclude: list[tuple[float, float]] = (),
               until=None) -> GoalCandidate:
        """Follow `path` to `cand`; returns the goal reached (`cand`, or its refinement on a closer map);
        raises Fallback to give the candidate up. `exclude`: peaks given up before (not fallen back to).
        `until(heat, cand)`: checked after each new view; True stops the drive there (returns `cand`)."""
        cfg = self.config
        leg = Leg(cand, path, support=cand.score, exclude=list(exclude))
        progress = ProgressChecker(required_movement=0.1, time_allowance=5.0)
        recoveries = default_recoveries(self.max_v, self.max_omega)
        self.follower.reset()
        while True:
            if self._time_left() <= 0:
                raise TimeoutError(f"time limit of {cfg.max_time_s:.0f} s reached before the goal")
            pose = self.env.pose
            if self.env.tipped:
                raise RuntimeError("the robot tipped over")
            if self.goal_checker.is_reached(pose, (leg.cand.x, leg.cand.y)):
                self._arrive(leg)
                return leg.cand
            if self.env.time - self._last_ground_t >= cfg.reground_every_s:
                heat = self.observe_and_ground()
                if until is not None and until(heat, leg.cand):
                    self._step(0.0, 0.0)
                    return leg.cand
                if self._on_new_view(leg, pose):
                    continue
            if progress.is_stuck(pose, self.env.time):
                self._recover(leg, progress, recoveries)
                continue
            v, w = self.follower.compute_command(pose, leg.path, self.costmap.obstacle_distance((pose.x, pose.y)))
            self._step(v, w)

    def _arrive(self, leg: Leg) -> None:
        """Stop at the goal; the closest view of it decides whether it still holds (Fallback if it faded)."""
        self._step(0.0, 0.0)
        if self.config.fade_ratio > 0:
            self.observe_and_ground()
            faded, _ = self._faded(leg.cand, leg.support, leg.exclude)
            if faded is not None:
                raise Fallback(f"at the goal, {faded}", "faded")

    def _on_new_view(self, leg: Leg, pose) -> bool:
        """After a new view while driving: leave a faded goal (Fallback), refine or re-place the goal
        (True: start the leg over), or replan when the map changed under the path."""
        cfg = self.config
        cand = leg.cand
        faded, now = self._faded(cand, leg.support, leg.exclude)
        if faded is not None:
            raise Fallback(faded, "faded")
        leg.support = max(leg.support, now)
        if self._follow_the_map(leg):
            return True
        blocked = goal_blocked(self.costmap.cost_at((cand.x, cand.y)))
        near = math.hypot(cand.x - pose.x, cand.y - pose.y) <= cfg.refine_within_m
        if should_refine(blocked, near, leg, cfg.max_refinements):
            # A goal the new map puts on an obstacle is re-placed by the same peak before giving up.
            new = self._refined(cand, blocked=blocked)
            res = self.plan(new) if new is not None else None
            if res is not None and res.success:
                leg.refinements += 0 if blocked else 1
                leg.moves += 1
                how = "re-placed off the obstacle" if blocked else "refined"
                self._event(f"goal {how} to ({new.x:.2f}, {new.y:.2f}), {moved_m(cand, new):.2f} m from the last")
                self._goal(new, "refined")
                leg.cand, leg.path = new, res.path
                self.follower.reset()
                return True
            if blocked:
                raise Fallback("its goal became occupied in the updated map")
        if not self._path_still_free(leg.path):
            self._event("the map changed under the path: replanning")
            res = self.plan(cand)
            if not res.success:
                raise Fallback(f"replanning failed: {res.reason}")
            leg.path = res.path
            self.follower.reset()
        return False

    def _follow_the_map(self, leg: Leg) -> bool:
        """Move the goal to where the map's instances now place it (a between's gap, the nearest crate),
        when that is elsewhere: the map grows and corrects itself on the way (an instance perceived from
        afar can fade as closer views come in), and its placement supersedes a peak's guess. True: the
        leg starts over with the new goal."""
        if self.referents is None or leg.moves >= 2 * self.config.max_refinements:
            return False
        if self._snaps_sides:
            return False  # the goal is a peak's, only snapped into a side box: refinement follows it
        cands = self.candidates(exclude=leg.exclude)
        if not cands or cands[0].source == "peak":
            return False
        new, cand = cands[0], leg.cand
        if cand.source != "peak" and moved_m(cand, new) <= self.config.goals.min_separation_m:
            return False  # the same placement, drifting: refinement's business
        if self._keeps_gap(cand) and self._same_gap(cand) is not None:
            return False  # its own pair still shows the gap
        if not self.reachable(new):
            return False
        res = self.plan(new)
        if not res.success:
            return False
        leg.moves += 1
        self._event(f"goal moved to where the map's instances place it ({new.source}): ({new.x:.2f}, {new.y:.2f}), "
                    f"{moved_m(cand, new):.2f} m from the last")
        new = replace(new, rank=cand.rank)
        self._goal(new, "refined")
        leg.cand, leg.path = new, res.path
        leg.support = new.score  # what the new place scores fades from, not what the old peak did
        self.follower.reset()
        return True

    def _keeps_gap(self, cand: GoalCandidate) -> bool:
        return cand.source == "gap" and self.config.keep_gap

    def _same_gap(self, cand: GoalCandidate) -> GoalCandidate | None:
        """The gap goal `cand`'s pair shows on the current map (the map's gap goal nearest it, within the
        peak separation), or None when no pair of instances shows a usable gap there any more."""
        sep = self.config.goals.min_separation_m
        gaps = [g for g in self._gaps() if moved_m(cand, g) <= sep]
        return min(gaps, key=lambda g: moved_m(cand, g), default=None)

    def _gaps(self) -> list[GoalCandidate]:
        """Every usable gap of the map's instances (`goals.between_goals`, the specs' order first), placed
        once per map update (`CostMap.frames`; the loop changes the map only by `update_map`) and robot
        pose: the fade check, the map-following and the refinement of one view all ask for them."""
        p = self.env.pose
        at = (self.costmap.frames, p.x, p.y, p.yaw)
        if at != self._gaps_at:
            self._gaps_cached = list(between_goals(self.costmap, self.referents, self._referent[1], p,
                                                   self.config.goals, stop_short_m=self.config.goal_tolerance_m))
            self._gaps_at = at
        return self._gaps_cached

    def _recover(self, leg: Leg, progress: ProgressChecker, recoveries) -> None:
        """No progress: run the next recovery behaviour, look again and replan (Fallback after too many)."""
        cfg = self.config
        if leg.recoveries >= cfg.max_recoveries:
            raise Fallback(f"stuck after {leg.recoveries} recoveries")
        rec = recoveries[leg.recoveries % len(recoveries)]
        leg.recoveries += 1
        self._event(f"no progress for {progress.time_allowance:.0f} s: recovery {rec.name}", "WARN")
        for v, w, dur in rec.commands:
            for _ in range(max(1, round(dur / cfg.control_dt))):
                self._step(v, w)
        progress.reset()
        self.observe_and_ground()
        res = self.plan(leg.cand)
        if not res.success:
            raise Fallback(f"replanning after recovery failed: {res.reason}")
        leg.path = res.path
        self.follower.reset()

    def _refined(self, cand: GoalCandidate, blocked: bool = False) -> GoalCandidate | None:
        """The same peak's goal re-placed on the current map, if it moved by more than 0.1 m.

        Why: a far heatmap's edge pixels land metres apart on the ground, so a goal placed from afar can
        sit on the region's rim; the views taken on the way are closer and weigh more in the fused layer.
        Unless the old goal is `blocked`, the new one must be in straight, free reach of it: a goal on the
        far side of the object is another approach, not a correction (an "at the cone" goal swung
        round the cone three times and the robot clipped it).
        """
        sep = self.config.goals.min_separation_m
        if self._keeps_gap(cand):
            new = self._same_gap(cand)
        else:
            same = [c for c in self.candidates()
                    if math.hypot(c.peak_xy[0] - cand.peak_xy[0], c.peak_xy[1] - cand.peak_xy[1]) < sep]
            new = same[0] if same else None
        if new is None:
            return None
        if moved_m(cand, new) <= 0.1 or not self.reachable(new):
            return None
        if not blocked:
            from planners.traversal import polyline_is_free

            if not polyline_is_free(self._planner_grid(), np.array([[cand.x, cand.y], [new.x, new.y]])):
                return None
        return replace(new, rank=cand.rank)  # the same candidate, re-placed: it keeps its rank

    def _faded(self, cand: GoalCandidate, support: float,
               exclude: list[tuple[float, float]]) -> tuple[str | None, float]:
        """(why to leave `cand` for another peak, or None; its peak's fused score now).

        The score now is the fused layer's best within half the peak separation of the old peak: a
        peak that only drifted within its region has not faded (mapnav.nav.drive.is_fading). The other
        peaks exclude those given up before.
        """
        ratio = self.config.fade_ratio
        if ratio <= 0 or (self._keeps_gap(cand) and self._same_gap(cand) is not None):
            return None, 0.0  # a gap its pair still shows is the map's to move, not the fused layer's
        now = self._peak_score_now(cand)
        if not is_fading(now, support, self.refusal_threshold, ratio):
            return None, now
        others = [c for c in self.candidates(exclude=[*exclude, cand.peak_xy]) if c.score >= self.refusal_threshold]
        if not others:
            return None, now
        return fade_reason(now, support, others[0]), now

    def _peak_score_now(self, cand: GoalCandidate) -> float:
        """The fused layer's best within half the peak separation of `cand`'s peak."""
        return self.costmap.affordance_near(cand.peak_xy, 0.5 * self.config.goals.min_separation_m)

    # ---- perception and the map ----------------------------------------------------------------

    def observe_and_ground(self) -> Heatmap:
        frame = self.env.observe()
        heat = self.grounder.predict(frame, self._instruction)
        self._view_confidence = heat.confidence
        for o in self.observers:
            o.on_frame(frame, heat)
        frozen = self._view_relative in self.config.anchor_frozen and (self.costmap.anchored is not None
                                                                      or self._left_start)
        if frozen:  # the goal keeps the meaning of the views where it was said: this one reveals obstacles only
            self.update_map(frame)
        else:
            ground = self.grounder.predict_ground(frame, self._instruction)  # None: project the image heatmap
            self.update_map(frame, heat.values, ground)
        self._last_ground_t = self.env.time
        if (self._view_relative and not frozen and self.costmap.anchored is None
                and heat.confidence > self._anchor_view[0]):
            # the most confident view before the goal is chosen is the one the goal will be anchored to
            self._anchor_view = (heat.confidence, self.env.time, self.costmap.view_support(self.config.anchor_fraction))
        for o in self.observers:
            o.on_costmap(self.costmap)
        return heat

    def update_map(self, frame, heat_values: np.ndarray | None = None, ground=None) -> None:
        """Fold one view into the maps: obstacles and affordance (the costmap), and where the named
        objects stand (the referent layer, for a between / nearest / farthest / side instruction, and the
        named objects a goal is placed by)."""
        if self.referents is not None or self.named_objects is not None:
            heats = self.grounder.referent_heatmaps(frame, self._instruction)
            if self.referents is not None:
                self.referents.add(frame, heats)
            if self.named_objects is not None and self.named_objects is not self.referents:
                self.named_objects.add(frame, heats)
        self.costmap.update(frame, heat_values, ground)

    def candidates(self, exclude: list[tuple[float, float]] = ()) -> list[GoalCandidate]:
        cfg = self.config.goals
        cands = select_goals(self.costmap, self.env.pose, cfg)
        sep = cfg.min_separation_m
        if self._snaps_sides and cands:
            boxes = side_boxes(self.referents, self._referent[0], self._referent[1][0], self._start, cfg)
            cands = [side_snap(self.costmap, boxes, c, cfg) for c in cands]
        elif self.referents is not None and cands:  # the map's instances place the goal first, the fused peaks after it
            placed = self._referent_goal()
            if placed is not None:
                rest = [c for c in cands if math.hypot(c.peak_xy[0] - placed.x, c.peak_xy[1] - placed.y) >= sep]
                cands = [placed] + [replace(c, rank=k + 1) for k, c in enumerate(rest)]
        return [c for c in cands if all(math.hypot(c.peak_xy[0] - x, c.peak_xy[1] - y) >= sep for x, y in exclude)]

    @property
    def _snaps_sides(self) -> bool:
        """Whether candidates are peaks snapped into the map's side boxes (`goals.side_snap`): a side
        relation mapped for its boxes, and the goal not taken from the boxes alone (side_from_map)."""
        return (self.referents is not None and self._referent[0] in SIDE_RELATIONS
                and not self.config.goals.side_from_map)

    def _unsnapped(self, cand: GoalCandidate) -> GoalCandidate | None:
        """The goal a snapped side candidate (`goals.side_snap`) had before it was snapped: the same
        peak's candidate on the current map; None for any other candidate."""
        if cand.source != "side" or not self._snaps_sides:
            return None
        near = 0.5 * self.config.goals.min_separation_m
        for c in select_goals(self.costmap, self.env.pose, self.config.goals):
            if math.hypot(c.peak_xy[0] - cand.peak_xy[0], c.peak_xy[1] - cand.peak_xy[1]) < near:
                return replace(c, rank=cand.rank)
        return None

    def _referent_goal(self) -> GoalCandidate | None:
        """The goal the map's perceived instances place: the pair's gap for between, beside the instance
        whose centre is nearest / farthest from where the instruction was given for nearest / farthest."""
        relation, cats = self._referent
        cfg = self.config.goals
        if relation == "between":
            gaps = self._gaps()
            return gaps[0] if gaps else None
        if relation in SIDE_RELATIONS:
            return side_goal(self.costmap, self.referents, relation, cats[0], self._start, self.env.pose, cfg)
        found = self.referents.instances(cats[0], cfg.referent_min_evidence, cfg.referent_min_cells)
        if not found:
            return None
        sx, sy = self._start.xy
        rng = [math.hypot(i.footprint.centroid.x - sx, i.footprint.centroid.y - sy) for i in found]
        pick = found[int(np.argmin(rng) if relation == "nearest" else np.argmax(rng))]
        return instance_goal(self.costmap, pick, self.env.pose, cfg)

    def reachable(self, cand: GoalCandidate) -> bool:
        """Whether the candidate's cell connects to the robot's through traversable cells (free,
        inflated or unknown) on the current map: a goal inside a seen enclosure is not worth planning."""
        mine = self.costmap.component(self.env.pose.xy)
        there = self.costmap.component((cand.x, cand.y))
        if mine < 0 or there < 0:  # off the map
            return True
        return mine == 0 or there == mine

    # ---- planning ------------------------------------------------------------------------------

    def _planner_grid(self):
        """The planners' view of the costmap, rebuilt only after the map took a new frame."""
        from planners import GridCostmap

        if self._grid is None or self._grid[0] != self.costmap.frames:  # GridCostmap copies the cost once
            cm = self.costmap
            self._grid = (cm.frames, GridCostmap(cm.cost, cm.origin_xy, cm.resolution))
        return self._grid[1]

    def plan(self, cand: GoalCandidate):
        """A path from the robot's pose to `cand` on the current map (planners.PlanResult); observers
        see every successful plan."""
        from planners import plan

        p = self.env.pose
        problem = (self._planner_grid(), (p.x, p.y, p.yaw), (cand.x, cand.y, None))
        res = plan(*problem, planner=self.config.planner, time_budget_s=self.config.planning_budget_s,
                   seed=self.config.seed)
        if self._search_harder(res, cand):
            # Iteration-bounded, so deterministic; the watchdog grows with the work asked for.
            res = plan(*problem, planner=self.config.planner, seed=self.config.seed,
                       iterations=self.config.replan_iterations, time_budget_s=REPLAN_WATCHDOG_S)
        if res.success:
            for o in self.observers:
                o.on_plan(cand, res.path)
        return res

    def _search_harder(self, res, cand: GoalCandidate) -> bool:
        """Whether a failed plan is worth a longer search: it found no solution (not an invalid start or
        goal, not the watchdog), the planner is bounded by iterations, and the map connects the goal
        to the robot through traversable cells (a goal in a seen enclosure stays unreachable)."""
        from planners.registry import get_planner_spec
        from planners.result import NO_SOLUTION

        if res.success or res.status != NO_SOLUTION or self.config.replan_iterations is None:
            return False
        spec = get_planner_spec(self.config.planner)
        if not spec.counts_iterations or (spec.iterations or 0) >= self.config.replan_iterations:
            return False
        return self.reachable(cand)

    def _path_still_free(self, path: np.ndarray) -> bool:
        from planners.traversal import polyline_is_free

        # Only the part ahead of the robot matters.
        d = np.hypot(path[:, 0] - self.env.pose.x, path[:, 1] - self.env.pose.y)
        ahead = path[int(np.argmin(d)):, :2]
        return polyline_is_free(self._planner_grid(), ahead[:: max(1, len(ahead) // 200)])

    # ---- motion --------------------------------------------------------------------------------

    def _step(self, v: float, omega: float, duration: float | None = None) -> None:
        self.env.step(v, omega, duration or self.config.control_dt)
        p = self.env.pose
        self._result.trajectory.append((round(self.env.time, 4), p.x, p.y, p.yaw))
        for o in self.observers:
            o.on_pose(self.env.time, p.x, p.y, p.yaw, v, omega)
        if self.env.tipped:  # whatever the base was doing: driving, turning to look, recovering
            raise RuntimeError("the robot tipped over")

    def _turn_to(self, yaw: float) -> bool:
        """Rotate in place to `yaw` (proportional, saturated), bounded in time; False when the time is up
        or the base does not turn (TURN_STALL_S of commanded turning without TURN_STALL_RAD of rotation)."""
        stall_steps = max(1, round(TURN_STALL_S / self.config.control_dt))
        yaws: list[float] = []
        for _ in range(int(2 * math.pi / (self.max_omega * self.config.control_dt)) + 20):
            err = wrap_angle(yaw - self.env.pose.yaw)
            if abs(err) < 0.05:
                break
            if self._time_left() <= 0:
                return False
            yaws.append(self.env.pose.yaw)
            if len(yaws) > stall_steps and abs(wrap_angle(yaws[-1] - yaws[-1 - stall_steps])) < TURN_STALL_RAD:
                self._step(0.0, 0.0)
                return False
            self._step(0.0, float(np.clip(2.5 * err, -self.max_omega, self.max_omega)))
        self._step(0.0, 0.0)
        return True

    def _time_left(self) -> float:
        self._check_wall()
        return self.config.max_time_s - self.env.time

    def _check_wall(self) -> None:
        """TimeoutError once the episode has run max_wall_s of wall time (simulated time may stall)."""
        limit = self.config.max_wall_s
        if limit is not None and time.perf_counter() - self._t_wall0 > limit:
            raise TimeoutError(f"wall-clock limit of {limit:.0f} s reached at t={self.env.time:.1f} s simulated")

    # ---- telling observers ---------------------------------------------------------------------

    def _event(self, text: str, level: str = "INFO") -> None:
        self.log(text)
        self._result.events.append(f"t={self.env.time:.1f}s {text}")
        for o in self.observers:
            o.on_event(self.env.time, text, level)

    def _goal(self, cand: GoalCandidate | None, fate: str) -> None:
        for o in self.observers:
            o.on_goal(self.env.time, cand, fate)
