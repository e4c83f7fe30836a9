"""Screenshot the MLflow UI's runs table of the experiment report, parent run expanded, in headless Chromium.

Starts ``mlflow ui`` on the local store, opens the ``cf-driver`` experiment, expands the parent
run of the report (the policies nested under it, the seeds under each arm) and saves a PNG.
Needs Debian's Chromium and the Playwright driver (not project dependencies):

    apt-get install -y chromium && python -m venv .venv-pw && .venv-pw/bin/pip install playwright mlflow-skinny
    .venv-pw/bin/python scripts/mlflow_screenshot.py --store mlflow.db --out docs/mlflow_experiment_runs.png
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def wait_http(url: str, timeout_s: float = 300.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        try:
            urllib.request.urlopen(url, timeout=2)
            return
        except OSError:
            time.sleep(1.0)
    raise TimeoutError(f"{url} did not answer in {timeout_s:.0f} s")


def experiment_id(uri: str, name: str) -> str:
    import json
    import urllib.parse

    query = urllib.parse.urlencode({"experiment_name": name})
    with urllib.request.urlopen(f"{uri}/api/2.0/mlflow/experiments/get-by-name?{query}", timeout=10) as r:
        return json.loads(r.read())["experiment"]["experiment_id"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default=str(REPO / "mlflow.db"), help="the sqlite MLflow store")
    ap.add_argument("--mlflow", default=str(REPO / ".venv" / "bin" / "mlflow"), help="the mlflow command that serves it")
    ap.add_argument("--experiment", default="cf-driver")
    ap.add_argument("--port", type=int, default=5077)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    ap.add_argument("--metrics", nargs="*", default=["DS", "RC", "IS"], help="metric columns to show")
    ap.add_argument("--out", default=str(REPO / "docs" / "mlflow_experiment_runs.png"))
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    uri = f"http://127.0.0.1:{args.port}"
    server = subprocess.Popen([args.mlflow, "ui", "--backend-store-uri", f"sqlite:///{Path(args.store).resolve()}",
                               "--host", "127.0.0.1", "--port", str(args.port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_http(uri)
        exp = experiment_id(uri, args.experiment)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=args.chromium, args=CHROMIUM_FLAGS)
            page = browser.new_page(viewport={"width": 1700, "height": 1000})
            page.goto(f"{uri}/#/experiments/{exp}/runs", wait_until="networkidle", timeout=300_000)
            page.wait_for_selector("text=experiment/", timeout=300_000)
            close = page.locator("[aria-label='Close']")
            if close.count():
                close.first.click()  # the assistant side panel
            # the run-name cell's expander of a parent run shows a plus icon while collapsed
            collapsed = page.locator("button[data-component-id*='runnamecellrenderer']:has(path[d^='M7.25 7.25V4.5'])")
            for _ in range(6):  # the parent, then each arm under it
                if not collapsed.count():
                    break
                collapsed.first.click()
                page.wait_for_timeout(1500)
            if args.metrics:  # the metric columns, picked in the Columns menu
                page.locator("[data-testid='column-selection-dropdown']").first.click()
                page.wait_for_timeout(1500)
                for metric in args.metrics:
                    item = page.get_by_role("menuitemcheckbox", name=metric, exact=True)
                    if not item.count():
                        item = page.get_by_text(metric, exact=True)
                    if item.count():
                        item.first.click()
                        page.wait_for_timeout(500)
                page.keyboard.press("Escape")
                page.wait_for_timeout(1500)
            Path(args.out).parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=args.out, full_page=True)
            browser.close()
    finally:
        server.terminate()
        server.wait(timeout=30)
    print(args.out)


if __name__ == "__main__":
    sys.exit(main())
