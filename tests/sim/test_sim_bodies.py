"""Bodies: the Khepera's documented layout and the parametric robot's parameters and bounds."""

import math

import pytest

from sim.bodies import BODY_BOUNDS, SensorMount, khepera, parametric_robot, robot_from_body
from sim.errors import SimConfigError


def test_khepera_layout():
    k = khepera()
    ir = [k.sensors[i] for i in k.sensor_indices("ir")]
    light = [k.sensors[i] for i in k.sensor_indices("light")]
    assert k.sensor_indices("ir") == list(range(8)) and k.sensor_indices("light") == list(range(8, 16))
    assert 0.050 <= k.body_diameter <= 0.060 and 0.050 <= k.wheel_base <= 0.055
    assert 0.0075 <= k.wheel_radius <= 0.008
    front = [s for s in ir if abs(s.direction) < math.pi / 2]
    rear = [s for s in ir if abs(s.direction) > math.pi / 2]
    assert len(front) == 6 and len(rear) == 2
    # manual numbering: 0 left, 2 and 3 ahead, 5 right, 6 rear right, 7 rear left
    assert ir[0].y > 0 and ir[5].y < 0 and ir[2].direction == ir[3].direction == 0.0
    assert ir[6].y < 0 < ir[7].y and ir[6].x < 0 and ir[7].x < 0
    assert all(math.hypot(s.x, s.y) <= k.radius for s in ir)
    assert [(s.x, s.y, s.direction) for s in light] == [(s.x, s.y, s.direction) for s in ir]
    assert all(s.range == 0.05 for s in ir)


def test_parametric_robot_from_the_paper():
    r = parametric_robot(0.68, 1.56, 10.53, 10.53, ir_positions=[0.97, 0.25], virtual_ir=8)
    assert r.body_diameter == pytest.approx(0.1053) and r.wheel_radius == pytest.approx(0.0156)
    assert r.motor_time_constant == 0.68 and len(r.virtual_sensors) == 8
    left = r.sensors[1]
    assert left.x == pytest.approx(0.0, abs=1e-12) and left.y == pytest.approx(r.radius)
    assert left.direction == pytest.approx(math.pi / 2) and left.position == 0.25
    assert r.max_turn_rate == pytest.approx(2 * r.max_speed / r.wheel_base)


@pytest.mark.parametrize("key, value", [("motor_time_constant", 0.4), ("wheel_radius", 3.5),
                                        ("body_size", 9.0), ("wheel_base", 4.9)])
def test_out_of_range_body_values_name_the_key(key, value):
    body = {"motor_time_constant": 0.68, "wheel_radius": 1.56, "body_size": 10.53, "wheel_base": 10.0}
    body[key] = value
    with pytest.raises(SimConfigError) as err:
        robot_from_body(body)
    assert err.value.where == f"body.{key}"
    assert isinstance(err.value, ValueError)


def test_wheel_base_cannot_exceed_body_and_missing_keys():
    with pytest.raises(SimConfigError, match="exceeds the body size") as err:
        parametric_robot(1.0, 2.0, 12.0, 13.0)
    assert err.value.where == "body.wheel_base"
    with pytest.raises(SimConfigError) as err:
        robot_from_body({"motor_time_constant": 1.0, "wheel_radius": 2.0, "body_size": 12.0})
    assert err.value.where == "body.wheel_base" and "missing" in err.value.what
    assert set(BODY_BOUNDS) == {"motor_time_constant", "wheel_radius", "body_size", "wheel_base"}


@pytest.mark.parametrize("p", [-0.1, 1.0, float("nan")])
def test_sensor_positions_must_lie_in_unit_interval(p):
    with pytest.raises(SimConfigError):
        SensorMount.at_position("ir", p, 0.05)


def test_robot_from_body_khepera():
    assert robot_from_body("khepera").name == "khepera"
