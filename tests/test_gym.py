"""circuitc.gym: every built-in task registered with Gymnasium, checked by Gymnasium's checker,
its vector entry point against SyncVectorEnv, and the README's example run as written."""

import dataclasses
import re
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.vector import SyncVectorEnv

import circuitc.gym as cgym
from circuitc.tasks import builtin_tasks, load_task
from circuitc.tasks.fitness import Penalty

README = Path(__file__).resolve().parent.parent / "README.md"


def test_every_builtin_task_has_a_continuous_and_a_discrete_id():
    ids = cgym.env_ids()
    assert len(ids) == 2 * len(builtin_tasks()) and "circuitc/ObstacleAvoidance-v0" in ids
    assert all(i in gymnasium.registry for i in ids)


@pytest.mark.parametrize("env_id", cgym.env_ids())
def test_check_env_is_clean(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Gymnasium's checker reports through warnings
        env = gymnasium.make(env_id)
        check_env(env.unwrapped)
    task = load_task(env.unwrapped.spec.kwargs["task"])
    space = env.action_space
    assert space == (gymnasium.spaces.Discrete(len(task.motor_table)) if env_id.endswith("Discrete-v0")
                     else gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32))
    assert env.unwrapped.max_steps == task.steps


def test_khepera_observations_carry_light_channels_only_where_the_task_reads_light():
    shapes = {t: gymnasium.make(cgym.env_name(t)).observation_space.shape for t in builtin_tasks()}
    assert shapes["obstacle-avoidance"] == shapes["box-pushing"] == shapes["exploration"] == (8,)
    assert shapes["phototaxis"] == (16,)


@pytest.mark.parametrize("task", ["obstacle-avoidance", "phototaxis"])
def test_episode_return_is_minus_the_task_penalty(task):
    env = gymnasium.make(cgym.env_name(task, discrete=True), max_steps=30).unwrapped
    env.reset(seed=4)
    words = [(3 * t) % 8 for t in range(30)]
    total = sum(env.step(w)[1] for w in words)
    # the same robot, stepped on its own Batch, scored by the task's Penalty
    robot_seed = env.reset(seed=4)[1]["robot_seed"]
    from sim.core import Batch

    t = load_task(task)
    batch = Batch(env.robot, t.world, [robot_seed], motor_table=np.asarray(t.motor_table))
    pen = Penalty(t.fitness, 1)
    light = np.array([s.kind == "light" for s in env.robot.sensors])
    for w in words:
        raw = batch.observe()
        pen.add(batch.step(np.array([w])), (raw[:, light].max(axis=1) / 1023.0) if light.any() else None)
    assert total == pytest.approx(-pen.value()[0], rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("env_id", ["circuitc/BoxPushingDiscrete-v0", "circuitc/Exploration-v0"])
def test_make_vec_matches_sync_vector_env(env_id):
    n = 4
    native = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", max_steps=6)
    sync = SyncVectorEnv([lambda: gymnasium.make(env_id, max_steps=6) for _ in range(n)])
    assert data_equivalence(native.reset(seed=9), sync.reset(seed=9), exact=True)
    native.action_space.seed(9)
    for step in range(14):
        action = native.action_space.sample()
        assert data_equivalence(native.step(action), sync.step(action), exact=True), step


def test_readme_gymnasium_example_runs_as_written(capsys):
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Gymnasium"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 12
    exec(compile(code, "README.md", "exec"), {})
    assert "return" in capsys.readouterr().out


def test_bump_trial_reward_is_paid_at_the_first_contact_only():
    task = load_task("obstacle-avoidance")
    task = dataclasses.replace(task, fitness=dataclasses.replace(task.fitness, bump=0.0, bump_trial=9.0,
                                                                 alpha=0.0, beta=0.0, gamma=0.0))
    pen = cgym.TaskPenalty(task, 2, np.zeros(1, dtype=np.int32))
    steps = [np.array([False, True]), np.array([True, True]), np.array([True, False])]
    got = [pen({"max_ir": np.zeros(2), "v": np.zeros(2), "w": np.zeros(2), "bump": b}, np.zeros((2, 1)))
           for b in steps]
    np.testing.assert_array_equal(np.array(got), [[0.0, 9.0], [9.0, 0.0], [0.0, 0.0]])


@pytest.mark.parametrize("options, error, words", [
    ({"start_pose": (100.0, 100.0, 0.0)}, ValueError, "beyond the world's walls (x 0 .. 0.6, y 0 .. 0.6 m)"),
    ({"start_pose": (0.0, 0.0, 0.0)}, ValueError, "beyond the world's walls"),
    ({"start_pose": (0.3, 0.3)}, ValueError, "must be finite (x, y, heading)"),
    ({"start_pose": (0.3, float("nan"), 0.0)}, ValueError, "must be finite (x, y, heading)"),
    ({"start_pose": "here"}, ValueError, "must be (x, y, heading)"),
    ({"start_pos": (0.3, 0.3, 0.0)}, ValueError, "unknown reset option 'start_pos'; the options are start_pose"),
    ([1, 2], TypeError, "options must be a dict, got list"),
])
def test_bad_reset_options_are_refused_with_their_reason(options, error, words):
    env = gymnasium.make("circuitc/ObstacleAvoidance-v0")
    with pytest.raises(error) as err:
        env.reset(seed=0, options=options)
    assert words in str(err.value)


def test_a_start_pose_on_an_obstacle_is_refused_and_a_free_one_kept():
    env = gymnasium.make("circuitc/ObstacleAvoidance-v0")
    free = env.reset(seed=0)[1]["pose"]
    assert np.array_equal(env.reset(seed=0, options={"start_pose": tuple(free)})[1]["pose"], free)
    layout = env.unwrapped.batch.layouts[0]
    cx, cy, _ = layout.circles[0] if layout.circles else (*layout.rects[0][:2], 0.0)
    with pytest.raises(ValueError, match="on a wall, an obstacle or the box"):
        env.reset(seed=0, options={"start_pose": (cx, cy, 0.0)})


@pytest.mark.parametrize("action", [2.7, 2.0, True, [1, 2]])
def test_a_discrete_action_must_be_one_whole_number(action):
    env = gymnasium.make("circuitc/ObstacleAvoidanceDiscrete-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="discrete action"):
        env.step(action)
    env.step(np.int64(2))


def test_the_vector_env_checks_its_actions_and_options_too():
    envs = gymnasium.make_vec("circuitc/ObstacleAvoidanceDiscrete-v0", num_envs=3,
                              vectorization_mode="vector_entry_point")
    poses = envs.reset(seed=1)[1]["pose"]
    assert np.array_equal(envs.reset(seed=1, options={"start_pose": poses})[1]["pose"], poses)
    with pytest.raises(ValueError, match=r"or an \[3, 3\] array of them"):
        envs.reset(seed=1, options={"start_pose": poses[:2]})
    with pytest.raises(ValueError, match="unknown reset option 'mask'; the options are start_pose, reset_mask"):
        envs.reset(seed=1, options={"mask": [True, False, False]})
    with pytest.raises(ValueError, match="whole number"):
        envs.step(np.array([1.5, 2.0, 0.0]))
