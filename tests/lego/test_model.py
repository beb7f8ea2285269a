"""Reading LDraw models: MPD submodels compose, STEP lines count, malformed lines are one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from circuitc.errors import CircuitcError
from circuitc.lego.model import parse_model

PIN = "1 0 0 0 0 1 0 0 0 1 0 0 0 1 4459.dat"


def test_mpd_submodel_places_its_parts_with_the_composed_transform():
    text = "\n".join([
        "0 FILE main.ldr", "0 main", "1 16 100 0 0 0 0 1 0 1 0 -1 0 0 wheelset.ldr", "0 STEP", PIN, "0 NOFILE",
        "0 FILE wheelset.ldr", "0 // circuitc role tyre side=left", "1 0 0 0 20 1 0 0 0 1 0 0 0 1 6578.dat",
        "0 NOFILE", ""])
    parts = parse_model(text)
    assert [p.file for p in parts] == ["6578.dat", "4459.dat"]
    tyre = parts[0]
    assert tyre.role == "tyre" and tyre.attr("side") == "left" and tyre.step == 0
    assert np.allclose(tyre.transform[:3, 3], [120, 0, 0])      # (0, 0, 20) turned by the placing matrix
    assert parts[1].step == 1


def test_a_submodel_that_places_itself_is_an_error():
    text = "0 FILE a.ldr\n1 16 0 0 0 1 0 0 0 1 0 0 0 1 a.ldr\n0 NOFILE\n"
    with pytest.raises(CircuitcError, match="places itself"):
        parse_model(text)


@pytest.mark.parametrize("line, message", [
    ("1 16 0 0 0 0 0 0 0 0 0 0 0 0 4459.dat", "a singular matrix"),
    ("1 16 0 0 0 1 0 0 0 0 0 0 0 1 4459.dat", "a singular matrix"),  # a row of zeros: flattened
    ("1 16 1e308 0 0 1 0 0 0 1 0 0 0 1 4459.dat", "a coordinate beyond"),
])
def test_a_part_that_cannot_be_placed_is_a_one_line_error(line, message):
    with pytest.raises(CircuitcError, match=message) as err:
        parse_model(line + "\n", "m.ldr")
    assert err.value.where == "m.ldr:1"


def test_a_mirrored_part_is_placed():
    (part,) = parse_model("1 16 0 0 0 -1 0 0 0 1 0 0 0 1 4459.dat\n")
    assert np.isclose(np.linalg.det(part.transform[:3, :3]), -1.0)


def test_submodels_nested_too_deep_are_an_error_not_a_crash():
    text = "".join(f"0 FILE s{i}.ldr\n1 16 0 0 0 1 0 0 0 1 0 0 0 1 s{i + 1}.ldr\n0 NOFILE\n" for i in range(3000))
    with pytest.raises(CircuitcError, match="nested more than 64 deep"):
        parse_model(text + "0 FILE s3000.ldr\n" + PIN + "\n0 NOFILE\n")


@settings(max_examples=200, deadline=None)
@given(st.lists(st.text(alphabet="0123456789 .-eE1abc/\\", max_size=40), max_size=6))
def test_any_type1_line_parses_or_is_a_one_line_error(words):
    line = "1 " + " ".join(words)
    try:
        parts = parse_model(line + "\n", "m.ldr")
    except CircuitcError as err:
        assert err.where == "m.ldr:1" and "\n" not in err.one_line()
    else:
        assert len(parts) == 1 and np.all(np.isfinite(parts[0].transform))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(["1", "2", "3", "4", "5", "0"]), st.lists(st.text(alphabet="0123456789 .-x", max_size=8),
                                                                  max_size=16))
def test_any_library_line_parses_or_is_a_one_line_error(kind, words):
    from circuitc.lego.library import parse_lines

    try:
        title, refs, tris = parse_lines(f"0 a part\n{kind} {' '.join(words)}\n", "p.dat")
    except CircuitcError as err:
        assert err.where == "p.dat:2"
    else:
        assert title == "a part" and tris.shape[1:] == (3, 3)


def test_an_ldrawdir_that_is_no_library_is_named_in_the_error(monkeypatch, tmp_path):
    from circuitc.lego.library import default_library

    monkeypatch.setenv("LDRAWDIR", str(tmp_path / "nowhere"))
    with pytest.raises(CircuitcError) as err:
        default_library()
    assert err.value.where == "LDRAWDIR" and "is not an LDraw library" in err.value.what
