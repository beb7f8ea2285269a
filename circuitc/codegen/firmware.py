"""Putting firmware together: the core, the target's glue, wiring and motor table, written out.

:func:`build_firmware` renders every file of a target in memory (every check happens before
anything is written); :func:`write_firmware` then writes them atomically, one file at a time
(:mod:`circuitc.atomic`), so an error never leaves a half-written output folder.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Sequence

from circuitc import __version__
from circuitc.atomic import write_files
from circuitc.codegen.cemit import CoreSources, emit_core
from circuitc.codegen.fixedpoint import LinearScale, LookupScale, MotorFilter
from circuitc.codegen.ir import CircuitIR
from circuitc.codegen.motors import ScaledRow, Table, check_table, default_table, format_fraction, scale_table
from circuitc.codegen.ports import Mode, Port, PortRequest, Wire, assign, sensor_angle, sensor_kind
from circuitc.codegen.render import render
from circuitc.codegen.targets import Target
from circuitc.errors import CircuitcError


@dataclass(frozen=True)
class Firmware:
    """Every file of one target's firmware, as text, with what went into it."""

    target: Target
    ir: CircuitIR
    core: CoreSources
    files: dict[str, str]
    wires: tuple[Wire, ...]
    rows: tuple[ScaledRow, ...]
    table_source: str
    period_ms: int
    notes: list[str] = field(default_factory=list)
    command_scale: Fraction = Fraction(1)
    motor_filter: MotorFilter | None = None

    def summary(self) -> dict:
        """Return a JSON-ready description (target, sensors, wiring, motor table, files)."""
        return {
            "target": self.target.name,
            "title": self.target.title,
            "sensors": list(self.ir.sensors),
            "sensors_read": [self.ir.sensors[i] for i in self.ir.sensors_read],
            "outputs": self.ir.n_outputs,
            "state_bits": self.ir.n_state,
            "gates": len(self.ir.gates),
            "wiring": [w.as_dict() for w in self.wires],
            "motor_units": self.target.motors.unit,
            "motor_table": [{"word": r.word, "left": r.left, "right": r.right,
                             "normalized": [format_fraction(x) for x in r.normalized]} for r in self.rows],
            "motor_table_source": self.table_source,
            "period_ms": self.period_ms,
            "command_scale": format_fraction(self.command_scale),
            "motor_filter": None if self.motor_filter is None else {
                "time_constant_s": self.motor_filter.tau_s, "coefficient": f"{self.motor_filter.coefficient}/4096"},
            "files": sorted(self.files),
        }


def _scale_name(mode: Mode) -> str:
    return "scale_" + mode.name.replace("-", "_")


def _host_wires(target: Target, ir: CircuitIR) -> tuple[Wire, ...]:
    wires = []
    for i in ir.sensors_read:
        name = ir.sensors[i]
        mode = target.modes[target.default_modes[sensor_kind(name)]]
        wires.append(Wire(i, name, Port(f"stdin column {i}", str(i), (mode.name,)), mode, sensor_angle(name), None))
    return tuple(wires)


def build_firmware(ir: CircuitIR, target: Target, *, table: Table | None = None, table_source: str = "",
                   period_ms: int | None = None, ports: Sequence[PortRequest] = (), title: str = "",
                   command_scale: Fraction | None = None, motor_filter_s: float | None = None) -> Firmware:
    """Render the firmware of *ir* for *target*; return it without writing anything.

    *table* is the normalized motor table (2^K rows; default: :func:`default_table`),
    *table_source* says where it came from, *period_ms* the control period (default: the
    target's, 100 ms), *ports* the user's ``--port`` pins, *command_scale* a factor in (0, 1]
    on every command (a build sheet's gearing leaves speed to spare) and *motor_filter_s* the
    time constant of a first-order filter on the commands (:class:`MotorFilter`). Raises :class:`CircuitcError` for
    anything the user can fix (too many sensors for the ports, a bad table, a bad period).
    """
    ir.validate()
    period = _period(target, period_ms)
    table, table_source = _checked_table(ir, table, table_source)
    _check_tables_fit(target, ir.n_outputs)
    scale = Fraction(1) if command_scale is None else Fraction(command_scale)
    table, table_source = _scaled(table, table_source, scale)
    filt = _motor_filter(motor_filter_s, period)
    rows = scale_table(table, target.motors)
    wires = _wires(target, ir, ports)
    core = emit_core(ir, title=title)
    context = _template_context(ir, target, title, wires, rows, table_source, period, filt)
    files = dict(core.files())
    for out, template in target.files.items():
        files[out] = render(template, **context)
    notes = [f"{w.sensor} -> port {w.port.name} ({w.mode.name}"
             + (f", {w.angle_error:.1f} deg from the circuit's sensor" if w.angle_error is not None else "") + ")"
             for w in wires]
    return Firmware(target, ir, core, files, wires, rows, table_source, period, notes, scale, filt)


def _period(target: Target, period_ms: int | None) -> int:
    """The control period in ms: *period_ms*, else the target's; raises CircuitcError outside 1..60000."""
    period = target.period_ms if period_ms is None else int(period_ms)
    if not 1 <= period <= 60000:
        raise CircuitcError("--period-ms", f"the control period must be 1..60000 ms, got {period_ms}")
    return period


