"""Trajectory pictures in the style of the paper's figures 6b and 9b (matplotlib, Agg renderer).

The arena's walls, the obstacles, the box (where it started, dashed, and where it ended), the
lights and the exploration grid (visited squares shaded) are drawn to scale, and the robot as a
circle outline with a heading tick every few steps along its path. PNG or SVG, chosen by the
file extension; the file is written atomically (a temporary file beside it, then a rename).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sim.files import write_atomically
from sim.geometry import rect_corners

FORMATS = (".png", ".svg")


def draw_obstacles(ax, lay) -> None:
    """Draw the walls, round obstacles and blocks of layout *lay* on the matplotlib axes *ax*
    (the fixed part of the world, the same in a trajectory picture and a replay's frames)."""
    # late: matplotlib costs start-up time and only drawing needs it
    from matplotlib.patches import Circle, Polygon

    for x1, y1, x2, y2 in lay.walls:
        ax.plot([x1, x2], [y1, y2], color="black", lw=2, solid_capstyle="round")
    for cx, cy, r in lay.circles:
        ax.add_patch(Circle((cx, cy), r, facecolor="0.55", edgecolor="black", lw=1))
    for rect in lay.rects:
        ax.add_patch(Polygon(rect_corners(rect), closed=True, facecolor="0.55", edgecolor="black", lw=1))


def plot_trajectory(rollout, path, robot: int = 0, *, every: int = 5, title: str | None = None,
                    dpi: int = 150) -> Path:
    """Draw robot *robot* of a :class:`~sim.rollout.Rollout` in its world and save it to *path*.

    *every*: draw the body every that many steps (and at the start and end). Returns the path
    written. The extension (.png or .svg) picks the format.
    """
    # a bare Figure (no pyplot) renders PNG with Agg and SVG with the SVG backend, and leaves
    # the caller's interactive backend alone
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle

    target = Path(path)
    if target.suffix.lower() not in FORMATS:
        raise ValueError(f"plot files must end in {' or '.join(FORMATS)}, got {target.name!r}")
    batch = rollout.batch
    lay = batch.layouts[robot]
    radius = batch.robots[robot].radius
    poses = rollout.poses[:, robot]
    fig = Figure(figsize=(6, 6 * (lay.bounds[3] - lay.bounds[1]) / max(lay.bounds[2] - lay.bounds[0], 1e-9)))
    ax = fig.add_subplot()
    if lay.grid is not None:
        g = lay.grid
        cw, ch = g.width / g.nx, g.height / g.ny
        visited = batch.visited[robot]
        for j in range(g.ny):
            for i in range(g.nx):
                if visited[j * g.nx + i]:
                    ax.add_patch(Rectangle((g.x + i * cw, g.y + j * ch), cw, ch, color="0.88", lw=0))
        for i in range(g.nx + 1):
            ax.plot([g.x + i * cw] * 2, [g.y, g.y + g.height], color="0.8", lw=0.4)
        for j in range(g.ny + 1):
            ax.plot([g.x, g.x + g.width], [g.y + j * ch] * 2, color="0.8", lw=0.4)
    draw_obstacles(ax, lay)
    if lay.box is not None:
        ax.add_patch(Polygon(rect_corners(lay.box), closed=True, fill=False, edgecolor="tab:brown", lw=1, ls="--"))
        end = rollout.boxes[-1, robot]
        moved = (end[0], end[1]) + tuple(lay.box[2:])
        ax.add_patch(Polygon(rect_corners(moved), closed=True, facecolor="burlywood", edgecolor="tab:brown", lw=1.2))
        ax.plot(rollout.boxes[:, robot, 0], rollout.boxes[:, robot, 1], color="tab:brown", lw=0.6)
    for light in lay.lights:
        ax.plot([light.x], [light.y], marker="*", color="gold", markersize=14, markeredgecolor="darkorange")
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", lw=0.6, alpha=0.6)
    steps = sorted(set(range(0, len(poses), max(1, int(every)))) | {len(poses) - 1})
    for t in steps:
        x, y, th = poses[t]
        ax.add_patch(Circle((x, y), radius, fill=False, edgecolor="tab:blue", lw=1.2 if t in (0, len(poses) - 1) else 0.7))
        ax.plot([x, x + radius * math.cos(th)], [y, y + radius * math.sin(th)], color="tab:blue", lw=0.7)
    x0, y0, x1, y1 = lay.bounds
    pad = 0.03 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    bumps = int(np.asarray(rollout.records["bump"][:, robot]).sum())
    ax.set_title(title if title is not None else f"{batch.robots[robot].name}, {len(poses) - 1} steps, {bumps} bumps")
    fig.tight_layout()
    return write_atomically(target, lambda tmp: fig.savefig(tmp, format=target.suffix[1:].lower(), dpi=dpi))
