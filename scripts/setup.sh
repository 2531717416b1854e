#!/usr/bin/env bash
# Set up rmp on a fresh machine: a virtual environment in .venv with the CPU build of torch.
#   scripts/setup.sh          the library, the CLI and the app
#   scripts/setup.sh --test   also pytest and Debian's chromium for the browser tests
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
# torch first and pinned: 2.13.0 is the CPU wheel; an unpinned torch would pull a CUDA build of several GB.
.venv/bin/python -m pip install -q --disable-pip-version-check torch==2.13.0
if [ "${1:-}" = "--test" ]; then
  .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[test]"
  if ! command -v chromium >/dev/null 2>&1; then
    echo "setup: installing Debian's chromium for the browser tests" >&2
    if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium >/dev/null
  fi
else
  .venv/bin/python -m pip install -q --disable-pip-version-check -e .
fi
echo "setup: compiling the numba kernels once (cached for later runs)" >&2
.venv/bin/python -m rmp.warmup
echo "setup: ready (.venv)" >&2
