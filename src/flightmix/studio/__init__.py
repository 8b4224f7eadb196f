"""flightmix studio: a local web page to build, check and fly a mixer (docs/studio.md).

A shell beside :mod:`flightmix.cli`: it calls the library, and the library never imports it.
Needs the ``studio`` extra (``pip install 'flightmix[studio]'``: Starlette and uvicorn).
"""

from __future__ import annotations

__all__: list[str] = []
