"""Ultrasonic range sensors (brief §2): three per ring at 90°, 210°, 330° in the ring frame, mounted
at the sensor radius (240 mm) and looking along the ring plane toward the ring centre.

Geometry of one sensor of a ring at pose ``(p, R)`` (world): direction ``e = R (cos θ, sin θ, 0)``,
apex ``q = p + s e``, beam axis ``b = −e``.

Models (``SensorConfig.model``):

* ``"cone"`` (default) — the distance from the apex to the NEAREST surface point inside the beam
  cone (half-angle 12° about ``b``), what a wide ultrasonic beam's first echo measures. The
  nearest point of a cone is the first hit of one of its rays, so the reading is the minimum
  first-hit distance over rays. On a smooth surface that minimum is the unconstrained foot of
  the perpendicular from the apex to the structure when it lies in the cone, else on the cone's
  boundary: the ray set is the axis, the foot direction (when inside) and ``boundary_rays``
  boundary rays with a parabolic refinement of the boundary minimum (exact for the foot case;
  ~1 µm on the boundary). On a rough surface (palm bark) an interior grid of rays every
  ``interior_step_deg`` (2°) is added, each ray's hit refined by one Newton step on the bark,
  and the plain minimum taken: within 0.2 mm of the exact nearest echo for the default bark
  (bark peaks between rays, and the single step).
* ``"beam_axis"`` — the paper's model: the first hit of the beam axis (refined like the cone's
  rays, so the cone's reading never exceeds it).

Readings: true distance + Gaussian noise (σ ``noise_mm``, from the plant's seeded generator),
rounded to ``quantum_mm``; no echo (``echo = False``, value 0) when no surface is in the beam or
the true distance is outside ``[sensor_min, sensor_max]`` of the robot (20–400 mm).

Timing (:class:`SensorSchedule`): each ring's sensors fire in turn, sensor ``k`` at
``phase + k·period/3 + n·period`` (period 60 ms: one reading per sensor every 60 ms, the ring's
three readings 20 ms apart).
"""

# ruff: noqa: N803, N806

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.plant.native import ConeKernel, Native
from ringclimb.hil.plant.params import param
from ringclimb.hil.plant.structures import LocalTube
from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SensorConfig:
    """The ultrasonic model (scenario table ``[sensors]``); geometry and range come from
    :class:`hil.robot.Robot` (``sensor_radius_um``, ``sensor_angles_deg``, ``sensor_min_um``,
    ``sensor_max_um``)."""

    model: str = param("cone", choices=("cone", "beam_axis"),
                       doc="nearest echo in the beam cone, or the paper's beam-axis hit")
    half_angle_deg: float = param(12.0, lo=0.0, hi=45.0, lo_open=True, unit="deg",
                                  doc="beam half-angle")
    noise_mm: float = param(1.0, lo=0.0, hi=50.0, unit="mm", doc="Gaussian noise σ")
    quantum_mm: float = param(0.1, lo=0.001, hi=10.0, unit="mm", doc="reading resolution")
    period_ms: float = param(60.0, lo=3.0, hi=10000.0, unit="ms",
                             doc="time between two readings of one sensor (sensors fire in turn)")
    ring_b_phase_ms: float = param(0.0, lo=0.0, hi=10000.0, unit="ms",
                                   doc="offset of ring B's firing schedule from ring A's")
    boundary_rays: int = param(72, lo=8, hi=3600, doc="rays on the cone's boundary")
    interior_step_deg: float = param(2.0, lo=0.1, hi=12.0, unit="deg",
                                     doc="spacing of the interior rays (rough structures)")
    interior_always: bool = param(False, doc="use the interior rays on smooth structures too")

    @property
    def period_us(self) -> int:
        return int(round(self.period_ms * 1000.0))


