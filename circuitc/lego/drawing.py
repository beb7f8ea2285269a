"""The top-view drawing of a build, as SVG, to scale.

The SVG's user unit is the millimetre and its ``width``/``height`` are given in mm, so printed
at 100 % it is the robot's true size: a builder can lay the robot on the print and turn each
sensor to the arrow drawn for it. The robot faces up the page; its left is the page's left.
"""

from __future__ import annotations

import math
from html import escape

import numpy as np

from circuitc.lego.check import LDU_MM, convex_hull
from circuitc.lego.library import part_geometry
from circuitc.lego.model import parse_model
from circuitc.lego.snap import Box, BuildPlan

#: room beyond a sensor label's centre for its text (mm)
LABEL_MM = 24.0
COLOURS = {
    "evolved": "#1f77b4", "built": "#d62728", "brick": "#f2c14e", "beam": "#9aa5b1", "motor": "#5b6770",
    "wheel": "#222222", "castor": "#c8ccd0", "sensor": "#2ca02c", "text": "#111111",
}


def _page(x: float, y: float) -> tuple[float, float]:
    """Map the body frame (x ahead, y left; mm) to the page (x right, y down; mm)."""
    return -y, -x


def _poly(box: Box, cls: str, fill: str, extra: str = "") -> str:
    pts = " ".join(f"{px:.2f},{py:.2f}" for px, py in (_page(x, y) for x, y in box.corners()))
    return f'<polygon class="{cls}" points="{pts}" fill="{fill}" stroke="#333" stroke-width="0.4"{extra}/>'


def _svg_open(element_id: str, half: float, top_pad: float, bottom_pad: float) -> str:
    """Return the opening <svg> tag of a top view *half* mm across from its centre, with room
    *top_pad* mm above and *bottom_pad* mm below (1 unit = 1 mm)."""
    size = 2 * half
    return (f'<svg xmlns="http://www.w3.org/2000/svg" id="{element_id}" class="robot-drawing" '
            f'width="{size:.2f}mm" height="{size + top_pad + bottom_pad:.2f}mm" '
            f'viewBox="{-half:.2f} {-half - top_pad:.2f} {size:.2f} {size + top_pad + bottom_pad:.2f}" '
            f'font-family="sans-serif">')


def _scale_and_legend(add, half: float, evolved_cm: float, disc: str) -> None:
    """Add a 5 cm scale bar, the legend of the two outlines (the evolved body and *disc*, the
    robot's own disc) and the heading label to a top view *half* mm across from its centre."""
    y0 = half + 6
    add(f'<line x1="{-half + 6:.2f}" y1="{y0:.2f}" x2="{-half + 56:.2f}" y2="{y0:.2f}" stroke="#000" stroke-width="0.8"/>')
    for x in (-half + 6, -half + 56):
        add(f'<line x1="{x:.2f}" y1="{y0 - 1.5:.2f}" x2="{x:.2f}" y2="{y0 + 1.5:.2f}" stroke="#000" stroke-width="0.6"/>')
    add(f'<text x="{-half + 31:.2f}" y="{y0 + 5:.2f}" font-size="3.5" text-anchor="middle">50 mm</text>')
    add(f'<text x="{half - 4:.2f}" y="{y0 - 1:.2f}" font-size="3.2" text-anchor="end" fill="{COLOURS["evolved"]}">'
        f'dashed: evolved body {evolved_cm:g} cm</text>')
    add(f'<text x="{half - 4:.2f}" y="{y0 + 4:.2f}" font-size="3.2" text-anchor="end" fill="{COLOURS["built"]}">'
        f'dotted: {disc}</text>')
    add(f'<text x="0" y="{-half - 3:.2f}" font-size="3.5" text-anchor="middle">front (heading)</text>')


