"""Shared helpers for the simulator tests: controllers and an independent penetration check."""

from __future__ import annotations

import math

from sim import geometry as geo


from sim.bench import braitenberg  # noqa: F401  (the Khepera obstacle avoider the tests drive with)


def open_world(size: float = 4.0) -> dict:
    """An empty square arena, big enough to drive in without meeting a wall."""
    return {"name": "open", "arena": [size, size]}


def gridded_world(walls: int = 40, box: bool = True) -> dict:
    """A 0.8 m arena with a ring of *walls* short walls inside it, circles and (with *box*) a box
    at its centre: enough surfaces for the broad phase's grid (sim.broadgrid), and a moving box."""
    c, r = 0.4, 0.36
    ring = [[c + r * math.cos(2 * math.pi * k / walls), c + r * math.sin(2 * math.pi * k / walls),
             c + r * math.cos(2 * math.pi * (k + 0.6) / walls), c + r * math.sin(2 * math.pi * (k + 0.6) / walls)]
            for k in range(walls)]
    world = {"name": f"gridded-{walls}", "arena": [0.8, 0.8], "walls": ring,
             "obstacles": [{"shape": "circle", "center": [x, y], "radius": 0.02}
                           for x, y in ((0.2, 0.4), (0.6, 0.4), (0.4, 0.2))]
                          + [{"shape": "rect", "center": [0.4, 0.62], "size": [0.05, 0.03], "angle": 0.3}]}
    if box:
        world |= {"box": {"center": [0.4, 0.4], "size": [0.06, 0.06]},
                  "start": {"around_box": [0.09, 0.2], "clearance": 0.005}}
    else:
        world["start"] = {"region": [0.25, 0.25, 0.55, 0.55]}
    return world


def deepest_overlap(layout, x: float, y: float, radius: float, box=None) -> float:
    """How far a disc at (x, y) reaches into any wall, obstacle or the box (<= 0: clear).

    Uses the plain geometry helpers, not the simulator's own contact code.
    """
    worst = -math.inf
    for seg in layout.static_segments():
        worst = max(worst, radius - geo.point_segment(x, y, seg)[0])
    for cx, cy, cr in layout.circles:
        worst = max(worst, radius + cr - math.hypot(x - cx, y - cy))
    for rect in layout.rects:
        worst = max(worst, radius - geo.point_rect_distance(x, y, rect))
    if box is not None:
        worst = max(worst, radius - geo.point_rect_distance(x, y, box))
    return worst
