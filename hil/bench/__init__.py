"""Benchmarks: commands that print figures as JSON (not timed tests).  ``python -m
ringclimb.hil.bench`` (``make bench``) runs :mod:`hil.bench.accuracy` (the core against the
references), :mod:`hil.bench.bus` (the hub's throughput), :mod:`hil.bench.climb` (every
structure at full height), :mod:`hil.bench.sim` (the lock-step real-time factor), the target's
figures (:mod:`hil.target.bench`), the soak (:mod:`hil.campaign.soak`) and the campaigns'
throughput (:mod:`hil.bench.campaign`); :mod:`hil.bench.plant` times the plant's kernels on its
own."""
