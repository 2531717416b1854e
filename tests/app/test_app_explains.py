"""The app explains itself (issue 23): legend and threshold in view, mm and degrees, a risk plot along the plan,
a clear scene, and figures for a paper. Through the App object, then in headless Chromium at 1400 x 900."""

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from rmp.app.scene_view import STALE, colour_of
from rmp.report.mapstyle import cmap_for, percent
from rmp.report.scene import colormap
from tests.waiting import app_page, wait_until


def _wait(cond, timeout=30.0):
    return wait_until(cond, timeout)


def _plan(a):
    assert a.plan()
    assert _wait(lambda: not a.session.running and "Done" in a.run.status.content, 60)
    return a.session.result


def test_coordinates_are_in_mm_and_kept_as_typed(app):
    a = app
    assert a.task_tab.start_in.label == "Start x, y [mm]" and a.task_tab.goal_in.label == "Goal x, y [mm]"
    assert tuple(a.task_tab.start_in.value) == (-45.0, 215.0)
    a.task_tab.start_in.value = (-44.2, 215.0)
    assert a.session.task.start == (-0.0442, 0.215)  # not rounded to the input's step
    a.task_tab.start_in.value = (-44.237, 214.9)
    assert a.session.task.start == pytest.approx((-0.044237, 0.2149), abs=1e-12)
    assert a.task_tab.eps.value == pytest.approx(0.1) and "[%]" in a.task_tab.eps.label
    a.task_tab.seed.value = 3  # another field changes: EPS stays bit for bit what it was
    assert a.session.task.max_p_f == 0.001


def test_a_typed_value_outside_the_range_gets_a_message_and_is_not_applied(app):
    a = app
    before = a.session.task.start
    a.task_tab.start_in.value = (5000.0, 0.0)
    assert a.session.task.start == before
    assert "start x = 5000 mm is outside the map's range" in a.task_tab.typed_msg.content
    a.task_tab.start_in.value = (-40.0, 210.0)  # the next successful action clears it
    assert a.task_tab.typed_msg.content == "" and a.session.task.start == (-0.04, 0.21)


def test_status_and_tables_speak_mm_degrees_and_the_marginal_goal_is_named(app):
    a = app
    r = _plan(a)
    assert f"length {1000 * r.path_length:.1f} mm" in a.run.status.content and " m," not in a.run.status.content
    assert "α [°]" in a.run.table.content and "x [mm]" in a.run.table.content
    assert "30.00" in a.run.table.content  # alpha of the waypoints, in degrees
    assert a.run.risk.plot.visible and len(a.run.risk.plot.data) == 7
    s, icn, thr, pf, eps = a.run.risk.plot.data[:5]
    assert s[0] == 0.0 and s[-1] == pytest.approx(1000 * r.path.samples.length)
    assert np.all(eps == pytest.approx(0.1)) and np.nanmax(pf) == pytest.approx(100 * r.path.max_p_f)
    before = np.flatnonzero(np.isfinite(a.run.risk.plot.data[5]))
    a.run.scrub.value = 60.0
    after = np.flatnonzero(np.isfinite(a.run.risk.plot.data[5]))
    assert len(before) == len(after) == 1 and after[0] > before[0]  # the scrubber moves the marker
    assert "α" in a.run.readout.content and "mm" in a.run.readout.content
    # a marginal goal: accepted, and its risk said in words in the status line
    pose = _marginal_point(a)
    a.task_tab.goal_in.value = tuple(1000 * pose[:2])
    st = a.run.status.content
    assert "goal accepted: P̄_F" in st and "exceeds EPS 0.1 %; plans will end there at that risk" in st


