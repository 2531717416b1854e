"""Output files, checked before any work and written atomically.

Every command that writes files declares them first (`Outputs.add`), checks them all at once
(`Outputs.check`: known extension, not a folder, not the same file twice, the folder writable or
creatable, nothing replaced without ``--force``), then writes each into a temporary file next to its
target. Only when every output has been written are they moved into place (`Outputs.commit`); on
any failure the temporaries and any folder the command created are removed, so a failed command
leaves the file system as it found it.

- The output folder is created (or probed with a file) during the check, and removed again, so a folder
  that cannot be made (under /sys, /proc, a read-only mount) is found before the work, not after.
- A file that appears while the command works (a second run writing the same output) is not replaced:
  without ``--force`` the final step links the temporary onto the name, which fails if the name exists.
- A symbolic link counts as existing even when it dangles.
- With ``--force`` a special file (a terminal, /dev/stdout, a FIFO) is written into, never renamed over;
  it needs no extension.
- Outputs get the permissions the umask gives (0644 under 022), not the temporary file's 0600.
"""

from __future__ import annotations

import errno
import os
import shutil
import stat
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from rmp.errors import InvalidParameter

_CHUNK = 1 << 20  # bytes copied at a time into a special file


def _existing_ancestor(p: Path) -> Path:
    p = p.absolute()
    while not p.exists():
        p = p.parent
    return p


def check_folder(folder: Path, what: str) -> None:
    """A folder that exists and is writable, or can be created (its nearest existing ancestor is a writable folder).

    Probed for real: the missing folders are created and a temporary file is made in the folder, then all of it
    is removed again (permission bits do not tell, e.g. for root under /sys or on a read-only mount)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InvalidParameter(f"{what} {folder} is a file, not a folder")
    base = _existing_ancestor(folder)
    if not base.is_dir():
        raise InvalidParameter(f"{what} {folder}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InvalidParameter(f"{what} {folder} is not writable ({base} does not allow writing)")
    made: list[Path] = []
    times = os.stat(base)
    try:
        d = folder.absolute()
        missing = []
        while not d.exists():
            missing.append(d)
            d = d.parent
        for x in reversed(missing):
            x.mkdir()
            made.append(x)
        fd, name = tempfile.mkstemp(prefix=".rmp-probe-", dir=folder)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InvalidParameter(f"{what} {folder} cannot be written ({why})") from None
    finally:
        for x in reversed(made):
            try:
                x.rmdir()
            except OSError:
                pass
        try:  # the user's folder keeps its times: the probe leaves no trace
            os.utime(base, ns=(times.st_atime_ns, times.st_mtime_ns))
        except OSError:
            pass


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def is_special(p: Path) -> bool:
    """True for an existing file that is neither a regular file nor a folder (a terminal, FIFO, /dev/stdout)."""
    try:
        mode = os.stat(p).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def _copy_into(src: Path, target: Path) -> None:
    """Write the bytes of `src` into the existing special file `target` (opened for writing, never replaced)."""
    with open(src, "rb") as f, open(target, "wb") as g:
        shutil.copyfileobj(f, g, _CHUNK)


def _place(tmp: Path, target: Path, force: bool) -> None:
    """Move a written temporary onto `target`; without `force`, refuse a target that appeared in the meantime."""
    if force and is_special(target):
        _copy_into(tmp, target)
        tmp.unlink()
        return
    if force:
        os.replace(tmp, target)
        return
    try:
        os.link(tmp, target)  # atomic, and fails if the name exists (a dangling link included)
    except FileExistsError:
        raise InvalidParameter(
            f"{target} appeared while this command ran (another run?); it was kept: pass --force to replace it"
        ) from None
    except OSError as exc:  # a file system without hard links: an exclusive create, then the bytes
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EMLINK, errno.EXDEV):
            raise
        try:
            fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            raise InvalidParameter(
                f"{target} appeared while this command ran (another run?); it was kept: pass --force to replace it"
            ) from None
        with os.fdopen(fd, "wb") as g, open(tmp, "rb") as f:
            shutil.copyfileobj(f, g, _CHUNK)
    tmp.unlink()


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
        if path is None:
            return None
        if not str(path).strip():  # Path("") is the current folder: never a file to write
            raise InvalidParameter(f"{option} {str(path)!r}: the name is empty; give a file or folder name")
        self.files[option] = (Path(path), extensions)
        return Path(path)

    def add_folder(self, option: str, folder: str | Path, names: list[str]) -> Path:
        """Declare files `names` that a command writes into `folder` (written in a staging folder first)."""
        if not str(folder).strip():  # Path("") is the current folder: never what an empty name meant
            raise InvalidParameter(f"{option} {str(folder)!r}: the name is empty; give a file or folder name")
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
            special = is_special(p)
            if p.is_dir():  # before the extension: a folder "keep" is not a file with the wrong extension
                raise InvalidParameter(f"{option} {p} is a folder; give a file name")
            if exts and p.suffix.lower() not in exts and not (special and self.force):
                raise InvalidParameter(f"{option} {p}: the extension must be {' or '.join(exts)}")
            key = p.absolute().resolve()
            if key in seen:
                raise InvalidParameter(f"{option} and {seen[key]} are the same file {p}")
            seen[key] = option
            exists = os.path.lexists(p)  # a dangling symbolic link exists too
            if exists and not self.force:
                raise InvalidParameter(f"{p} exists; pass --force to replace it")
            if p.exists() and not os.access(p, os.W_OK):
                raise InvalidParameter(f"{option} {p} exists and is not writable")
        probed: set[Path] = set()
        for option, (p, _) in self.files.items():  # after every cheaper check: this one creates and removes
            if not is_special(p) and p.parent.absolute() not in probed:
                head = option.split(" ")[0]
                check_folder(p.parent, f"{head if head in self.folders else option} folder")
                probed.add(p.parent.absolute())

    def temp(self, option: str) -> Path:
        """A temporary path next to the output `option`, to write into (created folders are remembered)."""
        p = self.files[option][0]
        self._make_parents(p.parent)
        where = Path(tempfile.gettempdir()) if is_special(p) else p.parent  # a special file: bytes copied in
        fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp" + p.suffix, dir=where)
        os.close(fd)
        os.chmod(name, 0o666 & ~_umask())  # what a plain open() would give, not mkstemp's 0600
        self._tmp[option] = Path(name)
        return Path(name)

    def commit(self) -> list[Path]:
        """Move every written temporary into place; returns the outputs written. Without --force a target that
        appeared while the command ran is kept: InvalidParameter, and the outputs placed so far are removed."""
        done: list[Path] = []
        try:
            for option, tmp in self._tmp.items():
                target = self.files[option][0]
                _place(tmp, target, self.force)
                done.append(target)
            for option, d in self._stage.items():
                folder, names = self.folders[option]
                for n in names:
                    if (d / n).exists():
                        _place(d / n, folder / n, self.force)
                        done.append(folder / n)
                shutil.rmtree(d, ignore_errors=True)
        except BaseException:
            if not self.force:  # what this commit linked into place is new: take it back
                for p in done:
                    if not is_special(p):
                        p.unlink(missing_ok=True)
            self.discard()
            raise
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

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.discard()
        else:
            self.commit()
