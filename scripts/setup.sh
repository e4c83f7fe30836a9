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
  # --no-compile: modules are byte-compiled when first imported, not all at install (torch + numpy:
  # 10.1 s vs 25.3 s wall, median of 3 pairs, farm-bench)
  .venv/bin/python -m pip install -q --no-compile --upgrade pip
  # torch pinned first so nothing pulls a CUDA build
  .venv/bin/python -m pip install -q --no-compile "torch==2.13.0"
  # a venv made before xgboost-cpu: drop xgboost and its CUDA NCCL wheel first (both xgboost
  # distributions write the same xgboost/ directory, so removing one after the other breaks it)
  .venv/bin/python -m pip uninstall -q -y xgboost nvidia-nccl-cu12 2>/dev/null || true
  .venv/bin/python -m pip install -q --no-compile -e ".[dev]"
  # pyproject's [tool.cfd] install-no-deps (dice-ml: it declares `xgboost`, the CUDA build)
  mapfile -t nodeps < <(.venv/bin/python -c 'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["tool"]["cfd"]["install-no-deps"]))')
  .venv/bin/python -m pip install -q --no-compile --no-deps "${nodeps[@]}"
  if .venv/bin/python -m pip list --format=freeze 2>/dev/null | grep -qi '^nvidia-'; then
    echo "setup: a CUDA (nvidia-*) wheel was installed; the project is CPU-only: see pyproject.toml" >&2
    exit 1
  fi
  echo "$want" > "$stamp"
fi
