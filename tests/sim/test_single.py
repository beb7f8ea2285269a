"""sim.single: one compiled call a step gives the Batch's own bits (readings, records, poses)."""

import numpy as np
import pytest

from sim.bodies import khepera, parametric_robot
from sim.core import Batch
from sim.single import SingleRobot
from sim_testkit import gridded_world

TABLE = np.array([[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [0.5, 0.5]])
CASES = [
    ("obstacle-avoidance", khepera(light=False)),
    ("phototaxis", khepera()),
    ("box-pushing", khepera(light=False)),
    ("exploration", khepera(light=False)),
    ("coevolve-obstacle-avoidance", parametric_robot(0.68, 1.56, 10.53, 10.53, ir_positions=[0.125, 0.0, 0.875])),
    (gridded_world(), khepera(light=False)),  # the broad phase's grid, and a box
]


@pytest.mark.parametrize("world,robot", CASES, ids=[c[0] if isinstance(c[0], str) else c[0]["name"] for c in CASES])
def test_single_robot_steps_are_the_batch_steps(world, robot):
    seed = 6
    ref = Batch(robot, world, [seed], motor_table=TABLE)
    fast = SingleRobot(Batch(robot, world, [seed], motor_table=TABLE))
    rng = np.random.default_rng(1)
    assert np.array_equal(ref.observe()[0], fast.observation())
    for t in range(250):
        if t % 3 == 0:
            i = int(rng.integers(len(TABLE)))
            expected = ref.step(np.array([i]))
            fast.step(i)
        else:
            cmd = rng.uniform(-1.3, 1.3, 2)  # outside [-1, 1] too: saturated alike
            expected = ref.step(cmd[None])
            fast.step(cmd)
        got = fast.records()
        assert expected.keys() == got.keys()
        for name in expected:
            assert np.array_equal(expected[name], got[name]), (t, name)
        assert np.array_equal(ref.observe()[0], fast.observation()), t
        assert np.array_equal(ref.poses(), fast.batch.poses()) and np.array_equal(ref.boxes(), fast.batch.boxes())
    assert fast.steps == ref.steps == 250
    assert np.array_equal(ref.visited, fast.batch.visited)


def test_bad_actions_are_refused_without_moving():
    fast = SingleRobot(Batch(khepera(light=False), "obstacle-avoidance", [0], motor_table=TABLE))
    pose = fast.batch.poses().copy()
    with pytest.raises(ValueError, match="out of range"):
        fast.step(len(TABLE))
    with pytest.raises(ValueError, match="finite"):
        fast.step([float("nan"), 0.0])
    assert fast.steps == 0 and np.array_equal(fast.batch.poses(), pose)
    with pytest.raises(ValueError, match="one robot"):
        SingleRobot(Batch(khepera(), "obstacle-avoidance", [0, 1]))
