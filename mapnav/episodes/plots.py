"""Matplotlib (Agg) figures of an evaluation: a top-down view per failed episode, success by relation.

The top-down view draws, in world metres: obstacles, the first heatmap laid on the ground (each ground
pixel of the start frame at its world position, coloured by heat), the goal's true region outlined
above it, every planned path, the driven trajectory, the start, the goal the robot chose and where it
stopped. The title gives the verdict in words that tell the robot's own "reached its goal" from the
episode's "succeeded" (its goal inside the true region).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from mapnav.fileio import atomic_write


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _fill(ax, geom, **kw) -> None:
    """Fill every polygon in `geom`, leaving its holes open (a room's walls are a ring, not a slab)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath
    from shapely.geometry.polygon import orient

    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty or g.geom_type != "Polygon":
            continue
        g = orient(g, 1.0)  # exterior counter-clockwise, holes clockwise: the fill rule cuts the holes out
        rings = [MplPath(np.asarray(r.coords)[:, :2], closed=True) for r in (g.exterior, *g.interiors)]
        ax.add_patch(PathPatch(MplPath.make_compound_path(*rings), **kw))


def _outline(ax, geom, **kw) -> None:
    """The boundary of every polygon in `geom`, holes included."""
    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty or g.geom_type != "Polygon":
            continue
        for ring in (g.exterior, *g.interiors):
            x, y = ring.xy
            ax.plot(x, y, **kw)


def _view_box(world, region, start, trajectory_xy, planned_paths, goal_xy, margin: float = 1.5,
              min_side: float = 6.0) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1): what the episode touched (start, trajectory, plans, its goal, the true region)
    with a margin, inside the world's bounds, so a small region in a large world is not a speck."""
    pts = [np.asarray([[start.x, start.y]]), np.asarray(trajectory_xy)[:, :2]]
    pts += [np.asarray(p)[:, :2] for p in planned_paths]
    if goal_xy:
        pts.append(np.asarray([goal_xy], dtype=float))
    if region.present and not region.empty:
        rx0, ry0, rx1, ry1 = region.geometry.bounds
        pts.append(np.asarray([[rx0, ry0], [rx1, ry1]]))
    a = np.concatenate(pts)
    lo, hi = a.min(axis=0) - margin, a.max(axis=0) + margin
    grow = np.maximum(0.0, min_side - (hi - lo)) / 2
    lo, hi = lo - grow, hi + grow
    wx0, wy0, wx1, wy1 = world.bounds
    return (max(lo[0], wx0), max(lo[1], wy0), min(hi[0], wx1), min(hi[1], wy1))


def verdict(row: dict) -> str:
    """One line: whether the episode succeeded and what the robot did, from a results row."""
    outcome, ok = row["outcome"], bool(row["success"])
    if row["expect"] == "refuse":
        if ok:
            return "succeeded: refused, and the target is absent"
        did = "drove to a goal of its own" if outcome == "reached" else "did not refuse"
        return f"failed: {did} although the target is absent"
    if ok:
        return "succeeded: reached its goal, inside the true region"
    if outcome == "reached":
        d = row.get("distance_to_region")
        if d is None:
            return "failed: reached its own goal, but the true region is empty"
        if d > 0:
            return f"failed: reached its own goal, {d:.2f} m outside the true region"
        if row.get("collisions"):
            return f"failed: reached its goal in the true region, but collided {row['collisions']} time(s)"
        return "failed: reached its goal in the true region, but not within the time limit"
    if outcome == "refused":
        return "failed: refused, although the target is there"
    return "failed: never reached a goal"


