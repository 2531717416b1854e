"""One line, whatever a message quotes: control characters escaped, long values shortened.

A file name or a robot name may hold a newline, a tab or an escape sequence; a message that quotes it
must still be one line on stderr and must not move the terminal's cursor. `escape` writes every such
character as its Python escape (``\\n``, ``\\t``, ``\\x1b``); `quote` also puts the value in quotes and
shortens it to `limit` characters.
"""

from __future__ import annotations

import unicodedata

_LINE_BREAKS = "\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029"  # what str.splitlines splits on


def _unsafe(ch: str) -> bool:
    return ch in _LINE_BREAKS or unicodedata.category(ch) in ("Cc", "Zl", "Zp")


def escape(text: object) -> str:
    """`text` as a string with every control character or line break written as its escape (``\\n``)."""
    s = str(text)
    if not any(_unsafe(ch) for ch in s):
        return s
    return "".join(repr(ch)[1:-1] if _unsafe(ch) else ch for ch in s)


def quote(text: object, limit: int = 60) -> str:
    """`text` in quotes, escaped, and shortened to `limit` characters ("'1111...' (120,000 characters)")."""
    s = str(text)
    if len(s) <= limit:
        return repr(s)
    return f"{repr(s[:limit])[:-1]}...{repr(s)[-1]} ({len(s):,} characters)"
