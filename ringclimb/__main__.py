"""``python -m ringclimb``: the ``ringclimb`` command line."""

from __future__ import annotations

import sys

from ringclimb.cli import main

if __name__ == "__main__":
    sys.exit(main())