def plot_episode(path: Path, world, region, start, trajectory_xy: np.ndarray, planned_paths, start_frame,
                 first_heat: np.ndarray | None, row: dict) -> Path:
    """Write a PNG top-down view of one episode to `path`; trajectory_xy [T, 2] world metres."""
    import cv2

    from mapnav.tasks.masks import ground_mask

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=100)
    try:
        handles: list = []  # legend entries with no plotted line of their own
        _fill(ax, world.obstacles, color="0.35", alpha=0.9, lw=0)
        for o in world.objects:
            if o.flat:
                _fill(ax, o.footprint(), color=o.rgb, alpha=0.35, lw=0)
        if first_heat is not None:
            on_ground, xy = ground_mask(start_frame)  # bool [H, W], float [H, W, 2]
            heat = first_heat
            if heat.shape != on_ground.shape:
                heat = cv2.resize(heat, (on_ground.shape[1], on_ground.shape[0]), interpolation=cv2.INTER_LINEAR)
            keep = on_ground & (heat > 0.05)
            vs, us = np.nonzero(keep)
            step = max(1, len(vs) // 4000)
            sc = ax.scatter(xy[vs[::step], us[::step], 0], xy[vs[::step], us[::step], 1],
                            c=heat[vs[::step], us[::step]], cmap="turbo", vmin=0, vmax=1, s=2, alpha=0.6, lw=0)
            fig.colorbar(sc, ax=ax, fraction=0.035, pad=0.02).set_label("first view's heatmap on the ground", fontsize=7)
        if region.present and not region.empty:
            # Above the heat (which may cover it), outlined, so where the robot should have gone is plain.
            # Hatched, unlike the flat objects' solid fills.
            _fill(ax, region.geometry, fill=False, hatch="////", edgecolor="darkgreen", lw=0, zorder=3)
            _outline(ax, region.geometry, color="darkgreen", lw=2.0, zorder=3)
            from matplotlib.patches import Patch

            handles.append(Patch(fill=False, hatch="////", edgecolor="darkgreen", lw=2.0, label="true goal region"))
        for i, p in enumerate(planned_paths):
            ax.plot(p[:, 0], p[:, 1], color="tab:cyan", lw=1.2, ls="--", label="planned" if i == 0 else None)
        ax.plot(trajectory_xy[:, 0], trajectory_xy[:, 1], color="tab:orange", lw=2, label="driven")
        ax.plot([start.x], [start.y], "o", color="k", label="start")
        ax.arrow(start.x, start.y, 0.6 * np.cos(start.yaw), 0.6 * np.sin(start.yaw), width=0.03, color="k")
        if row.get("goal_xy"):
            gx, gy = row["goal_xy"]
            ax.plot([gx], [gy], "*", color="magenta", ms=13, mec="k", mew=0.6, label="its goal", zorder=5)
        ax.plot([trajectory_xy[-1, 0]], [trajectory_xy[-1, 1]], "X", color="tab:red", ms=9, label="stopped", zorder=5)
        x0, y0, x1, y1 = _view_box(world, region, start, trajectory_xy, planned_paths, row.get("goal_xy"))
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        if not region.present or region.empty:
            note = "no true goal region: the target is absent" if not region.present else "the true goal region is empty"
            ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=7)
        ax.set_title(f"{row['id']} [{row['grounder']}]\n{verdict(row)}\n{row['instruction']!r}", fontsize=9)
        reason = textwrap.shorten(f"robot: {row['outcome']}: {row['reason']}", 240, placeholder=" ...")
        ax.set_xlabel("x (m)\n" + "\n".join(textwrap.wrap(reason, 110)), fontsize=7)
        ax.set_ylabel("y (m)")
        handles = ax.get_legend_handles_labels()[0] + handles
        ax.legend(handles=handles, loc="best", fontsize=7, framealpha=0.8)
        _save_png(fig, path)
    finally:
        plt.close(fig)
    return path


def _save_png(fig, path: Path) -> None:
    """Lay the figure out and write it as a PNG beside `path`, renamed into place (the folder made if
    needed): an interrupted run leaves no half-written plot."""
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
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
        _save_png(fig, path)
    finally:
        plt.close(fig)
    return path
