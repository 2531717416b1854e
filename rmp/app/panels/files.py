"""The Files tab: downloads to the browser and exports into the server's output folder; every error is one
line in the panel."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from rmp.app.pictures import CHOICES, parse_choice, png_picture, svg_bytes
from rmp.errors import InvalidParameter, RmpError
from rmp.io.guard import describe_failure
from rmp.report.annotate import annotate, top_view_scale
from rmp.report.scene import over_white


class FilesPanel:
    """The Files tab: downloads to this browser (plan, trajectory, picture, the Plans table, every kept plan),
    and server-side exports into --out (for headless use). Every error is one line in the panel."""

    def __init__(self, gui, app) -> None:
        self.app = app
        self.dl_json = gui.add_button("Download plan (JSON)", disabled=True)
        self.dl_csv = gui.add_button("Download trajectory (CSV)", disabled=True)
        self.pic_format = gui.add_dropdown(
            "Picture",
            CHOICES,
            initial_value="SVG",
            hint="PNG at 2x or 3x (the scene as rendered), or SVG (vector, for a "
            "paper); cropped to all it draws, 5 mm margin",
        )
        self.pic_mechanism = gui.add_checkbox(
            "Mechanism in the picture",
            True,
            hint="draw the mechanism at the scrubbed point (or the endpoint edited last)",
        )
        self.dl_png = gui.add_button("Download picture", hint="map, contour, plans, legend and a short caption")
        self.dl_plans = gui.add_button("Download Plans table (CSV)", disabled=True)
        self.dl_bundle = gui.add_button("Download kept plans (JSON)", disabled=True)
        self.download_msg = gui.add_markdown("")
        with gui.add_folder("On the server", expand_by_default=False):
            gui.add_markdown(f"Output folder: `{app.session.out_dir.resolve()}` (files are never overwritten)")
            self.shot_btn = gui.add_button("Screenshot (PNG)")
            self.json_btn = gui.add_button("Plan JSON", disabled=True)
            self.csv_btn = gui.add_button("Trajectory CSV", disabled=True)
            self.export_msg = gui.add_markdown("")
        for btn, kind in (
            (self.dl_json, "plan"),
            (self.dl_csv, "trajectory"),
            (self.dl_png, "picture"),
            (self.dl_plans, "plans"),
            (self.dl_bundle, "kept"),
        ):
            btn.on_click(lambda e, k=kind: self.download(e.client, k))
        self.shot_btn.on_click(lambda e: self.screenshot(e.client))
        self.json_btn.on_click(lambda _e: self.export(app.session.export_json))
        self.csv_btn.on_click(lambda _e: self.export(app.session.export_trajectory))
        self.last_export: Path | None = None

    def enable_plan(self, enabled: bool) -> None:
        for b in (self.dl_json, self.dl_csv, self.json_btn, self.csv_btn):
            b.disabled = not enabled

    def payload(self, kind: str, client=None) -> tuple[str, bytes]:
        """(file name, content) of a download: plan, trajectory, task, plans (the table, CSV), kept (every kept
        plan, JSON) or picture (this client's view, annotated)."""
        s, book = self.app.session, self.app.book
        if kind == "plan":
            return f"{s.stem()}.json", s.plan_json().encode()
        if kind == "trajectory":
            return f"{s.stem()}_trajectory.csv", s.trajectory_csv().encode()
        if kind == "task":
            return "task.json", s.task_json().encode()
        if kind == "plans":
            return "plans.csv", book.table_csv().encode()
        if kind == "kept":
            return "kept_plans.json", json.dumps(book.bundle(), indent=2).encode()
        if kind == "picture":
            fmt, scale = parse_choice(self.pic_format.value)
            stamp = time.strftime("%Y%m%d-%H%M%S")
            if fmt == "svg":
                return f"picture_{stamp}.svg", svg_bytes(self.app, mechanism=self.pic_mechanism.value)
            if client is None:
                raise RmpError("a PNG picture needs a connected browser (it renders the scene); SVG does not")
            return (
                f"picture_{stamp}@{scale}x.png",
                png_picture(self.app, client, scale, mechanism=self.pic_mechanism.value),
            )
        raise InvalidParameter(f"unknown download {kind!r}")

    def download(self, client, kind: str, msg=None) -> bool:
        """Send a file to the browser that asked (its own downloads)."""
        msg = msg or self.download_msg
        try:
            name, content = self.payload(kind, client)
            if client is None:
                raise RmpError("no browser to send the file to")
            client.send_file_download(name, content, save_immediately=True)
        except Exception as exc:  # noqa: BLE001 - every download error is shown in the panel, none escapes
            msg.content = f"**Download failed:** {describe_failure(exc)[0]}"
            return False
        msg.content = f"Sent `{name}` ({len(content):,} bytes) to this browser's downloads."
        self.app.clear_errors()
        return True

    def export(self, fn) -> Path | None:
        self.last_export = None
        try:
            self.last_export = fn()
            self.export_msg.content = f"Wrote `{self.last_export}`"
        except Exception as exc:  # noqa: BLE001 - every export error is shown in the panel, none escapes
            self.export_msg.content = f"**Export failed:** {describe_failure(exc)[0]}"
        return self.last_export

    def caption(self) -> list[str]:
        return self.app.session.caption(self.app.map_alpha()[0]) + self.app.book.caption_lines()

    def picture(self, render: np.ndarray, m_per_px: float | None) -> np.ndarray:
        """The render with the legend, a scale bar (top-down views) and the caption (with the kept plans)."""
        field = self.app.map_tab.field.value
        _, vmin, vmax = self.app.session.map_layer(self.app.map_alpha()[0]).display_field(field)
        return annotate(
            over_white(render), field=field, vmin=vmin, vmax=vmax, caption=self.caption(), m_per_px=m_per_px
        )

    def render_picture(self, client, width: int | None = None, height: int | None = None) -> np.ndarray:
        """What `client` shows (its camera; its canvas size unless given), annotated."""
        if client is None:
            raise RmpError("a picture needs a connected browser (it renders the scene)")
        cam = client.camera
        width = width or int(min(max(cam.image_width, 200), 2400))
        height = height or int(min(max(cam.image_height, 200), 2400))
        img = client.get_render(height=height, width=width, transport_format="png")
        return self.picture(img, top_view_scale(cam.position, cam.look_at, cam.fov, height))

    def screenshot(self, client, width: int = 1200, height: int = 800) -> Path | None:
        """A picture of `client`'s view into the output folder on the server."""
        return self.export(lambda: self.app.session.export_png(self.render_picture(client, width, height)))
