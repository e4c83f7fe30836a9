#!/usr/bin/env bash
# One-time setup on a fresh machine: system GL libraries for the headless camera, a venv with everything.
# Idempotent: a second run checks and returns in about a second.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1' || ! ldconfig -p 2>/dev/null | grep -q 'libGL.so.1'; then
  if [ "$(id -u)" = 0 ]; then
    echo "setup: installing libegl1 libgl1 (headless OpenGL for the camera renderer)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libegl1 libgl1 >/dev/null
  else
    echo "setup: libEGL/libGL missing and not root: the camera falls back to the CPU renderer" >&2
  fi
fi

[ -x .venv/bin/python ] || "$PY" -m venv .venv
stamp=.venv/.cfd-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing the project into .venv (a few minutes the first time)"
  .venv/bin/python -m pip install -q --upgrade pip
  # torch pinned first so nothing pulls a CUDA build
  .venv/bin/python -m pip install -q "torch==2.13.0"
  .venv/bin/python -m pip install -q -e ".[dev]"
  echo "$want" > "$stamp"
fi
