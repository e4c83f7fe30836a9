"""Run a command (``dvc repro``, ``dvc exp run``) with one Prefect server for all its flows.

    python -m flows.server -- dvc repro
    python -m flows.server -- dvc exp run -S profile=smoke

Without ``PREFECT_API_URL`` every ``python -m flows.<stage>`` starts and stops a temporary server of its own
(Prefect's ephemeral mode): about 8 s of CPU a stage here, more than many smoke stages' own work. This starts
one server on a free local port, runs the command with ``PREFECT_API_URL`` pointing at it (its UI shows the
run's flows while it lasts), and stops it when the command ends. With ``PREFECT_API_URL`` already set (your own
server, as for ``flows.serve``) the command runs against that one and nothing is started.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

START_TIMEOUT_S = 180.0


class ServerError(RuntimeError):
    pass


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def healthy(api_url: str) -> bool:
    try:
        with urllib.request.urlopen(f"{api_url}/health", timeout=2) as r:
            return r.status == 200
    except OSError:
        return False


@contextmanager
def prefect_server(timeout_s: float = START_TIMEOUT_S):
    """Yield the API URL of a Prefect server started for the block (stopped after it), or of the one
    ``PREFECT_API_URL`` already names."""
    if os.environ.get("PREFECT_API_URL"):
        yield os.environ["PREFECT_API_URL"]
        return
    port = free_port()
    api_url = f"http://127.0.0.1:{port}/api"
    log_fd, log_name = tempfile.mkstemp(prefix="cfd-prefect-server-", suffix=".log")
    env = {**os.environ, "PREFECT_SERVER_ANALYTICS_ENABLED": "false"}
    proc = subprocess.Popen([sys.executable, "-m", "prefect", "server", "start", "--host", "127.0.0.1", "--port", str(port)],
                            stdout=log_fd, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
                            start_new_session=True)  # its own group: stopped with every process it starts
    os.close(log_fd)
    ok = False
    try:
        t0 = time.monotonic()
        while not healthy(api_url):
            if proc.poll() is not None or time.monotonic() - t0 > timeout_s:
                tail = Path(log_name).read_text(errors="replace")[-1500:]
                why = f"exited with {proc.returncode}" if proc.returncode is not None else f"not up after {timeout_s:.0f} s"
                raise ServerError(f"the Prefect server {why} (log {log_name}):\n{tail}")
            time.sleep(0.25)
        print(f"prefect: server for this run at {api_url.removesuffix('/api')} ({time.monotonic() - t0:.1f} s to start; "
              f"log {log_name})", file=sys.stderr, flush=True)
        yield api_url
        ok = True
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        if ok:
            Path(log_name).unlink(missing_ok=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", nargs=argparse.REMAINDER, help="the command to run, after --")
    args = ap.parse_args(argv)
    cmd = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not cmd:
        ap.error("give the command to run after --, e.g. `python -m flows.server -- dvc repro`")
    try:
        with prefect_server() as api_url:
            return subprocess.run(cmd, env={**os.environ, "PREFECT_API_URL": api_url}).returncode
    except ServerError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"error: {e.filename}: command not found", file=sys.stderr)
        return 127
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
