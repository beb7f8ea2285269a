"""The firmware targets: what each robot's glue reads and drives, and how it is compiled.

Every target shares the C89 core (``circuit.h``/``circuit.c``) and adds its own ``main.c``,
``Makefile`` and ``README.md`` from ``templates/targets/<name>/``. The vendor API each glue
uses, with its value ranges, is cited in that target's templates and in ``docs/firmware.md``.

=========  ============================  =====================  ===========================
target     robot, SDK                    compiler               motor units (1.0 = ...)
=========  ============================  =====================  ===========================
host       this machine (tests, SIL)     gcc (C99 glue)         normalized, printed
khepera    Khepera I/II, K-Team BIOS     m68k-linux-gnu-gcc     8 mm/s units (75/8)
khepera4   Khepera IV, libkhepera        arm-linux-gnueabi-gcc  0.6781 mm/s units (111)
rcx        LEGO RCX, brickOS             h8300-hms-gcc 3.4.6    PWM duty 0..255 + direction
nxt        LEGO NXT, nxtOSEK             arm-none-eabi-gcc      PWM duty -100..100 %
ev3        LEGO EV3, ev3dev-c            arm-linux-gnueabi-gcc  tacho speed_sp (573 cnt/s)
=========  ============================  =====================  ===========================

Full scale is the simulator's top wheel speed where the robot is the simulated one: the
Khepera's 75 mm/s (10 rad/s on 7.5 mm wheels, ``sim/bodies.py``) is 75/8 BIOS units and
75/0.6781 = 111 Khepera IV units; the EV3's 573 tacho counts/s (1 count = 1 degree) is the
simulated LEGO robot's 10 rad/s. The RCX and NXT take a PWM duty, not a speed: 1.0 is full
duty, open loop; their glue scales each wheel by a calibration constant (MOTOR_GAIN_LEFT/RIGHT,
per mille, measured as docs/firmware.md says) so that full duty matches the simulated speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from circuitc.codegen.fixedpoint import LinearScale, LookupScale, distance_table
from circuitc.codegen.motors import MotorUnits
from circuitc.codegen.ports import KHEPERA_IR_ANGLES, Mode, Port
from circuitc.errors import CircuitcError

CORE_WARNINGS = ("-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror")
GLUE_WARNINGS = ("-Wall", "-Wextra", "-Werror")

IDENTITY = LinearScale(0, 1023)

#: brickOS dsensor.h: the active light sensor's raw words for white and black, and what
#: ds_scale (x >> 6) makes of them
LIGHT_RAW_WHITE, LIGHT_RAW_BLACK = 0x5080, 0xFFC0
RCX_LIGHT = LinearScale(LIGHT_RAW_WHITE >> 6, LIGHT_RAW_BLACK >> 6, inverted=True)

#: the simulated LEGO IR sensor's range (sim.bodies.LEGO_IR_RANGE), cm
LEGO_IR_RANGE_CM = 10
#: NXT ultrasonic sensor: ecrobot_get_sonar_sensor in cm -> the simulated IR curve
NXT_SONAR = LookupScale(0, distance_table(256, Fraction(1), LEGO_IR_RANGE_CM),
                        "the simulated LEGO IR response at that distance in cm (range 10 cm)")
#: EV3 IR sensor, IR-PROX: 0..100 spans about 0..70 cm (LEGO), 0.7 cm per step
EV3_CM_PER_PROX = Fraction(7, 10)
EV3_IR_PROX = LookupScale(0, distance_table(101, EV3_CM_PER_PROX, LEGO_IR_RANGE_CM),
                          "proximity x 0.7 cm, the simulated LEGO IR response there (range 10 cm)")

#: the kernel_id.h that nxtOSEK's sg writes from circuit.oil (SG 2.00: the task section is
#: empty, the APPMODE becomes a bit mask); a compile check needs it beside main.c
NXT_KERNEL_ID_H = """/* kernel_id.h: as nxtOSEK's sg writes it from circuit.oil (for compile checks) */
#ifndef KERNEL_ID_H
#define KERNEL_ID_H

 /****** Object TASK ******/

 /****** Object APPMODE ******/

#define appmode1\t(AppModeType)( 1U << 0 )

