"""rmp's on-disk caches under `cache_dir()`, each folder held under a size cap, least recently used out first.

- `cache_dir()`: $RMP_CACHE, else $XDG_CACHE_HOME/rmp, else ~/.cache/rmp.
- Two folders there, each naming its own files: `MAPS` (``maps/<robot hash>.npz``, the maps of robots built on
  first use) and `FIELDS` (``fields/icn-<key>.npz``, ``fields/clear-<key>.npz``, the graph planner's lattice fields).
  Only regular files in the folder itself whose names match its patterns are counted, deleted or cleared; symbolic
  links are never followed, read or removed, and nothing outside the folder is looked at. A folder that is itself a
  symbolic link (`CacheFolder.linked`) is not used: reads miss, writes store nothing, it counts and clears nothing
  (and ``rmp cache`` refuses it in one line), so that nothing in the link's target is ever deleted.
- The cap: `DEFAULT_MAX_MB` per folder (1 MB = 10^6 bytes), or ``$RMP_CACHE_MAX_MB`` (a number >= 0; 0 keeps
  nothing on disk). Anything else there is refused in one line (`InvalidParameter`) by whatever uses the cache.
  The cap counts the finished files; a map build's ``.partial.npz`` and the temporaries of writes in flight come
  and go.
- Least recently used: a read sets the file's modification time to now (`CacheFolder.touch`); a write that would
  take the folder over its cap first deletes the files used longest ago, and a file larger than the cap alone is
  not stored (it is rebuilt when next needed).
- Concurrency: a write goes into a temporary file named after the entry, the process and a random token, then is
  renamed onto the entry (atomic); a file deleted under a reader is a cache miss; two processes that write at the
  same time may leave the folder over its cap by what they wrote, until the next write.
"""

from __future__ import annotations

import math
import os
import re
import secrets
import stat
import time
from collections.abc import Callable
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

from rmp.errors import InvalidParameter
from rmp.io.quoting import quote

DEFAULT_MAX_MB = 500.0  # [MB] the cap of each cache folder unless $RMP_CACHE_MAX_MB says otherwise
MAX_MB_ENV = "RMP_CACHE_MAX_MB"
STALE_TEMP_S = 3600.0  # [s] a temporary file this old is a leftover of a killed process: removable
_MB = 1_000_000


def cache_dir() -> Path:
    """Per-user cache for maps built on first use: $RMP_CACHE, else $XDG_CACHE_HOME/rmp, else ~/.cache/rmp."""
    base = os.environ.get("RMP_CACHE")
    if base:
        return Path(base)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rmp"


def max_mb() -> float:
    """The cap of each cache folder [MB]: $RMP_CACHE_MAX_MB if set, else `DEFAULT_MAX_MB`; InvalidParameter
    (one line naming the variable) if it is not a finite number >= 0."""
    text = os.environ.get(MAX_MB_ENV)
    if text is None or not text.strip():
        return DEFAULT_MAX_MB
    try:
        mb = float(text)
    except ValueError:
        mb = math.nan
    if not (math.isfinite(mb) and mb >= 0):
        raise InvalidParameter(
            f"{MAX_MB_ENV}={quote(text)} must be a number of megabytes >= 0 (the cap of each "
            f"cache folder; default {DEFAULT_MAX_MB:g}; 0 keeps nothing on disk)"
        )
    return mb


def max_bytes() -> int:
    """The cap of each cache folder [bytes] (see `max_mb`)."""
    return int(max_mb() * _MB)


@dataclass(frozen=True)
class Usage:
    """What one cache folder holds: its finished files (what the cap counts) and the others (partial builds,
    temporaries), counts and bytes."""

    files: int
    bytes: int
    other_files: int
    other_bytes: int


@dataclass(frozen=True)
class _Entry:
    name: str
    size: int
    mtime_ns: int


