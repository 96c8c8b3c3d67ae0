"""Fixtures of the designer's tests: the app, a live server on a free loopback port, and
Debian's Chromium driven by Playwright (Playwright's own browser download is not used)."""

import copy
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
def start_document(example_document):
    """The arm the test server starts at: the example with a 2 x 2 VM map and one family, so
    that ``smithpred analyze`` of a downloaded session takes seconds."""
    doc = copy.deepcopy(example_document)
    doc["analysis"]["vm_map"] = {"K": {"min": 5.0, "max": 40.0, "points": 2},
                                 "Td": {"min": 0.1, "max": 0.4, "points": 2}}
    doc["analysis"]["robustness"]["families"] = ["one_at_a_time"]
    return doc


@pytest.fixture(scope="session")
def app(start_document):
    from smithpred.web.app import create_app

    return create_app(start_document)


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


def open_designer(browser, url, margins=True):
    """A page at ``url`` once its plots (and ``margins``) are drawn; its console errors and
    uncaught exceptions are collected in ``page.errors``."""
    context = browser.new_context(accept_downloads=True, viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    pg.errors = []
    pg.on("console", lambda msg: pg.errors.append(msg.text) if msg.type == "error" else None)
    pg.on("pageerror", lambda exc: pg.errors.append(str(exc)))
    pg.goto(url)
    pg.wait_for_function("window.smithpred && window.smithpred.renders.length > 0",
                         timeout=60_000)
    if margins:
        pg.wait_for_selector("#margins[data-state=fresh]", timeout=60_000)
    return pg


@pytest.fixture(scope="module")
def designer(browser, server):
    """One designer page shared by a module's tests (loading it is most of their time)."""
    pg = open_designer(browser, server + "/")
    yield pg
    pg.context.close()


@pytest.fixture
def page(designer):
    """The shared designer page, its error list emptied for this test."""
    designer.errors.clear()
    return designer
