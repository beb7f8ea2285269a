"""Frames of one robot in its world: what the Gymnasium environments render and what replays
are made of (matplotlib, Agg renderer, no pyplot).

A :class:`FrameDrawer` draws a layout's fixed geometry once (walls, obstacles, lights, the
exploration grid) and then, for each frame, the robot's body and heading, each sensor's ray
coloured by its reading (dark: 0, bright yellow: 1023), the box and a caption line (the step,
and whatever the caller adds, e.g. the circuit's output word). :meth:`FrameDrawer.rgb` returns
the picture as an [H, W, 3] uint8 array.
"""

from __future__ import annotations

import math

import numpy as np

from sim.bodies import RobotSpec
from sim.geometry import rect_corners
from sim.plot import draw_obstacles
from sim.world import Layout

#: how the rays are coloured: a reading of 0 at the low end, 1023 at the high end
RAY_COLORMAP = "inferno"
#: how long a light sensor's ray is drawn, as a multiple of the body radius
LIGHT_RAY_RADII = 1.5


def sensor_segments(robot: RobotSpec, pose) -> np.ndarray:
    """Return each sensor's ray in the world frame, [m, 2, 2] (start and end points, m): IR rays
    are as long as the sensor's range, light rays :data:`LIGHT_RAY_RADII` body radii."""
    x, y, th = (float(v) for v in pose)
    c, s = math.cos(th), math.sin(th)
    out = np.zeros((len(robot.sensors), 2, 2))
    for j, sen in enumerate(robot.sensors):
        mx, my = x + c * sen.x - s * sen.y, y + s * sen.x + c * sen.y
        length = sen.range if sen.kind == "ir" else LIGHT_RAY_RADII * robot.radius
        a = th + sen.direction
        out[j] = ((mx, my), (mx + length * math.cos(a), my + length * math.sin(a)))
    return out


class FrameDrawer:
    """Draws frames of *robot* in *layout* at *size* pixels (width, height) and *dpi*; *bounds*
    (x0, y0, x1, y1) the part of the world shown (default: the layout's drawing bounds)."""

    def __init__(self, robot: RobotSpec, layout: Layout, *, size: tuple[int, int] = (400, 400), dpi: int = 100,
                 bounds: tuple[float, float, float, float] | None = None):
        # a bare Figure with an Agg canvas renders off screen and leaves pyplot's state alone
        from matplotlib import colormaps
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure
        from matplotlib.patches import Circle, Polygon, Rectangle

        self.robot, self.layout = robot, layout
        self.fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.88))
        self.ax = ax
        lay = layout
        if lay.grid is not None:
            g = lay.grid
            cw, ch = g.width / g.nx, g.height / g.ny
            self._cells = []
            for j in range(g.ny):
                for i in range(g.nx):
                    cell = Rectangle((g.x + i * cw, g.y + j * ch), cw, ch, color="0.88", lw=0, visible=False)
                    ax.add_patch(cell)
                    self._cells.append(cell)
        else:
            self._cells = []
        draw_obstacles(ax, lay)
        for light in lay.lights:
            ax.plot([light.x], [light.y], marker="*", color="gold", markersize=14, markeredgecolor="darkorange")
        self._box = None
        if lay.box is not None:
            self._box = Polygon(rect_corners(lay.box), closed=True, facecolor="burlywood", edgecolor="tab:brown", lw=1.2)
            ax.add_patch(self._box)
        self._trail, = ax.plot([], [], color="tab:blue", lw=0.6, alpha=0.6)
        self._cmap = colormaps[RAY_COLORMAP]
        self._rays = LineCollection([], linewidths=2.0)
        ax.add_collection(self._rays)
        self._body = Circle((0, 0), robot.radius, facecolor="lightsteelblue", edgecolor="tab:blue", lw=1.2, zorder=3)
        ax.add_patch(self._body)
        self._heading, = ax.plot([], [], color="navy", lw=1.5, zorder=4)
        self._caption = self.fig.text(0.5, 0.95, "", ha="center", va="center", fontsize=9, family="monospace")
        x0, y0, x1, y1 = bounds if bounds is not None else lay.bounds
        pad = 0.03 * max(x1 - x0, y1 - y0)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, y1 + pad)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        self._trail_xy: list[tuple[float, float]] = []

    def artists(self) -> list:
        """Return the artists a frame changes (for matplotlib's animation blitting)."""
        return [self._trail, self._rays, self._body, self._heading, self._caption] + ([self._box] if self._box else [])

    def draw(self, pose, readings, *, box=None, visited=None, caption: str = "", trail=None) -> list:
        """Update the frame: *pose* (x, y, heading), *readings* [m] raw (0 ... 1023), *box* its
        centre (x, y) or (x, y, angle), or None, *visited* the grid squares visited (bool, or None), *caption* the
        line above the arena, *trail* [k, 2] past positions (None keeps a trail of the poses
        drawn so far). Returns the changed artists."""
        x, y, th = (float(v) for v in pose)
        self._body.center = (x, y)
        r = self.robot.radius
        self._heading.set_data([x, x + r * math.cos(th)], [y, y + r * math.sin(th)])
        segs = sensor_segments(self.robot, pose)
        values = np.clip(np.asarray(readings, dtype=np.float64)[:len(segs)] / 1023.0, 0.0, 1.0)
        self._rays.set_segments(list(segs))
        self._rays.set_colors(self._cmap(0.15 + 0.85 * values))  # type: ignore[arg-type]  # RGBA rows, as matplotlib takes them
        if trail is None:
            self._trail_xy.append((x, y))
            trail = self._trail_xy
        trail = np.asarray(trail, dtype=np.float64).reshape(-1, 2)
        self._trail.set_data(trail[:, 0], trail[:, 1])
        if self._box is not None and box is not None:
            assert self.layout.box is not None  # the box patch is drawn for a layout with a box only
            w, h = self.layout.box[2], self.layout.box[3]
            a = float(box[2]) if len(box) > 2 else self.layout.box[4]
            self._box.set_xy(rect_corners((float(box[0]), float(box[1]), w, h, a)))
        if visited is not None:
            for cell, on in zip(self._cells, np.asarray(visited, dtype=bool)):
                cell.set_visible(bool(on))
        self._caption.set_text(caption)
        return self.artists()

    def rgb(self) -> np.ndarray:
        """Render the current frame; return it as an [H, W, 3] uint8 array."""
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()
