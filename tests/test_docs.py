"""The documentation's Python runs: every ```python block of README.md and docs/**/*.md, in order, per file.

Each page runs in a fresh namespace of its own (its blocks share it, as a reader would run them one after the
other), with the repository root as the working folder, and with `tempfile` pointed at a pytest tmp folder, so a
block that writes files (into `tempfile.mkdtemp()`) leaves the repository as it was. Blocks are parsed by Sybil
(the `test` extra); a block after ``<!-- skip: next -->`` is not run (at most MAX_SKIPPED in all: a block that
would take long, e.g. building a map for a new robot, says so in the text). bash, toml and text blocks are not run.
"""

import re
import tempfile
import warnings
from pathlib import Path

import pytest
from sybil import Sybil
from sybil.parsers.markdown import PythonCodeBlockParser, SkipParser

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
MAX_SKIPPED = 2
README_MAX_BYTES = 12_000
SKIP = re.compile(r"<!--\s*skip:\s*next\b.*?-->\s*\n```python\b")
DIRECTIVE = re.compile(r"<!--\s*skip:")
PYTHON_FENCE = re.compile(r"^```python\b", re.MULTILINE)
SYBIL = Sybil(parsers=[PythonCodeBlockParser(), SkipParser()])


def _pages_with_python() -> list[Path]:
    return [p for p in PAGES if PYTHON_FENCE.search(p.read_text(encoding="utf-8"))]


@pytest.fixture()
def docs_env(tmp_path, monkeypatch):
    """The repository root as working folder; files made with `tempfile` go under tmp_path."""
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    return tmp_path


def run_page(path: Path) -> int:
    """Run every python block of the page in order in one fresh namespace; the number of blocks run.

    A DeprecationWarning raised by a block's own call (an old form of the API) fails the page."""
    document = SYBIL.parse(path)
    ran = 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DeprecationWarning)
        for example in document:
            example.evaluate()
            ran += isinstance(example.parsed, str)  # a code block (a skip directive parses to a tuple)
    old = [w for w in caught if issubclass(w.category, DeprecationWarning) and Path(w.filename) == path]
    assert not old, f"{path.name} uses a deprecated form: {old[0].message}"
    return ran


@pytest.mark.parametrize("path", _pages_with_python(), ids=lambda p: str(p.relative_to(ROOT)))
def test_python_blocks_run(path, docs_env):
    assert run_page(path) >= 1


def test_a_broken_block_fails(docs_env):
    page = docs_env / "broken.md"
    page.write_text("# A page\n\n```python\nx = 1\n```\n\ntext\n\n```python\nassert x == 2, 'x is 1'\n```\n")
    with pytest.raises(AssertionError, match="x is 1"):
        run_page(page)


def test_blocks_share_a_namespace_per_page_only(docs_env):
    first, second = docs_env / "first.md", docs_env / "second.md"
    first.write_text("```python\nshared = 1\n```\n\n```python\nassert shared == 1\n```\n")
    second.write_text("```python\nassert 'shared' not in globals()\n```\n")
    assert run_page(first) == 2
    assert run_page(second) == 1


def test_skipped_blocks_are_few_and_marked():
    skipped = {p.relative_to(ROOT): len(SKIP.findall(p.read_text(encoding="utf-8"))) for p in PAGES}
    directives = sum(len(DIRECTIVE.findall(p.read_text(encoding="utf-8"))) for p in PAGES)
    assert sum(skipped.values()) == directives, "every skip directive stands right before a python block"
    assert sum(skipped.values()) <= MAX_SKIPPED, skipped


def test_readme_is_a_front_page():
    readme = ROOT / "README.md"
    assert readme.stat().st_size < README_MAX_BYTES
    text = readme.read_text(encoding="utf-8")
    assert "scripts/setup.sh && .venv/bin/python app.py" in text
    assert "scripts/setup.sh --test && .venv/bin/python -m pytest -q -n auto" in text
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" not in target:
            assert (ROOT / target).exists(), f"README.md links to {target}, which does not exist"
