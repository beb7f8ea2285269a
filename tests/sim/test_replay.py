"""sim.replay: GIF, MP4 and the self-contained HTML player, the player checked in headless Chromium."""

import json
import re

import numpy as np
import pytest
from PIL import Image

from sim.bodies import khepera
from sim.core import Batch
from sim.replay import replay_from_rollout, replay_page, write_replay
from sim.rollout import run
from sim_testkit import braitenberg
from tests.toolchain import chromium, require_tool

TABLE = np.array([[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [0.5, 0.5]])
BODY_RGB = (0xB0, 0xC4, 0xDE)  # the player's robot fill


def _replay(world="obstacle-avoidance", steps=40, words=False):
    batch = Batch(khepera(light=False), world, [3], motor_table=TABLE)
    policy = (lambda raw: np.full(len(raw), (batch.steps // 5) % 4)) if words else braitenberg
    return replay_from_rollout(run(batch, policy, steps), 0, title=f"{world} replay")


def test_replay_holds_every_step():
    rp = _replay(words=True)
    assert rp.steps == 40 and rp.poses.shape == (41, 3) and rp.readings.shape == (41, 8)
    assert list(rp.words[:10]) == [0] * 5 + [1] * 5
    assert "word 1 (001)" in rp.caption(5) and "wheels -1.00 +1.00" in rp.caption(5)
    x0, y0, x1, y1 = rp.view()
    assert x1 - x0 == pytest.approx(y1 - y0) and (rp.poses[:, 0] >= x0).all() and (rp.poses[:, 1] <= y1).all()


def test_html_page_embeds_the_whole_trial_and_fetches_nothing(tmp_path):
    rp = _replay("box-pushing")
    path = write_replay(rp, tmp_path / "r.html")
    text = path.read_text()
    assert text.startswith("<!DOCTYPE html>") and not re.search(r'(src|href)="(https?:)?//', text)
    data = json.loads(re.search(r"var d = (\{.*?\}), root", text).group(1))
    assert len(data["poses"]) == len(data["readings"]) == len(data["captions"]) == 41
    assert data["boxes"] is not None and len(data["sensors"]) == 8


def test_gif_has_a_frame_per_step(tmp_path):
    path = write_replay(_replay(steps=12), tmp_path / "r.gif")
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames == 13
        im.seek(12)
        assert len(im.convert("RGB").getcolors(1 << 16)) > 5


def test_mp4_when_ffmpeg_is_installed(tmp_path):
    require_tool("ffmpeg")
    path = write_replay(_replay(steps=12), tmp_path / "r.mp4")
    assert path.read_bytes()[4:8] == b"ftyp"


def test_an_ffmpeg_that_fails_is_one_error_about_the_video(tmp_path, monkeypatch):
    """ffmpeg takes every frame, then fails (a full disk, say): an OSError naming the video and
    ffmpeg's own last line, nothing left behind, and matplotlib's many lines of ffmpeg output
    kept off the log."""
    import errno
    import logging
    import os

    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\ncat > /dev/null\necho 'frame= 13 fps=0.0' >&2\necho 'Conversion failed!' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    target = tmp_path / "out" / "r.mp4"
    with pytest.raises(OSError) as caught:
        write_replay(_replay(steps=6), target)
    err = caught.value
    assert err.filename == str(target) and err.errno == errno.EIO
    assert err.strerror == "ffmpeg could not write the video (exit status 1): Conversion failed!"
    assert not any(p.is_file() for p in (tmp_path / "out").rglob("*"))
    assert logging.getLogger("matplotlib.animation").level == logging.NOTSET  # put back as it was


def test_ctrl_c_while_ffmpeg_writes_stays_an_interrupt(tmp_path, monkeypatch):
    """Ctrl-C stops ffmpeg too (exit 255), and matplotlib then raises its failure over the
    interrupt: the interrupt is what comes out, so the command exits 130 with its resume line."""
    import os

    from matplotlib import animation

    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\ncat > /dev/null\necho 'Exiting normally, received signal 2.' >&2\nexit 255\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    real, calls = animation.FFMpegWriter.grab_frame, [0]

    def grab_frame(self, **kw):
        calls[0] += 1
        if calls[0] == 3:
            raise KeyboardInterrupt
        return real(self, **kw)

    monkeypatch.setattr(animation.FFMpegWriter, "grab_frame", grab_frame)
    with pytest.raises(KeyboardInterrupt):
        write_replay(_replay(steps=6), tmp_path / "out" / "r.mp4")
    assert not any(p.is_file() for p in (tmp_path / "out").rglob("*"))


def test_other_extensions_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"\.gif, \.mp4, \.html"):
        write_replay(_replay(steps=2), tmp_path / "r.avi")
    assert not list(tmp_path.iterdir())


def test_player_plays_in_headless_chromium(tmp_path):
    page = tmp_path / "replay.html"
    page.write_text(replay_page(_replay(steps=60)))
    png = tmp_path / "shot.png"
    shot = chromium(tmp_path, f"--screenshot={png}", "--window-size=640,720", "--virtual-time-budget=3000",
                    page.as_uri())
    assert shot.returncode == 0, shot.stderr[-2000:]
    with Image.open(png) as im:
        pixels = np.asarray(im.convert("RGB")).reshape(-1, 3)
    colours = {tuple(p) for p in np.unique(pixels, axis=0)}
    assert len(colours) > 50  # walls, obstacles, rays, text: not a blank page
    # the script placed the robot (hidden until drawn) and coloured its rays from the palette
    assert (np.abs(pixels.astype(int) - BODY_RGB).sum(axis=1) < 6).sum() > 200