#endif\t/* ! KERNEL_ID_H */
"""


@dataclass(frozen=True)
class Target:
    """One firmware target (see the module table).

    ``cc`` is the cross compiler's command; ``cpu_flags`` go to every compile; ``glue_flags``
    to ``main.c`` only (``-ffreestanding`` on bare-metal targets); ``hosted`` says whether a C
    library is there (only then may the glue link). ``files`` maps each output file to its
    template under ``templates/``. ``ports``/``modes``/``default_modes`` describe the sensor
    inputs (:mod:`circuitc.codegen.ports`), ``motors`` the wheel command units. ``program_memory`` is the bytes a
    program has on a robot with little memory (0: megabytes), which the motor tables must fit in, and
    ``program_memory_note`` says what that memory is and where the SDK fixes it.
    """

    name: str
    title: str
    cc: str
    cpu_flags: tuple[str, ...]
    glue_flags: tuple[str, ...]
    hosted: bool
    ports: tuple[Port, ...]
    modes: dict[str, Mode]
    default_modes: dict[str, str]
    motors: MotorUnits
    files: dict[str, str] = field(default_factory=dict)
    period_ms: int = 100
    sdk: str = ""
    glue_files: tuple[str, ...] = ("main.c",)
    sdk_includes: tuple[str, ...] = ()
    sdk_marker: str = ""
    sdk_var: str = ""
    check_files: dict[str, str] = field(default_factory=dict)
    program_memory: int = 0
    program_memory_note: str = ""

    def include_dirs(self, root: Path) -> tuple[Path, ...]:
        """Return the include folders of the SDK unpacked at *root*, in the order its own build
        system passes them; an entry with a ``*`` is the first folder matching it (libkhepera
        builds into ``build-<target system>/``)."""
        return tuple(_first_match(root, d) for d in self.sdk_includes)

    def is_sdk_root(self, root: Path) -> bool:
        """True when *root* has the SDK's marker file (:attr:`sdk_marker`, ``*`` allowed)."""
        return not self.sdk_marker or _first_match(root, self.sdk_marker).is_file()

    @property
    def size_tool(self) -> str:
        """The binutils ``size`` matching :attr:`cc`."""
        return self.cc[: -len("gcc")] + "size" if self.cc.endswith("gcc") else "size"

    @property
    def core_flags(self) -> tuple[str, ...]:
        """Flags for ``circuit.c``: strict C89, warnings as errors, optimised for size."""
        return CORE_WARNINGS + ("-Os",) + self.cpu_flags

    @property
    def all_glue_flags(self) -> tuple[str, ...]:
        """Flags for the glue (``main.c``): warnings as errors, plus the target's own."""
        return GLUE_WARNINGS + ("-Os",) + self.cpu_flags + self.glue_flags


def _first_match(root: Path, pattern: str) -> Path:
    """Return ``root / pattern``, or with a ``*`` in it the first (sorted) existing match."""
    if "*" not in pattern:
        return root / pattern
    matches = sorted(root.glob(pattern))
    return matches[0] if matches else root / pattern


def _files(name: str, extra: tuple[str, ...] = ()) -> dict[str, str]:
    out = {f: f"targets/{name}/{f}.j2" for f in ("main.c", "Makefile", "README.md") + extra}
    return out


_KHEPERA_PORTS = tuple(Port(f"IR{k}", str(k), ("proximity",), a) for k, a in enumerate(KHEPERA_IR_ANGLES))

#: Khepera IV perimeter IR sensors in the order kh4_proximity_ir fills its buffer (libkhepera
#: kb_khepera4.c; the 4 ground sensors that follow are not wired), with their angles
_KH4_PERIMETER = (("back-left", 135.0), ("left", 90.0), ("front-left", 45.0), ("front", 0.0),
                  ("front-right", -45.0), ("right", -90.0), ("back-right", -135.0), ("back", 180.0))

TARGETS: dict[str, Target] = {}


def _register(t: Target) -> None:
    TARGETS[t.name] = t


_register(Target(
    name="host", title="this machine (tests and software in the loop)", cc="gcc",
    cpu_flags=(), glue_flags=("-std=c99",), hosted=True,
    ports=(), modes={"raw": Mode("raw", "IR", IDENTITY, "raw reading from standard input"),
                     "raw-light": Mode("raw-light", "LIGHT", IDENTITY, "raw reading from standard input")},
    default_modes={"IR": "raw", "LIGHT": "raw-light"},
    motors=MotorUnits("normalized command x 1000", Fraction(1000), 1000, True, "host prints per-mille commands"),
    files=_files("host", ("circuit_host.c",)), glue_files=("main.c", "circuit_host.c"),
    sdk="C99 standard library",
))

