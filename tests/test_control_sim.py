"""The follower and the mapping on the real PyBullet robot and camera."""

import math

import numpy as np
import pytest

from mapnav.control import GoalChecker, RegulatedPurePursuit
from mapnav.geometry import Pose2D
from mapnav.goals import GoalSelectionConfig, select_goals
from mapnav.mapping import CostMap, project_heatmap
from mapnav.mapping.costmap import CELL_FREE, CELL_OCCUPIED
from mapnav.sim.robot import MAX_OMEGA, MAX_V
from mapnav.sim.world import world_from_yaml

WORLD = """
name: mapping_test
kind: indoor
bounds: [0.0, 0.0, 8.0, 6.0]
start: [1.0, 3.0, 0.0]
objects:
  - {id: crate, category: box, pose: [3.5, 3.0, 0.0], size: [0.6, 0.6, 0.5]}
"""


@pytest.fixture(scope="module")
def env():
    from mapnav.sim.env import SimEnv

    with SimEnv(world_from_yaml(WORLD)) as e:
        yield e


def test_follower_drives_the_real_robot_to_waypoints(env):
    env.reset(Pose2D(1.0, 1.0, 0.0))
    waypoints = [(3.0, 1.0), (3.0, 2.2), (1.5, 2.2)]
    pts = [np.array([1.0, 1.0])]
    for a, b in zip([(1.0, 1.0)] + waypoints[:-1], waypoints):
        n = int(math.dist(a, b) / 0.05)
        pts += [np.array(a) + (np.array(b) - a) * k / n for k in range(1, n + 1)]
    path = np.array(pts)
    ctl, check = RegulatedPurePursuit(MAX_V, MAX_OMEGA), GoalChecker(0.25)
    passed = set()
    for _ in range(600):  # 60 s at 10 Hz
        pose = env.pose
        for k, w in enumerate(waypoints):
            if math.hypot(pose.x - w[0], pose.y - w[1]) < 0.3:
                passed.add(k)
        if check.is_reached(pose, waypoints[-1]):
            break
        v, w = ctl.compute_command(pose, path)
        env.step(v, w, 0.1)
    assert check.is_reached(env.pose, waypoints[-1])
    assert passed == {0, 1, 2}
    assert env.collisions == 0


def test_real_frame_projects_and_maps_the_crate(env):
    env.reset(Pose2D(1.0, 3.0, 0.0))
    f = env.observe()
    crate_id = next(b for b, name in f.body_names.items() if name == "crate")
    mask = f.seg == crate_id
    assert mask.sum() > 200
    xy, w = project_heatmap(mask.astype(np.float32), f, min_value=0.5)
    # Pixels on the crate land on its footprint boundary: the face at x = 3.2 (or its top).
    assert len(xy) > 100
    assert np.all((xy[:, 0] > 3.15) & (xy[:, 0] < 3.85) & (np.abs(xy[:, 1] - 3.0) < 0.35))
    cm = CostMap.from_bounds(env.world.bounds, margin=0.5)
    cm.update(f, mask.astype(np.float32))
    i, j = cm.world_to_cell((3.21, 3.0))
    assert cm.occupancy[i, j] == CELL_OCCUPIED
    i, j = cm.world_to_cell((2.5, 3.0))
    assert cm.occupancy[i, j] == CELL_FREE
    [g, *_] = select_goals(cm, f.robot_pose, GoalSelectionConfig(k=2))
    assert abs(g.peak_xy[0] - 3.2) < 0.2 and g.x < 3.2 - 0.2  # in front of the crate
