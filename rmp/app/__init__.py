"""The rmp app: plan reliable paths for a parallel manipulator in the browser (viser), or headless.

`app.py` at the repository's top parses the arguments and starts one of the two runs below. The session
(task, planner thread, exports) is `rmp.session.planner_session.PlannerSession`, kept plans `rmp.session.compare`, task
files `rmp.io.taskfile`, the tables `rmp.report.tables`, the drawable geometry `rmp.report.scene`, the browser driver
`rmp.report.browser`: the library knows nothing of this package.

Layout, one concept per module:

    scene_view.py   SceneView: the 3D scene (grid, map, mechanism, plans, handles), its heights and colours
    panels/         one module per part of the panel: run.py (Plan, Stop, status, progress; the Plan tab),
                    task.py, compare.py, map.py, files.py (the tabs). A sub-package, not five flat
                    `*_panel.py` files: they are one family (a panel builds widgets and shows values), as
                    mink's `tasks/` and `limits/`, and the package's top then lists what is not a panel.
    controller.py   App: the scene and the panels wired to one PlannerSession (what a click or drag does)
    mapview.py      the map on screen: texture cache, threshold contour, the legend above the tabs
    riskplot.py     the Plan tab's risk plot (ICN, P̄_F against arc length [mm]) and the animation speeds
    pictures.py     Download picture and --screenshot: the SVG figure and the cropped PNG at 2x or 3x
    spatial_picture.py  a spatial robot's PNG: the 3-D scene from a three-quarter camera, legend and caption
    upload.py       the upload door: a task or plan file read for this session's robot, failures in one line
    launch.py       what both runs start with: the session for a robot, a viser server quiet about
                    connections that are not browsers
    headless.py     `app.py --headless`: plan one task, write JSON, screenshot and HTML
    serve.py        the interactive app: check the address, serve until Ctrl+C

Panel: Plan / Stop, status and progress always on top; below them the tabs Plan (convergence plot and
result), Task, Compare, Map and Files.

Each endpoint has its own platform orientation (Task: start alpha, goal alpha; any value in the map's range):
the path turns the platform linearly in (x, y, alpha) between waypoints, and shows the platform's outline at
every waypoint. The map shown is the one at the alpha of the endpoint edited last, or of the point scrubbed
along the plan (Plan tab): the stored map at one of its alphas, the estimator's values in between
(`rmp.maps.layer`).
"""
