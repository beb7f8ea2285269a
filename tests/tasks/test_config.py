"""Task configs: the built-in tasks load, a user's TOML works the same way, mistakes name the key."""

from __future__ import annotations

import tomllib

import pytest

from circuitc.errors import CircuitcError
from circuitc.tasks import builtin_tasks, load_task, raw_config, task_from_config
from circuitc.tasks.tomlout import dumps

PAPER_TASKS = {"obstacle-avoidance", "box-pushing", "exploration", "coevolve-obstacle-avoidance", "phototaxis"}


def test_builtin_tasks_load():
    assert PAPER_TASKS <= set(builtin_tasks())
    for name in builtin_tasks():
        task = load_task(name)
        assert task.name == name
        assert len(task.motor_table) == 2 ** task.rules.outputs
        ev = task.evolution
        assert (ev.islands, ev.population, ev.generations) == (2, 50, 50)
        assert (ev.reproduction, ev.crossover, ev.mutation) == (0.10, 0.85, 0.05)
        assert (ev.migration_interval, ev.migration_rate) == (10, 0.10)
        assert task.rules.init_depth == (2, 6) and task.rules.max_depth == 13


def test_task_specifics():
    co = load_task("coevolve-obstacle-avoidance")
    assert co.coevolve and co.rules.terminals.positioned and co.fitness.response == "virtual-ir"
    assert co.test_world == "coevolve-obstacle-avoidance-changed"
    oa = load_task("obstacle-avoidance")
    assert not oa.coevolve and not oa.rules.terminals.positioned and oa.fitness.response == "ir"
    assert load_task("phototaxis").rules.terminals.kinds[-1].value == "LIGHT"
    assert load_task("exploration").fitness.function == "exploration"
    assert load_task("box-pushing").fitness.function == "box-pushing"


