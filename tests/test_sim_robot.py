"""The diff-drive base in real PyBullet: tracks (v, omega), counts collisions, is deterministic, rejects bad starts."""

from __future__ import annotations

import math

import pytest

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D, wrap_angle
from mapnav.sim.env import SimEnv
from mapnav.sim.robot import MAX_OMEGA, MAX_V
from mapnav.sim.world import World, world_from_yaml

OPEN = World(name="open", kind="outdoor", bounds=(-20, -20, 20, 20), start=(0.0, 0.0, 0.0))
WALLED = world_from_yaml(
    """
name: walled
kind: indoor
bounds: [0, 0, 6, 4]
perimeter: {}
start: [1.0, 2.0, 0.0]
objects:
  - {category: box, pose: [4.5, 3.2, 0.0]}
""",
    "walled.yaml",
)


def _measure(env: SimEnv, v: float, omega: float, settle: float = 0.5, window: float = 2.0):
    """Mean (v, omega) from the pose track over `window` s after `settle` s of the same command."""
    env.reset(Pose2D(0.0, 0.0, 0.0))
    env.step(v, omega, settle)
    dist, turn, prev = 0.0, 0.0, env.pose
    for _ in range(round(window / 0.05)):
        cur = env.step(v, omega, 0.05)
        heading = math.atan2(cur.y - prev.y, cur.x - prev.x)
        sign = 1.0 if math.cos(heading - prev.yaw) >= 0 else -1.0
        dist += sign * prev.distance_to(cur)
        turn += wrap_angle(cur.yaw - prev.yaw)
        prev = cur
    return dist / window, turn / window


@pytest.mark.parametrize("v, omega", [(0.5, 0.0), (0.3, 0.8), (-0.25, 0.0), (0.2, -1.2), (0.0, 1.0)])
def test_tracks_commanded_velocity_within_10_percent(v, omega):
    with SimEnv(OPEN) as env:
        v_meas, w_meas = _measure(env, v, omega)
        assert abs(v_meas - v) <= 0.1 * abs(v) + 0.01, (v, v_meas)
        assert abs(w_meas - omega) <= 0.1 * abs(omega) + 0.01, (omega, w_meas)
        v_inst, w_inst = env.robot.velocity()
        assert abs(v_inst - v) <= 0.1 * abs(v) + 0.02 and abs(w_inst - omega) <= 0.1 * abs(omega) + 0.02
        assert not env.tipped and env.collisions == 0


def test_commands_are_clamped():
    with SimEnv(OPEN) as env:
        assert env.robot.command(5.0, -9.0) == (MAX_V, -MAX_OMEGA)
        v_meas, w_meas = _measure(env, 5.0, 0.0)
        assert abs(v_meas - MAX_V) <= 0.1 * MAX_V


def test_time_advances_with_physics():
    with SimEnv(OPEN) as env:
        env.step(0.2, 0.0, 0.5)
        env.step(0.2, 0.0)
        assert env.time == pytest.approx(0.6)
        env.reset()
        assert env.time == 0.0 and env.pose.distance_to(Pose2D(0, 0, 0)) < 1e-3


def test_driving_into_a_wall_counts_collisions():
    with SimEnv(WALLED) as env:
        env.reset(Pose2D(1.0, 1.0, math.pi))  # facing the x = 0 wall, 0.8 m from contact
        for _ in range(40):
            env.step(0.5, 0.0)
        assert env.collisions == 1 and env.in_contact
        assert env.pose.x > 0.15  # the wall stopped the base
        for _ in range(10):
            env.step(-0.5, 0.0)  # back off
        assert not env.in_contact
        for _ in range(15):
            env.step(0.5, 0.0)  # and hit it again: a second episode
        assert env.collisions == 2
        assert not env.tipped


def test_free_driving_counts_no_collisions():
    with SimEnv(WALLED) as env:
        for _ in range(20):
            env.step(0.4, 0.3)
        assert env.collisions == 0 and not env.in_contact


def test_same_commands_give_the_same_poses():
    def run() -> list[tuple[float, float, float]]:
        with SimEnv(WALLED) as env:
            return [env.step(0.5, 0.6 * math.sin(k / 5)).as_tuple() for k in range(40)]

    assert run() == run()


@pytest.mark.parametrize(
    "start, words",
    [
        (Pose2D(float("nan"), 1.0, 0.0), "NaN"),
        (Pose2D(1.0, 1.0, float("inf")), "NaN or infinite"),
        (Pose2D(9.0, 1.0, 0.0), "outside"),
        (Pose2D(4.5, 3.2, 0.0), "obstacle"),
        (Pose2D(0.1, 2.0, 0.0), "obstacle"),
    ],
)
def test_bad_start_poses_are_rejected(start, words):
    with SimEnv(WALLED) as env:
        with pytest.raises(MapnavError, match=words) as info:
            env.reset(start)
        assert "\n" not in str(info.value)


def test_gui_without_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(MapnavError, match="DISPLAY"):
        SimEnv(OPEN, gui=True)
