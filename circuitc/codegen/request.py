"""What a firmware build is asked for besides the circuit and its motor table.

A :class:`FirmwareRequest` holds the sensor ports pinned, the command scale and the motor
filter, merged from the user's options and an individual's build record
(:mod:`circuitc.codegen.buildrecord`): an option wins over the record, and the record's ports
apply only to sensors the simplified circuit reads. :func:`control_period_ms` is the one rule
for the control period a task's time step gives the firmware.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Sequence

from circuitc.codegen.buildrecord import BuildSettings
from circuitc.codegen.ir import CircuitIR
from circuitc.codegen.ports import PortRequest


def control_period_ms(dt: float) -> int:
    """The firmware's control period for a task time step of *dt* seconds: whole ms, at least 1."""
    return max(1, round(dt * 1000))


@dataclass(frozen=True)
class FirmwareRequest:
    """The ports, command scale and motor filter to build firmware with (None: the target's default)."""

    ports: tuple[PortRequest, ...] = ()
    command_scale: Fraction | None = None
    motor_filter_s: float | None = None
    #: the build record the settings came from, if one applied to the target
    build: BuildSettings | None = None

    @classmethod
    def merged(cls, build: BuildSettings | None, ports: Sequence[PortRequest] = (),
               command_scale: Fraction | None = None, motor_filter_s: float | None = None) -> "FirmwareRequest":
        """Return the request of the user's *ports*, *command_scale* and *motor_filter_s* laid over
        the *build* record's: a sensor the user pins keeps the user's port; a scale or filter given
        replaces the record's."""
        requests = list(ports)
        scale = tau = None
        if build is not None:
            scale, tau = build.command_scale, build.motor_filter_s
            pinned = {r.sensor for r in requests}
            requests += [r for r in build.ports if r.sensor not in pinned]
        if command_scale is not None:
            scale = command_scale
        if motor_filter_s is not None:
            tau = motor_filter_s
        return cls(tuple(requests), scale, tau, build)

    def for_circuit(self, ir: CircuitIR) -> "FirmwareRequest":
        """Return this request without the build record's ports of sensors *ir* does not read
        (simplification may drop a sensor the body carries); the user's own pins stay."""
        if self.build is None:
            return self
        read = {ir.sensors[i] for i in ir.sensors_read}
        build_ports = self.build.ports
        return replace(self, ports=tuple(r for r in self.ports if r.sensor in read or r not in build_ports))
