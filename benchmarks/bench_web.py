"""Latency of the designer in the browser (``smithpred serve``), measured in Debian's Chromium:
a parameter change → every live plot redrawn (goal: p95 ≤ 150 ms), and → the exact margins
table updated; against what a user does without it (edit the file, rerun the CLI)."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import tomllib
import urllib.request
from pathlib import Path

import numpy as np

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
CHANGES = 40


def _server() -> tuple[subprocess.Popen, str]:
    """``smithpred serve --no-browser`` at the example arm, in its own process as a user runs
    it (not beside Playwright's client in this one), on a free port."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    exe = shutil.which("smithpred") or str(Path(sys.executable).with_name("smithpred"))
    proc = subprocess.Popen([exe, "serve", "--no-browser", "--port", str(port)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            with urllib.request.urlopen(url + "/api/health", timeout=1):
                return proc, url
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                raise RuntimeError("smithpred serve did not start") from None
            time.sleep(0.1)


def _browser_latency(url: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(url)
        page.wait_for_function("window.smithpred.marginsUpdates > 0", timeout=120_000)
        for i in range(CHANGES + 3):  # the first three warm the browser and the server
            renders = page.evaluate("window.smithpred.renders.length")
            updates = page.evaluate("window.smithpred.marginsUpdates")
            page.fill('input[data-path="controller.K_hat"]', f"{20.0 + 0.25 * (i % 9):g}")
            page.wait_for_function(f"window.smithpred.renders.length > {renders} && "
                                   f"window.smithpred.marginsUpdates > {updates}",
                                   timeout=120_000)
        renders = np.array(page.evaluate("window.smithpred.renders"))[-CHANGES:]
        margins = np.array(page.evaluate("window.smithpred.margins"))[-CHANGES:]
        phases = page.evaluate("window.smithpred.phases")[-CHANGES:]
        browser.close()
    fetch = np.array([p["fetch"] for p in phases])
    draw = np.array([p["draw"] for p in phases])
    return renders, margins, fetch, draw


def _api_round_trip(url: str, document: dict, n: int = 20) -> np.ndarray:
    body = json.dumps({"arm": document}).encode()
    times = []
    for _ in range(n + 2):  # the first two compile the simulation kernel and warm the server
        req = urllib.request.Request(url + "/api/live", data=body,
                                     headers={"Content-Type": "application/json"})
        t0 = time.perf_counter()
        with urllib.request.urlopen(req) as r:
            r.read()
        times.append(time.perf_counter() - t0)
    return np.array(times[2:]) * 1e3


def _cli_round_trip(document: dict) -> float:
    """Edit-and-rerun without the designer: ``smithpred simulate`` + ``analyze`` of the file."""
    from smithpred.config import arm_toml

    doc = json.loads(json.dumps(document))
    doc["analysis"].pop("vm_map", None)
    doc["analysis"].pop("robustness", None)
    exe = shutil.which("smithpred") or str(Path(sys.executable).with_name("smithpred"))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "arm.toml"
        path.write_text(arm_toml(doc), encoding="utf-8")
        best = np.inf
        for _ in range(2):
            t0 = time.perf_counter()
            for cmd in (["simulate", str(path), "--out", tmp], ["analyze", str(path), "--out",
                                                                 tmp]):
                subprocess.run([exe, *cmd], check=True, capture_output=True)
            best = min(best, time.perf_counter() - t0)
    return best


def _margins_time(document: dict) -> float:
    """Best of 3 of ``margins(P·Cv)`` (ms): a yardstick of how busy the machine was, to set
    against bench_analysis's figure for the same call."""
    import smithpred as sp
    from smithpred.config import build, parse_document

    setup = build(parse_document(document))
    G = sp.loop_gain(setup.true_plant, setup.controller)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        sp.margins(G)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def main() -> str:
    import importlib.util

    missing = [name for name in ("fastapi", "uvicorn", "plotly", "playwright")
               if importlib.util.find_spec(name) is None]
    if missing or not Path(CHROMIUM).exists():
        text = ("## Designer in the browser (smithpred serve)\n\nNot measured: needs "
                + ", ".join(missing + ([] if Path(CHROMIUM).exists() else [CHROMIUM]))
                + " (`pip install -e '.[webtest]'`, `apt-get install chromium`).")
        print(text)
        return text
    from smithpred.config import EXAMPLE_TOML

    document = tomllib.loads(EXAMPLE_TOML)
    proc, url = _server()
    load = os.getloadavg()[0]
    try:
        api = _api_round_trip(url, document)
        renders, margins, fetch, draw = _browser_latency(url)
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    cli = _cli_round_trip(document)
    load = max(load, os.getloadavg()[0])
    t_margins = _margins_time(document)

    def stats(x: np.ndarray) -> str:
        return f"{np.median(x):.0f} | {np.percentile(x, 95):.0f} | {x.max():.0f}"

    p95 = np.percentile(renders, 95)
    text = "\n".join([
        "## Designer in the browser (smithpred serve)",
        "",
        f"Example arm (design 2.3.3, 600 frequencies, 20 s at dt = 0.01), {CHANGES} changes of "
        "K̂ typed into the page in headless Chromium; times from the input event (ms). "
        f"Load average during the run: {load:.1f} on {os.cpu_count()} cores (other jobs "
        "included).",
        "",
        "| what | median | p95 | max |",
        "|---|---|---|---|",
        f"| change → all four live plots redrawn (goal p95 ≤ 150 ms) | {stats(renders)} |",
        f"| of which: `/api/live` answered (fetch) | {stats(fetch)} |",
        f"| of which: Plotly.react of the four plots (one figure) | {stats(draw)} |",
        f"| change → exact margins table updated (asked for once the plots are drawn) | "
        f"{stats(margins)} |",
        f"| `/api/live` round trip alone (Python client) | {stats(api)} |",
        "",
        "The next change is typed as soon as the margins are in; the page writes the address "
        "bar 0.6 s after typing pauses, so not within these runs. The server is `smithpred "
        "serve --no-browser` in its own process, as a user runs it.",
        "",
        f"Goal {'met' if p95 <= 150 else 'NOT met'} (p95 {p95:.0f} ms). Without the designer "
        f"(edit the file, rerun `smithpred simulate` and `smithpred analyze` without the "
        f"sweeps): {cli:.1f} s per change. Yardstick: `margins(P·Cv)` took {t_margins:.0f} ms "
        "in this run (see the robustness table for the same call on a quieter machine).",
    ])
    print(text)
    return text


if __name__ == "__main__":
    main()
