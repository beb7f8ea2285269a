"""Replays: one robot's trial, step by step, as an animation (GIF, MP4) or a self-contained
HTML page that plays it (inline SVG and a few lines of JavaScript, nothing fetched).

Every frame shows the world, the robot's body and heading, its path so far, each sensor's ray
coloured by its reading (dark: 0, bright: 1023), the box where there is one, and a caption with
the step and the controller's output word and wheel commands of that step. GIF frames are
drawn by :class:`sim.frames.FrameDrawer` and written by matplotlib's Pillow writer, MP4 by its
ffmpeg writer (when an ``ffmpeg`` program is installed). Files are written atomically.
"""

from __future__ import annotations

import errno
import html
import json
import logging
import math
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.bodies import RobotSpec
from sim.files import write_atomically
from sim.frames import FrameDrawer, LIGHT_RAY_RADII, RAY_COLORMAP
from sim.geometry import rect_corners
from sim.world import Layout

FORMATS = (".gif", ".mp4", ".html")
#: the smallest side (m) of the part of the world a replay shows
MIN_VIEW = 0.5
#: how many colours the HTML player's ray palette has
PALETTE_SIZE = 32


@dataclass
class Replay:
    """One robot's trial: *poses* [T+1, 3] (x, y, heading), *readings* [T+1, m] raw readings at
    each pose, *boxes* [T+1, 3] (x, y, angle) or None, *words* [T] the output word (motor-table
    index) of each step, or -1 where the step got wheel commands, *commands* [T, 2] the wheel
    commands, and a *title*."""

    robot: RobotSpec
    layout: Layout
    poses: np.ndarray
    readings: np.ndarray
    boxes: np.ndarray | None
    words: np.ndarray
    commands: np.ndarray
    title: str = ""
    dt: float = 0.1

    @property
    def steps(self) -> int:
        """The number of steps (frames - 1)."""
        return len(self.poses) - 1

    def view(self) -> tuple[float, float, float, float]:
        """Return the part of the world to show (x0, y0, x1, y1): the square around what the trial
        covers (the robot's path and sensor reach, the box's path), at least :data:`MIN_VIEW` m
        across, and no larger than the world's drawing bounds."""
        reach = max([self.robot.radius * 3] + [math.hypot(s.x, s.y) + s.range for s in self.robot.sensors
                                               if s.kind == "ir"])
        xs, ys = self.poses[:, 0], self.poses[:, 1]
        lo = [xs.min() - reach, ys.min() - reach]
        hi = [xs.max() + reach, ys.max() + reach]
        if self.boxes is not None:
            assert self.layout.box is not None  # box positions are kept for a layout with a box only
            half = 0.5 * max(self.layout.box[2], self.layout.box[3]) + reach
            lo = [min(lo[0], self.boxes[:, 0].min() - half), min(lo[1], self.boxes[:, 1].min() - half)]
            hi = [max(hi[0], self.boxes[:, 0].max() + half), max(hi[1], self.boxes[:, 1].max() + half)]
        bx0, by0, bx1, by1 = self.layout.bounds
        side = min(max(hi[0] - lo[0], hi[1] - lo[1], MIN_VIEW), max(bx1 - bx0, by1 - by0))
        out = []
        for a, b, wa, wb in ((lo[0], hi[0], bx0, bx1), (lo[1], hi[1], by0, by1)):
            c = 0.5 * (a + b)
            start = min(max(c - 0.5 * side, wa), wb - side) if wb - wa >= side else 0.5 * (wa + wb) - 0.5 * side
            out.append((start, start + side))
        return out[0][0], out[1][0], out[0][1], out[1][1]

    def caption(self, t: int) -> str:
        """Return frame *t*'s caption: the step, and the word and commands of the step it starts."""
        text = f"step {t}/{self.steps}  t = {t * self.dt:4.1f} s"
        if t < self.steps:
            w = int(self.words[t])
            left, right = self.commands[t]
            word = f"word {w} ({w:03b})  " if w >= 0 else ""
            text += f"   {word}wheels {left:+.2f} {right:+.2f}"
        return text


