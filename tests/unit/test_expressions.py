"""The safe expression compiler: values, precedence, implicit multiplication and rejected input."""

import builtins
import inspect
import re

import numpy as np
import pytest

from sandbox.disturbances import expression as expression_module
from sandbox.disturbances.expression import compile_expression
from sandbox.core.errors import ConfigError

FIELD = "disturbances.payload_force[0]"
T = np.linspace(0.0, 60.0, 6001)


@pytest.mark.parametrize(
    "text, formula",
    [
        ("15 sin(sin(0.02t)t)+cos(0.5t)", lambda t: 15 * np.sin(np.sin(0.02 * t) * t) + np.cos(0.5 * t)),
        ("15 sin(cos(0.04t+pi)t)+5cos(0.5t)", lambda t: 15 * np.sin(np.cos(0.04 * t + np.pi) * t) + 5 * np.cos(0.5 * t)),
        ("-25 sin(1.5t)+cos(0.5t)", lambda t: -25 * np.sin(1.5 * t) + np.cos(0.5 * t)),
        ("10 sin(t-5)", lambda t: 10 * np.sin(t - 5)),
    ],
)
def test_paper_expressions_match_numpy(text, formula):
    np.testing.assert_allclose(compile_expression(text, FIELD)(T), formula(T), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("-2^2", -4.0),
        ("-2**2", -4.0),
        ("2^3^2", 512.0),
        ("2**3**2", 512.0),
        ("(2^3)^2", 64.0),
        ("2^-1", 0.5),
        ("2*3+4", 10.0),
        ("2+3*4", 14.0),
        ("8/4/2", 1.0),
        ("10-4-3", 3.0),
        ("-(1+2)", -3.0),
        ("+-+3", -3.0),
        ("1e-3", 0.001),
        ("2.5E2", 250.0),
        (".5", 0.5),
        ("2pi", 2 * np.pi),
        ("2e", 2 * np.e),
        ("3(2)", 6.0),
        ("(1+1)(2+1)", 6.0),
        ("2 3", 6.0),
        ("1/2 4", 2.0),  # implicit '*' has the precedence of '*', left to right: (1/2)*4
        ("atan2(1, 1)", np.pi / 4),
        ("min(2, 3) + max(2, 3)", 5.0),
        ("clip(5, 0, 2) + clip(-5, 0, 2)", 2.0),
        ("step(0) + step(-1e-9)", 1.0),
        ("sign(-3) + floor(2.7) + abs(-4)", 5.0),
        ("log(e) + log10(1000) + sqrt(16) + exp(0)", 9.0),
    ],
)
def test_constant_expressions(text, expected):
    values = compile_expression(text, FIELD)(np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(values, expected, rtol=1e-15, atol=0)


@pytest.mark.parametrize(
    "text, formula",
    [
        ("2pi t", lambda t: 2 * np.pi * t),
        ("(t+1)(t-1)", lambda t: (t + 1) * (t - 1)),
        ("3(t)", lambda t: 3 * t),
        ("t sin(t)", lambda t: t * np.sin(t)),
        ("0.5t^2", lambda t: 0.5 * t**2),
        ("2t^2", lambda t: 2 * t**2),
        ("sin(t)cos(t)", lambda t: np.sin(t) * np.cos(t)),
        ("sin(0.02t)t", lambda t: np.sin(0.02 * t) * t),
        ("t/2t", lambda t: t / 2 * t),
        ("-t^2", lambda t: -(t**2)),
        ("step(t-5) 10 sin(t-5)", lambda t: np.where(t >= 5, 10 * np.sin(t - 5), 0.0)),
    ],
)
def test_implicit_multiplication_and_t(text, formula):
    np.testing.assert_allclose(compile_expression(text, FIELD)(T), formula(T), rtol=1e-14, atol=1e-12)


def test_result_is_shaped_like_t_even_for_constants():
    t = np.zeros((4, 5))
    assert compile_expression("3", FIELD)(t).shape == (4, 5)
    assert compile_expression("t + 1", FIELD)(t).shape == (4, 5)
    np.testing.assert_array_equal(compile_expression("2pi", FIELD)(np.arange(3.0)), np.full(3, 2 * np.pi))


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("__import__('os')", "unexpected character '_'"),
        ("import os", "unknown name 'import'"),
        ("t.__class__", "attribute access ('.') is not allowed"),
        ("t.real", "attribute access ('.') is not allowed"),
        ("sin.__globals__", "attribute access ('.') is not allowed"),
        ("1.real", "attribute access ('.') is not allowed"),
        ("open('x')", "unknown name 'open'"),
        ("exec('1')", "unknown name 'exec'"),
        ("eval(t)", "unknown name 'eval'"),
        ("lambda: 1", "unknown name 'lambda'"),
        ('"a"', "strings/quotes are not allowed"),
        ("[1]", "brackets"),
        ("{1}", "braces"),
        ("t;1", "unexpected character ';'"),
        ("t=1", "unexpected character '='"),
        ("x", "unknown name 'x' in expression; allowed: t, pi, e, sin, cos"),
        ("sin(1,2)", "function 'sin' takes 1 argument"),
        ("atan2(t)", "function 'atan2' takes 2 arguments"),
        ("clip(t, 1)", "function 'clip' takes 3 arguments"),
        ("sin t", "function 'sin' must be followed by '('"),
        ("(t", "unbalanced parentheses"),
        ("t)", "unbalanced parentheses"),
        ("", "empty expression"),
        ("   ", "empty expression"),
        ("1,2", "commas only separate function arguments"),
        ("2*", "ends unexpectedly"),
        ("*2", "unexpected '*'"),
        ("()", "unexpected ')'"),
        ("1.5.5", "malformed number"),
        ("1e999", "too large"),
        ("1/0", "not finite"),
        ("t" * 501, "too long"),
        ("(" * 60 + "t" + ")" * 60, "nested too deeply"),
        ("-" * 60 + "t", "nested too deeply"),
    ],
)
def test_rejected_inputs_raise_one_line_config_error(text, fragment):
    with pytest.raises(ConfigError) as info:
        compile_expression(text, FIELD)
    message = str(info.value)
    assert message.startswith(FIELD + ": ")
    assert fragment in message
    assert "\n" not in message
    assert info.value.field == FIELD


def test_non_finite_value_at_run_time_is_a_config_error():
    f = compile_expression("log(t - 5)", FIELD)
    assert np.isfinite(f(np.array([6.0, 7.0]))).all()
    with pytest.raises(ConfigError, match=r"not finite at t = 5 s"):
        f(np.array([6.0, 5.0]))


def test_no_eval_exec_or_compile_is_used(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("eval/exec/compile must not be used")

    with monkeypatch.context() as patched:  # undone on leaving, even on failure, so pytest can report
        for name in ("eval", "exec", "compile", "__import__"):
            patched.setattr(builtins, name, forbidden)
        values = compile_expression("15 sin(sin(0.02t)t)+cos(0.5t)", FIELD)(np.array([0.0, 10.0]))
    np.testing.assert_allclose(values, [1.0, 15 * np.sin(np.sin(0.2) * 10) + np.cos(5)], rtol=0, atol=1e-12)


def test_source_has_no_dynamic_code_execution():
    source = inspect.getsource(expression_module)
    assert not re.search(r"^\s*(import ast|from ast)", source, re.MULTILINE)
    assert not re.search(r"(?<![.\w])(eval|exec|compile|__import__)\s*\(", source)
