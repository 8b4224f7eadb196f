"""``flightmix studio``: a local web page to build, check and fly a mixer (docs/studio.md).

::

    flightmix studio [DIR] [--host 127.0.0.1] [--port P] [--no-browser]
                     [--udp HOST:PORT | --device DEV [--baud N]]

Serves :mod:`flightmix.studio` on ``http://127.0.0.1:P/`` (``--port 0``: a free port), prints
that address on stdout, opens the browser unless ``--no-browser`` and serves until Ctrl-C or
SIGTERM (exit 0). DIR (default the current folder) is where the page opens and saves files.
Exit code 2: bad input (no such DIR, the port in use, the studio extra not installed).
"""

from __future__ import annotations

import argparse
from typing import Any

from flightmix.errors import StudioError


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {text!r}")
    return value


def add_parser(subparsers: Any) -> None:
    """Add the ``studio`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "studio",
        help="a local web page to build, check and fly a mixer (needs flightmix[studio])",
        description=(
            "Serve flightmix studio, a page in the browser to design a mixer from an airframe, "
            "check it, see its authority and fly it in simulation, on this machine only "
            "(127.0.0.1). Files are opened from and saved to DIR. Serves until Ctrl-C."
        ),
    )
    p.add_argument(
        "dir",
        metavar="DIR",
        nargs="?",
        default=".",
        help="the folder to open and save files in (default: the current one)",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="the address to serve on (default 127.0.0.1: this machine only)",
    )
    p.add_argument(
        "--port",
        type=_port,
        default=8765,
        metavar="P",
        help="the port (default 8765; 0: a free one)",
    )
    p.add_argument("--no-browser", action="store_true", help="do not open the browser")
    board = p.add_mutually_exclusive_group()
    board.add_argument(
        "--udp", metavar="HOST:PORT", help="a SIL board over UDP, for the Board panel"
    )
    board.add_argument("--device", metavar="DEV", help="a board's serial port, for the Board panel")
    p.add_argument("--baud", type=int, default=921600, help="serial baud rate (default 921600)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix studio``; returns the exit code."""
    import os
    from pathlib import Path

    from flightmix.cli._common import one_line

    if not os.path.isdir(args.dir):
        what = "no such folder" if not os.path.lexists(args.dir) else "not a folder"
        raise StudioError(f"{one_line(args.dir)}: {what} (DIR: the folder to open and save in)")
    try:
        from flightmix.studio import serve
    except ModuleNotFoundError as exc:
        if (exc.name or "").split(".")[0] in ("starlette", "uvicorn", "anyio", "h11", "click"):
            raise StudioError(
                "flightmix studio needs the studio extra: pip install 'flightmix[studio]'"
            ) from None
        raise
    board = None
    if args.udp is not None:
        from flightmix.board import parse_udp_address

        parse_udp_address(args.udp)  # a malformed address before anything is served
    if args.device is not None and not os.path.exists(args.device):
        raise StudioError(f"--device {one_line(args.device)}: no such serial port")
    if args.udp is not None or args.device is not None:
        from flightmix.studio import BoardSession

        board = BoardSession(udp=args.udp, device=args.device, baud=args.baud)
    return serve(Path(args.dir), args.host.strip("[]"), args.port, not args.no_browser, board)
