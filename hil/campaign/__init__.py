"""Campaigns: many runs in the loop, on this machine or on a Dask cluster.

:mod:`hil.campaign.soak` (``ringclimb soak``) runs the safety soak of :mod:`hil.sim.soak`,
:mod:`hil.campaign.sweep` (``ringclimb sweep``) the runs a spec names (:mod:`hil.campaign.spec`:
scenarios × seeds × parameter values).  :mod:`hil.campaign.campaign` records each run as it ends
(:mod:`hil.campaign.store`) and resumes a stopped campaign, :mod:`hil.campaign.summary` sums it
up.  The runs execute in run hosts (:mod:`hil.campaign.host`), on local workers
(:mod:`hil.campaign.execute`) or as the tasks of a Dask cluster (:mod:`hil.campaign.cluster`);
:mod:`hil.campaign.runs` is what a host runs and a run's scenario as a file.  The specs shipped
are ``hil/campaigns/*.toml``.
"""
