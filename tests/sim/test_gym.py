"""sim.gym: the Gymnasium environment and vector environment on the batched core, checked by
Gymnasium's own checker and against its SyncVectorEnv."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
import gymnasium.wrappers.vector
from gymnasium.vector import SyncVectorEnv

from sim.bodies import khepera
from sim.core import Batch
from sim.gym import SimEnv, SimVectorEnv

TABLE = [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [0.4, 0.4]]


def max_ir_penalty(n):
    """A stateful test penalty: the largest IR reading, plus how many steps the robot bumped so far."""
    bumps = np.zeros(n)

    def penalty(records, raw):
        bumps[:] += records["bump"]
        return records["max_ir"] + bumps

    return penalty


def make(discrete=False, **options):
    options.setdefault("max_steps", 12)
    return SimEnv(khepera(light=False), "obstacle-avoidance", motor_table=TABLE, discrete=discrete,
                  penalty=max_ir_penalty, **options)


def make_vector(n, discrete=False, **options):
    options.setdefault("max_steps", 12)
    return SimVectorEnv(n, khepera(light=False), "obstacle-avoidance", motor_table=TABLE, discrete=discrete,
                        penalty=max_ir_penalty, **options)


@pytest.mark.parametrize("discrete", [False, True])
def test_check_env_passes_without_warnings(discrete):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # through a registered spec, so that the checker also makes the env in every render mode
        env_id = f"simtest/Obstacle{'Discrete' if discrete else ''}-v0"
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=make, kwargs={"discrete": discrete})
        check_env(gymnasium.make(env_id).unwrapped)


def test_spaces_have_the_robot_shapes():
    env = make(True)
    assert env.observation_space == gymnasium.spaces.Box(0, 1023, (8,), np.int32)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert make().action_space == gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)
    assert SimEnv(khepera(), "phototaxis").observation_space.shape == (16,)


def test_reset_without_seed_continues_the_seeded_sequence():
    a, b = make(), make()
    first = [a.reset(seed=7)[0], a.reset()[0], a.reset()[0]]
    second = [b.reset(seed=7)[0], b.reset()[0], b.reset()[0]]
    assert all(np.array_equal(x, y) for x, y in zip(first, second))
    seeds = {a.reset(seed=7)[1]["robot_seed"], a.reset()[1]["robot_seed"], a.reset()[1]["robot_seed"]}
    assert len(seeds) == 3


def test_steps_match_the_batch_and_truncate_at_max_steps():
    env = make(True)
    obs, info = env.reset(seed=3)
    batch = Batch(khepera(light=False), "obstacle-avoidance", [info["robot_seed"]], motor_table=np.asarray(TABLE))
    assert np.array_equal(obs, batch.observe()[0])
    for t in range(12):
        obs, reward, terminated, truncated, info = env.step(t % 4)
        rec = batch.step(np.array([t % 4]))
        assert np.array_equal(obs, batch.observe()[0]) and info["max_ir"] == rec["max_ir"][0]
        assert reward == -info["penalty"] and not terminated and truncated == (t == 11)
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(0)
    env.reset()
    env.step(0)


def test_rgb_array_frame_shows_the_world():
    env = make(render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 20  # walls, obstacles, body, rays: not blank


@pytest.mark.parametrize("discrete", [False, True])
def test_vector_env_matches_sync_vector_env(discrete):
    n, seed = 5, 11
    native = make_vector(n, discrete, max_steps=7)
    sync = SyncVectorEnv([lambda: make(discrete, max_steps=7) for _ in range(n)])
    assert native.observation_space == sync.observation_space and native.action_space == sync.action_space
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"]
    obs_a, info_a = native.reset(seed=seed)
    obs_b, info_b = sync.reset(seed=seed)
    assert data_equivalence(obs_a, obs_b, exact=True) and data_equivalence(info_a, info_b, exact=True)
    native.action_space.seed(seed)
    truncated_seen = 0
    for step in range(24):  # three episodes and their autoresets
        action = native.action_space.sample()
        a = native.step(action)
        b = sync.step(action)
        for x, y in zip(a, b):
            assert data_equivalence(x, y, exact=True), step
        truncated_seen += int(a[3].sum())
    assert truncated_seen == 3 * n


def test_vector_env_partial_reset_matches_sync_vector_env():
    n = 4
    native, sync = make_vector(n, max_steps=9), SyncVectorEnv([lambda: make(max_steps=9) for _ in range(n)])
    native.reset(seed=2)
    sync.reset(seed=2)
    actions = np.tile(np.array([[0.8, 0.3]], np.float32), (n, 1))
    for step in range(20):
        if step == 4:
            mask = np.array([False, True, False, True])
            a, b = native.reset(seed=[None, 40, None, None], options={"reset_mask": mask}), \
                sync.reset(seed=[None, 40, None, None], options={"reset_mask": mask.copy()})
            assert data_equivalence(a[0], b[0], exact=True)
        a, b = native.step(actions), sync.step(actions)
        for x, y in zip(a, b):
            assert data_equivalence(x, y, exact=True), step


def test_gymnasium_vector_wrappers_see_the_same_episodes():
    n = 3
    native = gymnasium.wrappers.vector.RecordEpisodeStatistics(make_vector(n, True, max_steps=5))
    sync = gymnasium.wrappers.vector.RecordEpisodeStatistics(SyncVectorEnv([lambda: make(True, max_steps=5)] * n))
    native.reset(seed=5)
    sync.reset(seed=5)
    episodes = []
    for step in range(11):
        action = np.array([step % 4, 1, 3])
        infos = native.step(action)[4], sync.step(action)[4]
        if "episode" in infos[0]:
            assert data_equivalence(infos[0]["episode"]["r"], infos[1]["episode"]["r"], exact=True)
            episodes.append(infos[0]["episode"]["l"])
    assert len(episodes) == 2 and all((length == 5).all() for length in episodes)


def test_vector_env_renders_one_frame_per_robot():
    env = make_vector(2, render_mode="rgb_array")
    env.reset(seed=0)
    frames = env.render()
    assert len(frames) == 2 and all(f.dtype == np.uint8 and f.ndim == 3 for f in frames)
    assert not np.array_equal(frames[0], frames[1])


HUMAN = """
import matplotlib.pyplot as plt
from sim.bodies import khepera
from sim.gym import SimEnv
env = SimEnv(khepera(light=False), "obstacle-avoidance", max_steps=3, render_mode="human")
assert "human" in env.metadata["render_modes"]
env.reset(seed=0)
for _ in range(3):
    env.step(env.action_space.sample())
