"""The studio's web server: a Starlette app serving the page and the JSON API, run by uvicorn.

Safe by default (docs/studio.md, "Security"):

- a request whose ``Host`` is not the address the studio serves on gets 403 (DNS rebinding);
- a ``POST`` needs the per-run token (``X-Flightmix-Token``, which the page reads from its
  ``<meta name="flightmix-token">``) and an ``Origin`` that is the page's own: else 403;
- a body over :data:`MAX_BODY_BYTES` gets 413, one that is not a JSON object 400;
- files only inside DIR (:mod:`flightmix.studio._files`): else 403;
- bad input gets 400 with the command's one line; a handler that crashes gets 500 with one line
  (logged on stderr, no traceback) and the server keeps serving.

The computations run on worker threads (:func:`compute`), so the event loop stays free for the
page, and Ctrl-C or SIGTERM stops the studio at once even during a long Monte-Carlo.
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import json
import logging
import secrets
import signal
import socket
import sys
import threading
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import uvicorn
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Route

from flightmix.errors import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    FlightmixError,
    OutputExistsError,
    StudioError,
    StudioFileMissingError,
    StudioPathError,
    StudioRequestError,
    one_line,
)
from flightmix.studio import _api
from flightmix.studio._files import StudioDir

#: Request bodies larger than this get 413.
MAX_BODY_BYTES = 4 * 1024 * 1024
#: The placeholder in index.html that the per-run token replaces.
TOKEN_PLACEHOLDER = "__FLIGHTMIX_TOKEN__"
#: The header a POST carries the token in.
TOKEN_HEADER = "x-flightmix-token"
#: The static files' types.
CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".svg": "image/svg+xml",
    ".png": "image/png",
    ".ico": "image/x-icon",
    ".json": "application/json",
}
#: The page when the package has no index.html (a source tree without the page).
PLACEHOLDER_PAGE = (
    '<!doctype html><html lang="en"><head><meta charset="utf-8">'
    f'<meta name="flightmix-token" content="{TOKEN_PLACEHOLDER}">'
    "<title>flightmix studio</title></head><body><h1>flightmix studio</h1>"
    "<p>The page is not installed; the JSON API is at /api/ (docs/studio.md).</p></body></html>"
)
#: Security headers of every answer.
HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}
#: The page's own headers: it loads nothing but /static/* and talks only to /api/*.
PAGE_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
        "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'"
    ),
}
#: A handler of the API: the request body (or query) in, the answer out.
Handler = Callable[[dict[str, Any]], dict[str, Any]]
#: The hosts reachable from this machine only (any other ``--host`` gets a warning).
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
#: The answer of a board endpoint when the studio has no board.
NO_BOARD = "no board: start flightmix studio with --udp HOST:PORT or --device DEV"


class HttpRefusal(Exception):
    """An answer other than 200, with its JSON body."""

    def __init__(self, status: int, body: dict[str, Any]) -> None:
        super().__init__(body.get("error"))
        self.status = status
        self.body = body


def log(line: str, prefix: str = "flightmix studio") -> None:
    """One line on the process's real stderr, at once (the command line holds ``sys.stderr``
    until a command ends; a server never ends on its own)."""
    stream = sys.__stderr__ or sys.stderr
    try:
        stream.write(f"{prefix}: {one_line(line)}\n")
        stream.flush()
    except (OSError, ValueError):  # pragma: no cover - stderr closed
        pass


def host_names(host: str, port: int) -> frozenset[str]:
    """The ``Host`` header values the studio answers: ``127.0.0.1:PORT``, ``localhost:PORT``
    and the ``--host`` given (IPv6 in brackets)."""
    names = {"127.0.0.1", "localhost", host}
    out = set()
    for name in names:
        shown = f"[{name}]" if ":" in name and not name.startswith("[") else name
        out.add(f"{shown}:{port}".lower())
    return frozenset(out)


def page_html(token: str) -> str:
    """index.html with the token in its ``<meta name="flightmix-token">``."""
    page = resources.files("flightmix.studio").joinpath("static", "index.html")
    try:
        text = page.read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError):
        text = PLACEHOLDER_PAGE
    return text.replace(TOKEN_PLACEHOLDER, token)


def build_app(
    root: Path,
    *,
    host: str,
    port: int,
    token: str,
    board: Any = None,
) -> Starlette:
    """The studio's Starlette app.

    Parameters
    ----------
    root
        DIR: the folder files are opened from and saved to.
    host, port
        The address served on (the ``Host`` and ``Origin`` a request must name).
    token
        The per-run token every POST must carry (``X-Flightmix-Token``).
    board
        The board link (:class:`flightmix.studio._board.BoardSession`), or ``None``: the board
        endpoints then answer 404.
    """
    hosts = host_names(host, port)
    studio = Studio(
        StudioDir(Path(root)), hosts, frozenset(f"http://{h}" for h in hosts), token, board
    )
    routes = [
        Route("/", studio.index, methods=["GET"]),
        Route("/static/{name:path}", studio.static, methods=["GET"]),
        Route("/api/examples", studio.endpoint("examples", post=False), methods=["GET"]),
        Route("/api/file", studio.endpoint("file", post=False), methods=["GET"]),
        *(
            Route(f"/api/{name}", studio.endpoint(name, post=True), methods=["POST"])
            for name in ("airframe", "design", "check", "authority", "sim", "save")
        ),
        *(
            Route(
                f"/api/board/{name}",
                studio.endpoint(f"board_{name}", post=True, needs_board=True),
                methods=["POST"],
            )
            for name in ("pull", "diff", "push")
        ),
    ]
    handlers: dict[Any, Callable[[Request, Exception], Awaitable[Response]]] = {
        404: _not_found,
        405: _not_allowed,
    }
    return Starlette(routes=routes, exception_handlers=handlers)


@dataclass(frozen=True)
class Studio:
    """What the app's endpoints share: DIR, the addresses and the token they accept, the board.

    Attributes
    ----------
    folder
        DIR.
    hosts
        The ``Host`` header values accepted (:func:`host_names`).
    origins
        The ``Origin`` header values a POST may carry: ``http://`` and a host of ``hosts``.
    token
        The per-run token.
    board
        The board session, or ``None``.
    """

    folder: StudioDir
    hosts: frozenset[str]
    origins: frozenset[str]
    token: str
    board: Any

    def check_host(self, request: Request) -> None:
        """403 unless the request names the studio's own address (DNS rebinding)."""
        if request.headers.get("host", "").lower() not in self.hosts:
            raise HttpRefusal(
                403,
                {"error": "forbidden: the Host header is not the studio's address "
                 "(open the URL flightmix studio printed)"},
            )  # fmt: skip

    def check_post(self, request: Request) -> None:
        """403 unless a POST carries the token and the page's own Origin."""
        given = request.headers.get(TOKEN_HEADER)
        if given is None or not secrets.compare_digest(given.encode(), self.token.encode()):
            raise HttpRefusal(
                403,
                {"error": "forbidden: missing or wrong X-Flightmix-Token "
                 "(reload the page flightmix studio printed)"},
            )  # fmt: skip
        origin = request.headers.get("origin")
        if origin is None or origin.lower() not in self.origins:
            raise HttpRefusal(403, {"error": "forbidden: the Origin is not the studio's own page"})

    def endpoint(
        self, name: str, *, post: bool, needs_board: bool = False
    ) -> Callable[[Request], Awaitable[Response]]:
        """The endpoint of ``/api/NAME``: the security rules, then the handler in the thread
        pool, its answer or error as JSON."""

        async def serve_request(request: Request) -> Response:
            try:
                self.check_host(request)
                if post:
                    self.check_post(request)
                    body = await read_body(request)
                else:
                    body = dict(request.query_params)
                if needs_board and self.board is None:
                    raise HttpRefusal(404, {"error": NO_BOARD})
                handler = _handler(name, self.folder, self.board)
                result = await compute(handler, body, request)
                return _json(200, _api.finite_object(result))
            except HttpRefusal as exc:
                return _json(exc.status, exc.body)
            except FlightmixError as exc:
                return _json(*_flightmix_error(exc))
            except Exception as exc:  # a bug: one line, and the server keeps serving
                text = one_line(f"{type(exc).__name__}: {exc}")
                log(f"internal error in {request.url.path}: {text}")
                return _json(500, {"error": f"internal error: {text}"})

        return serve_request

    async def index(self, request: Request) -> Response:
        """``GET /``: the page, with the token."""
        try:
            self.check_host(request)
        except HttpRefusal as exc:
            return _json(exc.status, exc.body)
        return HTMLResponse(page_html(self.token), headers={**HEADERS, **PAGE_HEADERS})

    async def static(self, request: Request) -> Response:
        """``GET /static/NAME``: a file of the page (static/ in the package)."""
        try:
            self.check_host(request)
        except HttpRefusal as exc:
            return _json(exc.status, exc.body)
        name = request.path_params["name"]
        suffix = Path(name).suffix.lower()
        missing = _json(404, {"error": f"no such file: /static/{one_line(name)}"})
        parts = name.split("/")
        if any(not p or p.startswith(".") for p in parts) or suffix not in CONTENT_TYPES:
            return missing
        entry = resources.files("flightmix.studio").joinpath("static", *parts)
        try:
            data = entry.read_bytes()
        except (FileNotFoundError, NotADirectoryError, IsADirectoryError):
            return missing
        return Response(data, media_type=CONTENT_TYPES[suffix], headers=HEADERS)


