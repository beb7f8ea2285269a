"""Sensor models: IR response (analytic and look-up table), ambient light, noise and quantisation.

IR: each sensor casts three rays, along its axis and at +-aperture from it. A ray meets the
nearest surface (wall, obstacle edge, circle, box) at distance d and angle of incidence psi.

* analytic model: ``g(x) = (4 / (1 + x)**2 - 1) / 3`` with ``x = d / range``, an inverse-square
  fall-off that is 1 touching and reaches 0 at the range (the angle of incidence is ignored);
* look-up-table model: the table of :mod:`sim.lut` read at ``(d / range, psi)``.

A side ray's response is weighted ``exp(-1/2)`` (a Gaussian lobe whose sigma is the aperture);
the sensor's response is the largest of its three rays'.

Light: a point light at distance D and bearing beta from a sensor's axis contributes
``intensity * max(cos beta, 0) * h**2 / (h**2 + D**2)`` (h: the light's half distance); walls,
obstacles and the box cast shadows (a light hidden behind them contributes nothing). The sum is
capped at 1. High means bright (the Khepera's own ambient scale, 0 ... 511 with high = dark, is
not used: controllers see brightness).

Every reading, IR and light, real and virtual, is then multiplied by ``1 + 0.05 u`` with u
uniform in [-1, 1) (:mod:`sim.noise`) and quantised to 10 bits: ``floor(1023 * value + 0.5)``
clipped to 0 ... 1023.

The batched loops that cast the rays, read the lights and quantise are in :mod:`sim.kernels`
(:func:`~sim.kernels.sense_ir`, :func:`~sim.kernels.ir_values`,
:func:`~sim.kernels.light_readings`, :func:`~sim.kernels.readings`); this module holds the
model's constants and plain-Python versions of its formulas for the reference loop.
"""

from __future__ import annotations

import math

import numpy as np

from sim import kernels
from sim.noise import NOISE_LEVEL

#: offsets of a sensor's three rays, in units of its aperture, and their weights
RAY_OFFSETS = (-1.0, 0.0, 1.0)
RAY_WEIGHTS = (math.exp(-0.5), 1.0, math.exp(-0.5))
RAYS_PER_SENSOR = len(RAY_OFFSETS)
FULL_SCALE = 1023


def analytic_response(x: np.ndarray) -> np.ndarray:
    """Return the analytic IR response in [0, 1] at normalised distances x = d / range (array)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.empty(x.shape)
    kernels.analytic_ir_array(np.ascontiguousarray(x).ravel(), out.ravel())
    return out


def analytic_response_scalar(x: float) -> float:
    """Return :func:`analytic_response` for one distance, in plain Python."""
    g = 1.0 + min(x, 1.0)
    return (4.0 / (g * g) - 1.0) * (1.0 / 3.0)


def quantize_scalar(value: float, noise: float, level: float = NOISE_LEVEL) -> int:
    """Return the raw 10-bit reading (an int) of a normalised *value* under noise u in [-1, 1):
    ``floor(1023 * value * (1 + level * u) + 0.5)`` clipped to 0 ... 1023, in plain Python
    (:func:`sim.kernels.quantize` is the batched core's)."""
    v = math.floor((1.0 + noise * level) * value * FULL_SCALE + 0.5)
    return int(min(max(v, 0), FULL_SCALE))
