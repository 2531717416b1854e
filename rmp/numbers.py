"""Safe parsing of numbers written as expressions: ``0.2``, ``pi/6``, ``-pi/12``, ``2*pi/3``."""

from __future__ import annotations

import ast
import math
import operator

from rmp.errors import InvalidParameter

_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow}
_NAMES = {"pi": math.pi, "e": math.e, "tau": math.tau}


def parse_number(text: str) -> float:
    """Evaluate a small arithmetic expression (numbers, pi, e, tau, + - * / **, parentheses).

    Raises:
        InvalidParameter: anything else, with the offending text in the message.
    """
    src = str(text).strip()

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
            return _BIN[type(node.op)](ev(node.left), ev(node.right))
        raise ValueError

    try:
        value = ev(ast.parse(src, mode="eval"))
    except (ValueError, SyntaxError, ZeroDivisionError, OverflowError, TypeError):
        raise InvalidParameter(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise InvalidParameter(f"not a finite number: {text!r}")
    return value
