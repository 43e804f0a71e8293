"""A picture of a world: the robot's start camera view beside a top-down map, for `mapnav show`.

The map shows the bounds, walls, paths, object footprints (filled with their colour, labelled by id),
the robot at its start pose and its camera's horizontal field of view as a wedge. The PNG is written to
a temporary file in the target directory and renamed, so a failure never leaves half a file.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mapnav.fileio import atomic_write, check_writable_file
from mapnav.geometry import Pose2D
from mapnav.sim.camera import CameraConfig
from mapnav.sim.world import ROBOT_RADIUS, World


def start_view(world: World, camera: CameraConfig = CameraConfig()) -> np.ndarray:
    """uint8 [H, W, 3]: what the robot's camera sees at the world's start pose."""
    from mapnav.sim.env import SimEnv

    with SimEnv(world, camera=camera) as env:
        return env.observe().rgb


def _fill(ax, geom, **kw) -> None:
    """Fill a shapely (Multi)Polygon on a matplotlib axis."""
    polys = getattr(geom, "geoms", [geom])
    for poly in polys:
        if poly.is_empty:
            continue
        xs, ys = poly.exterior.xy
        ax.fill(xs, ys, **kw)


def draw_map(ax, world: World, start: Pose2D, camera: CameraConfig = CameraConfig()) -> None:
    """Top-down map of `world` in world metres (x right, y up) on a matplotlib axis."""
    from matplotlib.patches import Circle, Rectangle, Wedge

    x0, y0, x1, y1 = world.bounds
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=world.floor_colour, edgecolor="black",
                           linewidth=1.0, linestyle="--", alpha=0.35, zorder=0))
    for path in world.paths:
        _fill(ax, path.line().buffer(path.width / 2), color=path.colour, alpha=0.9, zorder=1)
        xs, ys = zip(*path.points)
        ax.plot(xs, ys, color="black", linewidth=0.6, linestyle=":", zorder=2)
        ax.annotate(f"path {path.id}", path.points[0], fontsize=6, color="black", zorder=6)
    for wall in world.all_walls():
        _fill(ax, wall.footprint(), color="dimgray", zorder=3)
    for obj in world.objects:
        _fill(ax, obj.footprint(), facecolor=obj.rgb, edgecolor="black", linewidth=0.5,
              alpha=0.5 if obj.flat else 1.0, zorder=2 if obj.flat else 4)
        ax.annotate(obj.id, obj.xy, fontsize=6, ha="center", va="center", zorder=7,
                    bbox=dict(boxstyle="round,pad=0.15", facecolor="white", alpha=0.7, linewidth=0))
    reach = max(4.0, min(15.0, 0.4 * math.hypot(x1 - x0, y1 - y0)))
    yaw_deg = math.degrees(start.yaw)
    half = camera.hfov_deg / 2
    ax.add_patch(Wedge((start.x, start.y), reach, yaw_deg - half, yaw_deg + half, facecolor="gold",
                       alpha=0.25, edgecolor="orange", zorder=5))
    ax.add_patch(Circle((start.x, start.y), ROBOT_RADIUS, facecolor="royalblue", edgecolor="black", zorder=6))
    ax.arrow(start.x, start.y, 0.6 * math.cos(start.yaw), 0.6 * math.sin(start.yaw), width=0.05,
             color="black", zorder=6)
    margin = 0.5
    ax.set_xlim(x0 - margin, x1 + margin)
    ax.set_ylim(y0 - margin, y1 + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, linewidth=0.3, alpha=0.5)


def save_show_png(world: World, out: str | Path, camera: CameraConfig = CameraConfig()) -> Path:
    """Render the start view and the map side by side into `out` (PNG, written atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    out = Path(out)
    check_writable_file(out)
    rgb = start_view(world, camera)
    fig = Figure(figsize=(12, 5.6), dpi=110)
    ax_view, ax_map = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.25]})
    ax_view.imshow(rgb)
    ax_view.set_title(f"start camera view ({camera.width}x{camera.height}, hfov {camera.hfov_deg:g} deg)")
    ax_view.axis("off")
    draw_map(ax_map, world, world.start_pose, camera)
    ax_map.set_title(f"{world.name} ({world.kind}, {len(world.objects)} objects)", fontsize=10)
    fig.tight_layout()
    return atomic_write(out, lambda f: fig.savefig(f, format="png"))
