"""Robust sensor and motor models: a noise floor and per-trial variation a controller cannot exploit.

A simulator's sensor and motor models are never the real robot's; a controller evolved in one
model learns whatever that model gets exactly right and the world does not (Jakobi's minimal
simulation: what the robot must not rely on is varied from trial to trial, widely enough that
relying on it does not pay; domain randomisation in the same spirit). A :class:`RobustModel`
holds the ranges; :func:`draw` takes one trial's values from the robot's seed (its substream 3,
:mod:`sim.noise`), so a trial's variation, like its noise and start, is a function of its seed.

Per trial and robot:

* each real IR sensor's reading becomes ``offset + gain * response ** curve`` (``gain`` and
  ``offset`` drawn per sensor, ``curve`` per robot), plus an additive uniform noise of amplitude
  ``ir_floor`` counts drawn every step (channel :data:`sim.kernels.FLOOR_CHANNEL_BASE` + j), so
  an open-space reading is never exactly 0 and two empty sensors compare at random;
* every IR sensor's range and aperture are scaled, and its rays combine with drawn weights
  (side rays ``ray_side_weight``, the central ray ``ray_centre_weight``; the reading is the
  largest weighted ray);
* the motor time constant is scaled, and each wheel's speed multiplied by
  ``speed_gain * (1 +- imbalance)`` (left +, right -), ``imbalance`` uniform in
  [-wheel_imbalance, wheel_imbalance].

Offsets and the floor are in raw counts (of 1023), the rest are factors. A range ``(a, a)``
fixes a value; :data:`OFF` changes nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from sim.bodies import RobotSpec
from sim.errors import SimConfigError
from sim.noise import substream
from sim.sensors import RAY_WEIGHTS

FULL_SCALE = 1023.0
#: substream of a robot seed that the variation is drawn from (1: layout, 2: start pose)
VARIATION_STREAM = 3
_MAX_APERTURE = math.radians(80.0)


@dataclass(frozen=True)
class RobustModel:
    """The ranges of the robust model (see the module docstring); each pair is ``(low, high)``."""

    ir_offset: tuple[float, float] = (0.0, 0.0)
    ir_floor: float = 0.0
    ir_gain: tuple[float, float] = (1.0, 1.0)
    ir_range: tuple[float, float] = (1.0, 1.0)
    ir_curve: tuple[float, float] = (1.0, 1.0)
    ir_aperture: tuple[float, float] = (1.0, 1.0)
    ray_side_weight: tuple[float, float] = (RAY_WEIGHTS[0], RAY_WEIGHTS[0])
    ray_centre_weight: tuple[float, float] = (1.0, 1.0)
    motor_time_constant: tuple[float, float] = (1.0, 1.0)
    speed_gain: tuple[float, float] = (1.0, 1.0)
    wheel_imbalance: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                lo, hi = value
                if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                    raise SimConfigError(f"robust.{f.name}", f"must be [low, high] with low <= high, got {list(value)}")
                if f.name not in ("ir_offset",) and lo <= 0 and f.name != "ray_side_weight":
                    raise SimConfigError(f"robust.{f.name}", f"must be > 0, got {list(value)}")
                if f.name in ("ir_offset", "ray_side_weight") and lo < 0:
                    raise SimConfigError(f"robust.{f.name}", f"must be >= 0, got {list(value)}")
            elif not (math.isfinite(value) and value >= 0):
                raise SimConfigError(f"robust.{f.name}", f"must be a number >= 0, got {value!r}")
        if self.wheel_imbalance >= 1:
            raise SimConfigError("robust.wheel_imbalance", f"must be below 1, got {self.wheel_imbalance}")

    @property
    def max_wheel_gain(self) -> float:
        """Return the largest factor a wheel's speed can get (for the reach of a step)."""
        return self.speed_gain[1] * (1.0 + self.wheel_imbalance)


#: the plain model: no floor, no variation
OFF = RobustModel()


@dataclass(frozen=True)
class Variation:
    """One trial's draw: per real sensor ``gain`` and ``offset`` (normalized, counts / 1023); per robot
    ``curve``, ``range_scale``, ``aperture_scale``, ray ``weights`` (side, centre, side),
    ``tau_scale``, ``wheel_gain`` (left, right) and the ``floor`` amplitude (normalized)."""

    gain: tuple[float, ...]
    offset: tuple[float, ...]
    curve: float
    range_scale: float
    aperture_scale: float
    weights: tuple[float, float, float]
    tau_scale: float
    wheel_gain: tuple[float, float]
    floor: float


def draw(model: RobustModel, seed, n_sensors: int) -> Variation:
    """Return the variation of the trial with robot seed *seed* for a robot of *n_sensors* sensors."""
    rng = substream(seed, VARIATION_STREAM)

    def u(pair):
        lo, hi = pair
        return float(lo + (hi - lo) * rng.random())

    gain = tuple(u(model.ir_gain) for _ in range(n_sensors))
    offset = tuple(u(model.ir_offset) / FULL_SCALE for _ in range(n_sensors))
    curve, rscale, ascale = u(model.ir_curve), u(model.ir_range), u(model.ir_aperture)
    side, centre = u(model.ray_side_weight), u(model.ray_centre_weight)
    tau, speed = u(model.motor_time_constant), u(model.speed_gain)
    b = u((-model.wheel_imbalance, model.wheel_imbalance))
    return Variation(gain, offset, curve, rscale, ascale, (side, centre, side), tau, (speed * (1 + b), speed * (1 - b)),
                     model.ir_floor / FULL_SCALE)


def varied_robot(robot: RobotSpec, var: Variation) -> RobotSpec:
    """Return *robot* with its IR sensors' ranges and apertures and its motor time constant scaled."""
    def scaled(s):
        if s.kind != "ir":
            return s
        return replace(s, range=s.range * var.range_scale, aperture=min(s.aperture * var.aperture_scale, _MAX_APERTURE))

    return replace(robot, sensors=tuple(scaled(s) for s in robot.sensors),
                   virtual_sensors=tuple(scaled(s) for s in robot.virtual_sensors),
                   motor_time_constant=robot.motor_time_constant * var.tau_scale)


def plain_variation(n_sensors: int) -> Variation:
    """Return the variation that changes nothing (the plain model's)."""
    w = RAY_WEIGHTS
    return Variation((1.0,) * n_sensors, (0.0,) * n_sensors, 1.0, 1.0, 1.0, (w[0], w[1], w[2]), 1.0, (1.0, 1.0), 0.0)


def reading(var: Variation, j: int, response: float) -> float:
    """Return real IR sensor *j*'s reading before noise for a ray *response*, in plain Python
    (``offset + gain * response ** curve``, as :func:`sim.kernels.ir_values`)."""
    r = response ** var.curve if var.curve != 1.0 else response
    return var.offset[j] + var.gain[j] * r


def as_arrays(variations) -> dict[str, np.ndarray]:
    """Return the per-robot arrays of a list of variations (for tests and pictures)."""
    return {"curve": np.array([v.curve for v in variations]), "wheel_gain": np.array([v.wheel_gain for v in variations])}
