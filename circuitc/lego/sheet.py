"""The build sheet: everything about one build, rendered and written as one set of files.

:func:`make_sheet` builds it all in memory (snapping, BOM, LDraw model, drawing, the built
individual, and the HTML and Markdown pages through the jinja2 templates in
``templates/lego/``); :func:`write_sheet` then writes the files into a fresh temporary folder
beside the target and moves them into place, so an error leaves nothing written.
"""

from __future__ import annotations

import base64
import dataclasses
import math
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jinja2

from circuitc.body import BodyPlan
from circuitc import outputs
from circuitc.errors import CircuitcError
from circuitc.individual import Individual, individual_to_json
from circuitc.lego.bom import BomRow, bill_of_materials, bom_csv, bom_from_model
from circuitc.lego.catalog import Catalog, load_catalog
from circuitc.lego.checked_model import build_checked_model
from circuitc.lego.drawing import model_top_view_svg, top_view_svg
from circuitc.lego.ldraw import ldraw_model
from circuitc.lego.library import default_library, resolve_library
from circuitc.lego.model import parse_model
from circuitc.lego.render import render_model
from circuitc.lego.sensors import sensors_to_mount
from circuitc.lego.snap import BuildPlan, snap_body
from circuitc.resources import templates_dir
from circuitc.tree.printer import to_text

#: kits whose model is a designed chassis that the build checker passes
CHECKED_KITS = ("rcx", "nxt", "ev3")

#: the folder of the step pictures and views, when they are drawn
PICTURES = "pictures"

#: the files a sheet writes, in this order
OUTPUT_FILES = ("sheet.html", "sheet.md", "bom.csv", "model.ldr", "built-body.json", "top-view.svg")


@dataclass(frozen=True)
class BuildSheet:
    """A finished build sheet: the plan, its BOM, and the text of every output file."""

    individual: Individual
    plan: BuildPlan
    bom: list[BomRow]
    files: dict[str, str] = field(default_factory=dict)
    resim: object = None
    images: dict[str, bytes] = field(default_factory=dict)   # pictures, written under pictures/


def wheel_base_record(plan: BuildPlan) -> dict:
    """Return the build record's wheel base: ``wheel_base_mm`` as measured in a checked model, else the draft's
    ``wheel_base_studs``."""
    if plan.check is not None:
        return {"wheel_base_mm": round(plan.check.wheel_base_mm, 1)}
    return {"wheel_base_studs": plan.wheel_base_studs}


def built_individual(ind: Individual, plan: BuildPlan) -> Individual:
    """Return *ind* with the built body, fitness cleared, and a ``build`` record of the parts."""
    d = plan.drive
    record = {
        "kit": plan.kit.key,
        "evolved_body": plan.evolved.as_dict(),
        "wheel": plan.wheel.lego_size or plan.wheel.id,
        **wheel_base_record(plan),
        "motor": d.motor.part.number,
        "gear_ratio": str(d.ratio),
        "top_wheel_speed_rad_s": round(d.top_wheel_speed, 4),
        "command_scale": round(d.command_scale, 4),
        "hardware_time_constant_s": round(d.hardware_time_constant, 5),
        "firmware_time_constant_s": round(d.firmware_time_constant, 4),
        "sensors": [{"terminal": m.terminal.name, "port": m.port, "x_mm": round(m.mount_x, 2),
                     "y_mm": round(m.mount_y, 2), "direction_deg": round(math.degrees(m.direction), 2),
                     "position": round(m.built_position, 4), "level": m.level} for m in plan.sensors],
        "note": "motor_time_constant is reached with the firmware command filter; body_size is the disc "
                "that holds the whole built robot",
    }
    extra = dict(ind.extra)
    extra["build"] = record
    return ind.with_(body=plan.built, fitness=None, extra=extra)


def _environment() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                              autoescape=jinja2.select_autoescape(["html.j2"]),
                              undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                              keep_trailing_newline=True)


#: below this a value (relative to its scale) is floating-point noise of the snapping, shown as 0
_NOISE = 1e-9


def _denoise(value: float, scale: float = 1.0) -> float:
    return 0.0 if abs(value) < _NOISE * max(1.0, abs(scale)) else value


def _fmt(value: float, digits: int = 3) -> str:
    value = _denoise(value)
    return f"{value:.{digits}g}" if abs(value) < 1e5 else f"{value:.3e}"


