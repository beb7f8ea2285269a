"""C firmware for Khepera and LEGO robots, emitted from the simplified circuit.

The modules, each with one job:

==============  =============================================================================
``ir``          the gate-list IR every target is emitted from (the boundary with the logic)
``netlist``     the adapter from the logic compiler's netlist to the IR
``fixedpoint``  exact integer thresholds, sensor scaling and rounding (no floats in firmware)
``motors``      the normalized motor table and its scaling to each target's units
``ports``       wiring the read sensors to a target's physical ports
``targets``     the target registry (robot, SDK, compiler, ports, motor units, templates)
``render``      the jinja2 environment over ``templates/``
``cemit``       the C89 core (``circuit.h``, ``circuit.c``)
``firmware``    putting one target's files together and writing them atomically
``toolchains``  compile checks with the cross compilers, object sizes per section
``host``        the host build loaded with ctypes, a controller like any other
==============  =============================================================================
"""

from circuitc.codegen.cemit import CoreSources, emit_core
from circuitc.codegen.firmware import Firmware, build_firmware, write_firmware
from circuitc.codegen.ir import CircuitIR, IRGate
from circuitc.codegen.targets import TARGETS, Target, get_target

__all__ = ["CircuitIR", "CoreSources", "Firmware", "IRGate", "TARGETS", "Target", "build_firmware", "emit_core",
           "get_target", "write_firmware"]
