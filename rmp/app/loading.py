"""Loading an uploaded task file or plan JSON into the app: the task panel, the handles, the map, the obstacles and
(for a plan) the result shown, as after a plan; a bad file says why in one line and leaves the task as it was."""

from __future__ import annotations

from rmp.app.upload import read_upload, shown_name, upload_failure
from rmp.app.wording import on_screen, verdict


def load_upload(app, name: str, content: bytes, client=None) -> bool:
    """Load an uploaded task file or plan JSON (`rmp.app.upload`); a bad file says why in one line, the task
    stays as it was."""
    msg = app.task_tab.load_msg
    try:
        loaded = read_upload(name, content, app.session.robot)
        result = app.session.load(loaded)
    except Exception as exc:  # noqa: BLE001 - an upload never raises into the GUI
        msg.content = f"**Not loaded:** {upload_failure(shown_name(name), exc)}"
        app.toasts.refuse(
            client, app.task_tab.load_btn, f"{shown_name(name)} not loaded", msg.content[len("**Not loaded:** ") :]
        )  # in place of viser's "uploaded" toast
        return False
    app._syncing = True
    try:
        app.task_tab.show(app.session.task)
        for n in ("start", "goal"):
            h = app.view.handles[n]
            t = app.session.task  # a spatial robot's handle at (x, y, z)
            h.position = (*getattr(t, n), t.endpoint_alpha(n) if app.view.spatial else h.position[2])
    finally:
        app._syncing = False
    app._focus, app._scrub_pose, app._slice = "start", None, None
    app._show_slice(app.session.task.alpha_start)
    app.obstacle_view.draw()
    app.obstacles.sync()
    app.refresh_map()
    app.draw_mechanism(app._focus_pose())
    app.refresh_task()  # a task file: the current plan (if any) is now stale
    app.run.show_plot(app.session.task.planner == "ga")
    if result is not None and len(result.history):
        app.run.plot.data = (result.history_generations.astype(float), result.history)
    if result is not None:
        app._show_result(result)
        app.run.status.content = "Loaded plan (metrics recomputed here): " + verdict(result)
        app.run.show_failure(on_screen(why) if (why := result.failure()) else None)
    what = loaded.describe() if not app.view.spatial else f"a {loaded.kind}: {app.session.task.describe(app.third)}"
    msg.content = f"Loaded `{shown_name(name)}`: {what}."
    return True
