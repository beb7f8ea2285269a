"""Individual files and body plans: every field checked and named, saving is atomic."""

from __future__ import annotations

import json
import os

import pytest

from circuitc.body import BOUNDS, KHEPERA, PAPER_BODY, BodyPlan, body_from_json, check_body_plan
from circuitc.errors import CircuitcError
from circuitc.individual import FORMAT, Individual, individual_from_dict, load_individual, save_individual
from circuitc.tree import PAPER_BRAIN, parse, to_text


def paper_dict(**changes):
    data = {"format": FORMAT, "brain": PAPER_BRAIN, "body": PAPER_BODY.as_dict(),
            "task": "coevolve-obstacle-avoidance", "fitness": 123.4, "seed": 7}
    data.update(changes)
    return data


def test_paper_individual_round_trips_and_keeps_unknown_keys(tmp_path):
    data = paper_dict(notes={"by": "hand"}, generation=12)
    ind = individual_from_dict(data, "ind.json")
    assert ind.body == PAPER_BODY and to_text(ind.brain) == PAPER_BRAIN
    path = tmp_path / "ind.json"
    save_individual(ind, path)
    again = json.loads(path.read_text())
    assert again == data
    assert load_individual(path) == ind


def test_khepera_body_and_optional_fields():
    ind = individual_from_dict({"format": FORMAT, "brain": "(PROG (> IR2 0.5))", "body": "khepera"}, "k.json")
    assert ind.body is KHEPERA and ind.fitness is None and ind.seed is None and ind.task is None


@pytest.mark.parametrize("key", ["format", "brain", "body"])
def test_missing_required_key_is_named(key):
    data = paper_dict()
    del data[key]
    with pytest.raises(CircuitcError) as info:
        individual_from_dict(data, "ind.json")
    assert info.value.where == f"ind.json: {key}" and "missing" in info.value.what


@pytest.mark.parametrize("changes,where,fragment", [
    ({"format": "circuitc.individual/9"}, "ind.json: format", "expected"),
    ({"brain": 5}, "ind.json: brain", "must be a string"),
    ({"brain": "(PROG (> IR 0.5"}, "ind.json: brain:1:7", "never closed"),
    ({"body": "lego"}, "ind.json: body", "unknown fixed body"),
    ({"body": [1, 2]}, "ind.json: body", "must be"),
    ({"body": {**PAPER_BODY.as_dict(), "wheel_radius": 3.5}}, "ind.json: body.wheel_radius", "outside 1 .. 3 cm"),
    ({"body": {**PAPER_BODY.as_dict(), "wheel_base": 12.0}}, "ind.json: body.wheel_base", "exceeds the body size"),
    ({"body": {**PAPER_BODY.as_dict(), "body_size": "big"}}, "ind.json: body.body_size", "must be a number"),
    ({"body": {"wheel_base": 10, "wheel_radius": 1.5, "body_size": 12}}, "ind.json: body.motor_time_constant", "missing"),
    ({"body": {**PAPER_BODY.as_dict(), "legs": 4}}, "ind.json: body.legs", "unknown body parameter"),
    ({"fitness": "good"}, "ind.json: fitness", "finite number"),
    ({"seed": -1}, "ind.json: seed", "from 0 to 2**63 - 1"),
    ({"task": 3}, "ind.json: task", "task name"),
    ({"body": "khepera"}, "ind.json: brain:1:10", "positioned sensor"),
])
def test_bad_field_is_named(changes, where, fragment):
    with pytest.raises(CircuitcError) as info:
        individual_from_dict(paper_dict(**changes), "ind.json")
    assert info.value.where == where
    assert fragment in info.value.what


def test_fixed_sensor_tree_on_evolved_body_is_rejected():
    with pytest.raises(CircuitcError, match="positioned"):
        individual_from_dict(paper_dict(brain="(PROG (> IR2 0.5))"), "ind.json")


def test_not_an_object_and_bad_json(tmp_path):
    with pytest.raises(CircuitcError, match="JSON object"):
        individual_from_dict([1], "x.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "circuitc.individual/1",\n  "brain": }')
    with pytest.raises(CircuitcError) as info:
        load_individual(bad)
    assert info.value.where == f"{bad}:2:12"


def test_body_bounds():
    for low, high in BOUNDS.values():
        assert low < high
    check_body_plan(PAPER_BODY)
    with pytest.raises(CircuitcError, match="motor_time_constant"):
        check_body_plan(BodyPlan(0.1, 10, 1.5, 12))
    with pytest.raises(CircuitcError, match="finite"):
        check_body_plan(BodyPlan(float("nan"), 10, 1.5, 12))
    assert body_from_json("khepera") is KHEPERA
    assert BodyPlan.from_genes(PAPER_BODY.genes()) == PAPER_BODY


def test_save_is_atomic_and_failed_save_leaves_no_file(tmp_path, monkeypatch):
    ind = Individual(parse(PAPER_BRAIN), PAPER_BODY)
    target = tmp_path / "out" / "ind.json"
    save_individual(ind, target)
    before = target.read_text()

    import circuitc.individual as module

    def boom(_):
        raise RuntimeError("disk full")

    monkeypatch.setattr(module, "individual_to_json", boom)
    with pytest.raises(RuntimeError):
        save_individual(ind.with_(fitness=1.0), target)
    assert target.read_text() == before
    from circuitc import atomic

    with pytest.raises(RuntimeError):
        with atomic.atomic_open(tmp_path / "half.txt") as handle:
            handle.write("partial")
            boom(None)
    assert not (tmp_path / "half.txt").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert os.listdir(target.parent) == ["ind.json"]


def test_a_seed_beyond_what_seeds_take_is_refused():
    data = Individual(brain=PAPER_BRAIN, body=PAPER_BODY, seed=7).to_dict()
    assert individual_from_dict({**data, "seed": 2 ** 63 - 1}).seed == 2 ** 63 - 1
    with pytest.raises(CircuitcError, match=r"seed: must be an integer from 0 to 2\*\*63 - 1 or null, got 92233"):
        individual_from_dict({**data, "seed": 2 ** 63})


def test_a_key_twice_in_one_object_is_refused():
    from circuitc.individual import parse_json_text

    with pytest.raises(CircuitcError, match=r"ind.json: the key 'seed' appears twice in one object"):
        parse_json_text('{"format": "x", "seed": 1, "body": {"a": 1, "b": 2}, "seed": 2}', "ind.json")
    assert parse_json_text('{"a": {"k": 1}, "b": {"k": 2}}', "ind.json") == {"a": {"k": 1}, "b": {"k": 2}}
