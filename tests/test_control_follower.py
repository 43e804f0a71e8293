import math

import numpy as np
import pytest

from mapnav.control import (
    FollowerConfig, GoalChecker, ProgressChecker, RegulatedPurePursuit, back_up, default_recoveries, spin, wait,
)
from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D, wrap_angle

MAX_V, MAX_OMEGA = 0.6, 1.5
DT = 0.05


def _unicycle(pose: Pose2D, v: float, omega: float, dt: float = DT) -> Pose2D:
    """Exact arc integration of a unicycle."""
    if abs(omega) < 1e-9:
        return Pose2D(pose.x + v * dt * math.cos(pose.yaw), pose.y + v * dt * math.sin(pose.yaw), pose.yaw)
    r = v / omega
    yaw = pose.yaw + omega * dt
    return Pose2D(pose.x + r * (math.sin(yaw) - math.sin(pose.yaw)),
                  pose.y - r * (math.cos(yaw) - math.cos(pose.yaw)), wrap_angle(yaw))


def _drive(path, start: Pose2D, t_max=60.0, obstacle_distance=None):
    ctl = RegulatedPurePursuit(MAX_V, MAX_OMEGA)
    check = GoalChecker(0.25)
    pose, t, trace = start, 0.0, []
    while t < t_max:
        v, w = ctl.compute_command(pose, path, obstacle_distance)
        assert abs(v) <= MAX_V + 1e-9 and abs(w) <= MAX_OMEGA + 1e-9
        trace.append((pose.x, pose.y, v, w))
        if check.is_reached(pose, tuple(path[-1])) and abs(v) < 1e-9 and abs(w) < 1e-3:
            break
        pose = _unicycle(pose, v, w)
        t += DT
    return pose, t, np.array(trace)


def _densify(waypoints, step=0.05):
    pts = [np.asarray(waypoints[0], float)]
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        a, b = np.asarray(a, float), np.asarray(b, float)
        n = max(1, int(np.linalg.norm(b - a) / step))
        pts += [a + (b - a) * k / n for k in range(1, n + 1)]
    return np.array(pts)


def test_reaches_waypoints_of_an_l_shaped_path():
    path = _densify([(0, 0), (3, 0), (3, 2.5), (1, 3)])
    pose, t, trace = _drive(path, Pose2D(0, 0, 0))
    assert math.hypot(pose.x - 1, pose.y - 3) <= 0.25
    assert t < 40
    # Stays near the path: every visited point within 0.3 m of it.
    d = np.min(np.linalg.norm(trace[:, None, :2] - path[None], axis=2), axis=1)
    assert d.max() < 0.3
    assert trace[:, 2].max() > 0.4  # actually cruises on the straights


def test_rotates_in_place_when_the_path_starts_behind():
    path = _densify([(0, 0), (-2, 0)])
    ctl = RegulatedPurePursuit(MAX_V, MAX_OMEGA)
    v, w = ctl.compute_command(Pose2D(0, 0, 0), path)
    assert v == 0.0 and abs(w) == pytest.approx(1.2)
    pose, _, _ = _drive(path, Pose2D(0, 0, 0))
    assert math.hypot(pose.x + 2, pose.y) <= 0.25


def test_turns_to_the_final_yaw_of_a_3d_path():
    path = _densify([(0, 0), (2, 0)])
    path = np.concatenate([path, np.full((len(path), 1), math.pi / 2)], axis=1)
    pose, _, _ = _drive(path, Pose2D(0, 0, 0))
    assert math.hypot(pose.x - 2, pose.y) <= 0.25
    assert abs(wrap_angle(pose.yaw - math.pi / 2)) < 0.05


def test_speed_is_regulated_near_obstacles_and_the_goal():
    path = _densify([(0, 0), (5, 0)])
    free = RegulatedPurePursuit(MAX_V, MAX_OMEGA)
    for _ in range(5):
        v_free, _ = free.compute_command(Pose2D(1, 0, 0), path)
    near = RegulatedPurePursuit(MAX_V, MAX_OMEGA)
    v_near, _ = near.compute_command(Pose2D(1, 0, 0), path, obstacle_distance=0.3)
    assert v_free == pytest.approx(0.5) and v_near == pytest.approx(0.25)
    v_goal, _ = RegulatedPurePursuit(MAX_V, MAX_OMEGA).compute_command(Pose2D(4.7, 0, 0), path)
    assert v_goal == pytest.approx(0.5 * 0.3 / 0.6, abs=0.02)


def test_curvature_regulation_slows_tight_arcs():
    ctl = RegulatedPurePursuit(MAX_V, MAX_OMEGA, FollowerConfig(use_velocity_scaled_lookahead=False))
    th = np.linspace(0, math.pi, 60)
    arc = np.stack([0.5 * np.sin(th), 0.5 - 0.5 * np.cos(th)], 1)  # radius 0.5 m
    v, w = ctl.compute_command(Pose2D(0, 0, 0), arc)
    assert 0 < v < 0.5 and w > 0


def test_progress_checker_flags_a_stuck_robot():
    pc = ProgressChecker(required_movement=0.1, time_allowance=5.0)
    pose = Pose2D(0, 0, 0)
    t = 0.0
    for _ in range(40):  # moving at 0.1 m/s: never stuck
        assert not pc.is_stuck(pose, t)
        pose, t = Pose2D(pose.x + 0.05, 0, 0), t + 0.5
    stuck_at = None
    for _ in range(30):  # pushing against a wall: jitters 1 cm
        if pc.is_stuck(Pose2D(pose.x + 0.01 * (_ % 2), 0, 0), t):
            stuck_at = t
            break
        t += 0.5
    assert stuck_at is not None and 4.5 < stuck_at - 20.0 <= 5.5  # last real move at t = 19.5
    pc.reset()
    assert not pc.is_stuck(pose, t)


def test_goal_checker_tolerances():
    g = GoalChecker(0.25)
    assert g.is_reached(Pose2D(1.2, 0, 0), Pose2D(1.0, 0.1, 0))
    assert not g.is_reached(Pose2D(1.3, 0, 0), (1.0, 0.0))
    gy = GoalChecker(0.25, yaw_tolerance=0.2)
    assert not gy.is_reached(Pose2D(1.0, 0, 0.5), (1.0, 0.0, 0.0))
    assert gy.is_reached(Pose2D(1.0, 0, 0.1), (1.0, 0.0, 0.0))


def test_recoveries_are_finite_and_do_what_they_say():
    pose = Pose2D(0, 0, 0)
    for v, w, dur in back_up(0.3, 0.15).commands:
        n = round(dur / DT)
        for _ in range(n):
            pose = _unicycle(pose, v, w)
    assert pose.x == pytest.approx(-0.3, abs=0.01)
    (v, w, dur), = spin(-math.pi / 2, 1.0).commands
    assert v == 0 and w == -1.0 and dur == pytest.approx(math.pi / 2)
    assert wait(2.0).duration == 2.0
    recs = default_recoveries(MAX_V, MAX_OMEGA)
    assert [r.name for r in recs] == ["spin", "back_up", "wait"]
    assert all(abs(c[0]) <= MAX_V and abs(c[1]) <= MAX_OMEGA and c[2] > 0 for r in recs for c in r.commands)
    with pytest.raises(MapnavError):
        back_up(distance=-1)