assert plt.get_fignums() == [1], plt.get_fignums()
env.close()
assert plt.get_fignums() == []
print("shown")
"""


def test_human_mode_opens_a_window_where_a_display_exists(tmp_path):
    import os
    import subprocess
    import sys

    from tests.toolchain import require_module, require_tool

    xvfb = require_tool("xvfb-run")
    require_module("tkinter")  # matplotlib's window backend
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), MPLBACKEND="TkAgg")
    done = subprocess.run([xvfb, "-a", sys.executable, "-c", HUMAN], capture_output=True, text=True, timeout=120,
                          env=env, cwd=tmp_path)
    assert done.returncode == 0 and "shown" in done.stdout, done.stderr[-2000:]


def test_human_mode_is_refused_without_a_display(monkeypatch):
    import sys

    if sys.platform in ("darwin", "win32"):
        pytest.skip("macOS and Windows always have a display")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="no display"):
        make(render_mode="human")
    assert make().metadata["render_modes"] == ["rgb_array"]


def test_default_robot_reads_light_only_where_the_world_has_lights():
    from sim.env import RobotEnv

    assert SimEnv(None, "obstacle-avoidance").observation_space.shape == (8,)
    assert SimEnv(None, "phototaxis").observation_space.shape == (16,)
    assert RobotEnv(None, "obstacle-avoidance").reset(seed=1)[0].shape == (8,)
