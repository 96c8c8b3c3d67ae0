"""Fixtures of the designer's tests: the app, a live server on a free loopback port, and
Debian's Chromium driven by Playwright (Playwright's own browser download is not used)."""

import socket
import threading
import time
import tomllib
from pathlib import Path

import pytest

pytest.importorskip("fastapi")

from smithpred.config import EXAMPLE_TOML  # noqa: E402

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="session")
def example_document():
    return tomllib.loads(EXAMPLE_TOML)


@pytest.fixture(scope="session")
def app(example_document):
    from smithpred.web.app import create_app

    return create_app(example_document)


@pytest.fixture(scope="session")
def server(app):
    """The app served by uvicorn in a thread on a free port; its base URL."""
    import uvicorn

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not srv.started:
        assert time.monotonic() < deadline, "server did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    srv.should_exit = True
    thread.join(timeout=10)


@pytest.fixture(scope="session")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    if not CHROMIUM.exists():
        pytest.skip("needs Debian's chromium at /usr/bin/chromium (.ci/run installs it)")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    """A fresh page at the designer, with its console errors collected in ``page.errors``."""
    context = browser.new_context(accept_downloads=True, viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    pg.errors = []
    pg.on("console", lambda msg: pg.errors.append(msg.text) if msg.type == "error" else None)
    pg.on("pageerror", lambda exc: pg.errors.append(str(exc)))
    pg.goto(server + "/")
    pg.wait_for_function("window.smithpred && window.smithpred.renders.length > 0",
                         timeout=60_000)
    pg.wait_for_selector("#margins[data-state=fresh]", timeout=60_000)
    yield pg
    context.close()
