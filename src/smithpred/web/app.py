"""The designer's web application: the page, its assets and the JSON API under ``/api``.

Every answer about an arm comes from the code path of the CLI: the posted arm document is
written as TOML and validated exactly as a file (:func:`smithpred.config.parse_document`), built
(:func:`smithpred.config.build`) and reported by the CLI's own builders, so ``/api/design``,
``/api/simulate`` and ``/api/analyze`` return what ``smithpred design|simulate|analyze --json``
print for the downloaded ``arm.toml``. A bad document is HTTP 422 with the CLI's path-named
messages; a request body over :data:`MAX_BODY_BYTES` is 413. The computations are bounded by
the arm file's own limits (grid sizes, horizons) and run at most :data:`WORKERS` at a time.

The server reads no file but its fixed assets (the page, and ``plotly.min.js`` from the
``plotly`` package) and the arm file it was started with (read once, by the caller); it runs no
shell and evaluates no input. It writes nothing but the C export of ``/api/export`` and
``/api/export.zip`` (the CLI's ``smithpred export`` code path), into a temporary directory that
is deleted before the answer is sent (the zip is built in memory).
"""

from __future__ import annotations

import importlib.util
import io
import json
import queue
import tempfile
import threading
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import anyio
import orjson
from fastapi import FastAPI, Request
from fastapi.middleware.trustedhost import TrustedHostMiddleware
from fastapi.responses import (
    FileResponse,
    JSONResponse,
    PlainTextResponse,
    Response,
    StreamingResponse,
)

from ..config import ArmSetup, ConfigError, Issue, arm_toml, build, parse_document
from ..config.analysis_report import analyse, analysis_report
from ..config.design_report import design_report
from ..config.export_report import PRECISIONS, verified_export, write_export
from ..config.identify_report import (
    FREQUENCY_COLUMNS,
    TIME_COLUMNS,
    csv_columns,
    identify_columns,
    identify_report,
    relative_uncertainty,
)
from ..config.jsonout import finite_json
from ..config.simulation_report import (
    closed_loop,
    loop_is_stable,
    simulate_runs,
    simulation_report,
)
from ..config.tune_report import tune_arm, tune_report
from ..errors import InvalidParameterError, SmithPredError
from .live import live_report

__all__ = ["MAX_BODY_BYTES", "MAX_UPLOAD_BYTES", "SOURCE", "TUNE_BUDGET", "WORKERS",
           "create_app"]

#: Largest request body accepted (bytes).
MAX_BODY_BYTES = 256 * 1024
#: Largest body of ``/api/identify`` (a measurement CSV), bytes.
MAX_UPLOAD_BYTES = 4 * 1024 * 1024
#: Computations run at once (the others wait their turn).
WORKERS = 2
#: The name an API document goes by in answers: the file name its download gets.
SOURCE = "arm.toml"
#: The largest ``[tune]`` budget the designer runs (seconds, not the minutes of a full
#: ``smithpred tune``): maxiter, popsize, and no family larger than one at a time.
TUNE_BUDGET = {"maxiter": 4, "popsize": 6}

_STATIC = Path(__file__).with_name("static")
_ASSETS = {"app.js": "text/javascript", "ondemand.js": "text/javascript",
           "style.css": "text/css"}


class _BadRequest(Exception):
    def __init__(self, status: int, issues: list[Issue]) -> None:
        super().__init__(status)
        self.status = status
        self.issues = issues


def _plotly_js() -> Path:
    spec = importlib.util.find_spec("plotly")
    if spec is None or spec.origin is None:
        raise ModuleNotFoundError("plotly (install smithpred[web])")
    return Path(spec.origin).with_name("package_data") / "plotly.min.js"


def _issues_json(issues: list[Issue] | tuple[Issue, ...]) -> list[dict[str, Any]]:
    return [{"path": i.path, "message": i.message, "value": i.value, "text": str(i)}
            for i in issues]


