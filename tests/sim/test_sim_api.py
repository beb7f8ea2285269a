"""The single-robot environment, trajectory pictures and the benchmark's smoke run."""

import numpy as np
import pytest

from sim import bench
from sim.bodies import khepera, parametric_robot
from sim.core import Batch
from sim.env import RobotEnv
from sim.plot import plot_trajectory
from sim.rollout import run
from sim_testkit import braitenberg

TABLE = [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [0.4, 0.4]]


def test_env_follows_the_gymnasium_api_on_the_same_core():
    env = RobotEnv(khepera(), "obstacle-avoidance", motor_table=TABLE, max_steps=30,
                   reward=lambda info: -info["max_ir"])
    obs, info = env.reset(seed=4)
    assert obs.shape == env.observation_shape == (16,) and obs.dtype == np.int32 and env.n_actions == 4
    batch = Batch(khepera(), "obstacle-avoidance", [4], motor_table=np.asarray(TABLE))
    assert np.array_equal(info["pose"], batch.poses()[0])
    actions = [0, 0, 1, 3, 2, 0] * 5
    for t, a in enumerate(actions):
        obs, reward, terminated, truncated, info = env.step(a)
        rec = batch.step(np.array([a]))
        assert np.array_equal(obs, batch.observe()[0]) and np.array_equal(info["pose"], batch.poses()[0])
        assert reward == -rec["max_ir"][0] and not terminated and truncated == (t == len(actions) - 1)
        assert set(info) >= {"max_ir", "v", "w", "bump", "coverage", "pose", "step"}
    again, _ = env.reset(seed=4)
    first, _ = RobotEnv(khepera(), "obstacle-avoidance").reset(seed=4)
    assert np.array_equal(again, first)


def test_env_wheel_actions_and_default_seeds():
    env = RobotEnv(parametric_robot(1.0, 2.0, 12.0, 10.0, ir_positions=[0.0, 0.5]), "coevolve-obstacle-avoidance")
    a, _ = env.reset()
    b, _ = env.reset()
    assert env.seed == 1  # without a seed, resets count up from 0
    fresh = RobotEnv(parametric_robot(1.0, 2.0, 12.0, 10.0, ir_positions=[0.0, 0.5]), "coevolve-obstacle-avoidance")
    assert np.array_equal(a, fresh.reset(seed=0)[0]) and np.array_equal(b, fresh.reset(seed=1)[0])
    assert not np.array_equal(fresh.reset(seed=0)[1]["pose"], fresh.reset(seed=1)[1]["pose"])
    obs, reward, *_ = env.step([0.5, -0.5])
    assert obs.shape == (2,) and reward == 0.0
    with pytest.raises(RuntimeError):
        RobotEnv(khepera(), "phototaxis").step([0, 0])


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_trajectory_plot_is_written_atomically(tmp_path, suffix):
    ro = run(Batch(khepera(), "box-pushing", [1, 2]), braitenberg, 60)
    path = plot_trajectory(ro, tmp_path / f"traj{suffix}", robot=1, every=4)
    data = path.read_bytes()
    assert data.startswith(b"\x89PNG") if suffix == ".png" else b"<svg" in data[:400]
    assert [p.name for p in tmp_path.iterdir()] == [f"traj{suffix}"]
    plot_trajectory(run(Batch(khepera(), "exploration", [1]), braitenberg, 20), tmp_path / f"e{suffix}")
    with pytest.raises(ValueError):
        plot_trajectory(ro, tmp_path / "traj.jpg")


def test_bench_quick_smoke():
    rows = bench.run(quick=True)
    assert len(rows) >= 5
    for row in rows:
        assert {"case", "value", "unit", "baseline", "baseline_name"} <= set(row)
        if row["unit"] == "robot-steps/s":
            assert row["baseline_name"] in (bench.BASELINE, bench.SINGLE_BASELINE)
        else:  # the bound, stage and scaling rows (tests/sim/test_sim_bench.py)
            assert row["unit"] == bench.NS_UNIT and row["higher_is_better"] is False
        assert row["value"] > 0 and row["baseline"] > 0
    assert [r["baseline_name"] for r in rows].count(bench.SINGLE_BASELINE) == 1


def test_env_continues_after_a_seed_and_refuses_steps_after_truncation():
    env = RobotEnv(khepera(light=False), "obstacle-avoidance", max_steps=2)
    env.reset(seed=9)
    env.reset()
    assert env.seed == 10
    env.step([1.0, 1.0])
    env.step([1.0, 1.0])
    with pytest.raises(RuntimeError, match="truncated"):
        env.step([1.0, 1.0])


def test_robot_env_checks_a_given_start_pose():
    env = RobotEnv(None, "obstacle-avoidance")
    free = env.reset(seed=3)[1]["pose"]
    assert np.array_equal(env.reset(seed=3, options={"start_pose": tuple(free)})[1]["pose"], free)
    with pytest.raises(ValueError, match="beyond the world's walls"):
        env.reset(seed=3, options={"start_pose": (5.0, 5.0, 0.0)})
    with pytest.raises(ValueError, match="unknown reset option 'pose'"):
        env.reset(seed=3, options={"pose": tuple(free)})
