"""The pose update of paper §4.4 step 3 in float64 (reference of ``rc_pose_step``).

The moving ring's frame (columns X, Y, Z of ``R``, origin ``p``) is expressed in the fixed ring's
frame.  The ring advances ``delta`` along Z while shifting by ``(dx, dy)`` in its plane:
``w = dx X + dy Y + delta Z``, ``p' = p + w``, ``Z' = sign(delta) w/|w|``, ``X' = (Y × Z')/|.|``,
``Y' = Z' × X'``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def pose_step(
    p: ArrayLike, R: ArrayLike, dx: ArrayLike, dy: ArrayLike, delta: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Vectorised over leading axes: ``p`` (..., 3), ``R`` (..., 3, 3), steps (...) → (p', R')."""
    p_arr = np.asarray(p, dtype=np.float64)
    r_arr = np.asarray(R, dtype=np.float64)
    d = np.stack(
        np.broadcast_arrays(np.asarray(dx, float), np.asarray(dy, float), np.asarray(delta, float)),
        axis=-1,
    )
    w = np.einsum("...ij,...j->...i", r_arr, d)
    p_new = p_arr + w
    z = w / np.linalg.norm(w, axis=-1, keepdims=True)
    z = z * np.where(np.asarray(delta) < 0, -1.0, 1.0)[..., None]
    x = np.cross(r_arr[..., :, 1], z)
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(z, x)
    y = y / np.linalg.norm(y, axis=-1, keepdims=True)
    return p_new, np.stack([x, y, z], axis=-1)
