"""The interactive app: check the address, make the session, serve the App until Ctrl+C."""

from __future__ import annotations

import argparse
import ipaddress
import socket
import sys
import threading
import time
from pathlib import Path

from rmp.app.controller import App
from rmp.app.launch import make_session, start_server
from rmp.errors import InvalidParameter, RmpError
from rmp.io.outputs import check_folder


def check_host(host: str, timeout: float = 3.0) -> bool:
    """Resolve and test-bind `host` within `timeout` s; returns whether it is a loopback address.

    Raises InvalidParameter (one line) for a name that does not resolve or an address not on this machine.
    """
    found: dict = {}

    def resolve() -> None:
        try:
            found["info"] = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
        except OSError as exc:
            found["error"] = exc

    t = threading.Thread(target=resolve, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        raise InvalidParameter(f"--host {host!r}: the name did not resolve within {timeout:.0f} s")
    if "error" in found:
        raise InvalidParameter(f"--host {host!r} cannot be resolved ({found['error'].strerror or found['error']})")
    family, _, _, _, addr = found["info"][0]
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sock:
            sock.bind((addr[0], 0))
    except OSError as exc:
        raise InvalidParameter(
            f"--host {host!r} ({addr[0]}) cannot be bound on this machine: {exc.strerror or exc}"
        ) from None
    return ipaddress.ip_address(addr[0].split("%")[0]).is_loopback


def serve(args: argparse.Namespace) -> int:
    loopback = check_host(args.host)
    out_problem = None
    try:
        check_folder(Path(args.out), "--out")
    except RmpError as exc:
        out_problem = str(exc)
        print(f"app.py: warning: {out_problem}; exports will fail until it is fixed", file=sys.stderr, flush=True)
    session = make_session(
        args.estimator, args.out, args.robot, getattr(args, "obstacles", None), getattr(args, "ann", None)
    )
    server = start_server(args.host, args.port)
    if not loopback:
        print(
            f"app.py: warning: --host {args.host} is not a loopback address: anyone who can reach port "
            f"{server.get_port()} can drive this app and write files into {Path(args.out).resolve()}",
            file=sys.stderr,
            flush=True,
        )
    try:  # Ctrl+C at any point from here on quits cleanly
        app = App(server, session)
        if out_problem:
            app.files.export_msg.content = f"**Exports will fail:** {out_problem}"
        if server.get_port() != args.port:
            print(f"rmp app: port {args.port} is busy; using {server.get_port()}", flush=True)
        print(f"rmp app: open http://{args.host}:{server.get_port()}/ in a browser (Ctrl+C to quit)", flush=True)
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        session.stop()
        server.stop()
    return 0