def top_view_svg(plan: BuildPlan, *, element_id: str = "robot-top-view") -> str:
    """Return the top-view SVG of *plan*: body discs, chassis, wheels, motors, brick, sensors."""
    evolved_r = plan.evolved.body_size * 5.0
    built_r = plan.built.body_size * 5.0
    reach = [max(abs(v) for v in _page(m.mount_x + (16 + 9 * m.level) * math.cos(m.direction),
                                        m.mount_y + (16 + 9 * m.level) * math.sin(m.direction)))
             for m in plan.sensors]
    half = max([max(evolved_r, built_r) + 14.0] + [r + LABEL_MM for r in reach])
    size = 2 * half
    top_pad = 10.0
    bottom_pad = 18.0
    parts: list[str] = []
    add = parts.append
    add(_svg_open(element_id, half, top_pad, bottom_pad))
    add(f'<title>Top view of the built robot ({escape(plan.kit.name)}), to scale: 1 unit = 1 mm</title>')
    add('<rect x="{0:.2f}" y="{1:.2f}" width="{2:.2f}" height="{3:.2f}" fill="white"/>'.format(
        -half, -half - top_pad, size, size + top_pad + bottom_pad))
    add(f'<circle class="evolved-body" cx="0" cy="0" r="{evolved_r:.2f}" fill="none" stroke="{COLOURS["evolved"]}" '
        f'stroke-width="0.6" stroke-dasharray="3 2"/>')
    add(f'<circle class="built-body" cx="0" cy="0" r="{built_r:.2f}" fill="none" stroke="{COLOURS["built"]}" '
        f'stroke-width="0.6" stroke-dasharray="1 1.5"/>')
    for box in plan.castor_boxes():
        add(_poly(box, "castor", COLOURS["castor"]))
        cx, cy = _page(box.x, box.y)
        add(f'<circle cx="{cx:.2f}" cy="{cy:.2f}" r="9.5" fill="white" stroke="#333" stroke-width="0.4"/>')
    for box in plan.chassis_boxes():
        add(_poly(box, "beam", COLOURS["beam"]))
    for box in plan.motor_boxes():
        add(_poly(box, "motor", COLOURS["motor"], ' fill-opacity="0.85"'))
    add(_poly(plan.brick_box(), "brick", COLOURS["brick"], ' fill-opacity="0.55"'))
    for box in plan.wheel_boxes():
        add(_poly(box, "wheel", COLOURS["wheel"]))
    # the wheel axle line and the heading
    hb = plan.wheel_base_studs * 4.0
    add(f'<line x1="{-hb:.2f}" y1="0" x2="{hb:.2f}" y2="0" stroke="#555" stroke-width="0.3" stroke-dasharray="2 1"/>')
    add(f'<line class="heading" x1="0" y1="0" x2="0" y2="{-evolved_r * 0.45:.2f}" stroke="#000" stroke-width="0.8" '
        f'marker-end="url(#arrow)"/>')
    add('<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" '
        'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="context-stroke"/></marker>'
        '<marker id="sarrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" '
        f'orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{COLOURS["sensor"]}"/></marker></defs>')
    for m in plan.sensors:
        box = m.outline
        add(_poly(box, f"sensor sensor-level-{m.level}", COLOURS["sensor"], ' fill-opacity="0.35"'))
        # the evolved bearing on the evolved body's perimeter
        ex, ey = _page(evolved_r * math.cos(2 * math.pi * m.evolved_position),
                       evolved_r * math.sin(2 * math.pi * m.evolved_position))
        add(f'<circle class="evolved-sensor" cx="{ex:.2f}" cy="{ey:.2f}" r="1.2" fill="{COLOURS["evolved"]}"/>')
        # facing arrow from the sensor's front face
        fx, fy = m.mount_x, m.mount_y
        tx, ty = fx + 9 * math.cos(m.direction), fy + 9 * math.sin(m.direction)
        (a, b), (c, d) = _page(fx, fy), _page(tx, ty)
        add(f'<line class="sensor-direction" x1="{a:.2f}" y1="{b:.2f}" x2="{c:.2f}" y2="{d:.2f}" '
            f'stroke="{COLOURS["sensor"]}" stroke-width="0.7" marker-end="url(#sarrow)"/>')
        lift = 16 + 9 * m.level
        lx, ly = _page(m.mount_x + lift * math.cos(m.direction), m.mount_y + lift * math.sin(m.direction))
        label = f"{m.terminal.name} ({math.degrees(m.direction):.0f}\u00b0) p{m.port}"
        add(f'<text class="sensor-label" x="{lx:.2f}" y="{ly:.2f}" font-size="3.2" text-anchor="middle" '
            f'dominant-baseline="middle" fill="{COLOURS["text"]}">{escape(label)}</text>')
        mx, my = _page(m.mount_x, m.mount_y)
        add(f'<circle class="mount" cx="{mx:.2f}" cy="{my:.2f}" r="1" fill="#000"/>')
    _scale_and_legend(add, half, plan.evolved.body_size, f"built robot disc {plan.built.body_size:.1f} cm")
    add("</svg>")
    return "\n".join(parts) + "\n"


#: fill colour of each part role in the model drawing
ROLE_FILL = {"tyre": COLOURS["wheel"], "sensor": COLOURS["sensor"], "brick": COLOURS["brick"],
             "motor": COLOURS["motor"], "castor": COLOURS["castor"]}


