site_name: rmp — reliable motion planning for parallel manipulators
site_description: Monte Carlo failure maps, P_F estimators, reliable planners and whole-path checks for parallel manipulators (3RRR, 3RPR)
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - The app: guide/app.md
      - The command line: guide/cli.md
      - Python: guide/python.md
      - Robot files: guide/robot-files.md
      - Obstacle files: guide/obstacle-files.md
      - The planar 3RPR: guide/3rpr.md
      - Planners and motions: guide/planning.md
      - Timed trajectories: guide/timing.md
      - Reliability methods: guide/reliability.md
  - Design: design.md
  - Reproducing the paper:
      - Tables 1–4 and the whole path: reproduction.md
      - The full report: reproduce/report.md
  - Benchmarks: benchmarks.md
  - Dependencies: dependencies.md
  - API reference:
      - The rmp package: api/index.md
      - Robot and assets: api/robot.md
      - Monte Carlo and rare events: api/reliability.md
      - Maps and the Reliable CICN: api/maps.md
      - Planning: api/planning.md
      - Whole-path check: api/paths.md
      - Tolerance allocation: api/tolerances.md
      - Obstacles: api/obstacles.md
      - Figures: api/plots.md
      - Kinematics: api/kinematics.md
      - Errors: api/errors.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  # MathJax is loaded by the reader's browser; `mkdocs build` fetches nothing
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