_register(Target(
    name="khepera", title="Khepera I/II (K-Team BIOS, MC68331)", cc="m68k-linux-gnu-gcc",
    cpu_flags=("-mcpu=cpu32",), glue_flags=("-ffreestanding",), hosted=False,
    ports=_KHEPERA_PORTS,
    modes={"proximity": Mode("proximity", "IR", IDENTITY,
                             "sens_get_pointer()->oProximitySensor[k], 10-bit 0..1023 (1023 touching)")},
    default_modes={"IR": "proximity"},
    motors=MotorUnits("BIOS speed unit (1 pulse/10 ms = 8 mm/s)", Fraction(75, 8), 127, True,
                      "Khepera User Manual 3.1.5: encoder pulse 0.08 mm, speed in pulses per 10 ms"),
    files=_files("khepera"), sdk="K-Team Khepera BIOS/KOS (sys/kos.h)", sdk_includes=("include",),
    sdk_marker="include/sys/kos.h", sdk_var="KTEAM",
))

_register(Target(
    name="khepera4", title="Khepera IV (libkhepera, Gumstix Overo, Linux)", cc="arm-linux-gnueabi-gcc",
    cpu_flags=("-mcpu=cortex-a8",), glue_flags=("-std=gnu99",), hosted=True,
    ports=tuple(Port(n, str(i), ("proximity",), a) for i, (n, a) in enumerate(_KH4_PERIMETER)),
    modes={"proximity": Mode("proximity", "IR", IDENTITY,
                             "kh4_proximity_ir(buf, dsPic): 12 little-endian 16-bit values, 10-bit 0..1023")},
    default_modes={"IR": "proximity"},
    motors=MotorUnits("libkhepera speed unit (KH4_SPEED_TO_MM_S = 0.6781 mm/s)", Fraction(75 * 10000, 6781), 1000,
                      True, "libkhepera kb_khepera4.h: KH4_SPEED_TO_MM_S 0.6781"),
    files=_files("khepera4"), sdk="libkhepera 2.x (khepera/khepera.h)", sdk_includes=("build-*/include",),
    sdk_marker="build-*/include/khepera/khepera.h", sdk_var="LIBKHEPERA_ROOT",
))

_register(Target(
    name="rcx", title="LEGO RCX (brickOS, H8/3292)", cc="h8300-hms-gcc",
    cpu_flags=(), glue_flags=("-ffreestanding",), hosted=False,
    ports=tuple(Port(str(k), f"SENSOR_{k}", ("active", "passive")) for k in (1, 2, 3)),
    modes={"active": Mode("active", "IR", RCX_LIGHT,
                          "light sensor in active mode (ds_active): reflected light; ds_scale(SENSOR_n) from "
                          "LIGHT_RAW_WHITE>>6 = 322 (1023) to LIGHT_RAW_BLACK>>6 = 1023 (0)"),
           "passive": Mode("passive", "LIGHT", RCX_LIGHT,
                           "light sensor in passive mode (ds_passive): ambient light; ds_scale(SENSOR_n) from "
                           "322 (bright, 1023) to 1023 (dark, 0)")},
    default_modes={"IR": "active", "LIGHT": "passive"},
    motors=MotorUnits("brickOS PWM duty 0..255 (MIN_SPEED..MAX_SPEED) plus direction", Fraction(255), 255, False,
                      "brickOS dmotor.h: MIN_SPEED 0, MAX_SPEED 255; MotorDirection off/fwd/rev/brake"),
    files=_files("rcx"), sdk="brickOS 0.9.0 (dsensor.h, dmotor.h, unistd.h, time.h)", sdk_includes=("include", "boot"),
    sdk_marker="Makefile.user", sdk_var="BRICKOS_ROOT",
    program_memory=0xEF30 - 0xB000,
    program_memory_note="RAM brickOS gives a program's code, data and stack (from 0xb000 to the LCD data at "
                        "0xef30: Makefile.user, kernel/mm.c)",
))

