"""`app.py --headless`: plan one task without a GUI, then write the plan JSON (a file, or stdout), a
picture (PNG rendered by headless Chromium at --scale 1, 2 or 3, or SVG drawn without a browser; cropped to
everything it draws, the mechanism unless --no-mechanism, a short caption), and the scene as standalone HTML.
A spatial robot's PNG is its 3-D scene from a three-quarter camera that frames it all (`rmp.app.spatial_picture`,
legend and caption, no scale bar); its SVG is refused before planning (the vector figure is a planar top view).

Every output is checked, and its folder created and a temporary file written in it, before any planning:
an output that cannot be written fails in one line before the work, and a failure later leaves the file
system as it was (`rmp.io.outputs.Outputs`).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image
from tqdm import tqdm

from rmp.app.controller import App
from rmp.app.launch import free_port, make_session, start_server
from rmp.app.pictures import NOT_SPATIAL_SVG, annotated_png, picture_box, svg_bytes
from rmp.app.spatial import is_spatial
from rmp.app.spatial_picture import annotated_spatial_png, spatial_view
from rmp.cli.task_args import check_task_flags, graph_settings
from rmp.errors import InvalidParameter, InvalidTask, RmpError
from rmp.io.guard import EXIT_FAILS_CHECK
from rmp.io.outputs import Outputs
from rmp.io.quoting import escape
from rmp.report.browser import HeadlessPage, check_browser, find_chromium, need_playwright, wait_connected
from rmp.report.scene import default_view, over_white

if TYPE_CHECKING:
    from rmp.planning.result import PlanResult

SIZE_PX = (200, 4096)  # [px] the screenshot's allowed width and height
SCALES = (1, 2, 3)  # --scale of a PNG screenshot
STDOUT = "-"  # `--json` alone or `--json -`: the plan JSON on stdout


def wait_for_client(server, timeout: float = 30.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        clients = server.get_clients()
        if clients:
            return next(iter(clients.values()))
        time.sleep(0.05)
    raise RmpError(f"no browser connected to the app within {timeout:.0f} s")


SETTLE_RENDERS = 5  # at most this many renders more while the scene still changes (a texture still arriving)
SETTLED = 1e-3  # two renders whose differing pixels are at most this fraction show the same scene


def render_view(server, page, view, width: int, height: int) -> np.ndarray:
    """A PNG render (RGB, over white) of the scene from `view` by the browser behind `page`, once the scene has
    settled: rendered again (up to SETTLE_RENDERS times, 0.5 s apart) until two renders agree, so that a map
    texture still on its way (a loaded machine) is not missing from the picture."""
    wait_connected(page)
    client = wait_for_client(server)
    page.wait_for_timeout(1500)  # let textures and meshes arrive and draw

    def render() -> np.ndarray:
        return over_white(
            client.get_render(
                height=height,
                width=width,
                wxyz=view.wxyz,
                position=view.position,
                fov=view.fov,
                transport_format="png",
                timeout=60,
            )
        )

    img = render()
    for _ in range(SETTLE_RENDERS):
        page.wait_for_timeout(500)
        again = render()
        if (again != img).any(axis=-1).mean() <= SETTLED:
            return again
        img = again
    return img


def prepare_outputs(args: argparse.Namespace) -> tuple[Outputs, dict[str, Path]]:
    """The outputs, checked (`Outputs.check`), their folders created and a temporary file written into each:
    (outputs, temporary path per option). One line (InvalidParameter) for any that cannot be written."""
    check_task_flags(args)  # as `rmp plan`: a typed flag that does not apply is refused
    outs = Outputs(force=args.force)
    outs.add("--screenshot", args.screenshot, (".png", ".svg"))
    outs.add("--json", None if args.json == STDOUT else args.json, (".json",))
    outs.add("--export-html", args.export_html, (".html",))
    if not outs.files and args.json != STDOUT:
        raise InvalidParameter("--headless needs at least one of --screenshot, --json, --export-html")
    outs.check()
    for name, v in (("--width", args.width), ("--height", args.height)):
        if not SIZE_PX[0] <= v <= SIZE_PX[1]:
            raise InvalidParameter(f"{name} must be an integer in [{SIZE_PX[0]}, {SIZE_PX[1]}] pixels, got {v}")
    if args.scale not in SCALES:
        raise InvalidParameter(f"--scale must be 1, 2 or 3, got {args.scale}")
    if max(args.width, args.height) * args.scale > SIZE_PX[1]:
        raise InvalidParameter(
            f"--scale {args.scale} makes the screenshot {args.width * args.scale} x "
            f"{args.height * args.scale} px, over {SIZE_PX[1]} px; lower --width, --height or --scale"
        )
    svg = bool(args.screenshot) and str(args.screenshot).lower().endswith(".svg")
    if svg and args.scale != 1:
        raise InvalidParameter("--scale applies only to a PNG --screenshot (an SVG is vector)")
    if args.screenshot and not svg:  # fail before planning if there is no browser, or the one named is none
        need_playwright()
        if args.browser is not None:
            check_browser(args.browser, "--browser")
        find_chromium(args.browser)
    temps: dict[str, Path] = {}
    for option, (path, _) in outs.files.items():
        try:
            temps[option] = outs.temp(option)
        except OSError as exc:
            outs.discard()
            raise InvalidParameter(
                f"{option} {path}: the folder {path.parent} cannot be created or written into "
                f"({exc.strerror or type(exc).__name__})"
            ) from None
    return outs, temps


def plan_and_write(args: argparse.Namespace, outs: Outputs, temps: dict[str, Path]) -> tuple[PlanResult, str | None]:
    """Plan the task of `args` in an App without a browser, write the outputs; (PlanResult, plan JSON or None)."""
    with outs:  # on any failure below: the temporaries and the folders made for them are removed
        session = make_session(
            args.estimator, args.out, args.robot, getattr(args, "obstacles", None), getattr(args, "ann", None)
        )
        svg = bool(args.screenshot) and str(args.screenshot).lower().endswith(".svg")
        if svg and is_spatial(session.m):  # before planning: the vector figure is a planar top view
            raise InvalidParameter(NOT_SPATIAL_SVG)
        session.update(
            start=tuple(args.start[:2]),
            goal=tuple(args.goal[:2]),
            alpha_start=float(args.start[2]),
            alpha_goal=float(args.goal[2]),
            strategy=args.strategy,
            seed=args.seed,
            max_p_f=args.max_p_f,
            planner=args.planner,
            max_p_f_path=args.max_p_f_path,
            graph_settings=graph_settings(args, session.robot.arch),  # a flag not typed: the architecture's default
            settings=dict(
                max_generations=args.generations,
                population=args.population,
                waypoints=args.waypoints,
                check=args.check or "path",
            ),
        )
        session.validate()  # both alphas in the map's range (the map is shown at any of them), then the planner's
        server = start_server("127.0.0.1", free_port())
        try:
            app = App(server, session)
            app.map_tab.field.value = args.map
            ga = args.planner == "ga"
            bar = tqdm(
                total=args.generations if ga else 4,
                desc=f"{args.strategy} {args.planner}",
                unit="gen" if ga else "stage",
                file=sys.stderr,
                mininterval=0.3,
            )

            def progress(p):
                bar.n = min(p.generation, bar.total)
                bar.refresh()
                app._on_progress(p)

            session.start_plan(on_progress=progress, on_done=app._on_done)
            result = session.wait()
            bar.close()
            if result is None:
                raise InvalidTask(session.snapshot().error or "planning failed")
            app.draw_mechanism(result.waypoints[0])
            if args.verify:
                session.verify()
                session.verify_path()
            for w in result.warnings:
                print(f"app.py: warning: {w}", file=sys.stderr)
            plan_json = session.plan_json() if args.json else None
            if "--json" in temps:
                assert plan_json is not None  # --json names a file
                temps["--json"].write_text(plan_json)
            mech = not args.no_mechanism
            if svg:
                temps["--screenshot"].write_bytes(svg_bytes(app, mechanism=mech))
            elif args.screenshot:
                k = args.scale
                w, h = args.width * k, args.height * k
                spatial = app.view.spatial
                if spatial:  # a three-quarter view of the 3-D scene
                    view = spatial_view(app, w, h, mechanism=mech)
                else:
                    view = default_view(picture_box(app, mechanism=mech).reshape(-1, 2), w / h, margin=0.0)
                if not mech:
                    app.run.mechanism.value = "hidden"
                url = f"http://127.0.0.1:{server.get_port()}/"
                with HeadlessPage(url, width=min(w, 2400), height=min(h, 2400), executable=args.browser) as page:
                    img = render_view(server, page, view, w, h)
                if spatial:
                    img = annotated_spatial_png(app, img, k)
                else:
                    img = annotated_png(app, img, view, h, k, mechanism=mech)
                Image.fromarray(img).save(temps["--screenshot"], format="PNG")
            if args.export_html:
                temps["--export-html"].write_text(server.get_scene_serializer().as_html())
        finally:
            server.stop()
    return result, plan_json


def run_headless(args: argparse.Namespace) -> int:
    """The headless run (see the module docstring); with `--json` alone, stdout holds the plan JSON only: the
    summary, the "wrote" lines and whatever viser prints go to stderr."""
    outs, temps = prepare_outputs(args)
    to_stdout = args.json == STDOUT
    report = sys.stderr if to_stdout else sys.stdout
    with contextlib.redirect_stdout(report):
        result, plan_json = plan_and_write(args, outs, temps)
    if to_stdout:
        print(plan_json, flush=True)
    rep, settings = result.path, result.settings
    assert rep is not None and settings is not None  # every planner checks its path and gives its settings
    print(
        f"{result.strategy} plan by the {result.planner} planner ({settings.check} check), "
        f"{result.elapsed_s:.2f} s, length {result.path_length:.4f} m; along the path: min ICN {rep.min_icn:.4f}, "
        f"max P_F {100 * rep.max_p_f:.3g} % ({result.estimator}), reliable: {'yes' if result.feasible else 'no'}",
        file=report,
    )
    for p in (None if to_stdout else args.json, args.screenshot, args.export_html):
        if p:
            print(f"wrote {p}", file=report)
    why = result.failure()
    if why is not None:  # delivered, but not a success (rmp.io.guard)
        print(f"{getattr(args, 'prog', 'app.py')}: {escape(why)}", file=sys.stderr)
        return EXIT_FAILS_CHECK
    return 0
