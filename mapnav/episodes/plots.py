"""Matplotlib (Agg) figures of an evaluation: a top-down view per failed episode, success by relation.

The top-down view draws, in world metres: obstacles, the goal region, the first heatmap laid on the
ground (each ground pixel of the start frame at its world position, coloured by heat), every planned
path, the driven trajectory, the start and where the robot stopped.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _fill(ax, geom, **kw) -> None:
    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty or g.geom_type != "Polygon":
            continue
        x, y = g.exterior.xy
        ax.fill(x, y, **kw)


def plot_episode(path: Path, world, region, start, trajectory_xy: np.ndarray, planned_paths, start_frame,
                 first_heat: np.ndarray | None, row: dict) -> Path:
    """Write a PNG top-down view of one episode to `path`; trajectory_xy [T, 2] world metres."""
    import cv2

    from mapnav.tasks.masks import ground_mask

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=100)
    try:
        _fill(ax, world.obstacles, color="0.35", alpha=0.9, lw=0)
        for o in world.objects:
            if o.flat:
                _fill(ax, o.footprint(), color=o.rgb, alpha=0.35, lw=0)
        if region.present and not region.empty:
            _fill(ax, region.geometry, color="tab:green", alpha=0.35, lw=0)
        if first_heat is not None:
            on_ground, xy = ground_mask(start_frame)  # bool [H, W], float [H, W, 2]
            heat = first_heat
            if heat.shape != on_ground.shape:
                heat = cv2.resize(heat, (on_ground.shape[1], on_ground.shape[0]), interpolation=cv2.INTER_LINEAR)
            keep = on_ground & (heat > 0.05)
            vs, us = np.nonzero(keep)
            step = max(1, len(vs) // 4000)
            ax.scatter(xy[vs[::step], us[::step], 0], xy[vs[::step], us[::step], 1], c=heat[vs[::step], us[::step]],
                       cmap="turbo", vmin=0, vmax=1, s=2, alpha=0.6, lw=0)
        for i, p in enumerate(planned_paths):
            ax.plot(p[:, 0], p[:, 1], color="tab:cyan", lw=1.2, ls="--", label="planned" if i == 0 else None)
        ax.plot(trajectory_xy[:, 0], trajectory_xy[:, 1], color="tab:orange", lw=2, label="driven")
        ax.plot([start.x], [start.y], "o", color="k", label="start")
        ax.arrow(start.x, start.y, 0.6 * np.cos(start.yaw), 0.6 * np.sin(start.yaw), width=0.03, color="k")
        ax.plot([trajectory_xy[-1, 0]], [trajectory_xy[-1, 1]], "X", color="tab:red", ms=9, label="stopped")
        x0, y0, x1, y1 = world.bounds
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_title(f"{row['id']} [{row['grounder']}]: {row['outcome']}\n{row['instruction']!r}", fontsize=9)
        ax.set_xlabel(f"x (m) | {row['reason'][:90]}", fontsize=7)
        ax.legend(loc="upper right", fontsize=7)
        path.parent.mkdir(parents=True, exist_ok=True)
        _savefig_atomic(fig, path)
    finally:
        plt.close(fig)
    return path


def _savefig_atomic(fig, path: Path) -> None:
    """PNG beside `path`, renamed into place: an interrupted run leaves no half-written plot."""
    from mapnav.fileio import atomic_write

    atomic_write(path, lambda f: fig.savefig(f, format="png"))


def plot_success_by_relation(path: Path, per_grounder: dict[str, dict[str, dict]]) -> Path:
    """Bar chart: success rate per relation, one bar group per grounder ({grounder: {relation: row}})."""
    plt = _pyplot()
    relations = sorted({r for table in per_grounder.values() for r in table})
    fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * len(relations) + 2), 4), dpi=100)
    try:
        n = max(1, len(per_grounder))
        width = 0.8 / n
        x = np.arange(len(relations))
        for k, (g, table) in enumerate(sorted(per_grounder.items())):
            vals = [table.get(r, {}).get("success") or 0.0 for r in relations]
            ax.bar(x + (k - (n - 1) / 2) * width, vals, width, label=g)
        ax.set_xticks(x, relations, rotation=30, ha="right")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success")
        ax.legend(fontsize=8)
        fig.tight_layout()
        path.parent.mkdir(parents=True, exist_ok=True)
        _savefig_atomic(fig, path)
    finally:
        plt.close(fig)
    return path
