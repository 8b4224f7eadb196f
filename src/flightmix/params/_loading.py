"""How a parameter file gets onto a ROSflight board: the two ``ros2`` service calls.

rosflight_io's ``param_load_from_file`` service takes the request field ``filename`` (the user
guide writes ``file``, which the service rejects) with an absolute path, and sets every
parameter the file holds in the board's RAM; ``param_write`` then stores them in flash.
"""

from __future__ import annotations

import os
import re
import shlex
from pathlib import Path


def load_commands(path: str | os.PathLike[str]) -> tuple[str, str]:
    """The commands that load the parameter file at ``path`` onto the board and store them.

    >>> print(load_commands("/tmp/quad.yaml")[0].replace(" rosflight", "\\n  rosflight"))
    ros2 service call /param_load_from_file
      rosflight_msgs/srv/ParamFile "{filename: /tmp/quad.yaml}"
    >>> print(load_commands("/tmp/my quad.yaml")[0].split("ParamFile ")[1])
    '{filename: "/tmp/my quad.yaml"}'
    >>> load_commands("/tmp/quad.yaml")[1]
    'ros2 service call /param_write std_srvs/srv/Trigger'
    """
    absolute = str(Path(os.path.abspath(os.fspath(path))))
    if _PLAIN.fullmatch(absolute):
        request = f'"{{filename: {absolute}}}"'
    else:  # spaces, quotes, colons...: a YAML double-quoted string, quoted for the shell
        quoted = absolute.replace("\\", "\\\\").replace('"', '\\"')
        request = shlex.quote(f'{{filename: "{quoted}"}}')
    return (
        f"ros2 service call /param_load_from_file rosflight_msgs/srv/ParamFile {request}",
        "ros2 service call /param_write std_srvs/srv/Trigger",
    )


#: A path that needs no quoting, neither in YAML nor in the shell.
_PLAIN = re.compile(r"[A-Za-z0-9_./+-]+")


def load_instructions(path: str | os.PathLike[str]) -> str:
    """A few lines telling the user how to put the file at ``path`` on the board."""
    load, write = load_commands(path)
    return (
        "to load it onto the board (rosflight_io running), then store it in flash:\n"
        f"  {load}\n  {write}"
    )
