"""Worlds: config checking with key paths, TOML, random layouts, start poses, coverage."""

import math

import numpy as np
import pytest

from sim.bodies import khepera, parametric_robot
from sim.core import Batch
from sim.errors import SimConfigError
from sim.rollout import run
from sim.world import load_world, pose_is_free, start_pose
from sim.builtin_worlds import BUILTIN_WORLDS, builtin_config
from sim_testkit import braitenberg

BASE = {"arena": [1.0, 1.0]}


@pytest.mark.parametrize("config, where", [
    ({"arena": [1.0, 1.0], "colour": "red"}, "colour"),
    ({"arena": [1.0, -1.0]}, "arena[1]"),
    ({"walls": [[0, 0, 0, 0]]}, "walls[0]"),
    ({}, "arena"),
    (dict(BASE, obstacles=[{"shape": "circle", "center": [0.5, 0.5], "radius": 0.1},
                           {"shape": "circle", "center": [0.2, 0.2], "radius": -0.1}]), "obstacles[1].radius"),
    (dict(BASE, obstacles=[{"shape": "triangle", "center": [0.5, 0.5]}]), "obstacles[0].shape"),
    (dict(BASE, obstacles=[{"shape": "rect", "center": [0.5, 0.5], "size": [0.1]}]), "obstacles[0].size"),
    (dict(BASE, obstacles=[{"shape": "rect", "center": [0.5, 0.5], "size": [0.1, 0.1], "tilt": 3}]), "obstacles[0].tilt"),
    (dict(BASE, box={"center": [0.99, 0.5], "size": [0.1, 0.1]}), "box"),
    (dict(BASE, box={"center": [0.5, 0.5]}), "box.size"),
    (dict(BASE, box={"center": [5.0, 5.0], "size": [0.06, 0.06]}, start={"around_box": [0.09, 0.2]}), "box.center"),
    (dict(BASE, obstacles=[{"shape": "circle", "center": [0.5, 0.5], "radius": 0.1},
                           {"shape": "rect", "center": [1.5, 0.5], "size": [0.1, 0.1]}]), "obstacles[1].center"),
    (dict(BASE, obstacles=[{"shape": "circle", "center": [-0.2, 0.5], "radius": 0.1}]), "obstacles[0].center"),
    (dict(BASE, grid={"cells": [10, 0]}), "grid.cells"),
    (dict(BASE, lights=[{"intensity": 1.0}]), "lights[0].position"),
    (dict(BASE, start={"region": [0.8, 0.1, 0.2, 0.9]}), "start.region"),
    (dict(BASE, start={"around_box": [0.1, 0.2]}), "start.around_box"),
    (dict(BASE, random_obstacles={"count": [5, 2]}), "random_obstacles.count"),
    (dict(BASE, random_obstacles={"shapes": ["hexagon"]}), "random_obstacles.shapes"),
    (dict(BASE, virtual_ir=-1), "virtual_ir"),
])
def test_bad_world_configs_name_the_key(config, where):
    with pytest.raises(SimConfigError) as err:
        load_world(config)
    assert err.value.where == where
    assert err.value.what and isinstance(err.value, ValueError)


def test_unknown_world_names_and_files():
    with pytest.raises(SimConfigError, match="unknown world 'mars'") as err:
        load_world("mars")
    assert err.value.where == "world" and "obstacle-avoidance" in err.value.what
    with pytest.raises(SimConfigError, match="no such world file"):
        load_world("nowhere/arena.toml")
    with pytest.raises(SimConfigError):
        builtin_config("mars")


def test_toml_world_and_errors_name_the_file(tmp_path):
    path = tmp_path / "arena.toml"
    path.write_text('arena = [0.8, 0.5]\n\n[[obstacles]]\nshape = "circle"\ncenter = [0.4, 0.25]\nradius = 0.05\n'
                    '\n[box]\ncenter = [0.2, 0.25]\nsize = [0.05, 0.05]\n\n[grid]\ncells = [8, 5]\n')
    world = load_world(path).base
    assert len(world.walls) == 4 and world.circles == ((0.4, 0.25, 0.05),) and world.grid.count == 40
    path.write_text('arena = [0.8, 0.5]\n[[obstacles]]\nshape = "circle"\ncenter = [0.4, 0.25]\nradius = "big"\n')
    with pytest.raises(SimConfigError) as err:
        load_world(str(path))
    assert err.value.where == f"{path}: obstacles[0].radius"
    path.write_text("arena = [0.8, ")
    with pytest.raises(SimConfigError, match="not valid TOML"):
        load_world(path)


