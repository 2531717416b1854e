"""What both ways of running the app start with: the session for a robot and a viser server whose log
stays quiet about connections that are not browsers."""

from __future__ import annotations

import logging
import socket

import viser

from rmp.collision.obstacles import load_obstacles
from rmp.io.assets import ann_file as ann_file_of
from rmp.io.assets import estimator_for
from rmp.io.progress import robot_map
from rmp.io.robot import load_robot
from rmp.session.planner_session import PlannerSession

HANDSHAKE_FAILED = "opening handshake failed"  # websockets' record for a connection that never sent a request


class NotABrowser(logging.Filter):
    """Drops websockets' "opening handshake failed" records (each with a ~30-line traceback): a TCP connection
    that closes before a valid HTTP request (a health check, a port probe) is no error of the app. viser
    filters them only after the first valid request; this filter holds from the start."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.getMessage() != HANDSHAKE_FAILED


_NOT_A_BROWSER = NotABrowser()


def quiet_handshakes() -> None:
    """Install `NotABrowser` on websockets' server logger (once)."""
    log = logging.getLogger("websockets.server")
    if _NOT_A_BROWSER not in log.filters:
        log.addFilter(_NOT_A_BROWSER)


def start_server(host: str, port: int) -> viser.ViserServer:
    """A viser server on `host`, at `port` or the next free one (viser's choice), with `quiet_handshakes`."""
    quiet_handshakes()
    return viser.ViserServer(host=host, port=port, verbose=False)


def make_session(
    estimator: str,
    out_dir: str,
    robot_file: str | None = None,
    obstacles_file: str | None = None,
    ann_file: str | None = None,
) -> PlannerSession:
    """A session for the robot of `robot_file` (default: the paper's), with the obstacles of `obstacles_file`
    (default: none) and the estimator `estimator` (the ANN of `ann_file` when given, else the shipped one); a new
    robot's map is built on first use."""
    robot = load_robot(robot_file)
    obstacles = load_obstacles(obstacles_file)
    est = estimator_for(robot, estimator, ann_path=ann_file_of(estimator, ann_file))
    fmap = robot_map(robot)
    session = PlannerSession(robot.manipulator, fmap, est, out_dir, robot=robot)
    session.update(obstacles=obstacles)
    return session


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])
