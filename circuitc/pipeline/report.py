"""The run report: one self-contained HTML page of everything ``circuitc run`` produced.

Pictures are embedded (PNG as data URIs, SVG inline), so the page shows everything on its own;
links to the generated files (firmware, netlist exports, the build sheet) are relative to the
run folder the report sits in.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path

import jinja2

from circuitc import __version__
from circuitc.resources import templates_dir

_XML_PROLOGUE = re.compile(r"^\s*(<\?xml[^>]*\?>\s*)?(<!DOCTYPE[^>]*>\s*)?(<!--.*?-->\s*)*", re.S)


def png_data_uri(path: Path) -> str | None:
    """Return *path* as a ``data:image/png;base64,...`` URI, or None when the file is missing."""
    try:
        return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")
    except OSError:
        return None


def inline_svg(path: Path) -> str | None:
    """Return the SVG in *path* without its XML prologue, ready to inline; None when missing."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError:
        return None
    return _XML_PROLOGUE.sub("", text, count=1)


def inline_fragment(path: Path) -> str | None:
    """Return the HTML fragment in *path* (a replay player), ready to inline; None when missing."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError:
        return None


def render_report(out: Path, summaries: dict[str, dict]) -> str:
    """Return the HTML of the report for the run folder *out* from the stage *summaries*."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    evo = summaries.get("evolve", {})
    circuit = summaries.get("circuit", {})
    pictures = circuit.get("pictures", {}) if circuit else {}
    build = summaries.get("build", {})
    images = {
        "curve": png_data_uri(out / evo["curve"]) if evo.get("curve") else None,
        "trajectory": png_data_uri(out / summaries["trajectory"]["picture"]) if "trajectory" in summaries else None,
        "tree": inline_svg(out / pictures["tree"]) if pictures.get("tree") else None,
        "netlist": inline_svg(out / pictures["netlist"]) if pictures.get("netlist") else None,
        "drawing": inline_svg(out / build["drawing"]) if build.get("built") else None,
        "transfer": png_data_uri(out / summaries["transfer"]["picture"])
        if summaries.get("transfer", {}).get("picture") else None,
        "replay": inline_fragment(out / summaries["trajectory"]["replay_part"])
        if summaries.get("trajectory", {}).get("replay_part") else None,
    }
    return env.get_template("report/report.html.j2").render(
        version=__version__, s=summaries, images=images, out=out.name)
