"""The robust model: the noise floor and each variation change readings as stated; the core still
equals the reference loop bit for bit with it on."""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.bodies import khepera
from sim.core import Batch
from sim.reference import ReferenceRobot
from sim.robust import OFF, RobustModel, draw
from sim.world import load_world

OPEN = {"name": "open", "arena": [2.0, 2.0]}
WALLED = {"name": "walled", "arena": [0.3, 0.3], "obstacles": [{"shape": "circle", "center": [0.15, 0.2], "radius": 0.02}]}
FULL = RobustModel(ir_offset=(25.0, 60.0), ir_floor=20.0, ir_gain=(0.6, 1.4), ir_range=(0.8, 2.0),
                   ir_curve=(0.5, 2.0), ir_aperture=(0.5, 1.5), ray_side_weight=(0.3, 1.0),
                   ray_centre_weight=(0.3, 1.0), motor_time_constant=(0.1, 2.0), speed_gain=(0.85, 1.15),
                   wheel_imbalance=0.05)
poses = st.tuples(st.floats(0.05, 0.25), st.floats(0.05, 0.25), st.floats(-3.14, 3.14))


def _ir(world, model, pose, seed=3, noise=0.05):
    b = Batch(khepera(light=False), world, [seed], start_poses=[pose], robust=model, noise=noise)
    return b.observe()[0][:8].astype(int)


def test_open_space_reads_the_floor_never_zero():
    plain = _ir(OPEN, None, (1.0, 1.0, 0.0))
    assert (plain == 0).all()
    for seed in range(20):
        got = _ir(OPEN, FULL, (1.0, 1.0, 0.0), seed)
        assert (got > 0).all() and (got <= 60 + 21).all()


def test_the_floor_noise_changes_every_step_and_flips_empty_comparisons():
    model = RobustModel(ir_offset=(40.0, 40.0), ir_floor=20.0)
    b = Batch(khepera(light=False), OPEN, [1], start_poses=[(1.0, 1.0, 0.0)], robust=model)
    rows = []
    for _ in range(40):
        rows.append(b.observe()[0][:8].copy())
        b.step(np.zeros((1, 2)))
    rows = np.array(rows)
    assert rows.min() >= 40 * 0.95 - 20 - 1 and rows.max() <= 40 * 1.05 + 20 + 1
    flips = rows[:, 3] > rows[:, 7]
    assert 5 < flips.sum() < 35  # IR3 > IR7 of two empty sensors: a coin toss


@settings(max_examples=25, deadline=None)
@given(poses)
def test_gain_and_offset_scale_readings_as_stated(pose):
    base = _ir(WALLED, None, pose, noise=0.0)
    model = RobustModel(ir_gain=(0.5, 0.5), ir_offset=(100.0, 100.0))
    got = _ir(WALLED, model, pose, noise=0.0)
    want = np.floor(1023 * (100.0 / 1023 + 0.5 * base / 1023.0) + 0.5)
    assert np.all(np.abs(got - want) <= 1)  # base is itself rounded: half a count each way


@settings(max_examples=25, deadline=None)
@given(poses, st.sampled_from(["curve", "range", "side", "weights"]))
def test_each_ir_variation_moves_readings_the_stated_way(pose, which):
    base = _ir(WALLED, None, pose, noise=0.0)
    up = {"curve": RobustModel(ir_curve=(0.5, 0.5)),       # response ** 0.5 >= response
          "range": RobustModel(ir_range=(1.5, 1.5)),        # a longer range reads more
          "side": RobustModel(ray_side_weight=(1.0, 1.0)),  # heavier side rays
          "weights": RobustModel(ray_centre_weight=(1.0, 1.0), ray_side_weight=(1.0, 1.0))}[which]
    got = _ir(WALLED, up, pose, noise=0.0)
    assert np.all(got >= base)
    down = {"curve": RobustModel(ir_curve=(2.0, 2.0)), "range": RobustModel(ir_range=(0.8, 0.8)),
            "side": RobustModel(ray_side_weight=(0.3, 0.3)),
            "weights": RobustModel(ray_centre_weight=(0.3, 0.3), ray_side_weight=(0.3, 0.3))}[which]
    assert np.all(_ir(WALLED, down, pose, noise=0.0) <= base)


