"""The paper's co-evolution task is the fixed-body avoidance task but for the keys it names."""

from __future__ import annotations

from circuitc.tasks.config import raw_config
from circuitc.tasks import load_task

#: the keys that differ, each documented in docs/evolution.md ("Co-evolution as the paper ran it")
DIFFERENT = {("name",), ("description",), ("robot", "body"), ("world", "name"), ("world", "test"),
             ("fitness", "response"), ("evaluation", "trials"),
             ("evaluation", "final_trials"), ("evaluation", "final_world"), ("robust", "motor_time_constant")}


def _flat(cfg, prefix=()):
    out = {}
    for k, v in cfg.items():
        if isinstance(v, dict):
            out.update(_flat(v, prefix + (k,)))
        else:
            out[prefix + (k,)] = v
    return out


def test_every_other_key_is_the_fixed_body_tasks():
    paper, _ = raw_config("coevolve-obstacle-avoidance-paper")
    fixed, _ = raw_config("obstacle-avoidance")
    a, b = _flat(paper), _flat(fixed)
    differ = {k for k in set(a) | set(b) if a.get(k) != b.get(k)}
    assert differ == DIFFERENT


def test_the_paper_task_evolves_the_body_on_eight_virtual_sensors_with_no_sensor_budget():
    task = load_task("coevolve-obstacle-avoidance-paper")
    assert task.coevolve and task.fitness.response == "virtual-ir" and task.rules.max_sensors is None
    assert task.fitness.bump == load_task("obstacle-avoidance").fitness.bump
    assert task.test_world == "coevolve-obstacle-avoidance-changed"
