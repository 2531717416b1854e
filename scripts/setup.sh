#!/usr/bin/env bash
# Set up rmp on a fresh machine: a virtual environment in .venv with the CPU build of torch.
#   scripts/setup.sh          the library, the CLI and the app (with Playwright for PNG pictures)
#   scripts/setup.sh --test   also the test, lint, type-check and docs tools, the OMPL and OpenTURNS baselines,
#                             Dask, and Debian's chromium for the browser tests
# Every step says what it does; pip prints each package as it is fetched and installed.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
step() { echo "setup: $*" >&2; }
if [ ! -x .venv/bin/python ]; then
  step "making the virtual environment .venv"
  "$PY" -m venv .venv
fi
PIP=(.venv/bin/python -m pip install --disable-pip-version-check --progress-bar off)
# torch first and pinned: 2.13.0 is the CPU wheel; an unpinned torch would pull a CUDA build of several GB.
step "installing torch 2.13.0 (CPU build)"
"${PIP[@]}" torch==2.13.0
if [ "${1:-}" = "--test" ]; then
  step "installing rmp with its test, docs, cluster and baseline extras (about 3 minutes on a fresh machine)"
  "${PIP[@]}" -e ".[browser,test,docs,cluster,baselines]"
  if ! command -v chromium >/dev/null 2>&1; then
    step "installing Debian's chromium for the browser tests"
    if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium >/dev/null
  fi
else
  step "installing rmp (about 2 minutes on a fresh machine)"
  "${PIP[@]}" -e ".[browser]"
fi
step "compiling the numba kernels once (cached for later runs; 1-2 min the first time)"
.venv/bin/python -m rmp.cli.warmup
step "ready (.venv)"