_register(Target(
    name="nxt", title="LEGO NXT (nxtOSEK, AT91SAM7S256)", cc="arm-none-eabi-gcc",
    cpu_flags=("-mcpu=arm7tdmi",), glue_flags=("-ffreestanding",), hosted=False,
    ports=tuple(Port(f"S{k}", f"NXT_PORT_S{k}", ("light-active", "light", "sonar")) for k in (1, 2, 3, 4)),
    modes={"light-active": Mode("light-active", "IR", LinearScale(0, 1023, inverted=True),
                                "light sensor, lamp on (ecrobot_set_light_sensor_active): A/D 0..1023, "
                                "brighter is lower"),
           "light": Mode("light", "LIGHT", LinearScale(0, 1023, inverted=True),
                         "light sensor, lamp off (ecrobot_set_light_sensor_inactive): A/D 0..1023, brighter is lower"),
           "sonar": Mode("sonar", "IR", NXT_SONAR,
                         "ultrasonic sensor (ecrobot_get_sonar_sensor): distance in cm through the simulated "
                         "LEGO IR curve, 0 cm -> 1023, 10 cm and beyond -> 0; no reading keeps the last")},
    default_modes={"IR": "light-active", "LIGHT": "light"},
    motors=MotorUnits("nxt_motor_set_speed PWM duty -100..100 %", Fraction(100), 100, True,
                      "nxtOSEK nxt_motors.h: nxt_motor_set_speed(port, speed_percent, brake)"),
    files=_files("nxt", ("circuit.oil",)), sdk="nxtOSEK 3.02 (kernel.h, kernel_id.h, ecrobot_interface.h)",
    sdk_includes=("lejos_nxj/src/nxtvm/platform/nxt", "lejos_nxj/src/nxtvm/javavm", "ecrobot/bios", "ecrobot",
                  "ecrobot/c", "c++", "toppers_osek/kernel", "toppers_osek/com", "toppers_osek/include",
                  "toppers_osek/config/at91sam7s-gnu", "toppers_osek/config/at91sam7s-gnu/lego_nxt",
                  "toppers_osek/sg", "toppers_osek/syslib/at91sam7s-gnu/lego_nxt"),
    check_files={"kernel_id.h": NXT_KERNEL_ID_H}, sdk_marker="ecrobot/ecrobot.mak", sdk_var="NXTOSEK",
    program_memory=64 * 1024 - 64,
    program_memory_note="RAM nxtOSEK runs its .rxe and RAM images from, its own code included (ecrobot_rxe.ld)",
))

_register(Target(
    name="ev3", title="LEGO EV3 (ev3dev, ev3dev-c)", cc="arm-linux-gnueabi-gcc",
    cpu_flags=("-march=armv4t", "-mtune=arm926ej-s"), glue_flags=("-std=gnu99",), hosted=True,
    ports=tuple(Port(str(k), f"INPUT_{k}", ("ir-prox", "ambient")) for k in (1, 2, 3, 4)),
    modes={"ir-prox": Mode("ir-prox", "IR", EV3_IR_PROX,
                           "EV3 IR sensor, mode IR-PROX: proximity 0..100 (about 0.7 cm each) through the "
                           "simulated LEGO IR curve (range 10 cm)"),
           "ambient": Mode("ambient", "LIGHT", LinearScale(0, 100),
                           "EV3 color sensor, mode COL-AMBIENT: ambient light 0..100 %")},
    default_modes={"IR": "ir-prox", "LIGHT": "ambient"},
    motors=MotorUnits("tacho speed_sp in counts/s (large motor: 360 counts/rev, max_speed 1050)", Fraction(573), 1050,
                      True, "ev3dev tacho-motor class: speed_sp in tacho counts per second, up to max_speed"),
    files=_files("ev3"), sdk="ev3dev-c (ev3.h, ev3_port.h, ev3_sensor.h, ev3_tacho.h)", sdk_includes=("source/ev3",),
    sdk_marker="source/ev3/ev3.h", sdk_var="EV3DEV_C",
))


def get_target(name: str) -> Target:
    """Return the target called *name*; raise a user error listing the known ones."""
    try:
        return TARGETS[name]
    except KeyError:
        raise CircuitcError("--target", f"unknown target {name!r}; choose from {', '.join(TARGETS)}") from None
