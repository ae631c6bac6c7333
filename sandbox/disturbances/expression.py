"""Safe compiler for scenario formulas of time, e.g. the paper's ``15 sin(sin(0.02t)t)+cos(0.5t)``.

User text is never handed to eval/exec/compile, and Python's ``ast`` is not used either: a scenario
file must not be able to run code. A hand-written tokenizer and recursive-descent parser turn the
text into a tree of closures over numpy, so the grammar is exactly what is listed here:

    expr    := term (('+' | '-') term)*
    term    := unary (('*' | '/') unary | unary)*       # bare juxtaposition = implicit '*'
    unary   := ('+' | '-') unary | power
    power   := primary (('^' | '**') unary)?            # right-assoc; -2^2 = -4, 2^-1 = 0.5
    primary := number | 't' | 'pi' | 'e' | function '(' expr (',' expr)* ')' | '(' expr ')'

Implicit multiplication: every complete operand ends in a number, a name or ')', so a number, name
or '(' right after an operand multiplies it (``2pi t``, ``(t+1)(t-1)``, ``0.5t^2`` = 0.5*(t^2)).
Scientific notation wins over the constant e: ``2e3`` is 2000, ``2e`` is 2*e.
"""

from __future__ import annotations

import math
import re
from typing import Callable

import numpy as np

from sandbox.core.errors import ConfigError

MAX_LENGTH = 500
MAX_DEPTH = 50

CONSTANTS = {"pi": math.pi, "e": math.e}


def _step(x):
    return np.where(np.asarray(x) >= 0, 1.0, 0.0)


# name -> (numpy function, signature shown in errors); the arity is counted from the signature.
FUNCTIONS: dict[str, tuple[Callable, str]] = {
    "sin": (np.sin, "sin(x)"),
    "cos": (np.cos, "cos(x)"),
    "tan": (np.tan, "tan(x)"),
    "asin": (np.arcsin, "asin(x)"),
    "acos": (np.arccos, "acos(x)"),
    "atan": (np.arctan, "atan(x)"),
    "atan2": (np.arctan2, "atan2(y, x)"),
    "sinh": (np.sinh, "sinh(x)"),
    "cosh": (np.cosh, "cosh(x)"),
    "tanh": (np.tanh, "tanh(x)"),
    "exp": (np.exp, "exp(x)"),
    "log": (np.log, "log(x)"),
    "log10": (np.log10, "log10(x)"),
    "sqrt": (np.sqrt, "sqrt(x)"),
    "abs": (np.abs, "abs(x)"),
    "min": (np.minimum, "min(a, b)"),
    "max": (np.maximum, "max(a, b)"),
    "floor": (np.floor, "floor(x)"),
    "sign": (np.sign, "sign(x)"),
    "step": (_step, "step(x)"),
    "clip": (np.clip, "clip(x, lo, hi)"),
}
ALLOWED_NAMES = ", ".join(["t", *CONSTANTS, *FUNCTIONS])
_ALLOWED_SYNTAX = "numbers, names (" + ALLOWED_NAMES + "), + - * / ^ ** ( ) ,"

_NUMBER = re.compile(r"([0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)([eE][+-]?[0-9]+)?")  # ASCII digits only
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9]*")
_OPERATORS = ("**", "+", "-", "*", "/", "^", "(", ")", ",")  # '**' first so it is not read as '*' '*'
_SPECIAL_CHARACTERS = {
    "'": "strings/quotes are not allowed; an expression is a formula of t",
    '"': "strings/quotes are not allowed; an expression is a formula of t",
    "[": "brackets '[' ']' are not allowed; group with parentheses ( )",
    "]": "brackets '[' ']' are not allowed; group with parentheses ( )",
    "{": "braces '{' '}' are not allowed; group with parentheses ( )",
    "}": "braces '{' '}' are not allowed; group with parentheses ( )",
}