#: At most this many computations run at once (the others wait their turn).
MAX_COMPUTING = 4
_computing: dict[int, asyncio.Semaphore] = {}


async def compute(handler: Handler, body: dict[str, Any], request: Request) -> dict[str, Any]:
    """``handler(body)`` on a worker thread, so the event loop stays free for the page.

    The threads are daemons: Ctrl-C or SIGTERM ends the studio at once, even during a long
    Monte-Carlo (whose answer nobody is waiting for any more). A request whose page went away
    while it waited for its turn is not computed (HTTP 499, which nobody reads).
    """
    loop = asyncio.get_running_loop()
    slots = _computing.setdefault(id(loop), asyncio.Semaphore(MAX_COMPUTING))
    async with slots:
        if await request.is_disconnected():
            raise HttpRefusal(499, {"error": "the page went away"})
        done: asyncio.Future[dict[str, Any]] = loop.create_future()

        def settle(result: dict[str, Any] | None, error: BaseException | None) -> None:
            if done.done():
                return  # cancelled meanwhile (the server is stopping)
            if error is not None:
                done.set_exception(error)
            else:
                assert result is not None
                done.set_result(result)

        def work() -> None:
            result, error = None, None
            try:
                result = handler(body)
            except BaseException as exc:  # handed to the event loop, raised there
                error = exc
            with contextlib.suppress(RuntimeError):  # a closed loop: the studio has stopped
                loop.call_soon_threadsafe(settle, result, error)

        threading.Thread(target=work, name="flightmix-studio-compute", daemon=True).start()
        return await done