def test_speed_gain_and_imbalance_drive_the_wheels_as_stated():
    def drive(model):
        b = Batch(khepera(light=False), OPEN, [2], start_poses=[(1.0, 1.0, 0.0)], robust=model, noise=0.0)
        for _ in range(30):
            b.step(np.ones((1, 2)))
        return b.x[0] - 1.0, b.th[0]

    plain_dx, plain_th = drive(None)
    fast_dx, fast_th = drive(RobustModel(speed_gain=(1.1, 1.1)))
    assert fast_dx == pytest.approx(1.1 * plain_dx, rel=1e-6) and plain_th == fast_th == 0.0
    model = RobustModel(wheel_imbalance=0.05)
    var = draw(model, 2, 8)
    _, th = drive(model)
    assert np.sign(th) == -np.sign(var.wheel_gain[0] - var.wheel_gain[1])  # the faster left wheel turns it right


def test_time_constant_scale_slows_the_step_response():
    def speed_after(model, steps=2):
        b = Batch(khepera(light=False), OPEN, [2], start_poses=[(1.0, 1.0, 0.0)], robust=model, noise=0.0)
        for _ in range(steps):
            b.step(np.ones((1, 2)))
        return b.wl[0]
    assert speed_after(RobustModel(motor_time_constant=(2.0, 2.0))) < speed_after(None) < \
        speed_after(RobustModel(motor_time_constant=(0.2, 0.2)))


def test_variation_is_a_function_of_the_seed():
    assert draw(FULL, 7, 8) == draw(FULL, 7, 8)
    assert draw(FULL, 7, 8) != draw(FULL, 8, 8)
    assert draw(OFF, 7, 8).gain == (1.0,) * 8


@pytest.mark.parametrize("world", ["obstacle-avoidance", "box-pushing", "coevolve-obstacle-avoidance"])
def test_core_equals_reference_bit_for_bit_with_the_robust_model(world):
    rng = np.random.default_rng(4)
    from sim.bodies import parametric_robot
    robot = (parametric_robot(0.7, 1.5, 12.0, 10.0, ir_positions=[0.0, 0.1, 0.9]) if world.startswith("coevolve")
             else khepera(light=False))
    seeds = [11, 12, 13]
    table = np.array([[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [0.5, 0.5]])
    batch = Batch(robot, world, seeds, motor_table=table, robust=FULL)
    spec = load_world(world)
    refs = [ReferenceRobot(robot, spec.layout(s), s, motor_table=table, robust=FULL,
                           start=(batch.x[i], batch.y[i], batch.th[i])) for i, s in enumerate(seeds)]
    for _ in range(120):
        obs = batch.observe()
        virtual = batch.virtual_readings()
        for i, ref in enumerate(refs):
            readings, ref_virtual = ref.observe()
            assert list(obs[i, :len(robot.sensors)]) == readings and list(virtual[i]) == ref_virtual
        actions = rng.integers(0, 4, size=len(seeds))
        rec = batch.step(actions)
        for i, ref in enumerate(refs):
            mine = ref.step(int(actions[i]))
            assert rec["bump"][i] == mine["bump"] and rec["v"][i] == mine["v"]
            assert (batch.x[i], batch.y[i], batch.th[i]) == (ref.x, ref.y, ref.th)


def test_whole_trial_rollout_equals_stepping_with_the_robust_model():
    from tests.sim.test_sim_determinism import MIX
    from tests.sim.test_sim_rollout_tables import MOTORS, final_state, random_policy, step_by_step

    def make():
        robots, worlds, seeds = zip(*MIX)
        return Batch(list(robots), list(worlds), list(seeds), motor_table=MOTORS, robust=FULL)

    a, b = make(), make()
    got = a.rollout_tables(random_policy(a, 3), 120)
    want = step_by_step(b, random_policy(b, 3), 120)
    for k, v in got.items():
        np.testing.assert_array_equal(v, want[k], err_msg=k)
    np.testing.assert_array_equal(final_state(a), final_state(b))


@settings(max_examples=25, deadline=None)
@given(poses)
def test_the_aperture_moves_only_the_side_rays(pose):
    only_centre = RobustModel(ray_side_weight=(0.0, 0.0))
    wide = RobustModel(ray_side_weight=(0.0, 0.0), ir_aperture=(1.4, 1.4))
    np.testing.assert_array_equal(_ir(WALLED, only_centre, pose, noise=0.0), _ir(WALLED, wide, pose, noise=0.0))


def test_the_aperture_changes_what_the_side_rays_see():
    rng = np.random.default_rng(0)
    narrow, wide = RobustModel(ir_aperture=(0.6, 0.6)), RobustModel(ir_aperture=(1.4, 1.4))
    changed = 0
    for _ in range(40):
        pose = (rng.uniform(0.05, 0.25), rng.uniform(0.05, 0.25), rng.uniform(-3.1, 3.1))
        changed += not np.array_equal(_ir(WALLED, narrow, pose, noise=0.0), _ir(WALLED, wide, pose, noise=0.0))
    assert changed >= 10
