"""Pictures of an LDraw model: every build step and three views of the finished robot, drawn by LeoCAD.

LeoCAD (Debian package ``leocad``) renders headless under ``xvfb-run`` (package ``xvfb``):
``leocad -l LIBRARY -i step.png -f 1 -t N model.ldr`` saves ``step01.png`` .. ``stepNN.png``, the
model as it stands after each ``0 STEP``; ``--viewpoint home|top|front|back|left|bottom`` picks the camera, for
each step the one its ``0 // view:`` line names.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

from circuitc.errors import CircuitcError

#: the finished model from three sides
VIEWS = ("home", "top", "front", "left")
#: picture size (pixels)
WIDTH, HEIGHT = 640, 480


def renderer() -> list[str] | None:
    """Return the command prefix that runs LeoCAD headless, or None when LeoCAD or xvfb-run is missing."""
    leocad, xvfb = shutil.which("leocad"), shutil.which("xvfb-run")
    if not leocad or not xvfb:
        return None
    return [xvfb, "-a", leocad]


def _run(cmd: list[str], cwd: Path) -> None:
    try:
        done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300, check=False)
    except (OSError, subprocess.TimeoutExpired) as err:
        raise CircuitcError("leocad", f"could not render the model: {err}") from None
    if done.returncode != 0:
        last = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
        raise CircuitcError("leocad", f"rendering failed (status {done.returncode}): {last[0]}")


def render_model(model: str, lib: str, step_views: Sequence[str]) -> dict[str, bytes]:
    """Render *model* (LDraw text with one step for each of *step_views*) with library *lib*; return PNG bytes by name.

    Step k is drawn from LeoCAD's viewpoint ``step_views[k - 1]`` (``home``, ``back``, ``bottom``, ...): the
    model is drawn step by step once per viewpoint named. Names: ``step01.png`` .. for the steps,
    ``view-home.png``, ``view-top.png``, ``view-front.png``, ``view-left.png`` for the finished model. Raises
    :class:`CircuitcError` when LeoCAD is missing or fails.
    """
    prefix = renderer()
    if prefix is None:
        raise CircuitcError("leocad", "LeoCAD and xvfb-run are needed to draw the build steps (Debian packages "
                                      "leocad and xvfb)")
    out: dict[str, bytes] = {}
    with tempfile.TemporaryDirectory(prefix="circuitc-render-") as tmp:
        root = Path(tmp)
        (root / "model.ldr").write_text(model, encoding="utf-8")
        size = ["-w", str(WIDTH), "-h", str(HEIGHT)]
        steps = len(step_views)
        for view in dict.fromkeys(step_views):
            (root / view).mkdir()
            _run(prefix + ["-l", lib, "-i", f"{view}/step.png", *size, "-f", "1", "-t", str(steps), "--viewpoint",
                           view, "model.ldr"], root)
        for k, view in enumerate(step_views, start=1):
            path = root / view / f"step{k:02d}.png"
            if not path.is_file():
                raise CircuitcError("leocad", f"rendered no picture of step {k}")
            out[path.name] = path.read_bytes()
        for view in VIEWS:
            _run(prefix + ["-l", lib, "-i", f"view-{view}.png", *size, "--viewpoint", view, "model.ldr"], root)
            out[f"view-{view}.png"] = (root / f"view-{view}.png").read_bytes()
    return out