@dataclass(frozen=True)
class SensorSchedule:
    """Firing times of one ring's ``n`` sensors: sensor ``k`` at ``phase_us + (j·period)/n`` for
    every integer ``j ≡ k (mod n)`` (integer microseconds)."""

    period_us: int = 60_000
    n: int = 3
    phase_us: int = 0

    def slot_us(self, j: int) -> int:
        return self.phase_us + (j * self.period_us) // self.n

    def fired(self, t0_us: int, t1_us: int) -> list[tuple[int, int]]:
        """``(sensor, fire time)`` for every firing with ``t0 < t ≤ t1``, in time order."""
        if t1_us <= t0_us:
            return []
        # first slot index j with slot_us(j) > t0
        j = ((t0_us - self.phase_us) * self.n) // self.period_us
        while self.slot_us(j) <= t0_us:
            j += 1
        while self.slot_us(j - 1) > t0_us:
            j -= 1
        out = []
        while self.slot_us(j) <= t1_us:
            out.append((j % self.n, self.slot_us(j)))
            j += 1
        return out

    def sensor_at(self, t_us: int) -> int | None:
        """The sensor that fires exactly at ``t_us``, else None."""
        hits = self.fired(t_us - 1, t_us)
        return hits[0][0] if hits else None


def _cone_rays(half_angle_rad: float, n_boundary: int, interior_step_rad: float) -> tuple[
        FloatArray, FloatArray]:
    """Ray coefficients on the basis ``(b, e1, e2)``: boundary ``(n_boundary, 3)`` in azimuth
    order, and interior (the axis first, then rings every ``interior_step``) ``(m, 3)``."""
    psi = 2.0 * math.pi * np.arange(n_boundary) / n_boundary
    st, ct = math.sin(half_angle_rad), math.cos(half_angle_rad)
    boundary = np.stack([np.full(n_boundary, ct), st * np.cos(psi), st * np.sin(psi)], axis=1)
    rows = [np.array([[1.0, 0.0, 0.0]])]
    n_rings = int(math.floor(half_angle_rad / interior_step_rad - 1e-9))
    for j in range(1, n_rings + 1):
        th = j * interior_step_rad
        m = max(6, int(round(2.0 * math.pi * math.sin(th) / interior_step_rad)))
        ps = 2.0 * math.pi * (np.arange(m) + 0.5 * (j % 2)) / m
        rows.append(np.stack([np.full(m, math.cos(th)), math.sin(th) * np.cos(ps),
                              math.sin(th) * np.sin(ps)], axis=1))
    return boundary, np.concatenate(rows)


def _cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors (np.cross is slow on tiny arrays)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