def replay_from_rollout(rollout, robot: int = 0, title: str = "") -> Replay:
    """Return the :class:`Replay` of robot *robot* of a :class:`sim.rollout.Rollout` that kept its
    readings (``sensors``); the last pose shows the last readings seen."""
    if rollout.sensors is None:
        raise ValueError("the rollout kept no sensor readings")
    batch = rollout.batch
    poses = np.asarray(rollout.poses[:, robot], dtype=np.float64)
    raw = np.asarray(rollout.sensors[:, robot], dtype=np.int64)
    readings = np.concatenate([raw, raw[-1:]], axis=0) if len(raw) else np.zeros((1, batch.m), np.int64)
    lay = batch.layouts[robot]
    boxes = None
    if lay.box is not None:
        centres = np.asarray(rollout.boxes[:, robot], dtype=np.float64)
        boxes = np.concatenate([centres, np.full((len(centres), 1), lay.box[4])], axis=1)
    words = np.asarray(rollout.indices[:, robot], dtype=np.int64) if rollout.indices is not None \
        else np.full(len(poses) - 1, -1, np.int64)
    commands = np.asarray(rollout.commands[:, robot], dtype=np.float64) if rollout.commands is not None \
        else np.zeros((len(poses) - 1, 2))
    m = len(batch.robots[robot].sensors)
    return Replay(batch.robots[robot], lay, poses, readings[:, :m], boxes, words, commands, title, batch.dt)


def write_replay(replay: Replay, path, *, fps: float | None = None, size: tuple[int, int] = (480, 480)) -> Path:
    """Write *replay* to *path*: ``.gif``, ``.mp4`` or ``.html`` by its extension; return the path.

    *fps*: frames per second (default: real time, one frame a control step). Raises ValueError
    for another extension, or for MP4 when no ffmpeg program is installed.
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"a replay must end in {', '.join(FORMATS)}, got {target.name!r}")
    fps = fps if fps is not None else 1.0 / replay.dt
    if suffix == ".html":
        page = replay_page(replay, fps=fps)
        return write_atomically(target, lambda tmp: tmp.write_text(page, encoding="utf-8"))
    from matplotlib import animation  # matplotlib only for the video formats

    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ValueError("MP4 replays need the ffmpeg program (e.g. apt-get install ffmpeg); "
                         "write a .gif or .html replay instead")
    drawer = FrameDrawer(replay.robot, replay.layout, size=size, bounds=replay.view())
    # matplotlib takes a float frame rate (the stubs say int): 1 / dt need not be whole
    writer = (animation.PillowWriter(fps=fps) if suffix == ".gif"  # type: ignore[arg-type]
              else animation.FFMpegWriter(fps=fps, codec="libx264"))  # type: ignore[arg-type]

    def frame(t):
        box = replay.boxes[t] if replay.boxes is not None else None
        return drawer.draw(replay.poses[t], replay.readings[t], box=box, caption=replay.caption(t),
                           trail=replay.poses[:t + 1, :2])

    def save(tmp: Path) -> None:
        # the writers pick the format from the name, so the frames go to a name that keeps the
        # real extension, which then replaces the temporary file; the animation is made here, once
        # the temporary file could be made (one made and never saved warns as it is dropped)
        staged = tmp.with_name(tmp.name.removesuffix(".tmp"))
        anim = animation.FuncAnimation(drawer.fig, frame, frames=range(replay.steps + 1), blit=False, repeat=False)
        quiet = logging.getLogger("matplotlib.animation")
        level = quiet.level
        quiet.setLevel(logging.ERROR)  # a failing ffmpeg's own output is logged over many lines
        try:
            anim.save(str(staged), writer=writer, dpi=drawer.fig.dpi)
            os.replace(staged, tmp)
        except subprocess.CalledProcessError as err:
            if err.__context__ is not None and not isinstance(err.__context__, Exception):
                raise err.__context__ from None  # Ctrl-C or SIGTERM, which also stopped ffmpeg
            said = [line.strip() for line in _text(err.stderr).splitlines() if line.strip()]
            why = f": {said[-1]}" if said else ""
            raise OSError(errno.EIO, f"ffmpeg could not write the video (exit status {err.returncode}){why}",
                          str(target)) from None
        finally:
            quiet.setLevel(level)
            staged.unlink(missing_ok=True)

    return write_atomically(target, save)


def _text(output) -> str:
    """A subprocess's captured output as text (it may be bytes, text or None)."""
    if isinstance(output, bytes):
        return output.decode("utf-8", "replace")
    return output or ""