@dataclass(frozen=True)
class CacheFolder:
    """One folder under `cache_dir()` and the names of its files.

    `entry`: a full match of a finished file's name; `extra`: a full match of the other files it makes (partial
    builds, temporaries), which a clear removes (temporaries only once older than `STALE_TEMP_S`)."""

    name: str
    entry: re.Pattern
    extra: re.Pattern
    what: str

    @property
    def path(self) -> Path:
        """The folder (it need not exist)."""
        return cache_dir() / self.name

    def file(self, name: str) -> Path:
        """The path of one finished file; InvalidParameter if the cap's variable is bad or `name` is not one of
        this folder's names (a bug)."""
        max_mb()
        if not self.entry.fullmatch(name):
            raise ValueError(f"{name!r} is not a name of the {self.name} cache")
        return self.path / name

    @property
    def linked(self) -> bool:
        """Whether the folder is a symbolic link (then it is not used: see the module's docstring)."""
        return self.path.is_symlink()

    def hit(self, path: Path) -> bool:
        """Whether `path` is a finished file of this cache that can be read: a regular file, not a link, in a folder
        that is not a link."""
        try:
            return stat.S_ISREG(os.lstat(path).st_mode) and self._ours(path) and not self.linked
        except OSError:
            return False

    def touch(self, path: Path) -> None:
        """Mark `path` as used now (what the least-recently-used order reads); a missing file is let be."""
        if self._ours(path) and not self.linked:
            with suppress(OSError, NotImplementedError):
                os.utime(path, follow_symlinks=False)

    def store(self, path: Path, write: Callable[[Path], object]) -> bool:
        """Write a finished file through `write(temporary path)` and rename it onto `path`, first deleting the
        least recently used files as far as the cap needs. False (nothing stored, nothing raised) when the cap is
        0, the file alone is larger than the cap, or the folder cannot be written or is a link. The temporary is
        removed whatever happens (an exception from `write` is raised on)."""
        cap = max_bytes()
        if not self._ours(path) or cap == 0 or self.linked:
            return False
        tmp = path.with_name(f"{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp.npz")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write(tmp)
            size = os.lstat(tmp).st_size
            if size <= cap:
                self._make_room(cap - size, keep=path.name)
                os.replace(tmp, path)
                return True
        except OSError:
            pass  # an unwritable cache only costs a rebuild next time
        finally:
            with suppress(OSError):  # after the rename: gone already
                os.unlink(tmp)
        return False

    def usage(self) -> Usage:
        """Counts and bytes of this folder's own files."""
        done = self._entries(self.entry)
        other = self._entries(self.extra)
        return Usage(len(done), sum(e.size for e in done), len(other), sum(e.size for e in other))

    def clear(self) -> Usage:
        """Remove this folder's own files (finished, partial builds and stale temporaries); what was removed."""
        stale = time.time_ns() - int(STALE_TEMP_S * 1e9)
        done = self._remove(self._entries(self.entry))
        other = self._remove(
            [e for e in self._entries(self.extra) if not e.name.endswith(".tmp.npz") or e.mtime_ns < stale]
        )
        return Usage(len(done), sum(e.size for e in done), len(other), sum(e.size for e in other))

    def _ours(self, path: Path) -> bool:
        return Path(path).parent == self.path and bool(self.entry.fullmatch(Path(path).name))

    def _entries(self, pattern: re.Pattern) -> list[_Entry]:
        """Regular files (not links) in the folder itself whose names match `pattern`, oldest use first; none in a
        folder that is a link."""
        out = []
        if self.linked:
            return []
        try:
            with os.scandir(self.path) as it:
                for d in it:
                    if not pattern.fullmatch(d.name):
                        continue
                    with suppress(OSError):  # gone meanwhile: another process cleared it
                        if d.is_file(follow_symlinks=False):
                            st = d.stat(follow_symlinks=False)
                            out.append(_Entry(d.name, st.st_size, st.st_mtime_ns))
        except (FileNotFoundError, NotADirectoryError):
            return []
        return sorted(out, key=lambda e: (e.mtime_ns, e.name))

    def _remove(self, entries: list[_Entry]) -> list[_Entry]:
        gone = []
        for e in entries:
            with suppress(FileNotFoundError):
                os.unlink(self.path / e.name)
                gone.append(e)
        return gone

    def _make_room(self, budget: int, keep: str) -> None:
        """Delete the least recently used finished files (not `keep`, which is about to be replaced) until the
        others fit in `budget` bytes."""
        entries = [e for e in self._entries(self.entry) if e.name != keep]
        total = sum(e.size for e in entries)
        for e in entries:
            if total <= budget:
                break
            with suppress(FileNotFoundError):
                os.unlink(self.path / e.name)
            total -= e.size


_TEMP = r"\.[0-9]+-[0-9a-f]{8}\.tmp\.npz"  # what a write appends: .<pid>-<4 random bytes in hex>.tmp.npz


def _names(base: str) -> tuple[re.Pattern, re.Pattern]:
    """(finished files, other files) of a folder whose finished files are ``<base>.npz``: exactly the names rmp
    writes, nothing a person might call a file. The others are a map build's ``<base>.npz.partial.npz``, its
    temporary ``<base>.npz.partial.npz<T>``, a store's temporary ``<base>.npz<T>`` and the one a map's save makes
    inside it, ``<base>.npz<T><T>``, with <T> = ``.<pid>-<8 hex digits>.tmp.npz`` (`CacheFolder.store`,
    `rmp.maps.failure_map._atomic_savez`). ASCII only: ``\\d`` would take any script's digits."""
    return (
        re.compile(rf"{base}\.npz", re.ASCII),
        re.compile(rf"{base}\.npz(\.partial\.npz({_TEMP})?|{_TEMP}({_TEMP})?)", re.ASCII),
    )


MAPS = CacheFolder("maps", *_names("[0-9a-f]{16}"), "maps of robots built on first use")
FIELDS = CacheFolder("fields", *_names("(icn|clear)-[0-9a-f]{24}"), "the graph planner's lattice fields")
FOLDERS = (MAPS, FIELDS)