class UltrasonicModel:
    """The sensors of one robot (both rings share the geometry); stateless apart from constants."""

    def __init__(self, robot: Robot, config: SensorConfig | None = None,
                 native: Native | None = None) -> None:
        self.robot = robot
        self.config = config or SensorConfig()
        cfg = self.config
        th = np.deg2rad(np.asarray(robot.sensor_angles_deg, dtype=np.float64))
        self.directions = np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], axis=1)  # ring
        self.mount_radius_m = robot.sensor_radius_um * UM
        self.range_min_m = robot.sensor_min_um * UM
        self.range_max_m = robot.sensor_max_um * UM
        self.half_angle_rad = math.radians(cfg.half_angle_deg)
        self.cos_half = math.cos(self.half_angle_rad)
        step = math.radians(cfg.interior_step_deg)
        self._boundary, self._interior = _cone_rays(self.half_angle_rad, cfg.boundary_rays, step)
        # with interior rays, the boundary at the same spacing
        n_rough = max(12, int(round(2.0 * math.pi * math.sin(self.half_angle_rad) / step)))
        self._boundary_rough = _cone_rays(self.half_angle_rad, n_rough, step)[0]
        self.noise_m = cfg.noise_mm * 1e-3
        self.quantum_m = cfg.quantum_mm * 1e-3
        # the compiled ranges (hil.plant.native), or None: the Python below
        self.native = native
        self._cone = None if native is None else ConeKernel(
            native, self._interior, self._boundary_rough, self._boundary, self.cos_half)

    @property
    def n_sensors(self) -> int:
        return int(self.directions.shape[0])

    def schedule(self, ring: int) -> SensorSchedule:
        """Firing schedule of ring 0 (A) or 1 (B)."""
        phase = 0 if ring == 0 else int(round(self.config.ring_b_phase_ms * 1000.0))
        return SensorSchedule(self.config.period_us, self.n_sensors, phase)

    def apex_and_axis(self, p: FloatArray, R: FloatArray, k: int) -> tuple[FloatArray, FloatArray]:
        """World apex ``q`` and unit beam axis ``b`` of sensor ``k`` of a ring at ``(p, R)``."""
        e = R @ self.directions[k]
        return p + self.mount_radius_m * e, -e

    # ---- true (noise-free) ranges ------------------------------------------------------------
    def true_range(self, tube: LocalTube, p: FloatArray, R: FloatArray, k: int,
                   model: str | None = None) -> float:
        """Geometric range (m) of sensor ``k`` of the ring at ``(p, R)``; NaN when no surface
        is in the beam. ``tube`` is the structure's local model near the ring."""
        q, b = self.apex_and_axis(p, R, k)
        if (model or self.config.model) == "beam_axis":
            steps = 1 if tube.structure.roughness_amplitude > 0.0 else 2
            if self.native is not None:
                return float(self.native.ray_hit(tube, q, b[None, :], steps)[0])
            return float(tube.ray_hit(q, b[None, :], newton_steps=steps)[0])
        if self._cone is not None:
            rough = tube.structure.roughness_amplitude > 0.0 or self.config.interior_always
            v = self._cone.range(tube, q, b, R[:, 2], rough)
            if v is not None:
                return v
        return self._cone_range(tube, q, b, R[:, 2])

    def _cone_range(self, tube: LocalTube, q: FloatArray, b: FloatArray, z: FloatArray) -> float:
        basis = np.stack([b, z, _cross3(b, z)])  # rows: axis, ring normal, third
        rough = tube.structure.roughness_amplitude > 0.0 or self.config.interior_always
        u, rv, rho = tube.radial(q)
        foot = -rv / rho
        foot_in = float(foot @ b) >= self.cos_half
        if rough:
            parts = [self._interior @ basis, self._boundary_rough @ basis]
            if foot_in:
                parts.append(foot[None, :])
            # one Newton step on the bark, as the beam-axis model: the axis is the first ray,
            # so the cone's reading never exceeds the beam axis's
            t = tube.ray_hit(q, np.concatenate(parts), newton_steps=1)
            return math.nan if np.all(np.isnan(t)) else float(np.nanmin(t))
        if foot_in:
            # Smooth surface: the nearest point is the foot of the perpendicular, at the radial
            # distance (divided by the taper's sqrt(1 + r'²)).
            gap = float(rho) - float(tube.surface_radius(u, rv))
            return gap / math.sqrt(1.0 + tube.dr0 * tube.dr0) if gap > 0.0 else 0.0
        D = self._boundary @ basis
        t = tube.cylinder_hit(q, D)
        if np.all(np.isnan(t)):
            return math.nan
        nb = D.shape[0]
        j = int(np.nanargmin(t))
        exact = tube.smooth_cylinder
        for _ in range(4):  # refine the minimum and its neighbours; follow it if it moves
            idx = np.array([(j - 1) % nb, j, (j + 1) % nb])
            f = t[idx] if exact else tube.refine_hit(q, D[idx], t[idx])
            if np.isnan(f[1]) or not (f[1] > f[0] or f[1] > f[2]):
                break
            j = int(idx[0] if f[0] < f[2] else idx[2])
        fm, f0, fp = (float(v) for v in f)
        if math.isnan(f0):
            return float(np.nanmin(f))
        den = fm - 2.0 * f0 + fp
        if math.isfinite(fm) and math.isfinite(fp) and den > 0.0:
            f0 -= (fp - fm) ** 2 / (8.0 * den)
        return f0

    # ---- readings --------------------------------------------------------------------------------
    def measure(self, true_m: float, rng: np.random.Generator) -> tuple[float, bool]:
        """Noisy, quantised reading (m) and echo flag of a true range (one noise draw always,
        so the random stream does not depend on the geometry)."""
        noise = float(rng.normal(0.0, self.noise_m)) if self.noise_m > 0.0 else 0.0
        if not (math.isfinite(true_m) and self.range_min_m <= true_m <= self.range_max_m):
            return 0.0, False
        v = max(true_m + noise, 0.0)
        return round(v / self.quantum_m) * self.quantum_m, True
