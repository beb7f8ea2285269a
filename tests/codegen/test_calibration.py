"""Sensor calibration of the LEGO targets: each real reading maps onto the raw value the
simulated sensor gives for the same stimulus.

Distance readings (NXT ultrasonic in cm, EV3 IR-PROX at about 0.7 cm a step) go through a
table of the simulator's IR curve (``sim.sensors``, LEGO range ``sim.bodies.LEGO_IR_RANGE``);
the RCX light sensor spans brickOS's LIGHT_RAW_WHITE..LIGHT_RAW_BLACK.
"""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

from circuitc.codegen.targets import EV3_CM_PER_PROX, EV3_IR_PROX, NXT_SONAR, RCX_LIGHT, TARGETS
from sim.bodies import LEGO_IR_RANGE
from sim.sensors import analytic_response_scalar, quantize_scalar

TABLES = {"nxt sonar (cm)": (NXT_SONAR, 1.0), "ev3 ir-prox": (EV3_IR_PROX, float(EV3_CM_PER_PROX))}


def simulated_raw(cm: float) -> int:
    """The noiseless raw reading of the simulated LEGO IR sensor at *cm* centimetres."""
    return quantize_scalar(analytic_response_scalar(cm / (LEGO_IR_RANGE * 100)), 0.0)


def test_distance_tables_are_the_simulated_ir_curve():
    for what, (scale, cm_per_step) in TABLES.items():
        for v in range(0, 256):
            assert scale.apply(v) == simulated_raw(v * cm_per_step), (what, v)
        assert scale.apply(0) == 1023 and scale.apply(-1) == 1023


def test_ev3_ir_prox_is_not_seven_times_too_far():
    """IR-PROX spans about 70 cm: a reading of 15 (10.5 cm) is past the simulated range."""
    assert EV3_IR_PROX.apply(15) == 0 and EV3_IR_PROX.apply(14) > 0
    assert TARGETS["ev3"].modes["ir-prox"].scale is EV3_IR_PROX


def test_rcx_light_spans_brickos_raw_white_to_black():
    assert RCX_LIGHT.apply(0x5080 >> 6) == 1023 and RCX_LIGHT.apply(0xFFC0 >> 6) == 0
    assert RCX_LIGHT.apply(0) == 1023  # brighter than the white reference clamps


def test_lookup_scale_c_matches_python_for_every_reading(host_cc, tmp_path):
    scales = [s for s, _ in TABLES.values()]
    src = "\n\n".join(s.c_function(f"scale{i}") for i, s in enumerate(scales))
    src += "\n\nunsigned short apply(int i, long v);\nunsigned short apply(int i, long v)\n{\n"
    src += "".join(f"    if (i == {i}) return scale{i}(v);\n" for i in range(len(scales))) + "    return 0;\n}\n"
    Path(tmp_path, "s.c").write_text(src)
    r = subprocess.run([host_cc, "-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared",
                        "s.c", "-o", "s.so"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lib = ctypes.CDLL(str(tmp_path / "s.so"))
    lib.apply.restype = ctypes.c_ushort
    lib.apply.argtypes = [ctypes.c_int, ctypes.c_long]
    for i, s in enumerate(scales):
        for v in range(-3, 300):
            assert lib.apply(i, v) == s.apply(v), (i, v)
