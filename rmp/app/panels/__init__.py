"""The six parts of the panel, one module each: `run` (Plan, Stop, status, progress and the Plan tab),
`task`, `compare`, `map`, `files` and `tolerances` (the tabs). A panel builds its widgets and shows values; what the
widgets do is wired in `rmp.app.controller`."""
