"""The deployment path: a stage served to a real local Prefect server and run through its API (the UI's)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import REPO


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(predicate, timeout: float, what: str):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.5)
    raise TimeoutError(f"{what} did not happen within {timeout} s")


@pytest.fixture()
def prefect_server(tmp_path):
    import httpx

    port = _free_port()
    env = {**os.environ, "PREFECT_HOME": str(tmp_path / "prefect"), "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
           "PREFECT_API_URL": f"http://127.0.0.1:{port}/api"}
    env.pop("PREFECT_API_KEY", None)
    prefect = Path(sys.executable).with_name("prefect")
    server = subprocess.Popen([str(prefect), "server", "start", "--host", "127.0.0.1", "--port", str(port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)

    def healthy():
        try:
            return httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200
        except httpx.HTTPError:
            return False

    try:
        _wait(healthy, 60, "Prefect server health")
        yield env
    finally:
        os.killpg(server.pid, 15)
        server.wait(timeout=30)


def test_towns_stage_runs_as_a_deployment_from_the_server(prefect_server, tmp_path):
    from pipelines.world.maps import build_map
    from pipelines.world.recipes import TOWN_RECIPES

    data = tmp_path / "data"
    for name in ("Mini01", "Mini02", "Mini03"):
        build_map(TOWN_RECIPES[name], data / "inputs" / "maps" / f"{name}.net.xml")
    env = {**prefect_server, "CFD_DATA": str(data)}
    serve = subprocess.Popen([sys.executable, "-m", "flows.serve"], cwd=REPO, env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        os.environ.update({"PREFECT_API_URL": env["PREFECT_API_URL"]})
        from prefect.client.orchestration import get_client
        from prefect.settings import PREFECT_API_URL, temporary_settings

        with temporary_settings({PREFECT_API_URL: env["PREFECT_API_URL"]}), get_client(sync_client=True) as client:
            def deployment():
                try:
                    return client.read_deployment_by_name("towns/towns")
                except Exception:
                    return None

            dep = _wait(deployment, 90, "deployment towns/towns registered")
            run = client.create_flow_run_from_deployment(dep.id, parameters={"profile": "smoke"})
            final = _wait(lambda: (r := client.read_flow_run(run.id)).state.is_final() and r, 240, "flow run to finish")
            assert final.state.is_completed(), final.state.message
            assert final.parameters == {"profile": "smoke"}
        for name in ("Mini01", "Mini02", "Mini03"):
            assert (data / "towns" / name / "routes.json").exists()
    finally:
        os.environ.pop("PREFECT_API_URL", None)
        os.killpg(serve.pid, 15)
        serve.wait(timeout=30)
        shutil.rmtree(data, ignore_errors=True)
