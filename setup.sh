#!/usr/bin/env bash
# Set up (or refresh) the project's virtual environment in .venv. Idempotent.
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
# torch first and exactly: 2.13.0 (CPU) lies on local disk; a bare `torch` would pull a CUDA build.
.venv/bin/pip install -q --disable-pip-version-check "torch==2.13.0"
.venv/bin/pip install -q --disable-pip-version-check -e ".[dev]"