def _context(sheet_ind: Individual, plan: BuildPlan, bom: list[BomRow], svg: str, source: str,
             catalog: Catalog, resim) -> dict:
    def dev_row(d):
        rel = None if d.relative is None else _denoise(d.relative)
        diff = _denoise(d.difference, max(abs(d.evolved), abs(d.built)))
        if d.unit == "rev":
            deviation = f"{diff * 360:+.1f}\u00b0"
        else:
            deviation = f"{diff:+.3g} {d.unit}" + (f" ({rel * 100:+.1f} %)" if rel is not None else "")
        return {"name": d.name, "unit": d.unit, "evolved": _fmt(d.evolved, 4), "built": _fmt(d.built, 4),
                "deviation": deviation, "note": d.note, "flagged": d.flagged}

    sensors: list[dict[str, Any]] = [{"name": m.terminal.name, "part": m.part.part.number, "part_name": m.part.part.name,
                "port": m.port, "evolved": f"{m.evolved_position:.3f}", "built": f"{m.built_position:.3f}",
                "direction": f"{math.degrees(m.direction):.1f}", "mount": f"({m.mount_x:.0f}, {m.mount_y:.0f})",
                "level": m.level} for m in plan.sensors]
    if plan.check:      # a checked model: each sensor where the checker measured its face
        measured = {m.name: m for m in plan.check.sensors}
        for row in sensors:
            got = measured.get(row["name"].replace(" ", ""))
            if got is not None:
                row.update(built=f"{got.bearing_deg / 360:.3f}", direction=f"{got.facing_deg:.1f}",
                           mount=f"({got.x_mm:.0f}, {got.y_mm:.0f})", level="in model.ldr")
    d = plan.drive
    direct = ("direct drive (each wheel on its motor's own output axle)" if plan.check and plan.kit.key == "rcx"
              else "direct drive (wheel axle in the motor hub)")
    return {
        "source": source,
        "kit": plan.kit,
        "plan": plan,
        "brain": to_text(sheet_ind.brain),
        "deviations": [dev_row(x) for x in plan.deviations],
        "bom": bom,
        "sensors": sensors,
        "svg": svg,
        "warnings": list(plan.warnings),
        "drive": {
            "motor": d.motor.part.name, "motor_number": d.motor.part.number,
            "gears": (f"{d.gears.driver.teeth}-tooth on the motor, {d.gears.driven.teeth}-tooth on the wheel axle, "
                      f"{d.gears.distance_studs} studs apart" if d.gears else direct),
            "ratio": str(d.ratio), "top": f"{d.top_wheel_speed:.2f}", "scale": f"{d.command_scale:.3f}",
            "tau_hw": f"{d.hardware_time_constant * 1000:.1f}", "tau_fw": f"{d.firmware_time_constant:.3f}",
            "speed_source": catalog.sources[d.motor.speed_source], "inertia_note": d.motor.inertia_note,
            "rpm": f"{d.motor.no_load_rpm:g}", "stall": f"{d.motor.stall_torque_ncm:g}",
        },
        "mux": plan.kit.multiplexer if plan.multiplexers else None,
        "multiplexers": plan.multiplexers,
        "mass": f"{plan.mass_g:.0f}",
        "attribution": catalog.attribution,
        "resim": resim,
        "check": plan.check.summary().splitlines() if plan.check is not None else None,
        "steps": _steps(plan.model),
    }


def _steps(model: str) -> list[dict]:
    """Return each build step of *model*: its words, the parts it adds (file, count) and the viewpoint its picture
    is drawn from (``0 // view:``, else LeoCAD's ``home``)."""
    if not model:
        return []
    words: list[str] = []
    views: list[str] = []
    for line in model.splitlines():
        if line.startswith("0 // step: "):
            words.append(line[len("0 // step: "):])
            views.append("home")
        elif line.startswith("0 // view: ") and views:
            views[-1] = line[len("0 // view: "):].strip()
    parts = parse_model(model)
    out = []
    for k, text in enumerate(words):
        counts: dict[str, int] = {}
        for p in parts:
            if p.step == k:
                counts[p.file] = counts.get(p.file, 0) + 1
        out.append({"number": k + 1, "text": text, "parts": [f"{n} x {f}" for f, n in counts.items()],
                    "view": views[k]})
    return out


def plan_build(ind: Individual, kit: str, *, source: str = "", multiplexer: bool = False,
               catalog: Catalog | None = None, ldraw: str | None = None, compiled=None) -> BuildPlan:
    """Snap individual *ind* to the parts of *kit*; return the :class:`BuildPlan`.

    *compiled* is the brain's :class:`~circuitc.logic.compile.CompiledCircuit` where the caller
    has it already (it says which sensors to mount; otherwise the brain is compiled here).

    For a kit with a designed chassis (NXT, EV3) the plan carries the model, checked against the
    LDraw library *ldraw* (default: ``LDRAWDIR``, else the shipped subset), and the measured body.
    Raises :class:`CircuitcError` for a fixed body (the Khepera), an unknown kit, a body out of
    bounds, more sensors than the kit can connect, or a model that fails the build check.
    """
    catalog = catalog or load_catalog()
    kit_obj = catalog.kit(kit)
    if not isinstance(ind.body, BodyPlan):
        raise CircuitcError(f"{source}: body" if source else "body",
                            f"a build sheet needs an evolved body plan, not the fixed body {ind.body.name!r}")
    plan = snap_body(ind.body, sensors_to_mount(ind.brain, compiled), kit_obj, multiplexer=multiplexer, catalog=catalog)
    lib = resolve_library(ldraw) if ldraw else default_library()
    if kit_obj.key in CHECKED_KITS and lib is not None:
        title = f"circuitc build of {Path(source).name or 'robot'} ({kit_obj.name})"
        plan, model, report = build_checked_model(plan, catalog, str(lib), title, loose_parts(plan))
        plan = dataclasses.replace(plan, model=model, check=report, library=str(lib))
    else:
        why = "no LDraw library (give LDRAWDIR)" if lib is None else "no checked chassis design for this kit yet"
        plan = dataclasses.replace(plan, warnings=plan.warnings + (
            f"model.ldr is a parts layout, not a checked build ({why}): check it with circuitc build-check",))
    return plan


