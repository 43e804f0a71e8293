"""The robot: a differential-drive base of our own, described by a URDF generated in code.

Why our own: husky.urdf is skid-steer and reaches only 30-60 % of a commanded turn rate; a two-wheel
base with frictionless casters tracks (v, omega) closely under VELOCITY_CONTROL.

Geometry (base frame = the point between the wheel axles, x forward, y left, z up):
a cylinder of radius `ROBOT_RADIUS` (0.2 m), two driven wheels on the y axis, two frictionless
caster spheres fore and aft, and a thin mast (visual only) up to just below the camera.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path

from mapnav.geometry import Pose2D
from mapnav.sim.world import ROBOT_RADIUS

MAX_V = 0.6  # m/s, forward speed limit (both directions)
MAX_OMEGA = 1.5  # rad/s, turn-rate limit
WHEEL_RADIUS = 0.08  # m
WHEEL_WIDTH = 0.04  # m
WHEEL_SEPARATION = 0.34  # m, between the wheel centres (outer edge stays inside ROBOT_RADIUS)
WHEEL_MAX_TORQUE = 20.0  # N m, motor force for VELOCITY_CONTROL
MAST_TOP = 0.85  # m above the ground; the camera sits above it (see CameraConfig.mount_height)
TIP_ANGLE = math.radians(30.0)  # roll or pitch beyond this counts as tipped over

_BASE_BOTTOM = 0.02  # m above the axle
_BASE_HEIGHT = 0.2
_CASTER_RADIUS = 0.03
_CASTER_X = 0.14


def _inertia_cylinder(mass: float, r: float, h: float) -> str:
    ixx = mass * (3 * r * r + h * h) / 12.0
    izz = mass * r * r / 2.0
    return f'<inertia ixx="{ixx:.6f}" iyy="{ixx:.6f}" izz="{izz:.6f}" ixy="0" ixz="0" iyz="0"/>'


def robot_urdf() -> str:
    """The URDF text of the base (deterministic: the same text every call)."""
    r, h = ROBOT_RADIUS, _BASE_HEIGHT
    zc = _BASE_BOTTOM + h / 2
    mast_len = MAST_TOP - WHEEL_RADIUS - (_BASE_BOTTOM + h)
    mast_z = _BASE_BOTTOM + h + mast_len / 2
    caster_z = _CASTER_RADIUS - WHEEL_RADIUS  # sphere bottom touches the ground
    wheel = (
        f'<geometry><cylinder radius="{WHEEL_RADIUS}" length="{WHEEL_WIDTH}"/></geometry>'
    )
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="mapnav_diffdrive">',
        '<material name="body"><color rgba="0.25 0.3 0.38 1"/></material>',
        '<material name="dark"><color rgba="0.08 0.08 0.08 1"/></material>',
        '<material name="mast"><color rgba="0.7 0.7 0.72 1"/></material>',
        '<link name="base_link">',
        f'<inertial><origin xyz="0 0 0"/><mass value="8.0"/>{_inertia_cylinder(8.0, r, h)}</inertial>',
        f'<visual><origin xyz="0 0 {zc}"/><geometry><cylinder radius="{r}" length="{h}"/></geometry>'
        '<material name="body"/></visual>',
        f'<visual><origin xyz="0 0 {mast_z}"/><geometry><cylinder radius="0.02" length="{mast_len}"/>'
        '</geometry><material name="mast"/></visual>',
        f'<collision><origin xyz="0 0 {zc}"/><geometry><cylinder radius="{r}" length="{h}"/></geometry>'
        '</collision>',
        '</link>',
    ]
    for side, y in (("left", WHEEL_SEPARATION / 2), ("right", -WHEEL_SEPARATION / 2)):
        parts += [
            f'<link name="{side}_wheel">',
            f'<inertial><mass value="0.5"/>{_inertia_cylinder(0.5, WHEEL_RADIUS, WHEEL_WIDTH)}</inertial>',
            f'<visual><origin rpy="1.5707963 0 0"/>{wheel}<material name="dark"/></visual>',
            f'<collision><origin rpy="1.5707963 0 0"/>{wheel}</collision>',
            '</link>',
            f'<joint name="{side}_wheel_joint" type="continuous"><parent link="base_link"/>'
            f'<child link="{side}_wheel"/><origin xyz="0 {y} 0"/><axis xyz="0 1 0"/></joint>',
        ]
    for name, x in (("front_caster", _CASTER_X), ("rear_caster", -_CASTER_X)):
        sphere = f'<geometry><sphere radius="{_CASTER_RADIUS}"/></geometry>'
        parts += [
            f'<link name="{name}">',
            '<inertial><mass value="0.1"/><inertia ixx="0.00004" iyy="0.00004" izz="0.00004" '
            'ixy="0" ixz="0" iyz="0"/></inertial>',
            f'<visual>{sphere}<material name="dark"/></visual>',
            f'<collision>{sphere}</collision>',
            '</link>',
            f'<joint name="{name}_joint" type="fixed"><parent link="base_link"/><child link="{name}"/>'
            f'<origin xyz="{x} 0 {caster_z}"/></joint>',
        ]
    parts.append("</robot>")
    return "\n".join(parts)


def robot_urdf_path() -> Path:
    """Write the URDF once to a cache file named by its content hash (atomic), return the path."""
    text = robot_urdf()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    cache = Path(tempfile.gettempdir()) / "mapnav-urdf"
    cache.mkdir(parents=True, exist_ok=True)
    path = cache / f"diffdrive-{digest}.urdf"
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=cache, suffix=".urdf.tmp")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


class DiffDriveRobot:
    """The base in one PyBullet client: commands (v, omega), reports its pose and measured velocity."""

    def __init__(self, client_id: int, pose: Pose2D) -> None:
        from mapnav.sim.bullet import pybullet
        p = pybullet()

        self._p = p
        self._cid = client_id
        self.body_id = p.loadURDF(
            str(robot_urdf_path()), basePosition=self._position(pose),
            baseOrientation=p.getQuaternionFromEuler((0, 0, pose.yaw)), physicsClientId=client_id,
        )
        names = {
            p.getJointInfo(self.body_id, j, physicsClientId=client_id)[1].decode(): j
            for j in range(p.getNumJoints(self.body_id, physicsClientId=client_id))
        }
        self._left, self._right = names["left_wheel_joint"], names["right_wheel_joint"]
        for j in (names["front_caster_joint"], names["rear_caster_joint"]):
            p.changeDynamics(self.body_id, j, lateralFriction=0.0, rollingFriction=0.0,
                             spinningFriction=0.0, physicsClientId=client_id)
        for j in (self._left, self._right):
            p.changeDynamics(self.body_id, j, lateralFriction=1.2, physicsClientId=client_id)
        self.command(0.0, 0.0)

    @staticmethod
    def _position(pose: Pose2D) -> tuple[float, float, float]:
        return (float(pose.x), float(pose.y), WHEEL_RADIUS + 1e-3)

    def command(self, v: float, omega: float) -> tuple[float, float]:
        """Set wheel velocities for (v m/s, omega rad/s), clamped to MAX_V / MAX_OMEGA; returns the clamped pair."""
        v = max(-MAX_V, min(MAX_V, float(v)))
        omega = max(-MAX_OMEGA, min(MAX_OMEGA, float(omega)))
        half = WHEEL_SEPARATION / 2
        wheel_rates = ((v - omega * half) / WHEEL_RADIUS, (v + omega * half) / WHEEL_RADIUS)  # rad/s
        self._p.setJointMotorControlArray(
            self.body_id, [self._left, self._right], self._p.VELOCITY_CONTROL,
            targetVelocities=wheel_rates, forces=[WHEEL_MAX_TORQUE] * 2, physicsClientId=self._cid,
        )
        return v, omega

    def pose(self) -> Pose2D:
        pos, orn = self._p.getBasePositionAndOrientation(self.body_id, physicsClientId=self._cid)
        yaw = self._p.getEulerFromQuaternion(orn)[2]
        return Pose2D(float(pos[0]), float(pos[1]), float(yaw))

    def velocity(self) -> tuple[float, float]:
        """Measured (forward speed along the heading m/s, yaw rate rad/s)."""
        lin, ang = self._p.getBaseVelocity(self.body_id, physicsClientId=self._cid)
        yaw = self.pose().yaw
        return float(lin[0] * math.cos(yaw) + lin[1] * math.sin(yaw)), float(ang[2])

    def reset(self, pose: Pose2D) -> None:
        """Teleport to a pose, at rest, with the wheels stopped."""
        p, cid = self._p, self._cid
        p.resetBasePositionAndOrientation(self.body_id, self._position(pose),
                                          p.getQuaternionFromEuler((0, 0, pose.yaw)), physicsClientId=cid)
        p.resetBaseVelocity(self.body_id, (0, 0, 0), (0, 0, 0), physicsClientId=cid)
        for j in range(p.getNumJoints(self.body_id, physicsClientId=cid)):
            p.resetJointState(self.body_id, j, 0.0, 0.0, physicsClientId=cid)
        self.command(0.0, 0.0)

    def is_tipped(self) -> bool:
        _, orn = self._p.getBasePositionAndOrientation(self.body_id, physicsClientId=self._cid)
        roll, pitch, _ = self._p.getEulerFromQuaternion(orn)
        return abs(roll) > TIP_ANGLE or abs(pitch) > TIP_ANGLE
