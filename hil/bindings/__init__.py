"""ctypes bindings of the firmware core's test library (``libringcore.so``, the core plus the
batch entry points of ``firmware/test/``): :mod:`hil.bindings.core` (arithmetic, circle fit,
IK with the contour checks, pose update, singularity guard), :mod:`hil.bindings.core_beam`
(the beam-aware centring) and :mod:`hil.bindings.core_nv` (the non-volatile parameter store).
The tests drive the core through them and compare it with the float64 references."""
