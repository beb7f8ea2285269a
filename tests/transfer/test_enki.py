"""The Enki program: a known reading, the stale-ray workaround, deterministic trials, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from circuitc.body import KHEPERA
from circuitc.cli.inputs import load_controller
from circuitc.cli.main import main
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.tasks.config import load_task
from circuitc.transfer import enki, scenario
from circuitc.transfer.compare import transfer
from circuitc.tree.parser import parse
from tests.toolchain import require_enki
import dataclasses

from sim.bodies import khepera
from sim.core import Batch
from sim.world import load_world

AVOIDER = "examples/evolved-obstacle-avoidance.json"


@pytest.fixture(scope="module")
def program():
    require_enki()
    ctl = load_controller(AVOIDER)
    ir = compile_for_firmware(ctl.tree).ir
    return enki.build_program(ir, [enki.Wiring(i, i) for i in ir.sensors_read],
                              load_task("obstacle-avoidance").motor_table)


ARENA = load_world({"arena": [0.6, 0.6]}).base


def _front_reading(program, distances, *, stale=False, then_open=False):
    # IR2 of Enki's Khepera sits 1.6 cm ahead of the centre, facing straight ahead
    poses = [(60.0 - 1.6 - d, 30.0, 0.0) for d in distances] + ([(30.0, 30.0, 0.0)] if then_open else [])
    out = program.run(scenario.probe_scenario(scenario.enki_khepera(ir_noise=0.0), ARENA, poses, stale=stale))
    return enki.parse_probes(out)[:, 2]


def test_a_wall_at_a_known_distance_reads_enkis_response(program):
    # facing a flat wall, the side rays meet it at d / cos(15 deg), so the centre ray's correction
    # cancels them and the sensor reads the response function at d
    d = np.array([1.0, 1.5, 2.0, 3.0, 5.0, 8.0])
    got = _front_reading(program, d)
    want = [scenario.ir_response(x) for x in d]
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert got[0] == pytest.approx(757.959, abs=1e-3)  # m (c - x0^2) / (1 + 1.8 + 7) at 1 cm


def test_the_library_keeps_a_stale_reading_and_the_program_clears_it(program):
    stale = _front_reading(program, [4.0], stale=True, then_open=True)
    fresh = _front_reading(program, [4.0], then_open=True)
    assert stale[0] == fresh[0] == pytest.approx(scenario.ir_response(4.0))
    assert stale[1] == pytest.approx(stale[0])  # libenki 1.6.99: the wall is 26 cm away, the value stays
    assert fresh[1] == 0.0


def _circuitc_front(model, s_cm):
    """circuitc's front pair (IR2, IR3) facing a wall *s_cm* from the Khepera's edge, noise off."""
    x = 0.6 - khepera().radius - s_cm / 100.0 - 1e-6
    b = Batch(khepera(light=False), {"name": "wall", "arena": [0.6, 0.6]}, [1], start_poses=[(x, 0.3, 0.0)],
              noise=0.0, robust=model)
    return b.observe()[0][[2, 3]].astype(float)


@pytest.mark.parametrize("s_cm", [1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0])
def test_the_avoiders_robust_ranges_hold_enkis_reading(program, s_cm):
    # Enki's front sensors sit 1 cm inside its 2.6 cm body: a wall s from the edge is s + 1 cm away
    got = _front_reading(program, [s_cm + 1.0])[0]
    assert got == pytest.approx(scenario.ir_response(s_cm + 1.0))
    r = load_task("obstacle-avoidance").robust
    low = dataclasses.replace(r, ir_offset=(r.ir_offset[0],) * 2, ir_floor=0.0, ir_gain=(r.ir_gain[0],) * 2,
                              ir_range=(r.ir_range[0],) * 2, ir_curve=(r.ir_curve[1],) * 2)
    high = dataclasses.replace(r, ir_offset=(r.ir_offset[1],) * 2, ir_floor=0.0, ir_gain=(r.ir_gain[1],) * 2,
                               ir_range=(r.ir_range[1],) * 2, ir_curve=(r.ir_curve[0],) * 2)
    # the weakest and the strongest sensor the task draws (less and more the floor's noise)
    assert (_circuitc_front(low, s_cm) - r.ir_floor < got).all()
    assert (got < _circuitc_front(high, s_cm) + r.ir_floor).all()


def test_missing_enki_is_one_line_naming_the_package(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(enki, "ENKI_HEADER", tmp_path / "absent.h")
    assert main(["transfer", AVOIDER, "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "libenki-dev" in err


def test_transfer_runs_are_deterministic_and_match_circuitcs_starts():
    require_enki()
    ctl = load_controller(AVOIDER)
    task = load_task("obstacle-avoidance").for_individual(ctl.individual.extra)
    a = transfer(ctl.tree, ctl.body, task, trials=3, seed=5, steps=60)
    b = transfer(ctl.tree, ctl.body, task, trials=3, seed=5, steps=60)
    for x, y in ((a.circuitc, b.circuitc), (a.enki, b.enki)):
        np.testing.assert_array_equal(x.poses, y.poses)
        np.testing.assert_array_equal(x.bumps, y.bumps)
    # both start every trial from the same pose
    np.testing.assert_allclose(a.enki.poses[:, 0], a.circuitc.poses[:, 0], atol=1e-8)
    c = transfer(ctl.tree, ctl.body, task, trials=3, seed=6, steps=60)
    assert not np.array_equal(c.enki.poses, a.enki.poses)


def test_both_count_distance_as_the_path_driven_at_the_firmwares_speed():
    require_enki()
    # a brain whose outputs are always 0: word 0, full speed forward, in a 3 m arena
    never = "(AND (> IR{k} 0.5) (> 0.5 IR{k}))"
    tree = parse("(PROG " + " ".join(never.format(k=k) for k in (2, 3, 4)) + ")")
    task = load_task("obstacle-avoidance")
    rep = transfer(tree, KHEPERA, task, trials=12, seed=3, steps=40, poses=False,
                   world={"name": "open", "arena": [3.0, 3.0]})
    clear = (rep.circuitc.bumps == 0) & (rep.enki.bumps == 0)
    assert clear.sum() >= 8
    # the firmware's forward row is 9 BIOS units of 8 mm/s (75/8 rounded): 7.2 cm/s, 40 steps of 0.1 s
    assert rep.enki.distance[clear].mean() == pytest.approx(40 * 0.1 * 0.072, rel=0.01)
    # circuitc's 7.5 cm/s, its speed gain drawn about 1 and its motor lag on the first step
    assert rep.circuitc.distance[clear].mean() == pytest.approx(rep.enki.distance[clear].mean(), rel=0.05)


def test_transfer_cli_json_and_plot(tmp_path, capsys):
    require_enki()
    plot = tmp_path / "t.png"
    assert main(["transfer", "examples/evolved-coevolve-obstacle-avoidance.json", "--trials", "2", "--steps", "30",
                 "--json", "--plot", str(plot)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["task"] == "coevolve-obstacle-avoidance" and data["trials"] == 2
    assert set(data["enki"]) >= {"bump_free", "mean_distance", "mean_coverage", "mean_box_distance"}
    assert data["enki"]["mean_distance"] > 0
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_transfer_steps_are_bounded_as_a_tasks_are(capsys):
    require_enki()
    argv = ["transfer", "examples/evolved-coevolve-obstacle-avoidance.json", "--trials", "1", "--steps", "100001"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "evaluation.steps: must be a whole number from 1 to 100000" in err, err


def test_parametric_sensors_scale_the_khepera_response_to_their_range():
    from sim.bodies import parametric_robot

    robot = parametric_robot(0.5, 1.0, 10.0, 9.95, ir_positions=[0.0, 0.25])
    er = scenario.enki_parametric(robot)
    assert er.radius == pytest.approx(5.0) and er.wheel_base == pytest.approx(9.95)
    (x, y, _, a, rng, m, x0, c), (_, _, _, a2, *_rest) = er.sensors
    assert (x, y, a) == pytest.approx((5.0, 0.0, 0.0)) and a2 == pytest.approx(math.pi / 2)
    # twice the range: the reading at 2d equals the Khepera sensor's at d
    for d in (0.5, 2.0, 7.0):
        assert scenario.ir_response(2 * d, m=m, x0=x0, c=c, range_cm=rng) == pytest.approx(scenario.ir_response(d))


def test_bench_enki_quick_row(capsys):
    require_enki()
    assert main(["bench", "enki", "--quick", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert len(rows) == 1 and rows[0]["unit"] == "robot-steps/s" and rows[0]["value"] > 0 and rows[0]["baseline"] > 0


@pytest.mark.slow
def test_the_shipped_robots_in_enki():
    """The figures docs/evolution.md gives for the shipped robots in Enki (100 trials, seed 1)."""
    require_enki()
    figures = {}
    for name in ("obstacle-avoidance", "exploration", "coevolve-obstacle-avoidance"):
        ctl = load_controller(f"examples/evolved-{name}.json")
        task = load_task(name).for_individual(ctl.individual.extra)
        figures[name] = transfer(ctl.tree, ctl.body, task, trials=100, seed=1, poses=False).as_dict()
    oa = figures["obstacle-avoidance"]
    assert oa["enki"]["bump_free"] >= 95 and oa["circuitc"]["bump_free"] >= 95
    assert 0.9 <= oa["distance_ratio"] <= 1.1  # Enki's distance within 10 % of circuitc's
    assert figures["exploration"]["enki"]["mean_coverage"] >= 0.80
    assert figures["coevolve-obstacle-avoidance"]["enki"]["bump_free"] >= 90