def _marginal_point(a):
    """A lattice node at the map's alpha 30 deg whose P_bar_F is a few percent and whose ICN is above CICN."""
    layer = a.session.map_layer(a.session.task.alpha_goal)
    ok = (layer.p_f > 0.02) & (layer.p_f < 0.08) & (layer.icn > a.fmap.cicn + 0.01) & layer.in_workspace
    i = np.flatnonzero(ok)[len(np.flatnonzero(ok)) // 2]
    return np.array([*a.fmap.xy[i], a.session.task.alpha_goal])


@pytest.mark.slow
def test_both_maps_put_danger_at_the_yellow_end_with_the_threshold_contour(app):
    a = app
    hi, lo = colormap([1.0], 0, 1, cmap_for("failure"))[0], colormap([0.0], 0, 1, cmap_for("conditioning"))[0]
    assert tuple(hi) == tuple(lo) and hi[0] > 200 and hi[1] > 200  # yellow: high P_bar_F, low ICN
    assert a.view.contour.visible and len(a.view.contour.points) > 20
    failure_pts = np.array(a.view.contour.points)
    assert "Reliable CICN" in a.maps.contour_label and "danger at the yellow end" in a.maps.legend_note.content
    a.map_tab.field.value = "conditioning"
    assert np.allclose(np.array(a.view.contour.points), failure_pts)  # the same line on both maps
    a.task_tab.strategy.value = "unreliable"
    assert "ICN = CICN" in a.maps.contour_label


def test_stale_plan_is_dashed_faded_and_labelled(app):
    a = app
    _plan(a)
    n_solid = len(a.view.path.points)
    a.task_tab.start_in.value = (-40.0, 210.0)
    assert a.view.stale and colour_of(a.view.path) == STALE and max(STALE) < 128
    assert len(a.view.path.points) != n_solid and a.view.stale_label.visible and "stale" in a.view.stale_label.text


def test_compare_labels_are_unique_and_colours_avoid_the_mechanism(app):
    from rmp.app.scene_view import BLUE, GREY, ORANGE
    from rmp.session.compare import PALETTE

    colours = [c for _, c in PALETTE]
    assert len(set(colours)) == len(colours) and not {BLUE, GREY, ORANGE} & set(colours)
    a = app
    a.task_tab.planner.value = "ga"
    a.task_tab.g_max.value, a.task_tab.stall.value = 5_000_000, 1.0
    assert a.plan()
    assert _wait(lambda: a.session.snapshot().progress is not None, 180)
    a.stop()
    assert _wait(lambda: not a.session.running and a.session.result is not None)
    r = a.session.result
    assert a.compare.keep()
    plan = a.book.plans[0]
    assert plan.label == f"#1 reliable · ga · seed 0 · stopped at {r.generations:,} gen."
    assert "stopped at" in a.compare.table.content
    x, y = a.view.kept_slot(1)
    (x0, _), (x1, y1) = a.view.grid_bounds
    assert x0 < x < x0 + 0.02 and y < y1 and a.view.kept_slot(2)[1] < y  # a column in the grid's top left, one row
    assert a.view.kept[1][3].anchor == "center-left"  # each: labels grow into the grid, not off the canvas


def test_mechanism_toggle_and_no_broken_links(app):
    a = app
    a.run.mechanism.value = "hidden"
    assert not any(n.visible for n in a.view.links)
    a.run.mechanism.value = "ghosted"
    assert all(n.visible for n in a.view.links) and np.asarray(a.view.links[0].colors).min() > 100
    a.run.mechanism.value = "at the scrubbed point"
    why = a.view.show_mechanism((0.4, 0.4, 0.0), a.run.mechanism.value)  # far outside: chains cannot close
    assert why and "cannot close" in why and not any(n.visible for n in a.view.links) and a.view.mech_label.visible


def test_tiny_probabilities_and_the_svg_picture(app, tmp_path):
    assert percent(1.63e-145) == "< 1e-9 %"
    assert percent(0.0357, 2) == "3.6 %"
    a = app
    _plan(a)
    a.files.pic_format.value = "SVG"
    name, content = a.files.payload("picture")
    assert name.endswith(".svg")
    root = ET.fromstring(content)
    assert root.tag.endswith("svg") and float(root.get("width").rstrip("pt")) > 100
    text = content.decode()
    assert "P̄" in text or "P̄_F" in text or "glyph" in text  # matplotlib writes text as glyph paths
    a.files.pic_mechanism.value = False
    _, without = a.files.payload("picture")
    assert len(without) < len(content)


@pytest.mark.e2e
@pytest.mark.slow
def test_the_app_explains_itself_at_1400x900(app, tmp_path):
    a = app
    with app_page(a) as page:
        legend = page.get_by_text("danger at the yellow end").first  # the legend's note, above the tabs
        assert legend.is_visible() and "P̄_F" in legend.inner_text() and "P_bar_F" not in legend.inner_text()
        img = page.locator("img").first
        assert img.is_visible() and img.bounding_box()["y"] + img.bounding_box()["height"] <= 900
        page.get_by_role("tab", name="Task").click()
        for label in ("Start x, y [mm]", "Goal x, y [mm]"):
            assert page.get_by_text(label, exact=True).count() == 1
        assert page.get_by_text("Start x, y [m]", exact=True).count() == 0
        page.get_by_role("tab", name="Plan").click()
        page.get_by_role("button", name="Plan", exact=True).click()
        assert _wait(lambda: not a.session.running and "Done" in a.run.status.content, 60)
        plot = page.locator(".uplot").last
        plot.scroll_into_view_if_needed()
        page.wait_for_timeout(800)
        assert plot.is_visible()
        before = np.frombuffer(plot.screenshot(), np.uint8)
        a.run.scrub.value = 70.0
        page.wait_for_timeout(800)
        after = np.frombuffer(plot.screenshot(), np.uint8)
        assert before.tobytes() != after.tobytes()  # the marker moved
        drawn = np.asarray(Image.open(io.BytesIO(after.tobytes())).convert("RGB")).astype(int)
        for rgb in ((0x28, 0x46, 0xA0), (0xE6, 0x14, 0x8C)):  # the ICN and P̄_F curves are drawn, not just axes
            assert (np.abs(drawn - rgb).sum(-1) < 60).sum() > 300, rgb
        page.get_by_role("tab", name="Files").click()
        with page.expect_download(timeout=30_000) as info:
            page.get_by_role("button", name="Download picture").click()
        assert info.value.suggested_filename.endswith(".svg")
        root = ET.parse(info.value.path()).getroot()
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        pose = _marginal_point(a)
        a.task_tab.goal_in.value = tuple(1000 * pose[:2])
        page.get_by_text("goal accepted: P̄_F").first.wait_for(timeout=60_000)


def test_typed_numbers_outside_their_range_are_refused_in_the_panels_units_never_clamped(app):
    from rmp.app.panels.typed import Range

    a = app
    tt, tol, ob = a.task_tab, a.tolerances, a.obstacles
    numbers = [
        tt.eps,
        tt.eps_path,
        tt.seed,
        tt.population,
        tt.n_wp,
        tt.g_max,
        tt.p_mut,
        tt.var_xy,
        tt.stall,
        tol.eps,
        tol.samples,
        ob.radius,
        ob.width,
        ob.height,
        ob.rotation,
    ]
    assert all(w.min is None and w.max is None for w in numbers)  # the browser clamps to min/max on blur
    assert all(w.precision is not None for w in numbers[:9])  # else the browser rounds to the step's decimals
    before = a.session.task
    for w, v, says in [
        (tt.eps, 200.0, "EPS = 200 % is outside (0, 100] %"),
        (tt.eps, 0.0, "EPS = 0 %"),
        (tt.seed, -3, "seed = -3 is outside"),
        (tt.population, 3, "population p_ga = 3 is outside [4"),
        (tt.var_xy, -5.0, "mutation variance = -5 mm² is outside (0, ∞) mm²"),
        (tt.stall, 0.5000001 * 3, "stall fraction = 1.5 is outside (0, 1]"),
    ]:
        old = w.value
        w.value = v
        assert says in tt.number_msg.content and tt.number_msg.content.startswith("**Not applied:**"), tt.number_msg
        assert a.session.task == before  # nothing applied
        assert a.run.plan_btn.disabled and says in a.run.status.content  # Plan waits for a valid value
        w.value = old
        assert tt.number_msg.content == "" and not a.run.plan_btn.disabled
    tt.eps.value = 200.0  # a refused field does not hold back the others: the goal's alpha still applies
    tt.alpha_goal.value = 15.0
    assert a.session.task.alpha_goal == pytest.approx(np.radians(15.0)) and a.session.task.max_p_f == 0.001
    tt.goal_in.value = (150.0, -170.0)  # a valid typed coordinate does not hide the refused number
    assert "EPS = 200 %" in tt.number_msg.content and a.run.plan_btn.disabled
    tt.alpha_goal.value = 30.0
    tt.eps.value = 0.05  # in range: applied, as typed
    assert a.session.task.max_p_f == pytest.approx(0.0005, abs=1e-15)
    tt.eps.value = 0.1
    ob.add()
    ob.radius.value = -2.0
    assert "radius = -2 mm is outside [0.5, 500] mm" in ob.msg.content and ob.obstacles.circles[0].radius == 0.015
    assert Range("n", 4, 10, integer=True).problem(4.5) == "n must be a whole number, got 4.5"
    assert Range("x", 0, 1).problem("abc") == "x must be a number, got 'abc'"
    assert Range("x", 0, 1).problem(float("nan")).startswith("x must be a finite number")


def test_library_messages_are_shown_in_mm_and_degrees():
    from rmp.app.wording import on_screen
    from rmp.arch.poses import fmt_pose

    msg = f"start {fmt_pose((-0.0442, 0.1235, np.radians(30)))} has ICN 0.0895 <= CICN 0.1000 (s = 0.4123 m)"
    assert on_screen(msg) == "start (-44.2, 123.5) mm, α 30.00° has ICN 0.0895 ≤ CICN 0.1000 (s = 412.3 mm)"
    assert on_screen("clearance -4.05 mm; 0.5 m of path") == "clearance -4.05 mm; 0.5 m of path"  # only its forms