def compile_expression(text: str, field: str) -> Callable[[np.ndarray], np.ndarray]:
    """Compile `text` into f(t) -> float array shaped like t; errors are one-line ConfigErrors.

    Evaluating raises ConfigError(field, ...) if the result is not finite (log of 0, overflow, ...),
    because a NaN force would silently wreck the simulation.
    """
    if not isinstance(text, str):
        raise ConfigError(field, f"expression must be a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ConfigError(field, f"expression is too long ({len(text)} characters; at most {MAX_LENGTH})")
    tokens = _tokenize(text, field)
    node = _Parser(tokens, field).parse()

    def evaluate(t: np.ndarray) -> np.ndarray:
        # Contiguous input keeps numpy on one code path, so equal t give bit-equal values.
        t = np.ascontiguousarray(t, dtype=float)
        if not callable(node):
            return np.full(t.shape, node)
        with np.errstate(all="ignore"):
            out = np.asarray(node(t), dtype=float)
        if out.shape != t.shape:
            out = np.broadcast_to(out, t.shape).copy()
        bad = ~np.isfinite(out)
        if bad.any():
            raise ConfigError(
                field,
                f"expression {text.strip()!r} is not finite at t = {t[bad].flat[0]:g} s "
                "(division by zero, log/sqrt of a negative number or overflow)",
            )
        return out

    return evaluate


# --- tokenizer -------------------------------------------------------------------------------------


def _tokenize(text: str, field: str) -> list[tuple[str, str, int]]:
    """Tokens (kind, text, position) with kind in num/name/op/end; parentheses are checked here
    so unbalanced input gets a message about parentheses rather than a confusing parse error."""
    tokens: list[tuple[str, str, int]] = []
    i = 0
    while i < len(text):
        ch = text[i]
        if ch.isspace():
            i += 1
            continue
        if match := _NUMBER.match(text, i):
            number, end = match.group(), match.end()
            if text.startswith(".", end):
                raise ConfigError(field, f"malformed number {text[i:end + 1]!r} at position {i}")
            if number.endswith(".") and _NAME.match(text, end):  # '1.real' is attribute access, not 1*real
                raise ConfigError(field, "attribute access ('.') is not allowed")
            tokens.append(("num", number, i))
            i = end
            continue
        if match := _NAME.match(text, i):
            name = match.group()
            if name != "t" and name not in CONSTANTS and name not in FUNCTIONS:
                raise ConfigError(field, f"unknown name {name!r} in expression; allowed: {ALLOWED_NAMES}")
            tokens.append(("name", name, i))
            i = match.end()
            continue
        op = next((op for op in _OPERATORS if text.startswith(op, i)), None)
        if op is not None:
            tokens.append(("op", op, i))
            i += len(op)
            continue
        if ch == ".":
            raise ConfigError(field, "attribute access ('.') is not allowed")
        if ch in _SPECIAL_CHARACTERS:
            raise ConfigError(field, _SPECIAL_CHARACTERS[ch])
        raise ConfigError(field, f"unexpected character {ch!r} at position {i}; allowed: {_ALLOWED_SYNTAX}")
    if not tokens:
        raise ConfigError(field, "empty expression; write a number or a formula of t, e.g. '10 sin(t-5)'")
    open_positions = []
    for _, tok, pos in tokens:
        if tok == "(":
            open_positions.append(pos)
        elif tok == ")":
            if not open_positions:
                raise ConfigError(field, f"unbalanced parentheses: ')' at position {pos} has no matching '('")
            open_positions.pop()
    if open_positions:
        raise ConfigError(field, f"unbalanced parentheses: '(' at position {open_positions[-1]} is never closed")
    tokens.append(("end", "", len(text)))
    return tokens


# --- parser ----------------------------------------------------------------------------------------


def _variable_t(t):
    return t


class _Parser:
    """Recursive descent; every method returns a node: a float (constant, folded) or a closure t -> array."""

    def __init__(self, tokens: list[tuple[str, str, int]], field: str):
        self.tokens = tokens
        self.field = field
        self.index = 0
        self.depth = 0

    def parse(self):
        node = self.expr()
        kind, tok, pos = self.peek()
        if kind != "end":
            hint = "; commas only separate function arguments" if tok == "," else ""
            raise ConfigError(self.field, f"unexpected {tok!r} at position {pos}{hint}")
        return node

    def peek(self) -> tuple[str, str, int]:
        return self.tokens[self.index]

    def take(self) -> tuple[str, str, int]:
        token = self.tokens[self.index]
        self.index += 1
        return token

    def expr(self):
        node = self.term()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            node = _combine(np.add if op == "+" else np.subtract, [node, self.term()], self.field)
        return node

    def term(self):
        node = self.unary()
        while True:
            kind, tok, _ = self.peek()
            if tok in ("*", "/"):
                self.take()
                node = _combine(np.multiply if tok == "*" else np.divide, [node, self.unary()], self.field)
            elif kind in ("num", "name") or tok == "(":  # juxtaposition: implicit multiplication
                node = _combine(np.multiply, [node, self.unary()], self.field)
            else:
                return node

    def unary(self):
        # Every level of nesting (parentheses, calls, powers, signs) passes through here.
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ConfigError(self.field, f"expression is nested too deeply (more than {MAX_DEPTH} levels)")
        tok = self.peek()[1]
        if tok in ("+", "-"):
            self.take()
            operand = self.unary()
            node = operand if tok == "+" else _combine(np.negative, [operand], self.field)
        else:
            node = self.power()
        self.depth -= 1
        return node

    def power(self):
        base = self.primary()
        if self.peek()[1] in ("^", "**"):
            self.take()
            return _combine(np.power, [base, self.unary()], self.field)  # unary recurses: right-assoc
        return base

    def primary(self):
        kind, tok, pos = self.take()
        if kind == "num":
            value = float(tok)
            if not math.isfinite(value):
                raise ConfigError(self.field, f"number {tok!r} is too large")
            return value
        if kind == "name":
            if tok == "t":
                return _variable_t
            if tok in CONSTANTS:
                return CONSTANTS[tok]
            return self.call(tok)
        if tok == "(":
            node = self.expr()
            self.expect(")", "to close '('")
            return node
        if kind == "end":
            raise ConfigError(self.field, "expression ends unexpectedly; expected a number, t, a function call or '('")
        raise ConfigError(
            self.field, f"unexpected {tok!r} at position {pos}; expected a number, t, pi, e, a function call or '('"
        )

    def call(self, name: str):
        function, signature = FUNCTIONS[name]
        if self.peek()[1] != "(":
            raise ConfigError(self.field, f"function {name!r} must be followed by '(', e.g. {signature}")
        self.take()
        args = []
        if self.peek()[1] != ")":
            args.append(self.expr())
            while self.peek()[1] == ",":
                self.take()
                args.append(self.expr())
        self.expect(")", f"to close the call of {name!r}")
        arity = signature.count(",") + 1
        if len(args) != arity:
            plural = "s" if arity > 1 else ""
            raise ConfigError(
                self.field, f"function {name!r} takes {arity} argument{plural} ({signature}), got {len(args)}"
            )
        return _combine(function, args, self.field)

    def expect(self, tok: str, why: str):
        kind, got, pos = self.take()
        if got != tok:
            found = "the end" if kind == "end" else f"{got!r} at position {pos}"
            raise ConfigError(self.field, f"expected {tok!r} {why}, found {found}")


def _combine(function: Callable, args: list, field: str):
    """Node applying `function` to `args`; folded to a float now when every arg is constant, so
    constant mistakes like 1/0 are reported when the scenario is loaded, not mid-run."""
    if not any(callable(a) for a in args):
        with np.errstate(all="ignore"):
            value = float(function(*args))
        if not math.isfinite(value):
            raise ConfigError(field, "a constant part of the expression is not finite (division by zero, "
                                     "log/sqrt of a negative number or overflow)")
        return value
    parts = [a if callable(a) else (lambda t, c=a: c) for a in args]
    if len(parts) == 1:
        (only,) = parts
        return lambda t: function(only(t))
    return lambda t: function(*[part(t) for part in parts])
