"""`SimEnv`: one world in its own PyBullet client, with the robot and its camera.

The only simulator surface the rest of mapnav uses: reset to a start pose, observe a `Frame`, step
(v, omega) for a duration at 240 Hz, read pose / time / collisions. Deterministic: the same world,
start and command sequence give the same poses (own client, fixed step, deterministic pair order).
"""

from __future__ import annotations

import math
import os

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.sim.builder import Scene, build_world
from mapnav.sim.camera import Camera, CameraConfig
from mapnav.sim.frame import Frame
from mapnav.sim.robot import DiffDriveRobot
from mapnav.sim.world import ROBOT_RADIUS, World

PHYSICS_HZ = 240
ROBOT = "robot"
_SETTLE_STEPS = 12  # physics steps after a reset so the base rests on its wheels (not counted as time)


class SimEnv:
    """A context manager owning a PyBullet client (DIRECT unless gui=True and $DISPLAY is set)."""

    def __init__(self, world: World, gui: bool = False, camera: CameraConfig = CameraConfig()) -> None:
        from mapnav.sim.bullet import pybullet
        p = pybullet()

        if gui and not os.environ.get("DISPLAY"):
            raise MapnavError("--gui needs a display ($DISPLAY is not set); run without it for headless mode")
        self._p = p
        self.world = world
        self.client_id = p.connect(p.GUI if gui else p.DIRECT)
        if self.client_id < 0:
            raise MapnavError("could not start a PyBullet client")
        cid = self.client_id
        p.setPhysicsEngineParameter(fixedTimeStep=1.0 / PHYSICS_HZ, deterministicOverlappingPairs=1,
                                    physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        self.scene: Scene = build_world(world, cid)
        start = world.start_pose
        self.robot = DiffDriveRobot(cid, start)
        self.body_names = {**self.scene.body_names, self.robot.body_id: ROBOT}
        self.camera = Camera(cid, camera)
        self._time = 0.0
        self._collisions = 0
        self._touching: set[int] = set()
        self.reset()

    # ---- lifecycle ------------------------------------------------------------------------------

    def __enter__(self) -> "SimEnv":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.client_id is not None and self.client_id >= 0:
            try:
                self._p.disconnect(physicsClientId=self.client_id)
            finally:
                self.client_id = None  # type: ignore[assignment]

    # ---- control --------------------------------------------------------------------------------

    def check_start(self, start: Pose2D) -> None:
        """Raise MapnavError with one line if `start` is not a pose the robot can stand at."""
        vals = (start.x, start.y, start.yaw)
        if not all(math.isfinite(float(v)) for v in vals):
            raise MapnavError(f"start pose {vals} has a NaN or infinite value")
        x0, y0, x1, y1 = self.world.bounds
        if not (x0 <= start.x <= x1 and y0 <= start.y <= y1):
            raise MapnavError(
                f"start ({start.x:.2f}, {start.y:.2f}) is outside world {self.world.name!r} bounds "
                f"[{x0}, {y0}, {x1}, {y1}]"
            )
        if not self.world.is_free(start.x, start.y):
            raise MapnavError(
                f"start ({start.x:.2f}, {start.y:.2f}) is inside or too close to an obstacle in world "
                f"{self.world.name!r} (the robot needs {ROBOT_RADIUS:.1f} m clearance)"
            )

    def reset(self, start: Pose2D | None = None) -> None:
        """Put the robot at `start` (default: the world's start), at rest; time and collisions go to 0."""
        start = self.world.start_pose if start is None else start
        self.check_start(start)
        self.robot.reset(start)
        for _ in range(_SETTLE_STEPS):
            self._p.stepSimulation(physicsClientId=self.client_id)
        self._time = 0.0
        self._collisions = 0
        self._touching = self._obstacle_contacts()

    def observe(self) -> Frame:
        return self.camera.capture(self.robot.pose(), self._time, self.body_names)

    def _obstacle_contacts(self) -> set[int]:
        contacts = self._p.getContactPoints(bodyA=self.robot.body_id, physicsClientId=self.client_id)
        return {c[2] for c in contacts if c[2] in self.scene.obstacle_ids}

    def step(self, v: float, omega: float, duration: float = 0.1) -> Pose2D:
        """Drive (v, omega) for `duration` seconds of physics; count new contacts with obstacles."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise MapnavError(f"command (v={v}, omega={omega}) must be finite")
        if not (math.isfinite(duration) and duration > 0):
            raise MapnavError(f"step duration must be positive, got {duration}")
        self.robot.command(v, omega)
        n = max(1, round(duration * PHYSICS_HZ))
        for _ in range(n):
            self._p.stepSimulation(physicsClientId=self.client_id)
            touching = self._obstacle_contacts()
            self._collisions += len(touching - self._touching)  # a new contact episode per body
            self._touching = touching
        self._time += n / PHYSICS_HZ
        return self.robot.pose()

    # ---- state ----------------------------------------------------------------------------------

    @property
    def pose(self) -> Pose2D:
        return self.robot.pose()

    @property
    def time(self) -> float:
        return self._time

    @property
    def collisions(self) -> int:
        return self._collisions

    @property
    def in_contact(self) -> bool:
        """Whether the robot touches an obstacle right now."""
        return bool(self._touching)

    @property
    def tipped(self) -> bool:
        return self.robot.is_tipped()