def model_top_view_svg(plan: BuildPlan, *, element_id: str = "robot-top-view") -> str:
    """Return the top view of *plan*'s checked model, to scale, drawn from the parts' real geometry.

    Each part is the outline (convex hull) of its vertices seen from above; the sensors carry
    their measured face and facing arrow; the dotted circle is the measured body disc about the
    turning centre (between the tyres), the dashed one the evolved body.
    """
    report = plan.check
    assert report is not None, "only a checked model is drawn from its parts"
    parts = parse_model(plan.model)
    lib = plan.library
    hulls = []
    for p in parts:
        pts = part_geometry(lib, p.file).triangles.reshape(-1, 3) @ p.transform[:3, :3].T + p.transform[:3, 3]
        body = np.column_stack([-pts[:, 2] * LDU_MM, pts[:, 0] * LDU_MM])     # x ahead = -Z, y left = +X
        hulls.append((p, convex_hull(body), float(-pts[:, 1].min())))       # the part's top
    hulls.sort(key=lambda h: h[2])                                          # lower parts first
    evolved_r = plan.evolved.body_size * 5.0
    built_r = report.body_size_mm / 2
    reach = max([evolved_r, built_r] + [math.hypot(x, y) for _, hull, _ in hulls for x, y in hull])
    half = reach + LABEL_MM
    top_pad, bottom_pad = 10.0, 18.0
    size = 2 * half
    out: list[str] = []
    add = out.append
    add(_svg_open(element_id, half, top_pad, bottom_pad))
    add(f'<title>Top view of the built robot ({escape(plan.kit.name)}) from model.ldr, to scale: 1 unit = 1 mm'
        f'</title>')
    add(f'<rect x="{-half:.2f}" y="{-half - top_pad:.2f}" width="{size:.2f}" height="{size + top_pad + bottom_pad:.2f}" '
        f'fill="white"/>')
    add(f'<circle class="evolved-body" cx="0" cy="0" r="{evolved_r:.2f}" fill="none" stroke="{COLOURS["evolved"]}" '
        f'stroke-width="0.6" stroke-dasharray="3 2"/>')
    add(f'<circle class="built-body" cx="0" cy="0" r="{built_r:.2f}" fill="none" stroke="{COLOURS["built"]}" '
        f'stroke-width="0.6" stroke-dasharray="1 1.5"/>')
    add('<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" '
        'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="context-stroke"/></marker>'
        '<marker id="sarrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" '
        f'orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{COLOURS["sensor"]}"/></marker></defs>')
    for p, hull, _ in hulls:
        cls = {"tyre": "wheel", "sensor": "sensor sensor-level-0"}.get(p.role, p.role or "part")
        fill = ROLE_FILL.get(p.role, COLOURS["beam"])
        pts = " ".join(f"{px:.2f},{py:.2f}" for px, py in (_page(x, y) for x, y in hull))
        add(f'<polygon class="{cls}" points="{pts}" fill="{fill}" fill-opacity="0.55" stroke="#333" '
            f'stroke-width="0.3"><title>{escape(p.file)}</title></polygon>')
    add(f'<line class="heading" x1="0" y1="0" x2="0" y2="{-evolved_r * 0.45:.2f}" stroke="#000" stroke-width="0.8" '
        f'marker-end="url(#arrow)"/>')
    by_name = {m.terminal.name.replace(" ", ""): m for m in plan.sensors}
    for s in report.sensors:
        m = by_name.get(s.name)
        ex, ey = _page(evolved_r * math.cos(math.radians(s.stated_deg)), evolved_r * math.sin(math.radians(s.stated_deg)))
        add(f'<circle class="evolved-sensor" cx="{ex:.2f}" cy="{ey:.2f}" r="1.2" fill="{COLOURS["evolved"]}"/>')
        f = math.radians(s.facing_deg)
        (a, b), (c, d) = _page(s.x_mm, s.y_mm), _page(s.x_mm + 9 * math.cos(f), s.y_mm + 9 * math.sin(f))
        add(f'<line class="sensor-direction" x1="{a:.2f}" y1="{b:.2f}" x2="{c:.2f}" y2="{d:.2f}" '
            f'stroke="{COLOURS["sensor"]}" stroke-width="0.7" marker-end="url(#sarrow)"/>')
        lx, ly = _page(s.x_mm + 16 * math.cos(f), s.y_mm + 16 * math.sin(f))
        label = f"{m.terminal.name if m else s.name} ({s.facing_deg:.0f}\u00b0)" + (f" p{m.port}" if m else "")
        add(f'<text class="sensor-label" x="{lx:.2f}" y="{ly:.2f}" font-size="3.2" text-anchor="middle" '
            f'dominant-baseline="middle" fill="{COLOURS["text"]}">{escape(label)}</text>')
    _scale_and_legend(add, half, plan.evolved.body_size, f"measured robot disc {report.body_size_mm / 10:.1f} cm")
    add("</svg>")
    return "\n".join(out) + "\n"