# ----------------------------------------------------------------------------- the HTML player
def _palette() -> list[str]:
    # late: matplotlib costs start-up time and only drawing needs it
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    cmap = colormaps[RAY_COLORMAP]
    return [to_hex(cmap(0.15 + 0.85 * k / (PALETTE_SIZE - 1))) for k in range(PALETTE_SIZE)]


def _round(a, digits: int = 5):
    return np.round(np.asarray(a, dtype=np.float64), digits).tolist()


def replay_data(replay: Replay) -> dict:
    """Return what the HTML player needs as plain JSON data (lengths in m, angles in rad)."""
    r = replay.robot
    sensors = [[s.x, s.y, s.direction, s.range if s.kind == "ir" else LIGHT_RAY_RADII * r.radius] for s in r.sensors]
    return {
        "radius": r.radius, "sensors": _round(sensors, 6), "poses": _round(replay.poses),
        "readings": np.asarray(replay.readings, dtype=np.int64).tolist(),
        "boxes": _round(replay.boxes) if replay.boxes is not None else None,
        "box_size": list(replay.layout.box[2:4]) if replay.layout.box is not None else None,
        "captions": [replay.caption(t) for t in range(replay.steps + 1)],
        "palette": _palette(),
    }


def _world_svg(lay: Layout) -> str:
    x0, y0, x1, y1 = lay.bounds
    w = max(x1 - x0, y1 - y0)
    line = 0.006 * w
    parts = []
    for cx, cy, r in lay.circles:
        parts.append(f'<circle cx="{cx:.5f}" cy="{cy:.5f}" r="{r:.5f}" fill="#8c8c8c" stroke="#000" '
                     f'stroke-width="{line / 2:.5f}"/>')
    for rect in lay.rects:
        pts = " ".join(f"{px:.5f},{py:.5f}" for px, py in rect_corners(rect))
        parts.append(f'<polygon points="{pts}" fill="#8c8c8c" stroke="#000" stroke-width="{line / 2:.5f}"/>')
    for ax, ay, bx, by in lay.walls:
        parts.append(f'<line x1="{ax:.5f}" y1="{ay:.5f}" x2="{bx:.5f}" y2="{by:.5f}" stroke="#000" '
                     f'stroke-width="{line:.5f}" stroke-linecap="round"/>')
    for light in lay.lights:
        parts.append(f'<circle cx="{light.x:.5f}" cy="{light.y:.5f}" r="{0.02 * w:.5f}" fill="gold" '
                     f'stroke="darkorange" stroke-width="{line / 2:.5f}"/>')
    return "\n".join(parts)


_STYLE = """<style>
.circuitc-replay { display: inline-block; font-family: sans-serif; font-size: 0.85em; }
.circuitc-replay svg { display: block; background: #fff; border: 1px solid #ccc; }
.circuitc-replay .rp-controls { display: flex; gap: 0.5em; align-items: center; margin-top: 0.3em; }
.circuitc-replay .rp-controls input { flex: 1; }
.circuitc-replay .rp-caption { font-family: monospace; white-space: pre; margin-top: 0.2em; }
</style>"""

