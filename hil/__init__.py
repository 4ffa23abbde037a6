"""The hardware-in-the-loop harness: everything that stands in for the robot's world, in rooms
by role (each imports only the rooms above it in this list):

* :mod:`hil.robot` — the default robot of the brief (joints, limits, sensor layout);
* :mod:`hil.reference` — float64 references (IK, FK, circle fits, pose update, readings);
* :mod:`hil.bindings` — ctypes bindings of the firmware core's test library;
* :mod:`hil.plant` — the plant simulator (structures, sensors, legs, clamps, invariants);
* :mod:`hil.bus` — the virtual CAN bus (the socketcand codec and the hub);
* :mod:`hil.sim` — the lock-step run (runner, the plant on the bus, oracles, scenarios,
  faults, ``ringclimb sim``, the soak's draw); its scenarios are ``hil/scenarios/*.toml``;
* :mod:`hil.campaign` — many runs: the soak and sweeps (``ringclimb soak``, ``ringclimb
  sweep``), sequential, on local workers or a Dask cluster; its specs are
  ``hil/campaigns/*.toml``;
* :mod:`hil.target` — the Cortex-M4 build under QEMU (images, kernel vectors, replay);
* :mod:`hil.bench` — the benchmarks of ``make bench``.
"""