def _error(status: int, issues: list[Issue] | tuple[Issue, ...],
           invalid: str = "invalid arm document") -> JSONResponse:
    return JSONResponse({"error": invalid if status == 422 else "bad request",
                         "issues": _issues_json(issues)}, status_code=status)


async def _payload(request: Request, limit: int = MAX_BODY_BYTES) -> Any:
    """The JSON body of a request (at most ``limit`` bytes, parsed without eval)."""
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind != "application/json":  # also makes a browser ask before a cross-site request
        raise _BadRequest(415, [Issue("", "the body must be application/json")])
    declared = request.headers.get("content-length")
    if declared is not None and (not declared.isdigit() or int(declared) > limit):
        raise _BadRequest(413, [Issue("", f"request body over {limit} bytes")])
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > limit:
            raise _BadRequest(413, [Issue("", f"request body over {limit} bytes")])
    try:
        return json.loads(body)
    except (ValueError, RecursionError):
        raise _BadRequest(422, [Issue("", "the body is not valid JSON")]) from None


async def _document(request: Request, options: tuple[str, ...] = ()) -> Any:
    """The ``arm`` of a ``{"arm": {...}}`` body; with ``options``, the pair (arm, the body's
    other keys, each one of ``options``)."""
    payload = await _payload(request)
    if not isinstance(payload, dict) or "arm" not in payload or not set(payload) <= {
            "arm", *options}:
        shape = ", ".join(['"arm": <arm document>', *(f'"{k}": ...' for k in options)])
        raise _BadRequest(422, [Issue("", f"the body must be {{{shape}}}")])
    if not options:
        return payload["arm"]
    return payload["arm"], {k: v for k, v in payload.items() if k != "arm"}


def _setup(document: Any) -> ArmSetup:
    return build(parse_document(document, SOURCE))


def _computed(section: str, compute: Callable[[], Any]) -> Any:
    """Run ``compute``; a library refusal (e.g. a work limit) becomes an issue of ``section``
    (of the parameter itself when the refusal names ``section``)."""
    try:
        return compute()
    except ConfigError:
        raise
    except InvalidParameterError as exc:
        if exc.name == section:
            raise ConfigError(SOURCE, [Issue(section, exc.allowed, exc.value)]) from None
        raise ConfigError(SOURCE, [Issue(section, str(exc))]) from None
    except SmithPredError as exc:
        raise ConfigError(SOURCE, [Issue(section, str(exc))]) from None


def _margins_only(document: Any) -> Any:
    """The document without the VM map and the robustness families (the margins alone)."""
    if not isinstance(document, dict) or not isinstance(document.get("analysis"), dict):
        return document
    analysis = {k: v for k, v in document["analysis"].items() if k not in ("vm_map", "robustness")}
    return {**document, "analysis": analysis}


def _design(document: Any) -> Any:
    setup = _setup(document)
    return _computed("controller", lambda: design_report(setup))


def _simulate(document: Any) -> Any:
    setup = _setup(document)
    if not setup.config.simulation.runs:
        raise ConfigError(SOURCE, [Issue("simulation.runs", "the document has no runs")])
    loop = _computed("simulation", lambda: closed_loop(setup))
    stable = _computed("simulation", lambda: loop_is_stable(setup, loop))
    return simulation_report(setup, _computed("simulation", lambda: simulate_runs(setup, loop)),
                             stable)


def _analyze(document: Any, progress: Any = None) -> Any:
    return _analysis_of(_setup(document), progress)


def _analysis_of(setup: ArmSetup, progress: Any = None) -> Any:
    """``smithpred analyze --json`` of a built arm."""
    return analysis_report(_computed("analysis", lambda: analyse(setup, progress)))


def _live(document: Any) -> Any:
    setup = _setup(document)
    return _computed("simulation", lambda: live_report(setup))


