"""The app's upload door: a task file or plan JSON from the browser, read for this session's robot.

Every failure becomes one line that names the file: what `rmp.io.taskfile.read_task_file` refuses, a plan made
for another robot, and input beyond what Python's JSON reader and numbers take (nesting deeper than the
recursion limit, integers of thousands of digits, numbers too large for a float), which would otherwise
reach the panel as "internal error (a bug)".
"""

from __future__ import annotations

import re
import sys

from rmp.errors import RmpError
from rmp.io.guard import describe_failure
from rmp.io.robot import Robot
from rmp.io.taskfile import InvalidTaskFile, LoadedTask, read_task_file

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")
NAME_SHOWN = 80  # characters of an uploaded file's name quoted in a message


def shown_name(name: str) -> str:
    """An uploaded file's name as a message quotes it: control characters escaped (one line), at most
    NAME_SHOWN characters."""
    text = _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode(), name or "the file")
    return text if len(text) <= NAME_SHOWN else text[: NAME_SHOWN - 3] + "..."


def check_plan_robot(loaded: LoadedTask, robot: Robot, name: str) -> None:
    """InvalidTaskFile unless a plan's "robot" ({"name", "hash"}, as every plan JSON carries it) is `robot`;
    a plan without the key (older files) and a task file pass."""
    if loaded.plan is None or "robot" not in loaded.plan:
        return
    have = loaded.plan["robot"]
    if not isinstance(have, dict) or not isinstance(have.get("hash"), str):
        raise InvalidTaskFile(f'{name}: "robot" must be {{"name": ..., "hash": ...}} as a plan JSON carries it')
    if have["hash"] != robot.hash:
        other = shown_name(str(have.get("name", "another robot")))
        raise InvalidTaskFile(
            f"{name} is a plan for the robot {other} ({shown_name(have['hash'])[:20]}), not "
            f"for this app's robot {shown_name(robot.name)} ({robot.hash}); start the app "
            "with --robot for that robot to load it"
        )


def read_upload(name: str, content: bytes, robot: Robot) -> LoadedTask:
    """The task or plan in an uploaded file, checked to be for `robot`; InvalidTaskFile (one line) otherwise."""
    shown = shown_name(name)
    try:
        loaded = read_task_file(content, shown)
    except RmpError:
        raise
    except (RecursionError, OverflowError, ValueError) as exc:
        raise InvalidTaskFile(upload_failure(shown, exc)) from None
    check_plan_robot(loaded, robot, shown)
    return loaded


def upload_failure(name: str, exc: BaseException) -> str:
    """One line for a failed upload of the file `name`: input too deep or too large named as such, any other
    failure as the guard words it (`rmp.io.guard.describe_failure`)."""
    if isinstance(exc, RmpError):
        return describe_failure(exc)[0]
    if isinstance(exc, RecursionError):
        return f"{name} is nested too deeply to be a task or plan JSON"
    if isinstance(exc, OverflowError):
        return f"{name} holds a number too large for a task or plan ({str(exc).splitlines()[0][:80]})"
    if isinstance(exc, ValueError) and "integer string conversion" in str(exc):
        return f"{name} holds an integer of more than {sys.get_int_max_str_digits():,} digits"
    if isinstance(exc, ValueError):
        return f"{name} holds a value no task or plan can have ({str(exc).splitlines()[0][:80]})"
    return describe_failure(exc)[0]
