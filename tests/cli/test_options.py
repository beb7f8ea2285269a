"""The shared option checks: a count is a whole number of at least one, named in the error."""

from pathlib import Path

import pytest

from circuitc.cli import options
from circuitc.cli.main import main
from circuitc.errors import CircuitcError


def test_a_count_of_one_or_more_passes_and_none_means_not_given():
    assert options.positive_int(1, "--trials") == 1
    assert options.positive_int(250, "--steps") == 250
    assert options.positive_int(None, "--steps") is None


@pytest.mark.parametrize("value", [0, -3])
def test_a_count_below_one_names_the_option(value):
    with pytest.raises(CircuitcError) as err:
        options.positive_int(value, "--runs")
    assert err.value.where == "--runs"
    assert err.value.what == f"must be a whole number >= 1, got {value}"


@pytest.mark.parametrize("argv, option", [
    (["sim", "examples/paper-robot.json", "--trials", "0"], "--trials"),
    (["sim", "examples/paper-robot.json", "--steps", "0"], "--steps"),
    (["verify", "examples/paper-robot.json", "--trials", "0"], "--trials"),
    (["verify", "examples/paper-robot.json", "--steps", "-1"], "--steps"),
    (["coupling", "examples/evolved-coevolve-obstacle-avoidance.json", "--trials", "0"], "--trials"),
])
def test_the_commands_word_the_count_error_alike(capsys, argv, option):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].endswith(f"{option}: must be a whole number >= 1, got {argv[-1]}")


@pytest.mark.parametrize("command", [["compile", "examples/paper-robot.json", "--target", "host"],
                                     ["build-sheet", "examples/evolved-coevolve-obstacle-avoidance.json", "--kit",
                                      "rcx"]])
def test_standard_output_cannot_take_a_folder_of_files(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(Path(__file__).resolve().parents[2])
    assert main(command + ["-o", "-"]) == 2
    assert "'-' (standard output) cannot take a folder of files" in capsys.readouterr().err
    assert not Path("-").exists()