class OneLineLog(logging.Handler):
    """uvicorn's log records as one line each on the real stderr (no traceback); a request
    cancelled because the studio is stopping is not news."""

    def emit(self, record: logging.LogRecord) -> None:
        info = record.exc_info
        if info and info[0] is not None and issubclass(info[0], asyncio.CancelledError):
            return
        text = record.getMessage()
        if info and info[1] is not None:
            text += f": {type(info[1]).__name__}: {info[1]}"
        log(text)


def quiet_uvicorn() -> None:
    """Route uvicorn's loggers to :class:`OneLineLog` (warnings and errors only)."""
    for name in ("uvicorn", "uvicorn.error", "uvicorn.access"):
        logger = logging.getLogger(name)
        logger.handlers = [OneLineLog(logging.WARNING)]
        logger.propagate = False


async def read_body(request: Request) -> dict[str, Any]:
    """The request's JSON object (``{}`` for an empty body).

    Raises
    ------
    HttpRefusal
        413 over :data:`MAX_BODY_BYTES`; 400 not JSON, or not an object.
    """
    too_big = HttpRefusal(413, {"error": f"request body over {MAX_BODY_BYTES // 2**20} MB"})
    length = request.headers.get("content-length")
    if length is not None and length.isdigit() and int(length) > MAX_BODY_BYTES:
        raise too_big
    chunks = bytearray()
    async for chunk in request.stream():
        chunks.extend(chunk)
        if len(chunks) > MAX_BODY_BYTES:
            raise too_big
    if not chunks.strip():
        return {}
    try:
        data = json.loads(bytes(chunks).decode("utf-8"), parse_constant=_no_constant)
    except (UnicodeDecodeError, ValueError) as exc:
        raise HttpRefusal(
            400,
            {"error": f"the body is not JSON: {one_line(str(exc))}", "field": None, "line": None},
        ) from None
    if not isinstance(data, dict):
        raise HttpRefusal(
            400, {"error": "the body must be a JSON object", "field": None, "line": None}
        )
    return data


async def _not_found(request: Request, exc: Exception) -> Response:
    return _json(404, {"error": f"no such page: {one_line(request.url.path)}"})


async def _not_allowed(request: Request, exc: Exception) -> Response:
    return _json(405, {"error": f"{request.method} is not allowed on {one_line(request.url.path)}"})


def _no_constant(name: str) -> None:
    raise ValueError(f"{name} is not a JSON number")  # caught below, in read_body


def _json(status: int, body: dict[str, Any]) -> Response:
    return JSONResponse(body, status_code=status, headers=HEADERS)


def _flightmix_error(exc: FlightmixError) -> tuple[int, dict[str, Any]]:
    """The status and body of a library error: 403 a path outside DIR, 404 a missing file,
    409 an existing one, else 400 with the field and line."""
    if isinstance(exc, StudioPathError):
        return 403, {"error": one_line(str(exc))}
    if isinstance(exc, StudioFileMissingError):
        return 404, {"error": one_line(str(exc))}
    if isinstance(exc, OutputExistsError):
        return 409, {"error": one_line(str(exc)), "exists": True}
    return 400, _api.error_body(exc)


