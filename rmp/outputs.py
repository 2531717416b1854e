"""Output files, checked before any work and written atomically.

Every command that writes files declares them first (`Outputs.add`), checks them all at once
(`Outputs.check`: known extension, not a folder, not the same file twice, the folder writable or
creatable, nothing replaced without ``--force``), then writes each into a temporary file next to its
target. Only when every output has been written are they renamed into place (`Outputs.commit`); on
any failure the temporaries and any folder the command created are removed, so a failed command
leaves the file system as it found it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from rmp.errors import InvalidParameter


def _existing_ancestor(p: Path) -> Path:
    p = p.absolute()
    while not p.exists():
        p = p.parent
    return p


def check_folder(folder: Path, what: str) -> None:
    """A folder that exists and is writable, or can be created (its nearest existing ancestor is a writable folder)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InvalidParameter(f"{what} {folder} is a file, not a folder")
    base = _existing_ancestor(folder)
    if not base.is_dir():
        raise InvalidParameter(f"{what} {folder}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InvalidParameter(f"{what} {folder} is not writable ({base} does not allow writing)")


@dataclass
class Outputs:
    """The output files of one command (see module docstring)."""

    force: bool = False
    files: dict[str, tuple[Path, tuple[str, ...]]] = field(default_factory=dict)
    folders: dict[str, tuple[Path, list[str]]] = field(default_factory=dict)
    _tmp: dict[str, Path] = field(default_factory=dict)
    _stage: dict[str, Path] = field(default_factory=dict)
    _made: list[Path] = field(default_factory=list)

    def add(self, option: str, path: str | Path | None, extensions: tuple[str, ...]) -> Path | None:
        """Declare an output (None: not requested); `option` names it in error messages."""
        if path is None or path == "":
            return None
        self.files[option] = (Path(path), extensions)
        return Path(path)

    def add_folder(self, option: str, folder: str | Path, names: list[str]) -> Path:
        """Declare files `names` that a command writes into `folder` (written in a staging folder first)."""
        folder = Path(folder)
        if folder.exists() and not folder.is_dir():
            raise InvalidParameter(f"{option} {folder} is a file, not a folder")
        self.folders[option] = (folder, list(names))
        for n in names:
            self.files[f"{option} {n}"] = (folder / n, ())
        return folder

    def _make_parents(self, d: Path) -> None:
        missing = []
        d = d.absolute()
        while not d.exists():
            missing.append(d)
            d = d.parent
        for x in reversed(missing):
            x.mkdir()
            self._made.append(x)

    def staging(self, option: str) -> Path:
        """A temporary folder inside the output folder of `option`; its declared files are moved out on commit."""
        folder = self.folders[option][0]
        self._make_parents(folder)
        d = Path(tempfile.mkdtemp(prefix=".rmp-staging-", dir=folder))
        self._stage[option] = d
        return d

    def check(self) -> None:
        """Raise InvalidParameter (one line, naming the option and path) before any work is done."""
        seen: dict[Path, str] = {}
        for option, (p, exts) in self.files.items():
            if exts and p.suffix.lower() not in exts:
                raise InvalidParameter(f"{option} {p}: the extension must be {' or '.join(exts)}")
            if p.is_dir():
                raise InvalidParameter(f"{option} {p} is a folder; give a file name")
            key = p.absolute().resolve()
            if key in seen:
                raise InvalidParameter(f"{option} and {seen[key]} are the same file {p}")
            seen[key] = option
            if p.exists() and not self.force:
                raise InvalidParameter(f"{p} exists; pass --force to replace it")
            if p.exists() and not os.access(p, os.W_OK):
                raise InvalidParameter(f"{option} {p} exists and is not writable")
            check_folder(p.parent, f"{option} folder")

    def temp(self, option: str) -> Path:
        """A temporary path next to the output `option`, to write into (created folders are remembered)."""
        p = self.files[option][0]
        self._make_parents(p.parent)
        fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp" + p.suffix, dir=p.parent)
        os.close(fd)
        self._tmp[option] = Path(name)
        return Path(name)

    def commit(self) -> list[Path]:
        """Move every written temporary into place; returns the outputs written."""
        done = []
        for option, tmp in self._tmp.items():
            target = self.files[option][0]
            os.replace(tmp, target)
            done.append(target)
        for option, d in self._stage.items():
            folder, names = self.folders[option]
            for n in names:
                if (d / n).exists():
                    os.replace(d / n, folder / n)
                    done.append(folder / n)
            shutil.rmtree(d, ignore_errors=True)
        self._tmp.clear()
        self._stage.clear()
        self._made.clear()
        return done

    def discard(self) -> None:
        """Remove the temporaries and the folders this command created (after a failure)."""
        for tmp in self._tmp.values():
            try:
                tmp.unlink()
            except OSError:
                pass
        self._tmp.clear()
        for d in self._stage.values():
            shutil.rmtree(d, ignore_errors=True)
        self._stage.clear()
        for d in reversed(self._made):
            try:
                d.rmdir()
            except OSError:
                pass
        self._made.clear()

    def __enter__(self) -> "Outputs":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.discard()
        else:
            self.commit()
