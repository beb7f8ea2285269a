"""The coupling test's bodies: the paper's Table 1 layout and the grid."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from circuitc.body import BOUNDS, PAPER_BODY, BodyPlan
from circuitc.evolve.coupling import (CASES, body_grid, case_trajectories, coupling_table, mcnemar_exact,
                                      paired_difference, paper_bodies, table_markdown)
from circuitc.individual import Individual
from circuitc.tasks import load_task
from circuitc.tree.parser import parse

GENES = ("body_size", "wheel_base", "wheel_radius")


@pytest.mark.parametrize("evolved", [PAPER_BODY, BodyPlan(1.0, 8.0, 1.0, 10.0), BodyPlan(0.7, 12.0, 2.9, 24.9)])
def test_paper_layout_changes_one_and_two_genes_and_names_the_cases(evolved):
    bodies = paper_bodies(evolved)
    plans = [b for b, _, _ in bodies]
    assert plans[0] == evolved and bodies[0][1] == () and bodies[0][2] == ""
    assert len({p.genes() for p in plans}) == len(plans)          # no body twice
    for plan, changed, case in bodies:
        assert plan.motor_time_constant == evolved.motor_time_constant
        assert plan.wheel_base <= plan.body_size
        for g in GENES:
            lo, hi = BOUNDS[g]
            assert lo <= getattr(plan, g) <= hi
        assert set(changed) == {g for g in GENES if getattr(plan, g) != getattr(evolved, g)}
        assert case == "" or len(changed) >= 1
    ones = [b for b in bodies if len(b[1]) == 1]
    twos = [b for b in bodies if len(b[1]) == 2]
    assert ones and twos
    # one row first, then two, then three genes changed
    counts = [len(c) for _, c, _ in bodies]
    assert counts == sorted(counts)
    cases = {case: plan for plan, _, case in bodies if case}
    assert sorted(cases) == sorted(CASES)
    a, b, c, d, e = (cases[k] for k in "abcde")
    # (a) a much wider wheel base than (b) on small wheels; (b) body and base enlarged
    assert a.wheel_base > b.wheel_base > evolved.wheel_base - 1e-9 and a.wheel_radius == BOUNDS["wheel_radius"][0]
    assert b.body_size > evolved.body_size
    # (c, d, e): the largest body on the largest wheels, with a medium, small and wide base
    for x in (c, d, e):
        assert x.body_size == BOUNDS["body_size"][1] and x.wheel_radius == BOUNDS["wheel_radius"][1]
    assert d.wheel_base < c.wheel_base < e.wheel_base


def test_paper_layout_table_runs_every_body_on_the_same_trials(tmp_path):
    task = load_task("coevolve-obstacle-avoidance-paper")
    ind = Individual(brain=parse("(PROG (> IR 0.0 0.3) (> IR 0.5 0.3) (> IR 0.9 0.3))"), body=PAPER_BODY,
                     task=task.name)
    table = coupling_table(task, ind, trials=3, seed=0, steps=30)
    assert table["layout"] == "paper"
    assert [r["evolved"] for r in table["rows"]].count(True) == 1
    assert len(table["rows"]) == len(paper_bodies(PAPER_BODY))
    for r in table["rows"]:
        assert 0 <= r["successes"] <= 3 and len(r["failed_trials"]) == 3 - r["successes"]
        d = r["vs_evolved"]
        assert d["evolved_only"] - d["this_only"] == table["evolved_successes"] - r["successes"]
        assert r["vs_evolved"] == {"evolved_only": 0, "this_only": 0, "p": 1.0} or not r["evolved"]
    md = table_markdown(table)
    assert "| evolved * |" in md and "(a) much wider wheel base, small wheels" in md
    paths = case_trajectories(task, ind, table, tmp_path)
    drawn = {p.name for p in paths}
    for r in table["rows"]:
        label = "evolved" if r["evolved"] else r["case"]
        if label:
            assert (f"trajectory-{label}-safe.png" in drawn) == (r["successes"] > 0)
            assert (f"trajectory-{label}-bump.png" in drawn) == (r["successes"] < 3)
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in paths)


def test_grid_layout_is_every_combination():
    grid = body_grid(PAPER_BODY, sizes=["evolved", 20.0], bases=["evolved"], radii=[1.0, "evolved"])
    assert len(grid) == 4 and PAPER_BODY in grid


def test_the_cli_keeps_grid_levels_to_the_grid(capsys):
    from circuitc.cli.main import main

    robot = Path(__file__).resolve().parents[2] / "examples" / "evolved-coevolve-obstacle-avoidance-paper.json"
    assert main(["coupling", str(robot), "--layout", "paper", "--sizes", "20"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("circuitc: error: --layout: ") and "\n" not in err


@pytest.mark.parametrize("b, c, p", [(0, 0, 1.0), (3, 3, 1.0), (0, 5, 0.0625), (5, 0, 0.0625), (1, 9, 0.021484375),
                                     (2, 1, 1.0)])
def test_mcnemar_exact_matches_the_binomial_tails(b, c, p):
    assert mcnemar_exact(b, c) == pytest.approx(p, rel=1e-12)


@given(st.sets(st.integers(0, 49)), st.sets(st.integers(0, 49)))
def test_paired_difference_counts_the_trials_only_one_body_got_through(evolved_failed, failed):
    d = paired_difference(sorted(evolved_failed), sorted(failed), 50)
    assert d["evolved_only"] == len(failed - evolved_failed) and d["this_only"] == len(evolved_failed - failed)
    # a split of n discordant trials no more uneven than n/2 either way is as likely as can be
    assert 0.0 < d["p"] <= 1.0 and (d["p"] == 1.0) == (abs(d["evolved_only"] - d["this_only"]) <= 1)


def test_paired_difference_refuses_trial_numbers_out_of_range():
    with pytest.raises(ValueError, match="outside"):
        paired_difference([0, 50], [], 50)