def _write(tmp_path, text: str, name: str = "my.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_user_file_with_base(tmp_path):
    path = _write(tmp_path, 'base = "obstacle-avoidance"\nname = "mine"\n[evolution]\npopulation = 12\n'
                            '[fitness]\nbump = 3.0\n')
    task = load_task(path)
    assert task.name == "mine" and task.evolution.population == 12 and task.fitness.bump == 3.0
    assert task.fitness.alpha == load_task("obstacle-avoidance").fitness.alpha
    assert "base" not in task.config


def test_config_overlay_on_a_named_task(tmp_path):
    over = _write(tmp_path, "[evaluation]\nsteps = 50\n")
    task = load_task("box-pushing", over)
    assert task.name == "box-pushing" and task.steps == 50 and task.fitness.function == "box-pushing"


def test_overrides():
    task = load_task("obstacle-avoidance").with_overrides(evolution__population=8, evaluation__trials=2)
    assert task.evolution.population == 8 and task.trials == 2
    assert task.config["evolution"]["population"] == 8


@pytest.mark.parametrize("text, where, what", [
    ('base = "obstacle-avoidance"\n[evolution]\npopsize = 3\n', "evolution.popsize", "unknown key"),
    ('base = "obstacle-avoidance"\ncolour = 3\n', "colour", "unknown key"),
    ('base = "obstacle-avoidance"\n[evolution]\nislands = 3\n', "evolution.islands", "power of two"),
    ('base = "obstacle-avoidance"\n[evolution]\npopulation = "many"\n', "evolution.population", "whole number"),
    ('base = "obstacle-avoidance"\n[evolution]\ncrossover = 0.5\n', "evolution.reproduction", "must be 1"),
    ('base = "obstacle-avoidance"\n[fitness]\nalpha = -1\n', "fitness.alpha", ">= 0"),
    ('base = "obstacle-avoidance"\n[fitness]\nfunction = "dance"\n', "fitness.function", "one of"),
    ('base = "obstacle-avoidance"\n[fitness]\nresponse = "sonar"\n', "fitness.response", "one of"),
    ('base = "box-pushing"\n[fitness]\nresponse = "virtual-ir"\n', "fitness.response", "obstacle-avoidance"),
    ('base = "obstacle-avoidance"\n[motors]\ntable = [[1, 1]]\n', "motors.table", "8 commands"),
    ('base = "obstacle-avoidance"\n[motors]\ntable = [[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,2]]\n',
     "motors.table[7]", "-1..1"),
    ('base = "obstacle-avoidance"\n[brain]\nfunctions = ["XOR"]\n', "brain.functions", "AND"),
    ('base = "obstacle-avoidance"\n[brain]\ninit_depth = [2, 20]\n', "brain.init_depth", "max_depth"),
    ('base = "obstacle-avoidance"\n[robot]\nbody = "lego"\n', "robot.body", "one of"),
    ('base = "obstacle-avoidance"\n[brain]\nmax_sensors = 4\n', "brain.max_sensors", "evolved body"),
    ('base = "coevolve-obstacle-avoidance"\n[brain]\nmax_sensors = -1\n', "brain.max_sensors", "from 0 to"),
    ('base = "obstacle-avoidance"\n[robot]\nsensors = ["SONAR"]\n', "robot.sensors", "IR"),
    ('base = "phototaxis"\n[robot]\nsensors = ["IR"]\n', "robot.sensors", "LIGHT"),
    ('base = "obstacle-avoidance"\n[evaluation]\nsteps = 0\n', "evaluation.steps", "from 1 to"),
    ('base = "obstacle-avoidance"\n[evaluation]\nfinal_world = "both"\n', "evaluation.final_world", "one of"),
    ('base = "obstacle-avoidance"\n[fitness]\nbump_trial = -5\n', "fitness.bump_trial", ">= 0"),
    ('base = "obstacle-avoidance"\n[world]\nname = 3\n', "world.name", "world name"),
    ('base = "obstacle-avoidance"\nevolution = 3\n', "evolution", "table"),
    ('base = "nothing"\n', "task", "unknown task"),
    ('name = "x"\n', "world.name", "missing"),
    ('base = "obstacle-avoidance"\n[evolution]\nislands = 8\npopulation = 10\nmigration_rate = 0.5\n',
     "evolution.migration_rate",
     "whole population"),
])
def test_bad_configs_name_the_key(tmp_path, text, where, what):
    path = _write(tmp_path, text)
    with pytest.raises(CircuitcError) as err:
        load_task(path)
    message = err.value.one_line()
    assert where in message and what in message
    if where != "task":
        assert str(path) in message


def test_final_world_picks_where_a_runs_candidates_are_compared():
    paper = load_task("coevolve-obstacle-avoidance-paper")
    assert paper.final_world == "test" and paper.for_final_choice().world == paper.test_world
    assert paper.for_final_choice().test_world == paper.test_world
    fixed = load_task("obstacle-avoidance")
    assert fixed.final_world == "train" and fixed.for_final_choice() is fixed


def test_unreadable_files(tmp_path):
    with pytest.raises(CircuitcError, match="no such task file"):
        load_task(tmp_path / "missing.toml")
    bad = _write(tmp_path, "[evolution\n")
    with pytest.raises(CircuitcError, match="not valid TOML"):
        load_task(bad)
    with pytest.raises(CircuitcError, match="unknown task 'dance'"):
        load_task("dance")


def test_base_loop(tmp_path):
    _write(tmp_path, 'base = "b.toml"\n', "a.toml")
    _write(tmp_path, 'base = "a.toml"\n', "b.toml")
    with pytest.raises(CircuitcError, match="loops"):
        load_task(tmp_path / "a.toml")


def test_written_config_reads_back():
    for name in builtin_tasks():
        cfg, _ = raw_config(name)
        text = dumps(cfg)
        assert tomllib.loads(text) == cfg
        assert task_from_config(tomllib.loads(text)) == load_task(name)


def test_inline_world_table_roundtrips():
    cfg, _ = raw_config("obstacle-avoidance")
    cfg["world"] = {"name": {"name": "tiny", "arena": [0.3, 0.3],
                             "obstacles": [{"shape": "circle", "center": [0.15, 0.15], "radius": 0.02}]}}
    assert tomllib.loads(dumps(cfg)) == cfg
    assert task_from_config(cfg).world["arena"] == [0.3, 0.3]


def test_inline_world_key(tmp_path):
    world = "[world.inline]\nname = \"tiny\"\narena = [0.3, 0.3]\n"
    task = load_task(_write(tmp_path, 'base = "obstacle-avoidance"\n' + world))
    assert task.world == {"name": "tiny", "arena": [0.3, 0.3]} and task.test_world == task.world
    # a named world laid over an inline one replaces it
    task = load_task(_write(tmp_path, 'base = "box-pushing"\n[world]\nname = "box-pushing"\n', "b.toml"))
    assert task.world == "box-pushing"
    both = _write(tmp_path, 'base = "obstacle-avoidance"\n[world]\nname = "x"\n[world.inline]\narena = [1, 1]\n',
                  "c.toml")
    with pytest.raises(CircuitcError, match="world.inline: give world.name or world.inline, not both"):
        task_from_config(tomllib.loads(both.read_text()) | {"name": "c"})
    assert isinstance(load_task("box-pushing").world, dict)