def _checked_table(ir: CircuitIR, table: Table | None, table_source: str) -> tuple[Table, str]:
    """The motor table for *ir*'s outputs and where it came from (circuitc's default without one)."""
    if table is None:
        return default_table(ir.n_outputs), (table_source
                                             or f"circuitc's default table for {ir.n_outputs} outputs (docs/firmware.md)")
    return check_table(list(table), ir.n_outputs), table_source


def _check_tables_fit(target: Target, n_outputs: int) -> None:
    """Raise CircuitcError when the glue's two motor tables for *n_outputs* outputs alone outgrow the memory a
    program has on *target* (targets without a :attr:`~Target.program_memory` have megabytes)."""
    if not target.program_memory:
        return
    c_type, size = target.motors.c_type
    need = 2 * 2 ** n_outputs * size
    if need <= target.program_memory:
        return
    most = max(k for k in range(1, n_outputs) if 2 * 2 ** k * size <= target.program_memory)
    raise CircuitcError(f"--target {target.name}",
                        f"{n_outputs} outputs need two motor tables of {2 ** n_outputs} {c_type} "
                        f"({need} bytes), more than the {target.program_memory} bytes of "
                        f"{target.program_memory_note}; at most {most} outputs fit")


def _scaled(table: Table, table_source: str, scale: Fraction) -> tuple[Table, str]:
    """*table* with every command multiplied by *scale* in (0, 1], and its source saying so."""
    if not 0 < scale <= 1:
        raise CircuitcError("--command-scale", f"must be in (0, 1], got {format_fraction(scale)}")
    if scale == 1:
        return table, table_source
    return tuple((l * scale, r * scale) for l, r in table), f"{table_source}, scaled by {format_fraction(scale)}"


def _motor_filter(motor_filter_s: float | None, period: int) -> MotorFilter | None:
    """The first-order command filter of time constant *motor_filter_s* (None for none or 0)."""
    if motor_filter_s is None:
        return None
    if not (isinstance(motor_filter_s, (int, float)) and 0 <= motor_filter_s <= 60):
        raise CircuitcError("--motor-filter-s", f"the filter time constant must be 0..60 s, got {motor_filter_s}")
    return MotorFilter(period / 1000.0, float(motor_filter_s)) if motor_filter_s > 0 else None


def _wires(target: Target, ir: CircuitIR, ports: Sequence[PortRequest]) -> tuple[Wire, ...]:
    """The port each sensor the circuit reads is wired to (*ports*: the user's pins)."""
    if target.ports:
        return assign(target.name, target.ports, target.modes, ir.sensors, ir.sensors_read, ports,
                      target.default_modes)
    if ports:
        raise CircuitcError("--port", f"the {target.name} target has no sensor ports to pin")
    return _host_wires(target, ir)


def _template_context(ir: CircuitIR, target: Target, title: str, wires: Sequence[Wire], rows: Sequence[ScaledRow],
                      table_source: str, period: int, filt: MotorFilter | None) -> dict:
    """The names the target's templates (main.c, Makefile, README) are rendered with."""
    scales: dict[str, LinearScale | LookupScale] = {}
    for w in wires:
        scales.setdefault(_scale_name(w.mode), w.mode.scale)
    wire_rows = [{
        "index": w.index, "sensor": w.sensor, "port": w.port.name, "c_name": w.port.c_name, "mode": w.mode.name,
        "mode_description": w.mode.description, "scale": _scale_name(w.mode),
        "angle": "" if w.angle is None else f"{w.angle:.1f} deg",
        "angle_error": "" if w.angle_error is None else f"{w.angle_error:.1f} deg",
    } for w in wires]
    read = set(ir.sensors_read)
    return dict(
        version=__version__,
        target=target,
        title=title or ir.source,
        n_sensors=ir.n_sensors,
        n_outputs=ir.n_outputs,
        n_state=ir.n_state,
        raw_len=max(ir.n_sensors, 1),
        wires=wire_rows,
        modes_used=sorted({w.mode.name for w in wires}),
        scale_functions=[s.c_function(name) for name, s in sorted(scales.items())],
        scale_notes=[f"{name}: {s.describe()}" for name, s in sorted(scales.items())],
        table_type=target.motors.c_type[0],
        rows=[{"word": r.word, "left": r.left, "right": r.right,
               "normalized": f"({format_fraction(r.normalized[0])}, {format_fraction(r.normalized[1])})"}
              for r in rows],
        table_source=table_source,
        period_ms=period,
        sensor_rows=[{"index": i, "name": n, "read": i in read} for i, n in enumerate(ir.sensors)],
        example_line=" ".join(["512"] * ir.n_sensors),
        motors=target.motors,
        full_scale=format_fraction(target.motors.full_scale),
        stride="CIRCUIT_NUM_SENSORS" if ir.n_sensors > 0 else "1",
        filter=filt,
        filter_c=filt.c_function() if filt else "",
    )


def write_firmware(fw: Firmware, out_dir: str | Path) -> list[Path]:
    """Write every file of *fw* into *out_dir* (created if needed), the set whole or not at all
    (:func:`circuitc.atomic.write_files`); return their paths. Raises :class:`CircuitcError`,
    before writing any, when one of them cannot be replaced (a folder, a link, a device of that
    name), and with *out_dir* as it was when the disk is full."""
    return write_files(out_dir, dict(fw.files))
