"""Built-in worlds for the paper's tasks, as plain config dicts (the TOML format, in metres).

``obstacle-avoidance``, ``box-pushing``, ``exploration`` and ``phototaxis`` are Khepera-sized
(the Khepera is 57 mm across); ``coevolve-obstacle-avoidance`` is LEGO-sized (bodies of 10-25 cm)
and adds eight virtual IR sensors for fitness; ``coevolve-obstacle-avoidance-changed`` is the
same enclosure with a random obstacle layout drawn from each trial's seed (the paper's "changed
environments" for the brain-body coupling test). The layouts are our choice.
"""

from __future__ import annotations

import copy

from sim.errors import SimConfigError

_OBSTACLE_AVOIDANCE = {
    "name": "obstacle-avoidance",
    "arena": [0.6, 0.6],
    "obstacles": [
        {"shape": "circle", "center": [0.15, 0.45], "radius": 0.03},
        {"shape": "circle", "center": [0.42, 0.18], "radius": 0.035},
        {"shape": "circle", "center": [0.30, 0.30], "radius": 0.025},
        {"shape": "rect", "center": [0.45, 0.45], "size": [0.10, 0.04], "angle": 30},
        {"shape": "rect", "center": [0.14, 0.15], "size": [0.04, 0.10]},
    ],
    "start": {"clearance": 0.01},
}

_BOX_PUSHING = {
    "name": "box-pushing",
    "arena": [0.8, 0.8],
    "box": {"center": [0.4, 0.4], "size": [0.06, 0.06]},
    "start": {"around_box": [0.09, 0.2], "clearance": 0.005},
}

_EXPLORATION = {
    "name": "exploration",
    "arena": [0.6, 0.4],
    "grid": {"origin": [0.0, 0.0], "size": [0.6, 0.4], "cells": [12, 8]},
    "start": {"clearance": 0.01},
}

_COEVOLVE = {
    "name": "coevolve-obstacle-avoidance",
    "arena": [2.0, 2.0],
    "obstacles": [
        {"shape": "circle", "center": [0.5, 1.45], "radius": 0.12},
        {"shape": "circle", "center": [1.45, 0.55], "radius": 0.10},
        {"shape": "rect", "center": [1.4, 1.4], "size": [0.40, 0.15], "angle": 35},
        {"shape": "rect", "center": [0.55, 0.5], "size": [0.15, 0.35]},
    ],
    "virtual_ir": 8,
    "start": {"clearance": 0.03},
}

_COEVOLVE_CHANGED = {
    "name": "coevolve-obstacle-avoidance-changed",
    "arena": [2.0, 2.0],
    "random_obstacles": {"count": [3, 6], "shapes": ["circle", "rect"], "radius": [0.06, 0.15],
                         "size": [0.10, 0.40], "region": [0.1, 0.1, 1.9, 1.9], "clearance": 0.3},
    "virtual_ir": 8,
    "start": {"clearance": 0.03},
}

_PHOTOTAXIS = {
    "name": "phototaxis",
    "arena": [0.6, 0.6],
    "obstacles": [{"shape": "rect", "center": [0.3, 0.3], "size": [0.12, 0.03], "angle": -45}],
    "lights": [{"position": [0.5, 0.5], "intensity": 1.0, "half_distance": 0.15}],
    "start": {"region": [0.0, 0.0, 0.3, 0.3], "clearance": 0.01},
}

BUILTIN_WORLDS: dict[str, dict] = {
    str(w["name"]): w for w in (_OBSTACLE_AVOIDANCE, _BOX_PUSHING, _EXPLORATION, _COEVOLVE, _COEVOLVE_CHANGED, _PHOTOTAXIS)
}


def builtin_config(name: str) -> dict:
    """Return a deep copy of the config dict of built-in world *name* (to edit and pass back)."""
    if name not in BUILTIN_WORLDS:
        raise SimConfigError("world", f"unknown world {name!r}; built-in worlds: {', '.join(BUILTIN_WORLDS)}")
    return copy.deepcopy(BUILTIN_WORLDS[name])
