"""The lock-step run: the plant, the two firmware nodes and the host in simulated time, bit for
bit reproducible.  :mod:`hil.sim.runner` is the bus and the clock (``SimBus``, ``LockStep``),
:mod:`hil.sim.plant_bus` puts the plant on it, :mod:`hil.sim.simcodec` holds the integer codecs
compiled from the DBC, :mod:`hil.sim.oracles` and :mod:`hil.sim.oracle_worker` recompute every
firmware result in float64, :mod:`hil.sim.scenario` loads the scenarios (``hil/scenarios/``),
:mod:`hil.sim.faults` injects faults, and :mod:`hil.sim.simulation` (``ringclimb sim``) and
:mod:`hil.sim.soak` (the safety soak's draw and verdicts; ``ringclimb soak`` is
:mod:`hil.campaign.soak`) run whole climbs."""
