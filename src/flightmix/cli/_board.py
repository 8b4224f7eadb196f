"""``flightmix board pull|push|diff``: parameters to and from a ROSflight board over MAVLink.

::

    flightmix board pull (--device DEV [--baud N] | --udp HOST:PORT) [--sysid N] -o saved.yaml
                         [--force]
    flightmix board push FILE (--device ... | --udp ...) [--write] [--dry-run] [--force] [--json]
    flightmix board diff FILE (--device ... | --udp ...) [--json]

Exit codes: 0 done and verified (push), nothing differs (diff); 1 some values differ on the board
(each named), or the file holds names the board does not have or values it does not take; 2 bad
input, an armed board, no board answering (one line naming the port and how long flightmix
waited), or pymavlink/pyserial missing for a serial port (the one-line install hint). Matrix entries
the firmware computes itself at boot are compared within 1e-6 (:mod:`flightmix.board._derived`).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK

EXIT_DIFFERENT = EXIT_FOUND_ERROR


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``board`` subcommand (with pull, push and diff) to ``subparsers``."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        "board",
        help="pull, push or diff the parameters of a board over MAVLink (serial or UDP)",
        description=(
            "Talk to a ROSflight board directly over its MAVLink link (USB/UART serial, or UDP "
            "to a SIL board): pull every parameter, push a file with every value read back, or "
            "show what a push would change. A serial port needs the board extra: "
            "pip install 'flightmix[board]'."
        ),
    )
    sub = parser.add_subparsers(dest="board_command", required=True, parser_class=type(parser))

    pull = sub.add_parser("pull", help="save every parameter of the board, as param_save_to_file")
    _link_arguments(pull)
    pull.add_argument("-o", "--output", required=True, metavar="FILE", help="file to write")
    pull.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    pull.set_defaults(run=run_pull)

    push = sub.add_parser(
        "push", help="set what differs, read every value back, then optionally store it"
    )
    push.add_argument("file", metavar="FILE", help="the parameter file to push")
    _link_arguments(push)
    push.add_argument(
        "--write", action="store_true", help="store to flash (WRITE_PARAMS) once verified"
    )
    push.add_argument("--dry-run", action="store_true", help="show what would change; send nothing")
    push.add_argument(
        "--force", action="store_true", help="push a file that flightmix check finds errors in"
    )
    push.add_argument("--json", action="store_true", help="print JSON instead of text")
    push.set_defaults(run=run_push)

    diff = sub.add_parser("diff", help="what a push of FILE would change, changing nothing")
    diff.add_argument("file", metavar="FILE", help="the parameter file")
    _link_arguments(diff)
    diff.add_argument("--json", action="store_true", help="print JSON instead of a table")
    diff.set_defaults(run=run_diff)
    parser.set_defaults(run=run)
    return parser


def _link_arguments(p: argparse.ArgumentParser) -> None:
    port = p.add_mutually_exclusive_group(required=True)
    port.add_argument("--device", metavar="DEV", help="serial port of the board (/dev/ttyACM0)")
    port.add_argument(
        "--udp", metavar="HOST:PORT", help="a SIL board over UDP (rosflight_sim: 127.0.0.1:14525)"
    )
    p.add_argument("--baud", type=int, default=921600, help="serial baud rate (default 921600)")
    p.add_argument(
        "--sysid",
        type=int,
        metavar="N",
        help="the board's SYS_ID (default: learnt from its traffic)",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=3.0,
        metavar="SECONDS",
        help="how long to wait for the board to answer (default 3)",
    )


def _need_board_extra() -> None:
    """Import the board link (pymavlink) or raise the one-line install hint (exit 2)."""
    import importlib

    from flightmix.errors import BoardLinkError

    try:
        for module in ("flightmix.board._link", "flightmix.board._push"):
            importlib.import_module(module)
    except ModuleNotFoundError as exc:
        missing = (exc.name or "pymavlink").split(".")[0]
        raise BoardLinkError(
            f"the board link needs {missing}: pip install 'flightmix[board]'"
        ) from None


def _open(args: argparse.Namespace) -> Any:
    from flightmix.errors import BoardLinkError

    _need_board_extra()
    from flightmix.board import (
        BoardLink,
        LinkTimeouts,
        SerialTransport,
        UdpTransport,
        parse_udp_address,
    )

    if args.sysid is not None and not 0 < args.sysid < 256:
        raise BoardLinkError(f"--sysid {args.sysid}: expected 1..255")
    if not args.timeout > 0:
        raise BoardLinkError(f"--timeout {args.timeout}: expected a positive number of seconds")
    if args.udp is not None:
        transport: Any = UdpTransport(*parse_udp_address(args.udp))
    else:
        try:
            transport = SerialTransport(args.device, args.baud)
        except ModuleNotFoundError:
            raise BoardLinkError(
                "serial ports need pyserial: pip install 'flightmix[board]'"
            ) from None
    return BoardLink(transport, args.sysid, LinkTimeouts(answer=args.timeout))


def _progress(label: str) -> Any:
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int) -> None:
        end = "\n" if done >= total else ""
        print(f"\r{label} {done}/{total}", end=end, file=sys.stderr, flush=True)

    return show


def run_pull(args: argparse.Namespace) -> int:
    """``flightmix board pull``."""
    import os

    from flightmix.errors import OutputExistsError, ParamError
    from flightmix.params import save_params

    _need_board_extra()
    if not args.force and os.path.lexists(args.output):
        raise OutputExistsError(f"{args.output}: exists; use --force to overwrite")
    link = _open(args)
    try:
        board = link.pull(_progress("pulling"))
    finally:
        link.close()
    params = board.to_paramset()
    try:
        save_params(params, args.output, force=args.force)
    except ParamError as exc:
        raise ParamError(f"{link.transport.name}: the board holds {exc}; nothing written") from None
    print(
        f"pulled {len(params)} parameters from {link.transport.name} (system {link.sysid}) "
        f"-> {args.output}",
        file=sys.stderr,
    )
    return EXIT_OK


def _read_file(path: str, force: bool) -> tuple[Any, tuple[str, ...]]:
    """The values of ``path`` the board would take, and the names it would skip; refuses a
    file with check errors unless ``force``."""
    from flightmix.check import check_file, scan_file
    from flightmix.errors import BoardRefusedError

    report = check_file(path)
    errors = report.errors
    if errors and not force:
        first = errors[0]
        raise BoardRefusedError(
            f"{path}: flightmix check finds {len(errors)} error{'s' if len(errors) > 1 else ''} "
            f"(first: {first.rule}: {first.message}); fix the file or use --force"
        )
    scan = scan_file(path)
    skipped = tuple(sorted(scan.names - set(scan.params)))
    return scan.params, skipped


def run_push(args: argparse.Namespace) -> int:
    """``flightmix board push``."""
    _need_board_extra()
    from flightmix.board import push_params
    from flightmix.cli._diff import render_diff

    file, skipped = _read_file(args.file, args.force)
    link = _open(args)
    try:
        report = push_params(
            link,
            file,
            skipped=skipped,
            write=args.write,
            dry_run=args.dry_run,
            progress=_progress("pulling"),
        )
    finally:
        link.close()
    if args.json:
        from flightmix.cli._common import dumps_json

        sys.stdout.write(dumps_json({"file": args.file, **report.to_json()}) + "\n")
    else:
        verb = "would change" if args.dry_run else "changes"
        print(
            render_diff(report.diff, f"pushing {args.file} to {report.port}").replace(
                " changes ", f" {verb} ", 1
            )
        )
        if not args.dry_run:
            state = "verified" if report.verified else "NOT verified"
            print(f"{report.sets} sets sent; every value of the file read back: {state}")
            if report.write_asked:
                print(
                    "stored to flash (WRITE_PARAMS acknowledged)"
                    if report.written
                    else "NOT stored to flash"
                )
        for line in report.notes():
            print(line)
    for line in report.problems():
        print(f"flightmix: {line}", file=sys.stderr)
    return report.exit_code


def run_diff(args: argparse.Namespace) -> int:
    """``flightmix board diff``."""
    _need_board_extra()
    from flightmix.board import board_diff
    from flightmix.cli._diff import render_diff
    from flightmix.params import load_params

    file = load_params(args.file)
    link = _open(args)
    try:
        board = link.pull(_progress("pulling"))
    finally:
        link.close()
    result = board_diff(board, file)
    if args.json:
        from flightmix.cli._common import dumps_json

        data = {"file": args.file, "port": link.transport.name, **result.to_json()}
        sys.stdout.write(dumps_json(data) + "\n")
    else:
        print(render_diff(result.diff, f"pushing {args.file} to {link.transport.name}"))
        for line in result.notes():
            print(line)
    return EXIT_OK if result.same else EXIT_DIFFERENT


def run(args: argparse.Namespace) -> int:
    """Run the chosen ``flightmix board`` subcommand (pull, push or diff)."""
    handlers = {"pull": run_pull, "push": run_push, "diff": run_diff}
    return int(handlers[args.board_command](args))
