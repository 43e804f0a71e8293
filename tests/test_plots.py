"""Eval plots: the title tells the robot's own "reached its goal" from the episode's "succeeded", and the
view frames what the episode touched, the true goal region included."""

from __future__ import annotations

import numpy as np
import pytest

from mapnav.episodes.plots import _view_box, plot_episode, verdict


def _row(**kw) -> dict:
    row = {"id": "e", "grounder": "g", "instruction": "go to the chair", "expect": "reach", "outcome": "reached",
           "success": False, "distance_to_region": 0.0, "collisions": 0, "reason": "r", "goal_xy": [1.0, 2.0]}
    row.update(kw)
    return row


@pytest.mark.parametrize("row, words", [
    (_row(success=True), "succeeded: reached its goal, inside the true region"),
    (_row(distance_to_region=1.234), "failed: reached its own goal, 1.23 m outside the true region"),
    (_row(collisions=2), "failed: reached its goal in the true region, but collided 2 time(s)"),
    (_row(outcome="refused", goal_xy=None), "failed: refused, although the target is there"),
    (_row(outcome="failed"), "failed: never reached a goal"),
    (_row(expect="refuse", outcome="refused", success=True), "succeeded: refused, and the target is absent"),
    (_row(expect="refuse", outcome="reached"), "failed: drove to a goal of its own although the target is absent"),
])
def test_verdict_words(row, words):
    assert verdict(row) == words


def test_a_reached_failure_never_reads_as_success():
    v = verdict(_row(distance_to_region=0.03))
    assert v.startswith("failed:") and "reached its own goal" in v and "succeeded" not in v


def test_plot_frames_the_episode_and_its_true_region(tmp_path):
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.phrasings import parse
    from mapnav.tasks.regions import evaluate

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset()
        start = env.pose
        frame = env.observe()
    region = evaluate(parse("free space between the sweepers"), world, start)
    assert region.present and not region.empty
    traj = np.array([[start.x, start.y], [start.x + 1.0, start.y + 0.2]])
    box = _view_box(world, region, start, traj, [], None)
    rx0, ry0, rx1, ry1 = region.geometry.bounds
    wx0, wy0, wx1, wy1 = world.bounds
    assert box[0] <= min(start.x, rx0) and box[2] >= rx1 and box[1] <= ry0 and box[3] >= ry1
    assert wx0 <= box[0] and box[2] <= wx1 and wy0 <= box[1] and box[3] <= wy1
    assert box[2] - box[0] >= 6.0 - 1e-9 or box[2] - box[0] == wx1 - wx0

    out = tmp_path / "plots" / "e.png"
    heat = np.zeros(frame.shape, np.float32)
    heat[150:, 100:140] = 0.9
    plot_episode(out, world, region, start, traj, [traj], frame, heat, _row(distance_to_region=0.8))
    import cv2

    img = cv2.imread(str(out))
    assert img is not None and img.shape[0] > 300 and img.shape[1] > 300
    assert not list(out.parent.glob("*.tmp")) and not list(out.parent.glob(".*"))


def test_a_ring_is_filled_with_its_hole_left_open():
    """A room's walls are a polygon with a hole: the inside must not be drawn as obstacle."""
    from shapely.geometry import Point

    from mapnav.episodes.plots import _fill, _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(2, 2), dpi=50)
    try:
        ax.set_position([0, 0, 1, 1])
        ax.set_xlim(-2, 2)
        ax.set_ylim(-2, 2)
        ax.axis("off")
        _fill(ax, Point(0, 0).buffer(2.0).difference(Point(0, 0).buffer(1.5)), color="0.35")
        fig.canvas.draw()
        px = np.asarray(fig.canvas.buffer_rgba())[..., :3]  # [100, 100, 3]
        assert (px[50, 50] == 255).all()  # the hole: background
        assert (px[50, 94] < 120).all()  # the ring: obstacle grey
    finally:
        plt.close(fig)
