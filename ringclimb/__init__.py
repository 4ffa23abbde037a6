"""ringclimb: firmware tools and hardware-in-the-loop harness for a climbing 6-6 parallel robot.

The package has three parts, each a folder of the repository:

* :mod:`ringclimb.protocol` (``protocol/``): the CAN messages of ``ringclimb.dbc``, their
  end-to-end check and enums, and the C generator;
* :mod:`ringclimb.host` (``host/``): the library that drives the robot over CAN or its serial
  console; it depends on the protocol only, never on the simulator;
* :mod:`ringclimb.hil` (``hil/``): the hardware-in-the-loop harness: float64 references, the
  plant simulator, the virtual CAN bus, the lock-step run, the target tooling, benchmarks.

:mod:`ringclimb.cli` is the ``ringclimb`` command line (also ``python -m ringclimb``), the one
module that uses both the host library and the harness.  Importing this package imports none
of the parts.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__: str = version("ringclimb")
except PackageNotFoundError:  # run from a checkout that is not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
