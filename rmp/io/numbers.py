"""Safe parsing of numbers written as expressions: ``0.2``, ``pi/6``, ``-pi/12``, ``2*pi/3``; and of exact integers.

An expression is at most `MAX_CHARS` characters and `MAX_DEPTH` operators deep (parentheses, unary signs
and binary operators all count), so neither the parser nor the evaluator can run out of stack. Integers
(counts, seeds) are read exactly: an integer literal never goes through a float, so a seed above 2**53
keeps every digit.
"""

from __future__ import annotations

import ast
import math
import operator
import re
import warnings

from rmp.errors import InvalidParameter
from rmp.io.quoting import quote

MAX_CHARS = 200  # longer than any number a person types (a float's repr is at most 24 characters)
MAX_DEPTH = 32  # operators nested into each other (-(-(...)), ((...)), and each + of 1+2+...)
SEED_MAX = 2**64 - 1  # the largest seed numpy's generators take from one 64-bit word

_BIN = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_NAMES = {"pi": math.pi, "e": math.e, "tau": math.tau}
_INT = re.compile(r"^[+-]?\d+(_\d+)*$")


def _check_size(text: str) -> str:
    src = str(text).strip()
    if len(src) > MAX_CHARS:
        raise InvalidParameter(f"not a number: {quote(src)}: longer than {MAX_CHARS} characters")
    return src


def _depth(tree: ast.AST) -> int:
    """How deeply operators nest in an expression tree (iterative: no recursion on the input's depth)."""
    deepest, stack = 0, [(tree, 0)]
    while stack:
        node, d = stack.pop()
        deepest = max(deepest, d)
        stack.extend((child, d + isinstance(node, (ast.UnaryOp, ast.BinOp))) for child in ast.iter_child_nodes(node))
    return deepest


def parse_number(text: str) -> float:
    """Evaluate a small arithmetic expression (numbers, pi, e, tau, + - * / **, parentheses).

    Raises:
        InvalidParameter: anything else (too long, too deeply nested, too large), with the offending text.
    """
    src = _check_size(text)

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id in _NAMES:
            return _NAMES[node.id]
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            out = _BIN[type(node.op)](ev(node.left), ev(node.right))
            if isinstance(out, complex):  # (-1)**0.5: a negative number to a fractional power
                raise InvalidParameter(f"not a real number: {quote(src)} (a negative number to a fractional power)")
            return out
        raise ValueError

    try:
        with warnings.catch_warnings():  # "1j0": Python's SyntaxWarning would be a second line (with --debug)
            warnings.simplefilter("ignore")
            tree = ast.parse(src, mode="eval")
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        raise InvalidParameter(f"not a number: {quote(src)}") from None
    if _depth(tree) > MAX_DEPTH:
        raise InvalidParameter(f"not a number: {quote(src)} nests more than {MAX_DEPTH} operators")
    try:
        value = ev(tree)
    except InvalidParameter:
        raise
    except OverflowError:
        raise InvalidParameter(f"not a finite number: {quote(src)} is too large") from None
    except (ValueError, ZeroDivisionError, TypeError):
        raise InvalidParameter(f"not a number: {quote(src)}") from None
    if not math.isfinite(value):
        raise InvalidParameter(f"not a finite number: {quote(src)}")
    return value


def parse_integer(text: str, lo: int | None = None, hi: int | None = None, what: str = "integer") -> int:
    """An integer: an exact literal (``18446744073709551615``, ``1_000``) or an expression of integral value
    (``1e4``, ``2**10``; exact only up to 2**53, so larger values must be written as literals).

    Raises:
        InvalidParameter: not an integer, or outside [lo, hi] (each bound optional).
    """
    src = _check_size(text)
    if _INT.match(src):
        v = int(src)
    else:
        x = parse_number(src)
        if x != int(x):
            raise InvalidParameter(f"not an integer: {quote(src)}")
        if abs(x) >= 2**53:
            raise InvalidParameter(f"{what} {quote(src)} is not exact above 2**53 as an expression; write its digits")
        v = int(x)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s, hi_s = ("" if b is None else _bound(b) for b in (lo, hi))
        raise InvalidParameter(f"{what} must lie in [{lo_s}, {hi_s}], got {quote(src)}")
    return v


def _bound(b: int) -> str:
    """A bound as people write it: 2**64 - 1 rather than its 20 digits."""
    for k in (63, 64):
        if abs(b) in (2**k, 2**k - 1):
            return f"{'-' if b < 0 else ''}2**{k}{' - 1' if abs(b) == 2**k - 1 else ''}"
    return str(b)


def parse_seed(text: str) -> int:
    """A random seed: an integer in [0, 2**64 - 1], read exactly."""
    return parse_integer(text, 0, SEED_MAX, "a seed")
