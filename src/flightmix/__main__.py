"""``python -m flightmix``: the command line."""

import sys

from flightmix.cli import main

sys.exit(main())
