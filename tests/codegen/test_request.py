"""The firmware request: options laid over a build record, and the control-period rule."""

from fractions import Fraction

from circuitc.codegen.buildrecord import BuildSettings
from circuitc.codegen.ir import GT, CircuitIR, IRGate
from circuitc.codegen.ports import PortRequest
from circuitc.codegen.request import FirmwareRequest, control_period_ms

RECORD = BuildSettings("nxt", Fraction(3, 4), 0.3, (PortRequest("IR0", "S1", None), PortRequest("IR1", "S2", None)))


def test_without_a_record_the_options_are_the_request():
    req = FirmwareRequest.merged(None, [PortRequest("IR1", "S4", None)], Fraction(1, 2), 0.1)
    assert req == FirmwareRequest((PortRequest("IR1", "S4", None),), Fraction(1, 2), 0.1, None)
    assert FirmwareRequest.merged(None) == FirmwareRequest()


def test_an_option_wins_over_the_record():
    req = FirmwareRequest.merged(RECORD, [PortRequest("IR1", "S4", None)], None, 0.0)
    # the user's pin first, then the record's ports of the other sensors
    assert req.ports == (PortRequest("IR1", "S4", None), PortRequest("IR0", "S1", None))
    assert req.command_scale == Fraction(3, 4)  # the record's: no option given
    assert req.motor_filter_s == 0.0  # the option's, though it is zero
    assert FirmwareRequest.merged(RECORD, command_scale=Fraction(1, 3)).command_scale == Fraction(1, 3)


def test_the_record_ports_of_unread_sensors_are_dropped():
    ir = CircuitIR(sensors=("IR0", "IR1", "IR2"), gates=(IRGate(GT, (1,), 500),), outputs=(0,))
    assert ir.sensors_read == (1,)
    req = FirmwareRequest.merged(RECORD, [PortRequest("IR2", "S3", None)]).for_circuit(ir)
    # IR0's record port goes (the circuit does not read it); the user's IR2 pin stays, so that
    # the wiring names the mistake
    assert req.ports == (PortRequest("IR2", "S3", None), PortRequest("IR1", "S2", None))
    plain = FirmwareRequest.merged(None, [PortRequest("IR0", "S3", None)])
    assert plain.for_circuit(ir) is plain


def test_control_period_is_the_time_step_in_whole_ms():
    assert control_period_ms(0.1) == 100
    assert control_period_ms(0.05) == 50
    assert control_period_ms(0.0004) == 1  # never below 1 ms
    assert control_period_ms(0.0126) == 13
