"""``smithpred serve [arm.toml] [--port 8765] [--host 127.0.0.1] [--no-browser]``: the designer
in the browser (:mod:`smithpred.web`, needs the ``web`` extra).

The page opens at the given arm file (read at start; the example arm when none is given)
and never writes files: "Download arm.toml" hands the session's file to the browser. The server
listens on the loopback address unless ``--host`` says otherwise (then it warns: anyone who can
reach that address can use it).
"""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import tomllib
import webbrowser
from pathlib import Path

_LOOPBACK = ("127.0.0.1", "localhost", "::1")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "serve",
        help="design in the browser: live exact responses, Nyquist and margins (extra: web)",
        description="Start the local web designer at an arm file (default: the example arm) "
        "and open it in the browser.",
    )
    p.add_argument("file", type=Path, nargs="?", help="the arm file to start from")
    p.add_argument("--port", type=int, default=8765, help="TCP port (default 8765)")
    p.add_argument("--host", default=None,
                   help="address to listen on (default 127.0.0.1, this machine only)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=run)


def _document(path: Path | None) -> dict:
    from ..config import EXAMPLE_TOML, load_config

    if path is None:
        return tomllib.loads(EXAMPLE_TOML)
    load_config(path)  # every problem of the file, named as by the other commands
    return tomllib.loads(path.read_text(encoding="utf-8"))


def _port_free(host: str, port: int) -> str | None:
    try:
        info = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
        with socket.socket(info[0], socket.SOCK_STREAM) as probe:
            probe.bind(info[4])
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def run(args: argparse.Namespace) -> int:
    try:
        import uvicorn

        from ..web.app import create_app
    except ModuleNotFoundError as exc:
        print(f"smithpred serve: error: {exc.name or exc} is missing; install the web extra: "
              "pip install 'smithpred[web]'", file=sys.stderr)
        return 2
    host = args.host or "127.0.0.1"
    loopback = host in _LOOPBACK
    if not loopback:
        print(f"smithpred serve: warning: listening on {host}: anyone who can reach this "
              "address can use the designer (no authentication)", file=sys.stderr)
    if not 0 < args.port < 65536:
        print(f"smithpred serve: error: --port {args.port}: must be in 1..65535", file=sys.stderr)
        return 2
    app = create_app(_document(args.file),
                     allowed_hosts=[*_LOOPBACK, "[::1]"] if loopback else None)
    problem = _port_free(host, args.port)
    if problem:
        print(f"smithpred serve: error: cannot listen on {host}:{args.port} ({problem}); "
              "choose another --port", file=sys.stderr)
        return 2
    url = f"http://{'[' + host + ']' if ':' in host else host}:{args.port}/"
    print(f"smithpred designer at {url} (Ctrl-C stops it)")
    if not args.no_browser:
        threading.Timer(1.0, webbrowser.open, args=(url,)).start()
    uvicorn.run(app, host=host, port=args.port, log_level="warning")
    return 0