def _arm_file(document: Any) -> str:
    """The arm file of a valid document (its TOML text)."""
    parse_document(document, SOURCE)
    return arm_toml(document, SOURCE)


def _tune_setup(document: Any) -> ArmSetup:
    """The arm of a tuning request, refused unless its ``[tune]`` is within
    :data:`TUNE_BUDGET`."""
    setup = _setup(document)
    spec = setup.config.tune
    if spec is None:
        raise ConfigError(SOURCE, [Issue("tune", "missing: the [tune] table to run")])
    more = "in the designer (a quick tune; run `smithpred tune` for more)"
    issues = [Issue(f"tune.{key}", f"must be <= {most} {more}", getattr(spec, key))
              for key, most in TUNE_BUDGET.items() if getattr(spec, key) > most]
    if spec.family not in (None, "one_at_a_time"):
        issues.append(Issue("tune.family", f"must be one_at_a_time or absent {more}",
                            spec.family))
    if issues:
        raise ConfigError(SOURCE, issues)
    return setup


def _tune(setup: ArmSetup, progress: Any = None) -> Any:
    """``smithpred tune --json`` of an arm checked by :func:`_tune_setup`."""
    return tune_report(setup, tune_arm(setup, None if progress is None else progress("tuning")))


_IDENTIFY_KEYS = ("csv", "name", "frequency_response", "n_modes", "periods", "level")


def _identify(payload: Any) -> Any:
    """``smithpred identify --json`` of an uploaded CSV (nothing written: ``files`` empty).

    ``payload``: ``{"csv": text, "name": file name, "frequency_response": bool, "n_modes": int,
    "periods": int or null, "level": float}`` (all but ``csv`` optional, defaults as the CLI's).
    """
    if not isinstance(payload, dict) or not isinstance(payload.get("csv"), str) or not set(
            payload) <= set(_IDENTIFY_KEYS):
        raise ConfigError(SOURCE, [Issue("", "the body must be {\"csv\": <CSV text>, "
                                     + ", ".join(f'"{k}": ...' for k in _IDENTIFY_KEYS[1:])
                                     + "}")])
    name = payload.get("name", "data.csv")
    frequency = payload.get("frequency_response", False)
    n_modes = payload.get("n_modes", 1)
    periods = payload.get("periods")
    level = payload.get("level", 0.95)
    issues = []
    if not (isinstance(name, str) and 0 < len(name) <= 255 and name.isprintable()):
        issues.append(Issue("name", "must be a file name (printable, at most 255 characters)",
                            name))
    if not isinstance(frequency, bool):
        issues.append(Issue("frequency_response", "must be true or false", frequency))
    for key, value in (("n_modes", n_modes), ("periods", periods)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)):
            issues.append(Issue(key, "must be an integer", value))
    if not isinstance(level, float | int) or isinstance(level, bool):
        issues.append(Issue("level", "must be a number in (0, 1)", level))
    if issues:
        raise ConfigError(SOURCE, issues)
    columns = FREQUENCY_COLUMNS if frequency else TIME_COLUMNS
    cols = _computed("data", lambda: csv_columns(payload["csv"], name, *columns))
    fit = _computed("data", lambda: identify_columns(cols, frequency, n_modes, periods))
    rel, capped = _computed("level", lambda: relative_uncertainty(fit, float(level)))
    return identify_report(fit, rel, capped, float(level), {})


def _export_options(options: dict[str, Any]) -> tuple[float, str]:
    """The sample time ``Ts`` (required) and ``precision`` of an export request."""
    from .._checks import positive

    if "Ts" not in options:
        raise ConfigError(SOURCE, [Issue("Ts", "required: the sample time (s)")])
    Ts = _computed("Ts", lambda: positive("Ts", options["Ts"]))
    precision = options.get("precision", "double")
    if precision not in PRECISIONS:
        raise ConfigError(SOURCE, [Issue("precision", f"must be one of {list(PRECISIONS)}",
                                         precision)])
    return Ts, precision


