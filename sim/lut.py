"""The look-up-table IR model: responses indexed by distance and angle of incidence.

The table shipped in ``sim/data/khepera_ir_lut.json`` was **not measured**. It is computed by
:func:`khepera_table` (regenerate it with ``python -m sim.regenerate_lut``) from a published model of the
Khepera's IR proximity response: the exponential fit ``1100 * exp(-(d - 1 cm) / 2.5 cm)`` (and
1100 below 1 cm) of the Enki simulator's Khepera model (``KheperaIRSensorModel`` in
``enki/robots/khepera/Khepera.cpp``, github.com/enki-community/enki). That curve is shifted down
by its value at 5 cm, so the reading reaches 0 at the 5 cm range of the Webots Khepera model,
rescaled so a saturated sensor reads 1023, and clipped to 0 ... 1023. Its angular dimension is
our choice: a Lambertian reflector, the response times the cosine of the angle between the ray
and the surface normal.

Rows are distances normalised by the sensor's range (0 ... 1), columns angles of incidence
(0 ... 90 degrees); values are normalised responses in [0, 1] (raw / 1023). A sensor with another
range (a LEGO-sized robot's) reads the same table at ``distance / range``.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim import kernels
from sim.errors import SimConfigError
from sim.files import write_atomically

FORMAT = "sim.ir-table/1"
KHEPERA_LUT_PATH = Path(__file__).resolve().parent / "data" / "khepera_ir_lut.json"

_RANGE_CM = 5.0
_DISTANCE_STEPS = 51  # every 1 mm over the Khepera's 5 cm
_ANGLE_STEPS = 19  # every 5 degrees


def _enki_khepera_ir(d_cm: float) -> float:
    """The Enki Khepera IR fit, in raw counts, at distance *d_cm* (cm)."""
    return 1100.0 * math.exp(-max(d_cm - 1.0, 0.0) / 2.5)


def khepera_table() -> dict:
    """Return the Khepera IR table as a JSON-ready dict (see the module docstring for its making)."""
    floor = _enki_khepera_ir(_RANGE_CM)
    distances = [i / (_DISTANCE_STEPS - 1) for i in range(_DISTANCE_STEPS)]
    angles = [90.0 * j / (_ANGLE_STEPS - 1) for j in range(_ANGLE_STEPS)]
    rows = []
    for x in distances:
        counts = (_enki_khepera_ir(x * _RANGE_CM) - floor) * 1023.0 / (1023.0 - floor)
        radial = min(max(counts, 0.0), 1023.0) / 1023.0
        rows.append([round(radial * math.cos(math.radians(a)), 6) for a in angles])
    return {
        "format": FORMAT,
        "description": "Khepera IR proximity response by distance and angle of incidence. GENERATED, not "
                       "measured: Enki's Khepera fit 1100*exp(-(d-1cm)/2.5cm), shifted to reach 0 at 5 cm, "
                       "scaled to 1023, times cos(incidence). Regenerate with: python -m sim.regenerate_lut",
        "range_m": _RANGE_CM / 100.0,
        "distance_norm": distances,
        "incidence_deg": angles,
        "response": rows,
    }


@dataclass(frozen=True)
class IRTable:
    """A loaded IR table: ``distances`` (normalised by range), ``angles`` (rad), ``values`` [nd, na] in [0, 1]."""

    distances: np.ndarray
    angles: np.ndarray
    values: np.ndarray
    source: str

    def lookup(self, x: np.ndarray, cos_incidence: np.ndarray) -> np.ndarray:
        """Return responses in [0, 1] at normalised distances *x* and incidence cosines (same shapes).

        Bilinear interpolation (:func:`sim.kernels.lut_ir`) at the incidence angle (the C
        library's arccos); distances past the table's end read its last row (0).
        """
        x, c = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(cos_incidence, dtype=np.float64))
        out = np.empty(x.shape)
        nd, na = self.values.shape
        kernels.lut_ir_array(self.flat, nd, na, np.ascontiguousarray(x).ravel(), np.ascontiguousarray(c).ravel(),
                             self.angle_scale, out.ravel())
        return out

    @functools.cached_property
    def flat(self) -> np.ndarray:
        """Return the values flattened, row by row (for the compiled look-up)."""
        return np.ascontiguousarray(self.values, dtype=np.float64).ravel()

    @functools.cached_property
    def cell_bounds(self) -> np.ndarray:
        """Return, per distance cell i (rows i and i + 1), a bound on every look-up inside it:
        the cell's largest entry, raised by a relative 1e-12 to cover the interpolation's rounding.
        The compiled sensor loop skips the arccos of a ray that cannot raise its sensor's reading."""
        v = np.asarray(self.values, dtype=np.float64)
        return np.maximum(v[:-1].max(axis=1), v[1:].max(axis=1)) * (1.0 + 1e-12)

    @property
    def angle_scale(self) -> float:
        """Return the column position per radian of incidence, (na - 1) / (pi / 2)."""
        return (self.values.shape[1] - 1) / (0.5 * np.pi)

    def lookup_scalar(self, x: float, cos_incidence: float) -> float:
        """Return the same value as :meth:`lookup` for one ray, in plain Python.

        The angle comes from ``math.acos``, the C library's, as in the compiled kernels.
        """
        nd, na = self.values.shape
        fd = min(max(x, 0.0), 1.0) * (nd - 1)
        fa = math.acos(min(max(cos_incidence, 0.0), 1.0)) * ((na - 1) / (0.5 * np.pi))
        i = min(int(fd), nd - 2)
        j = min(int(fa), na - 2)
        u, w = fd - i, fa - j
        rows = self.rows
        top = rows[i][j] + (rows[i][j + 1] - rows[i][j]) * w
        bottom = rows[i + 1][j] + (rows[i + 1][j + 1] - rows[i + 1][j]) * w
        return top + (bottom - top) * u

    @functools.cached_property
    def rows(self) -> list[list[float]]:
        """Return the values as nested Python lists (for the plain-Python reference)."""
        return self.values.tolist()


def _check_axis(values, where: str, lo: float, hi: float) -> np.ndarray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 2 or not np.all(np.diff(arr) > 0) or arr[0] != lo or arr[-1] != hi:
        raise SimConfigError(where, f"must be an increasing list from {lo} to {hi} (evenly spaced)")
    if not np.allclose(np.diff(arr), (hi - lo) / (arr.size - 1)):
        raise SimConfigError(where, "must be evenly spaced")
    return arr


@functools.lru_cache(maxsize=8)
def load_table(path: str | os.PathLike | None = None) -> IRTable:
    """Load an IR table file (default: the shipped Khepera table) and return it checked.

    Raises SimConfigError(path, ...) for a missing file, bad JSON, a wrong format tag, axes that
    are not evenly spaced over [0, 1] and [0, 90] degrees, values outside [0, 1], or a row set
    that is not non-increasing with distance.
    """
    p = Path(path) if path is not None else KHEPERA_LUT_PATH
    where = str(p)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SimConfigError(where, "no such look-up table file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise SimConfigError(where, f"cannot read the look-up table: {err}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise SimConfigError(f"{where}: format", f"expected {FORMAT!r}")
    distances = _check_axis(data.get("distance_norm"), f"{where}: distance_norm", 0.0, 1.0)
    angles_deg = _check_axis(data.get("incidence_deg"), f"{where}: incidence_deg", 0.0, 90.0)
    try:
        values = np.asarray(data.get("response"), dtype=np.float64)
    except (TypeError, ValueError):
        raise SimConfigError(f"{where}: response", "must be a table of numbers") from None
    if values.shape != (distances.size, angles_deg.size):
        raise SimConfigError(f"{where}: response", f"must have {distances.size} rows of {angles_deg.size} numbers")
    if not np.all(np.isfinite(values)) or values.min() < 0 or values.max() > 1:
        raise SimConfigError(f"{where}: response", "values must lie in [0, 1]")
    if np.any(np.diff(values, axis=0) > 0):
        raise SimConfigError(f"{where}: response", "responses must not grow with distance")
    return IRTable(distances, np.radians(angles_deg), values, where)


def write_table(path: str | os.PathLike = KHEPERA_LUT_PATH) -> Path:
    """Write the generated Khepera table to *path* atomically (temp file + rename); return the path."""
    target = Path(path)
    table = khepera_table()
    lines = [f" {json.dumps(k)}: {json.dumps(v)}," for k, v in table.items() if k != "response"]
    rows = ",\n".join(f"  {json.dumps(row)}" for row in table["response"])
    text = "{\n" + "\n".join(lines) + f'\n "response": [\n{rows}\n ]\n}}\n'
    return write_atomically(target, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def main(argv=None) -> int:
    """Regenerate the shipped table (``python -m sim.regenerate_lut [--out PATH]``); return 0."""
    parser = argparse.ArgumentParser(prog="python -m sim.regenerate_lut", description="Regenerate the Khepera IR look-up table.")
    parser.add_argument("--out", default=str(KHEPERA_LUT_PATH), help="where to write it (default: the shipped file)")
    print(write_table(parser.parse_args(argv).out))
    return 0
