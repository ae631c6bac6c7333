"""Numbers as YAML 1.2 reads them, in a scenario, a --set value and a web number box alike, and the
bound on nesting."""

from __future__ import annotations

import math

import pytest

from sandbox.config.load import load_scenario
from sandbox.config.yaml12 import MAX_DEPTH, NestingError, safe_load
from sandbox.core.tunables import Tunable

# (as written, as YAML 1.2's core schema reads it)
NUMBERS = [("1e0", 1.0), ("1E+2", 100.0), ("-1e-3", -1e-3), (".5", 0.5), ("-.5", -0.5), ("1.", 1.0),
           ("2.5e3", 2500.0), ("+3", 3), ("012", 12), ("0o12", 10), ("0x1F", 31), ("0", 0), ("-.inf", -math.inf)]
# YAML 1.1 forms that YAML 1.2 reads as text
TEXTS = ["1_000", "1:30", "1e", "e3", "0b11", "infinity", "1,5"]


@pytest.mark.parametrize("text,value", NUMBERS)
def test_yaml_1_2_numbers(text, value):
    read = safe_load(f"x: {text}")["x"]
    assert read == value and type(read) is type(value), (text, read)


@pytest.mark.parametrize("text", TEXTS)
def test_yaml_1_1_only_forms_stay_text(text):
    assert safe_load(f"x: {text}")["x"] == text


def test_quoted_numbers_stay_text_and_booleans_are_unchanged():
    assert safe_load("a: '1e-3'\nb: true\nc: no\nd: null") == {"a": "1e-3", "b": True, "c": False, "d": None}


def test_scenario_takes_scientific_notation(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("payload: {mass_kg: 1e0}\ncontroller: {integral: {h_x0: 3E+2}}\n")
    s = load_scenario(path, {"cables.length_m": safe_load("1.2e0")})
    assert (s.payload.mass_kg, s.controller.integral.h_x0, s.cables.length_m) == (1.0, 300.0, 1.2)


def test_nesting_limit_is_exact():
    at_limit = "[" * MAX_DEPTH + "]" * MAX_DEPTH
    assert safe_load(at_limit) is not None
    with pytest.raises(NestingError, match=f"deeper than {MAX_DEPTH} levels"):
        safe_load("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))


def test_deep_nesting_is_refused_before_the_stack_runs_out():
    with pytest.raises(NestingError):
        safe_load("a: " + "{b: " * 5000 + "1" + "}" * 5000)


@pytest.mark.parametrize("text,value", [("1e-3", 1e-3), (" 2.5E+1 ", 25.0), (".5", 0.5), ("3", 3.0)])
def test_number_box_reads_as_yaml_1_2(text, value):
    assert Tunable(name="g", label="gain", description="a gain", low=0.0, high=100.0).check(text) == value


@pytest.mark.parametrize("text", ["1_0", "infinity", "nan", "0x", "1e", ""])
def test_number_box_refuses_what_yaml_1_2_reads_as_text(text):
    with pytest.raises(ValueError, match="gain: not a"):
        Tunable(name="g", label="gain", description="a gain", low=0.0, high=100.0).check(text)


@pytest.mark.parametrize("low,low_open,says_or_0", [(0.0, False, False), (0.0, True, True), (0.5, False, True)])
def test_a_range_names_zero_apart_only_when_it_does_not_hold_it(low, low_open, says_or_0):
    t = Tunable(name="h", label="h", description="a gain 0 switches off", low=low, high=10.0, zero_allowed=True,
                low_open=low_open)
    assert t.allowed().endswith(" or 0") is says_or_0, t.allowed()
    assert t.check("0") == 0.0