_SCRIPT = """(function () {
  var d = DATA, root = document.getElementById(ID), NS = "http://www.w3.org/2000/svg";
  var body = root.querySelector(".rp-body"), head = root.querySelector(".rp-head");
  var trail = root.querySelector(".rp-trail"), box = root.querySelector(".rp-box");
  var slider = root.querySelector("input"), button = root.querySelector("button");
  var caption = root.querySelector(".rp-caption"), raysGroup = root.querySelector(".rp-rays");
  var rays = d.sensors.map(function () {
    var l = document.createElementNS(NS, "line");
    l.setAttribute("stroke-width", d.radius / 6); l.setAttribute("stroke-linecap", "round");
    raysGroup.appendChild(l); return l;
  });
  var last = d.poses.length - 1, t = 0, timer = null;
  slider.max = last;
  function show(k) {
    t = k; var p = d.poses[k], x = p[0], y = p[1], th = p[2], c = Math.cos(th), s = Math.sin(th);
    body.setAttribute("cx", x); body.setAttribute("cy", y); body.setAttribute("visibility", "visible");
    head.setAttribute("x1", x); head.setAttribute("y1", y);
    head.setAttribute("x2", x + d.radius * c); head.setAttribute("y2", y + d.radius * s);
    d.sensors.forEach(function (sen, j) {
      var mx = x + c * sen[0] - s * sen[1], my = y + s * sen[0] + c * sen[1], a = th + sen[2];
      var v = Math.max(0, Math.min(1023, d.readings[k][j]));
      rays[j].setAttribute("x1", mx); rays[j].setAttribute("y1", my);
      rays[j].setAttribute("x2", mx + sen[3] * Math.cos(a)); rays[j].setAttribute("y2", my + sen[3] * Math.sin(a));
      rays[j].setAttribute("stroke", d.palette[Math.round(v / 1023 * (d.palette.length - 1))]);
    });
    trail.setAttribute("points", d.poses.slice(0, k + 1).map(function (q) { return q[0] + "," + q[1]; }).join(" "));
    if (d.boxes) {
      var b = d.boxes[k], w = d.box_size[0] / 2, h = d.box_size[1] / 2, bc = Math.cos(b[2]), bs = Math.sin(b[2]);
      box.setAttribute("points", [[w, h], [-w, h], [-w, -h], [w, -h]].map(function (q) {
        return (b[0] + bc * q[0] - bs * q[1]) + "," + (b[1] + bs * q[0] + bc * q[1]); }).join(" "));
    }
    slider.value = k; caption.textContent = d.captions[k];
  }
  function play() {
    if (timer) { clearInterval(timer); timer = null; button.textContent = "play"; return; }
    if (t >= last) show(0);
    button.textContent = "pause";
    timer = setInterval(function () { if (t >= last) { play(); return; } show(t + 1); }, 1000 / FPS);
  }
  button.addEventListener("click", play);
  slider.addEventListener("input", function () { if (timer) play(); show(+slider.value); });
  show(0); play();
})();"""


def replay_fragment(replay: Replay, *, element_id: str = "replay", fps: float = 10.0, width: int = 420) -> str:
    """Return the HTML fragment of the player (a ``<div>`` with its style, SVG and script) for
    embedding in a page; *element_id* must be unique in that page."""
    lay = replay.layout
    x0, y0, x1, y1 = replay.view()
    pad = 0.03 * max(x1 - x0, y1 - y0)
    vx, vy, vw, vh = x0 - pad, y0 - pad, (x1 - x0) + 2 * pad, (y1 - y0) + 2 * pad
    height = max(1, round(width * vh / vw))
    line = 0.004 * max(vw, vh)
    data = json.dumps(replay_data(replay), separators=(",", ":")).replace("</", "<\\/")
    script = (_SCRIPT.replace("ID", json.dumps(element_id)).replace("FPS", f"{float(fps):g}")
              .replace("DATA", data))  # the data last: nothing in it is taken for a placeholder
    title = f'<div class="rp-title"><b>{html.escape(replay.title)}</b></div>' if replay.title else ""
    return f"""<div class="circuitc-replay" id="{html.escape(element_id)}">
{_STYLE}
{title}<svg width="{width}" height="{height}" viewBox="{vx:.5f} {-(vy + vh):.5f} {vw:.5f} {vh:.5f}" role="img"
 aria-label="replay of the robot's trial">
<g transform="scale(1,-1)">
{_world_svg(lay)}
<polygon class="rp-box" points="" fill="burlywood" stroke="#8b5a2b" stroke-width="{line:.5f}"/>
<polyline class="rp-trail" points="" fill="none" stroke="#1f77b4" stroke-opacity="0.6" stroke-width="{line:.5f}"/>
<g class="rp-rays"></g>
<circle class="rp-body" r="{replay.robot.radius:.5f}" fill="#b0c4de" stroke="#1f77b4"
 stroke-width="{line:.5f}" visibility="hidden"/>
<line class="rp-head" stroke="#000080" stroke-width="{1.5 * line:.5f}"/>
</g>
</svg>
<div class="rp-controls"><button type="button">play</button><input type="range" min="0" max="0" value="0"
 aria-label="step"></div>
<div class="rp-caption"></div>
<script>
{script}
</script>
</div>"""


def replay_page(replay: Replay, *, fps: float = 10.0) -> str:
    """Return a whole self-contained HTML page that plays *replay*."""
    title = html.escape(replay.title or "replay")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
</head>
<body>
{replay_fragment(replay, fps=fps, width=560)}
</body>
</html>
"""
