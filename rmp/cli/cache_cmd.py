"""``rmp cache``: what rmp keeps under its cache folder (`rmp.io.cache`), and ``--clear`` to remove it."""

from __future__ import annotations

import argparse
import os
from typing import Any

from rmp.cli.args import add_force_arg, add_json_arg
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.errors import InvalidParameter
from rmp.io.cache import DEFAULT_MAX_MB, FOLDERS, MAX_MB_ENV, cache_dir, max_mb
from rmp.io.outputs import Outputs


def _mb(n: int) -> float:
    return round(n / 1e6, 3)


def cmd_cache(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    root, cap = cache_dir(), max_mb()
    if root.exists() and not root.is_dir():
        raise InvalidParameter(
            f"the cache {root} is a file, not a folder" + (" (RMP_CACHE)" if os.environ.get("RMP_CACHE") else "")
        )
    for f in FOLDERS:
        if f.linked:
            raise InvalidParameter(
                f"the cache folder {f.path} is a symbolic link; rmp neither uses nor clears it "
                "(nothing in its target is touched): remove the link"
            )
    removed = {f.name: f.clear() for f in FOLDERS} if args.clear else {}
    folders: list[dict[str, Any]] = []
    for f in FOLDERS:
        u = f.usage()
        row: dict[str, Any] = {
            "name": f.name,
            "what": f.what,
            "path": str(f.path),
            "files": u.files,
            "bytes": u.bytes,
            "other_files": u.other_files,
            "other_bytes": u.other_bytes,
        }
        if args.clear:
            r = removed[f.name]
            row["removed_files"], row["removed_bytes"] = r.files + r.other_files, r.bytes + r.other_bytes
        folders.append(row)
    obj = {
        "cache_dir": str(root),
        "max_mb_per_folder": cap,
        "max_mb_from": MAX_MB_ENV if os.environ.get(MAX_MB_ENV, "").strip() else "default",
        "folders": folders,
    }
    with outs:
        emit_json(outs, args, obj)
    if json_to_stdout(args):
        return 0
    if args.clear:
        n, b = sum(r["removed_files"] for r in folders), sum(r["removed_bytes"] for r in folders)
        print(f"removed {n} cache files ({_mb(b):g} MB); they are rebuilt when next needed")
    print(f"cache {root} (cap {cap:g} MB per folder, {obj['max_mb_from']})")
    rows = [
        {
            "folder": r["name"],
            "files": r["files"],
            "MB": _mb(r["bytes"]),
            "partial/temp": r["other_files"],
            "holds": r["what"],
        }
        for r in folders
    ]
    print(fmt_table(rows, ["folder", "files", "MB", "partial/temp", "holds"]))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    c = sub.add_parser(
        "cache",
        help=help_of("cache"),
        description=f"The cache is $RMP_CACHE, else $XDG_CACHE_HOME/rmp, else ~/.cache/rmp. Each "
        f"folder is held under {DEFAULT_MAX_MB:g} MB (${MAX_MB_ENV} sets another cap in "
        "MB; 0 keeps nothing), the least recently used files deleted first.",
    )
    c.add_argument(
        "--clear",
        action="store_true",
        help="remove every cache file rmp made (only its own file names in its own folders; nothing "
        "else is touched) without asking: each is rebuilt when next needed (default: only list)",
    )
    add_json_arg(c, "the cache folders (path, files, bytes)")
    add_force_arg(c, "an existing --json file")
    c.set_defaults(func=cmd_cache)