def test_builtin_worlds_load_and_edit():
    assert set(BUILTIN_WORLDS) >= {"obstacle-avoidance", "box-pushing", "exploration",
                                   "coevolve-obstacle-avoidance", "phototaxis"}
    for name in BUILTIN_WORLDS:
        assert load_world(name).name == name
    cfg = builtin_config("obstacle-avoidance")
    cfg["obstacles"].pop()
    assert len(load_world(cfg).base.rects) == 1 and len(load_world("obstacle-avoidance").base.rects) == 2
    assert load_world("coevolve-obstacle-avoidance").base.virtual_ir == 8


def test_changed_environments_are_seeded():
    world = load_world("coevolve-obstacle-avoidance-changed")
    layouts = [world.layout(s) for s in range(6)]
    assert len({(lay.circles, lay.rects) for lay in layouts}) == 6
    assert world.layout(3) == layouts[3]
    fixed = dict(builtin_config("coevolve-obstacle-avoidance-changed"))
    fixed["random_obstacles"] = dict(fixed["random_obstacles"], seed=7)
    world = load_world(fixed)
    assert world.layout(1) == world.layout(2)


@pytest.mark.parametrize("name", list(BUILTIN_WORLDS))
def test_start_poses_never_overlap(name):
    world = load_world(name)
    robot = parametric_robot(1.0, 2.0, 25.0, 20.0) if name.startswith("coevolve") else khepera()
    for seed in range(40):
        lay = world.layout(seed)
        x, y, th = start_pose(lay, robot.radius, seed)
        assert pose_is_free(lay, x, y, robot.radius)
        x0, y0, x1, y1 = lay.bounds
        assert x0 + robot.radius <= x <= x1 - robot.radius and y0 + robot.radius <= y <= y1 - robot.radius
        assert -math.pi <= th <= math.pi
    poses = [start_pose(world.layout(s), robot.radius, s) for s in range(10)]
    assert len(set(poses)) == 10 and poses[4] == start_pose(world.layout(4), robot.radius, 4)


def test_impossible_start_raises():
    with pytest.raises(SimConfigError, match="no free start pose") as err:
        start_pose(load_world({"arena": [0.2, 0.2]}).layout(), 0.125, 1, tries=50)
    assert err.value.where == "start"


def test_box_pushing_starts_around_the_box():
    world = load_world("box-pushing")
    for seed in range(20):
        lay = world.layout(seed)
        x, y, _ = start_pose(lay, khepera().radius, seed)
        assert 0.09 <= math.hypot(x - lay.box[0], y - lay.box[1]) <= 0.2


def test_coverage_increases():
    b = Batch(khepera(), "exploration", list(range(4)))
    ro = run(b, braitenberg, 300)
    cov = ro["coverage"]
    assert np.all(np.diff(cov, axis=0) >= 0)
    assert np.all(cov[0] > 0) and np.all(cov[-1] > cov[0]) and cov.max() <= 1.0
    assert cov[0, 0] == pytest.approx(1 / 96, abs=1 / 96 + 1e-12)
    assert np.all(run(Batch(khepera(), "obstacle-avoidance", [1]), braitenberg, 5)["coverage"] == 0)


@pytest.mark.parametrize("config", [
    # an obstacle centred behind a wall that bulges into the arena, or centred on the wall line
    dict(BASE, obstacles=[{"shape": "circle", "center": [-0.05, 0.5], "radius": 0.2}]),
    dict(BASE, obstacles=[{"shape": "rect", "center": [1.02, 0.5], "size": [0.1, 0.3]}]),
    dict(BASE, obstacles=[{"shape": "circle", "center": [1.0, 0.5], "radius": 0.05}]),
    # a world of walls alone, its obstacle within their bounding box, and walls beyond the arena
    {"walls": [[0, 0, 2, 0], [2, 0, 2, 1], [2, 1, 0, 1], [0, 1, 0, 0]],
     "obstacles": [{"shape": "circle", "center": [1.5, 0.5], "radius": 0.1}]},
    dict(BASE, walls=[[1.0, 0.0, 1.5, 0.0]], obstacles=[{"shape": "circle", "center": [1.3, 0.1], "radius": 0.05}]),
])
def test_obstacles_that_reach_into_the_walls_box_load(config):
    assert load_world(config).base.circles or load_world(config).base.rects
