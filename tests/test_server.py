"""flows.server: one Prefect server for a command's flows, stopped after it; a user's own server respected."""

from __future__ import annotations

import os
import subprocess
import sys

from flows.server import healthy

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHOW_URL = "import os, sys; print('URL', os.environ['PREFECT_API_URL']); sys.exit(3)"


def _server(*cmd, **env):
    base = {k: v for k, v in os.environ.items() if k != "PREFECT_API_URL"}
    return subprocess.run([sys.executable, "-m", "flows.server", "--", *cmd], cwd=REPO, env={**base, **env},
                          capture_output=True, text=True, timeout=300)


def test_command_runs_against_a_server_started_for_it_and_stopped_after():
    proc = _server(sys.executable, "-c", SHOW_URL)
    assert proc.returncode == 3, proc.stderr[-2000:]  # the command's own exit code
    url = next(line.split()[1] for line in proc.stdout.splitlines() if line.startswith("URL "))
    assert url.startswith("http://127.0.0.1:") and url.endswith("/api")
    assert f"server for this run at {url.removesuffix('/api')}" in proc.stderr
    assert not healthy(url)  # stopped with the command


def test_a_set_prefect_api_url_is_used_as_is():
    proc = _server(sys.executable, "-c", SHOW_URL, PREFECT_API_URL="http://127.0.0.1:9/api")
    assert proc.returncode == 3 and "URL http://127.0.0.1:9/api" in proc.stdout
    assert "server for this run" not in proc.stderr


def test_no_command_or_a_missing_one_is_one_line():
    assert _server().returncode == 2
    proc = _server("no-such-command-cfd", PREFECT_API_URL="http://127.0.0.1:9/api")
    assert proc.returncode == 127 and proc.stderr.strip() == "error: no-such-command-cfd: command not found"
