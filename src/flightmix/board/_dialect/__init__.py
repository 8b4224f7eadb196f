"""The ROSflight MAVLink 1 dialect: ``rosflight.xml`` and the module pymavlink generates from it.

:mod:`flightmix.board._dialect.rosflight` is pymavlink's generated code (never edited by hand);
:func:`generate` writes it again from the XML with pymavlink's mavgen (``python -m
flightmix.board._dialect``; the shipped file was made by pymavlink 2.4.50), and
``tests/board/test_dialect.py`` checks that this gives the shipped file byte for byte.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

#: The dialect definition (message ids, field names, types and order of the firmware's).
XML = Path(__file__).with_name("rosflight.xml")
#: The generated module shipped in the package.
GENERATED = Path(__file__).with_name("rosflight.py")


def generate(output: Path = GENERATED) -> Path:
    """Write pymavlink's Python code for :data:`XML` (MAVLink 1.0) to ``output``; returns it.

    The file is named as ``output`` is; the dialect name inside it is ``output``'s stem.
    """
    from pymavlink.generator import mavgen

    opts = mavgen.Opts(str(output), wire_protocol="1.0", language="Python3", validate=False)
    with contextlib.redirect_stdout(io.StringIO()):  # mavgen reports each step on stdout
        ok = mavgen.mavgen(opts, [str(XML)])
    if not ok:
        raise RuntimeError(f"mavgen could not generate {output} from {XML}")
    return output
