"""``circuitc sim --animate``: a replay of one trial as GIF or HTML; a bad name is one line."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from circuitc.cli.main import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_animate_writes_a_gif_and_an_html_replay(tmp_path, capsys):
    robot = EXAMPLES / "evolved-obstacle-avoidance.json"
    gif, page = tmp_path / "trial.gif", tmp_path / "trial.html"
    assert main(["sim", str(robot), "--trials", "2", "--steps", "15", "--plot-trial", "1", "--animate", str(gif)]) == 0
    assert f"replay of trial 1: {gif}" in capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.n_frames == 16
    assert main(["sim", str(robot), "--trials", "1", "--steps", "15", "--animate", str(page)]) == 0
    assert "circuitc-replay" in page.read_text() and "step 15/15" in page.read_text()


def test_animate_refuses_other_formats(tmp_path, capsys):
    assert main(["sim", str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--animate", str(tmp_path / "x.avi")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("circuitc: error: ") and ".gif, .mp4 or .html" in err and not list(tmp_path.iterdir())