def loose_parts(plan: BuildPlan) -> list[tuple[str, int, str]]:
    """Return (name, quantity, reason) of the parts the checked model does not place."""
    out = []
    why = "one per motor, per sensor" + (" and per multiplexer (to its brick port)" if plan.multiplexers else "")
    out.append(("connector cables", 2 + len(plan.sensors) + plan.multiplexers, f"{why}; cables are not modelled"))
    if plan.multiplexers:
        mux = plan.kit.multiplexer
        assert mux is not None, "a plan with multiplexers comes from a kit that has one"
        out.append((mux.name, plan.multiplexers, f"{mux.maker}; {mux.note}"))
    return out


def make_sheet(ind: Individual, kit: str, *, source: str = "", multiplexer: bool = False, resim=None,
               catalog: Catalog | None = None, plan: BuildPlan | None = None, pictures: bool = False) -> BuildSheet:
    """Build the whole sheet for individual *ind* on *kit* in memory and return it.

    *resim* is an optional :class:`~circuitc.lego.resim.ResimResult` shown side by side on the
    sheet; *plan* a plan already made by :func:`plan_build` for the same arguments; *pictures*
    asks LeoCAD for a picture of every build step and three views (see :mod:`circuitc.lego.render`). Raises
    :class:`CircuitcError` as :func:`plan_build` does.
    """
    catalog = catalog or load_catalog()
    kit_obj = catalog.kit(kit)
    if plan is None:
        plan = plan_build(ind, kit, source=source, multiplexer=multiplexer, catalog=catalog)
    if plan.model:
        bom = bom_from_model(plan.model, plan.library, loose_parts(plan))
    else:
        bom = bill_of_materials(plan, catalog)
    svg = model_top_view_svg(plan) if plan.check is not None else top_view_svg(plan)
    built = built_individual(ind, plan)
    env = _environment()
    ctx = _context(ind, plan, bom, svg, source, catalog, resim)
    images: dict[str, bytes] = {}
    if pictures and plan.model:
        images = render_model(plan.model, plan.library, [step["view"] for step in ctx["steps"]])
    ctx["pictures"] = {name: base64.b64encode(data).decode("ascii") for name, data in images.items()}
    files = {
        "sheet.html": env.get_template("lego/sheet.html.j2").render(**ctx),
        "sheet.md": env.get_template("lego/sheet.md.j2").render(**ctx),
        "bom.csv": bom_csv(bom),
        "model.ldr": plan.model or ldraw_model(plan, title=f"circuitc build of {Path(source).name or 'robot'} "
                                                          f"({kit_obj.name})", catalog=catalog),
        "built-body.json": individual_to_json(built),
        "top-view.svg": svg,
    }
    return BuildSheet(ind, plan, bom, files, resim, images)


def write_sheet(sheet: BuildSheet, out_dir: str | os.PathLike) -> list[Path]:
    """Write every file of *sheet* into *out_dir*; return their paths.

    The files are first written to a :func:`circuitc.outputs.staging_folder` (inside an existing
    *out_dir*, else beside it); a new *out_dir* is then renamed into place in one step, an
    existing one gets each file and the pictures folder by an atomic rename. On any error
    nothing is left behind; the temporary folders of killed writers are removed first.
    """
    target = Path(out_dir)
    if target.exists() and not target.is_dir():
        raise CircuitcError(str(target), "exists and is not a folder")
    if target.is_dir():  # every file it will replace checked first: none replaced if one cannot be
        for name in OUTPUT_FILES:
            outputs.check_replaceable(target / name)
        pictures = target / PICTURES
        if pictures.is_symlink() or (pictures.exists() and not pictures.is_dir()):
            raise CircuitcError(str(pictures), "is not a folder: circuitc replaces the pictures folder only")
    with outputs.staging_folder(target, "cannot write the build sheet") as tmp:
        for name in OUTPUT_FILES:
            outputs.write_synced(tmp / name, sheet.files[name])
        if sheet.images:
            (tmp / PICTURES).mkdir()
            os.chmod(tmp / PICTURES, 0o755)
            for name, data in sheet.images.items():
                outputs.write_synced(tmp / PICTURES / name, data)
        existed = target.exists()
        outputs.put_in_place(tmp, target, list(OUTPUT_FILES) + ([PICTURES] if sheet.images else []))
        if existed and not sheet.images and (target / PICTURES).is_dir():  # the last sheet's pictures
            shutil.rmtree(target / PICTURES)
    return [target / name for name in OUTPUT_FILES] + [target / PICTURES / name for name in sheet.images]