def _export(request: tuple[Any, dict[str, Any]], zipped: bool = False) -> Any:
    """``smithpred export --json`` of the document (or, ``zipped``, the zip of the files it
    writes), computed in a temporary directory deleted before returning."""
    document, options = request
    Ts, precision = _export_options(options)
    setup = _setup(document)
    run = _computed("Ts", lambda: verified_export(setup, Ts))
    with tempfile.TemporaryDirectory(prefix="smithpred-export-") as tmp:
        summary = _computed("Ts", lambda: write_export(setup, run, Path(tmp), precision))
        if not zipped:
            return summary
        data = io.BytesIO()
        with zipfile.ZipFile(data, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(Path(tmp).iterdir()):
                archive.write(path, path.name)
        return data.getvalue()


def create_app(document: Any, allowed_hosts: list[str] | None = None) -> FastAPI:
    """The application, starting the page at the arm document ``document``.

    Parameters
    ----------
    document : dict
        The arm document the page opens with (e.g. ``tomllib.loads`` of the arm file the
        server was started with); validated here.
    allowed_hosts : list of str, optional
        The only ``Host`` headers answered (e.g. the loopback names, against DNS rebinding);
        default: any.

    Raises
    ------
    ConfigError
        If ``document`` is not a valid arm.

    Examples
    --------
    >>> import tomllib
    >>> from fastapi.testclient import TestClient
    >>> from smithpred.config import EXAMPLE_TOML
    >>> client = TestClient(create_app(tomllib.loads(EXAMPLE_TOML)))
    >>> client.get("/api/health").json()["status"]
    'ok'
    """
    from .. import __version__

    parse_document(document, SOURCE)
    app = FastAPI(title="smithpred designer", docs_url=None, redoc_url=None, openapi_url=None)
    if allowed_hosts is not None:
        app.add_middleware(TrustedHostMiddleware, allowed_hosts=allowed_hosts)
    slots = threading.BoundedSemaphore(WORKERS)

    def bounded(compute: Callable[[Any], Any], document: Any) -> Any:
        with slots:
            return compute(document)
    plotly_js = _plotly_js()

    async def answer(request: Request, compute: Callable[[Any], Any],
                     options: tuple[str, ...] = (),
                     respond: Callable[[Any], Response] | None = None, *,
                     read: Callable[[Request], Any] | None = None,
                     invalid: str = "invalid arm document") -> Response:
        """Read the body (``{"arm": ...}`` with ``options``, or ``read(request)``), compute in
        a worker thread (at most WORKERS at once), answer JSON (or ``respond(result)``); a bad
        body or document is the 4xx answer of its issues."""
        try:
            body = await (read(request) if read else _document(request, options))
            result = await anyio.to_thread.run_sync(bounded, compute, body)
        except _BadRequest as exc:
            return _error(exc.status, exc.issues, invalid)
        except ConfigError as exc:
            return _error(422, exc.issues, invalid)
        return JSONResponse(finite_json(result)) if respond is None else respond(result)

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(_STATIC / "index.html", media_type="text/html")

    @app.get("/static/{name}", include_in_schema=False)
    def asset(name: str) -> Response:
        if name == "plotly.min.js":
            return FileResponse(plotly_js, media_type="text/javascript")
        if name not in _ASSETS:  # a fixed list: no path from a request reaches the disk
            return PlainTextResponse("not found", status_code=404)
        return FileResponse(_STATIC / name, media_type=_ASSETS[name])

    @app.get("/api/health")
    def health() -> dict[str, Any]:
        return {"status": "ok", "version": __version__}

    @app.get("/api/arm")
    def start_document() -> dict[str, Any]:
        return {"arm": document}

    @app.post("/api/design")
    async def design(request: Request) -> Response:
        return await answer(request, _design)

    @app.post("/api/simulate")
    async def simulate(request: Request) -> Response:
        return await answer(request, _simulate)

    @app.post("/api/analyze")
    async def analyze(request: Request) -> Response:
        return await answer(request, _analyze)

    @app.post("/api/margins")
    async def margins(request: Request) -> Response:
        return await answer(request, lambda doc: _analyze(_margins_only(doc)))

    @app.post("/api/live")
    async def live(request: Request) -> Response:
        # live_report's numbers are finite or None already: no finite_json pass (~2 ms), and
        # orjson writes its ~8000 numbers in 0.2 ms instead of json's 3.6 (same JSON text
        # up to float formatting: both print the shortest repr that round-trips)
        return await answer(request, _live, respond=lambda result: Response(
            orjson.dumps(result), media_type="application/json"))

    @app.post("/api/export")
    async def export(request: Request) -> Response:
        """``smithpred export --json``: body ``{"arm": ..., "Ts": s, "precision": ...}``."""
        return await answer(request, _export, ("Ts", "precision"))

    @app.post("/api/export.zip")
    async def export_zip(request: Request) -> Response:
        """The files ``smithpred export`` writes (C controller, tests, vectors,
        ``verification.json``) as one zip download."""
        return await answer(request, lambda req: _export(req, zipped=True), ("Ts", "precision"),
                            lambda data: Response(data, media_type="application/zip", headers={
                                "Content-Disposition":
                                    'attachment; filename="smithpred_controller.zip"'}))

    @app.post("/api/identify")
    async def identify(request: Request) -> Response:
        """``smithpred identify --json`` of an uploaded measurement CSV (see :func:`_identify`;
        at most :data:`MAX_UPLOAD_BYTES`)."""
        return await answer(request, _identify, read=lambda req: _payload(req, MAX_UPLOAD_BYTES),
                            invalid="invalid measurements")

    @app.post("/api/arm.toml")
    async def download(request: Request) -> Response:
        return await answer(request, _arm_file, respond=lambda text: PlainTextResponse(
            text, media_type="application/toml",
            headers={"Content-Disposition": 'attachment; filename="arm.toml"'}))

    def streamed(compute: Callable[[Any, Any], Any]) -> Callable[[Any], Response]:
        return lambda setup: StreamingResponse(_stream(compute, setup, slots),
                                               media_type="application/x-ndjson")

    @app.post("/api/analyze/stream")
    async def analyze_stream(request: Request) -> Response:
        """``/api/analyze`` as NDJSON: ``{"progress": label, "done", "total"}`` lines, then
        ``{"result": ...}`` or ``{"error": ..., "issues": [...]}``."""
        return await answer(request, _setup, respond=streamed(_analysis_of))

    @app.post("/api/tune/stream")
    async def tune_stream(request: Request) -> Response:
        """``smithpred tune --json`` of the document's ``[tune]`` (within
        :data:`TUNE_BUDGET`) as NDJSON, like ``/api/analyze/stream``."""
        return await answer(request, _tune_setup, respond=streamed(_tune))

    return app


def _stream(compute: Callable[[Any, Any], Any], setup: ArmSetup,
            slots: threading.BoundedSemaphore) -> Iterator[str]:
    """Run ``compute(setup, progress)`` (the arm built once, when the request was checked) in a
    worker thread and yield its progress, then its answer."""
    lines: queue.Queue[dict[str, Any] | None] = queue.Queue()

    def progress(label: str) -> Callable[[int, int], None]:
        return lambda done, total: lines.put({"progress": label, "done": done, "total": total})

    def work() -> None:
        try:
            with slots:
                lines.put({"result": finite_json(compute(setup, progress))})
        except ConfigError as exc:
            lines.put({"error": "invalid arm document", "issues": _issues_json(exc.issues)})
        finally:
            lines.put(None)

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    while (line := lines.get()) is not None:
        yield json.dumps(line) + "\n"
    worker.join()
