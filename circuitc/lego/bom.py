"""The bill of materials of a build: every part with its LDraw file, name and quantity."""

from __future__ import annotations

import csv
import io
from collections import OrderedDict
from dataclasses import dataclass

from circuitc.lego.catalog import Catalog, Part, load_catalog
from circuitc.lego.library import part_geometry
from circuitc.lego.model import parse_model
from circuitc.lego.snap import BuildPlan

CSV_HEADER = ("part", "ldraw_file", "name", "quantity")


@dataclass(frozen=True)
class BomRow:
    """One line of the bill of materials; ``ldraw_file`` is empty for a part LDraw lacks."""

    part: str
    ldraw_file: str
    name: str
    quantity: int
    lego: str | None = None


def bill_of_materials(plan: BuildPlan, catalog: Catalog | None = None) -> list[BomRow]:
    """Return the parts of *plan*, grouped by part, in build order (brick, drive, chassis, sensors)."""
    catalog = catalog or load_catalog()
    rows: OrderedDict[str, list] = OrderedDict()

    def add(part: Part, n: int = 1) -> None:
        if part.file in rows:
            rows[part.file][1] += n
        else:
            rows[part.file] = [part, n]

    hw = catalog.hardware
    add(plan.kit.brick.part)
    add(plan.drive.motor.part, 2)
    add(plan.wheel.rim, 2)
    add(plan.wheel.tyre, 2)
    add(catalog.beam_at_least(plan.chassis_holes), 2)
    _, cross = catalog.axle_at_least(plan.cross_axle_studs)
    add(cross, 2)
    _, wheel_axle = catalog.axle_at_least(plan.wheel_axle_studs)
    add(wheel_axle, 2)
    add(hw["bush"], 6)          # both ends of each cross axle, wheel axles inboard
    add(hw["half_bush"], 2)     # between each wheel and its side beam
    if plan.drive.gears:
        g = plan.drive.gears
        add(g.driver.part, 2)
        add(g.driven.part, 2)
        add(catalog.beam_at_least(g.distance_studs + 1), 2)   # stands on the side beam, holds the motor axle
        _, motor_axle = catalog.axle_at_least(3)
        add(motor_axle, 2)
        add(hw["friction_pin"], 4)
    add(hw["castor"], 2)
    add(hw["friction_pin"], 4)  # castors to the cross beams
    add(hw["friction_pin"], 4)  # brick to the chassis
    for m in plan.sensors:
        add(m.part.part)
    add(hw["friction_pin"], 2 * len(plan.sensors))  # each sensor on a pin it can turn on, and its arm
    out = [BomRow(p.number, p.file, p.name, n, p.lego) for p, n in rows.values()]
    if plan.multiplexers:
        mux = plan.kit.multiplexer
        assert mux is not None, "a plan with multiplexers comes from a kit that has one"
        out.append(BomRow(mux.key, "", f"{mux.name} ({mux.maker}; {mux.note})", plan.multiplexers))
    return out


def bom_from_model(model: str, lib: str, loose: list[tuple[str, int, str]]) -> list[BomRow]:
    """Return the BOM counted from the type-1 lines of *model*, titled with the LDraw titles.

    *loose* lists (name, quantity, reason) for what the model does not place (cables, a
    multiplexer LDraw lacks); each becomes a row with an empty ``ldraw_file`` and the reason.
    """
    counts: OrderedDict[str, int] = OrderedDict()
    for p in parse_model(model):
        counts[p.file] = counts.get(p.file, 0) + 1
    rows = [BomRow(f.removesuffix(".dat"), f, part_geometry(lib, f).title, n) for f, n in counts.items()]
    rows += [BomRow("loose", "", f"{name} (loose: {reason})", n) for name, n, reason in loose]
    return rows


def bom_csv(rows: list[BomRow]) -> str:
    """Return the rows as CSV text with the header ``part,ldraw_file,name,quantity``."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_HEADER)
    for r in rows:
        writer.writerow((r.part, r.ldraw_file, r.name, r.quantity))
    return buf.getvalue()
