"""Plan, Stop and the status line stay in view while the panel scrolls.

viser lays the panel out as one scrolling column: scrolled down to a long result table, the controls on top of it
(Plan, Stop, the status line, the red failure line and the progress bar) go out of view. A short script, sent to
every browser that connects (`rmp.app.hover.run_script`), makes their rows sticky at the top of the panel's scroll
area, one under the other, on the panel's own background, and turns the clipping (`overflow: hidden`) of the
column's wrappers into `overflow: clip`, which clips alike but lets a sticky row stick (with `min-width: 0`, which
`hidden` implied for them as grid items: else a wide plot or table would widen the panel's column). It runs again every
`REPIN_MS`, as the panel can be drawn anew (a narrow window). Without it the panel scrolls as viser's does.
"""

from __future__ import annotations

from rmp.app.hover import run_script

REPIN_MS = 500  # [ms] between two passes of the script

SCRIPT_TEMPLATE = """
(() => {
  if (window.__rmpPinned) return;
  window.__rmpPinned = true;
  const button = (name) => [...document.querySelectorAll("button")].find(
    (b) => b.getAttribute("role") !== "tab" && b.textContent.trim() === name);
  const pin = () => {
    const plan = button("Plan"), stop = button("Stop");
    if (!plan || !stop) return;
    let column = plan.parentElement;
    while (column && !column.contains(stop)) column = column.parentElement;
    if (!column) return;
    let row = plan;
    while (row.parentElement !== column) row = row.parentElement;
    const rows = [];
    for (let r = row; r; r = r.nextElementSibling) {
      rows.push(r);
      if (r.querySelector(".mantine-Progress-root")) break;
    }
    let paper = column;
    while (paper && getComputedStyle(paper).backgroundColor === "rgba(0, 0, 0, 0)") paper = paper.parentElement;
    const background = paper ? getComputedStyle(paper).backgroundColor : "white";
    const gap = parseFloat(getComputedStyle(column).rowGap) || 0;
    let top = 0;
    for (const r of rows) {
      Object.assign(r.style, { position: "sticky", top: top + "px", zIndex: "5", background: background });
      top += r.offsetHeight + gap;
    }
    for (let a = column; a && !a.classList.contains("mantine-ScrollArea-viewport"); a = a.parentElement) {
      const cs = getComputedStyle(a);
      if (cs.overflowX === "hidden" || cs.overflowY === "hidden") {
        a.style.overflow = "clip";
        a.style.minWidth = "0";  // a scroll container's automatic minimum width (as a grid item) is 0; clip's is not
      }
    }
  };
  pin();
  setInterval(pin, %(ms)d);
})();
"""


class PinnedControls:
    """Sends the script to every browser that connects (and to those already connected)."""

    def __init__(self, server) -> None:
        self.script = SCRIPT_TEMPLATE % {"ms": REPIN_MS}
        server.on_client_connect(lambda client: run_script(client, self.script))