def _handler(name: str, folder: StudioDir, board: Any) -> Handler:
    """The function that answers ``/api/NAME`` (looked up at each request)."""
    if name == "examples":
        return lambda body: _api.examples(folder.listing(), None if board is None else board.target)
    if name == "file":
        return lambda body: _read_file(folder, body)
    if name == "save":
        return lambda body: _save_file(folder, body)
    if name.startswith("board_"):
        method: Handler = getattr(board, name.removeprefix("board_"))
        return method
    api_function: Handler = getattr(_api, name)
    return api_function


def _read_file(folder: StudioDir, query: dict[str, Any]) -> dict[str, Any]:
    path, text, kind = folder.read(query.get("path"))
    return {"path": path, "text": text, "kind": kind}


def _save_file(folder: StudioDir, body: dict[str, Any]) -> dict[str, Any]:
    text = _api.text_field(body, "text") or ""
    overwrite = body.get("overwrite", False)
    if not isinstance(overwrite, bool):
        raise StudioRequestError("overwrite: expected true or false")
    path = folder.save(body.get("path"), text, overwrite=overwrite)
    from flightmix.params._loading import load_commands

    absolute = str(folder.resolve(path))
    return {
        "path": path,
        "written": True,
        "absolute_path": absolute,
        "load_commands": list(load_commands(absolute)),
    }


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (port 0: a free one).

    Raises
    ------
    OSError
        The address is in use or cannot be bound.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    infos = socket.getaddrinfo(host, port, family, socket.SOCK_STREAM)
    address = infos[0][4]
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.bind(address)
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    sock.set_inheritable(True)
    return sock


def url_of(host: str, port: int) -> str:
    """``http://HOST:PORT/`` (IPv6 in brackets)."""
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def serve(
    root: Path,
    host: str = "127.0.0.1",
    port: int = 0,
    open_browser: bool = True,
    board_target: Any = None,
) -> int:
    """Serve the studio on ``host:port`` until Ctrl-C or SIGTERM; returns the exit code (0).

    Prints ``flightmix studio: http://HOST:PORT/`` (the real port when ``port`` is 0) on stdout
    once it answers, then opens the browser unless ``open_browser`` is false.

    Parameters
    ----------
    root
        DIR, an existing folder.
    board_target
        A :class:`flightmix.studio._board.BoardSession`, or ``None`` (no board).

    Raises
    ------
    StudioError
        The address cannot be bound (in use).
    """
    try:
        sock = bind(host, port)
    except OSError as exc:
        advice = ""
        if exc.errno == errno.EADDRINUSE:
            advice = " (another program uses it: give another --port, or --port 0 for a free one)"
        raise StudioError(
            f"cannot serve on {one_line(host)}:{port}: {exc.strerror or exc}{advice}"
        ) from None
    if host.lower() not in LOCAL_HOSTS:
        log(f"warning: --host {host}: the studio is reachable from the network, by anyone "
            "who can reach this address", prefix="flightmix")  # fmt: skip
    real_port = int(sock.getsockname()[1])
    url = url_of(host, real_port)
    token = secrets.token_urlsafe(32)
    app = build_app(root, host=host, port=real_port, token=token, board=board_target)
    config = uvicorn.Config(
        app,
        log_config=None,
        log_level="warning",
        access_log=False,
        lifespan="off",
        timeout_graceful_shutdown=2,
    )

    class StudioServer(uvicorn.Server):
        async def startup(self, sockets: list[socket.socket] | None = None) -> None:
            await super().startup(sockets)
            print(f"flightmix studio: {url}", flush=True)
            if open_browser:
                open_in_browser(url)

    server = StudioServer(config)
    quiet_uvicorn()
    # uvicorn catches SIGINT and SIGTERM, shuts down gracefully, then raises the signal again
    # for the handler before it: that one does nothing, so the exit is a clean 0.
    previous = {s: signal.signal(s, _ignore_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        server.run(sockets=[sock])
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        sock.close()
        if board_target is not None:
            board_target.close()
    return EXIT_OK if server.started else EXIT_BAD_INPUT


def open_in_browser(url: str) -> None:
    """Open ``url`` in the user's browser, on a thread of its own (a browser that runs in the
    terminal would otherwise hold the server); on a Linux without a display, say so instead."""
    import os
    import webbrowser

    graphical = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if sys.platform.startswith("linux") and not graphical:
        log(f"note: no display to open a browser on; open {url} in one", prefix="flightmix")
        return
    threading.Thread(target=webbrowser.open, args=(url,), name="flightmix-browser",
                     daemon=True).start()  # fmt: skip


def _ignore_signal(signum: int, frame: object) -> None:
    """The handler uvicorn's re-raised signal lands in after a graceful shutdown."""
