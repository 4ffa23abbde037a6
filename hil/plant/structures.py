"""Structures the robot climbs: a centre line ``c(s)`` (``s`` = arc length, m) with a radius
``r(s)`` along it, and the geometric queries the sensors, clamps, collision checks and oracles need.

Frames and conventions
----------------------
World frame, z up; every structure starts at the world origin. ``s`` runs from 0 (bottom) to
``length_m`` (top); outside that range the centre line continues (the first/last segment extended,
or the defining formula evaluated), so queries near the ends never fail. The surface point at
``(s, φ)`` is ``c(s) + r_s(s, φ)(cos φ n1(s) + sin φ n2(s))`` with the normal frame
``n1 = normalise(ref − (ref·t) t)``, ``n2 = t × n1`` (``ref`` is world x, or world y for a
structure whose tangent comes near x) and ``r_s = r(s) + δr(s, φ)`` where ``δr`` is the bark
roughness (zero except on the palm trunk).

* :meth:`Structure.evaluate` — centre, unit tangent ``t = c'``, curvature vector ``k = c''``
  (``|k| = 1/ρ``, ρ the radius of curvature), radius and ``dr/ds``; vectorised over ``s``.
* :meth:`Structure.closest` — the centre-line parameter closest to each point (Newton on
  ``(p − c(s))·t(s) = 0``, unique while the point is nearer the centre line than ρ).
* :meth:`Structure.surface_distance` — radial distance of each point to the surface in the normal
  plane through its closest centre-line point: > 0 in the air, < 0 inside the material. (Equal to
  the Euclidean distance for a smooth tube of constant radius; a taper of slope r' makes it larger
  by ``sqrt(1 + r'²)``, < 1.0001 for the default palm.)
* :meth:`Structure.cross_section` — where the centre line crosses a ring's plane, in ring
  coordinates: the true centre of the structure in that plane (the centring oracle).
* :meth:`Structure.local_tube` — a second-order local model around one centre-line point
  (:class:`LocalTube`), used per tick by the sensors, pads and ring-gap checks because it costs a
  few numpy operations instead of a full evaluation per point. Its error is third order in the
  distance ``u`` along the centre line from its anchor (≈ κτu³/6, 3 µm for the default helix at
  u = 40 mm) on lines, arcs, helices and the palm, but where the curvature jumps (a straight joining
  an arc) it is ``Δκ u²/2`` for the points past the junction: up to 0.3 mm for a 2 m bend over a
  sensor footprint of ±35 mm. The plant re-anchors every ring as it moves.

Kinds (``kind`` in a scenario's ``[structure]`` table): ``straight_tube``, ``tilted_tube``,
``bend``, ``s_bend``, ``helix``, ``palm_trunk``.
"""

# Matrix and vector names follow the maths.
# ruff: noqa: N803, N806

from __future__ import annotations

import dataclasses
import logging
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.plant.params import param
from ringclimb.hil.reference.rotation import axis_angle_deg

FloatArray = NDArray[np.float64]

log = logging.getLogger(__name__)

# Coarse table spacing for closest-point queries without a hint (m).
_COARSE_STEP_M = 0.02
# Extra centre line sampled beyond each end in the coarse table and the palm's arc-length table.
_END_MARGIN_M = 1.0
# Newton on the closest point: stop when every step is below this (m).
_NEWTON_TOL_M = 1e-13


@dataclass(frozen=True)
class CentreLineSample:
    """The centre line at parameters ``s`` (leading shape ``S``)."""

    s: FloatArray  # S
    centre: FloatArray  # S + (3,)
    tangent: FloatArray  # S + (3,), unit
    curvature: FloatArray  # S + (3,), c''(s), normal to the tangent, |k| = 1/ρ
    radius: FloatArray  # S, smooth radius r(s)
    radius_slope: FloatArray  # S, dr/ds


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.einsum("...i,...i->...", a, b)


@dataclass(frozen=True)
class Structure(ABC):
    """A centre line with a radius along it (see the module docstring). Subclasses are frozen
    dataclasses whose fields are the scenario parameters."""

    kind: ClassVar[str] = ""
    _cache: dict[str, Any] = field(
        default_factory=dict, init=False, repr=False, compare=False, hash=False
    )

    # ---- per-kind definition -------------------------------------------------------------
    @property
    @abstractmethod
    def length(self) -> float:
        """Arc length of the structure (m)."""

    @abstractmethod
    def _eval(self, s: FloatArray) -> tuple[FloatArray, ...]:
        """``(centre, tangent, curvature, radius, radius_slope)`` at a 1-D array ``s``."""

    def roughness(self, s: ArrayLike, phi: ArrayLike) -> FloatArray:
        """Radial perturbation ``δr(s, φ)`` of the surface (m); zero for smooth structures."""
        return np.zeros(np.broadcast_shapes(np.shape(s), np.shape(phi)))

    @property
    def roughness_amplitude(self) -> float:
        """A bound on ``|δr|`` (m)."""
        return 0.0

    def describe(self) -> str:
        return f"{self.kind} (length {self.length:.2f} m)"

    # ---- common queries ------------------------------------------------------------------
    def evaluate(self, s: ArrayLike) -> CentreLineSample:
        s_arr = np.asarray(s, dtype=np.float64)
        flat = s_arr.reshape(-1)
        c, t, k, r, dr = self._eval(flat)
        shp = s_arr.shape
        return CentreLineSample(
            s=s_arr, centre=c.reshape(shp + (3,)), tangent=t.reshape(shp + (3,)),
            curvature=k.reshape(shp + (3,)), radius=r.reshape(shp), radius_slope=dr.reshape(shp),
        )

    def centre(self, s: ArrayLike) -> FloatArray:
        """Centre-line points ``c(s)`` (m), shape ``S + (3,)``."""
        return self.evaluate(s).centre

    def tangent(self, s: ArrayLike) -> FloatArray:
        """Unit tangents ``c'(s)``, shape ``S + (3,)``."""
        return self.evaluate(s).tangent

    def curvature_vector(self, s: ArrayLike) -> FloatArray:
        """``c''(s)`` (1/m), shape ``S + (3,)``."""
        return self.evaluate(s).curvature

    def curvature(self, s: ArrayLike) -> FloatArray:
        """``κ(s) = |c''(s)|`` (1/m)."""
        return np.linalg.norm(self.curvature_vector(s), axis=-1)

    def radius(self, s: ArrayLike) -> FloatArray:
        """Smooth radius ``r(s)`` (m), without roughness."""
        return self.evaluate(s).radius

    @property
    def reference_axis(self) -> FloatArray:
        """The world vector the normal frame's ``n1`` is projected from."""
        ref = self._cache.get("ref")
        if ref is None:
            s = np.linspace(0.0, self.length, 101)
            t = self.tangent(s)
            ref = np.array([1.0, 0.0, 0.0])
            if np.max(np.abs(t[:, 0])) > 0.9:
                ref = np.array([0.0, 1.0, 0.0])
            self._cache["ref"] = ref
        return ref

    def normal_frame_from_tangent(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        ref = self.reference_axis
        n1 = _unit(ref - _dot(t, ref)[..., None] * t)
        return n1, np.cross(t, n1)

    def normal_frame(self, s: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``(n1, n2)`` at ``s``, each ``S + (3,)`` (the frame in which φ is measured)."""
        return self.normal_frame_from_tangent(self.tangent(s))

    def surface_point(self, s: ArrayLike, phi: ArrayLike) -> FloatArray:
        """The surface point at ``(s, φ)`` (roughness included), shape ``broadcast + (3,)``."""
        s_arr, phi_arr = np.broadcast_arrays(np.asarray(s, float), np.asarray(phi, float))
        ev = self.evaluate(s_arr)
        n1, n2 = self.normal_frame_from_tangent(ev.tangent)
        rs = ev.radius + self.roughness(s_arr, phi_arr)
        radial = np.cos(phi_arr)[..., None] * n1 + np.sin(phi_arr)[..., None] * n2
        return ev.centre + rs[..., None] * radial

    def _coarse(self) -> tuple[FloatArray, FloatArray]:
        tab = self._cache.get("coarse")
        if tab is None:
            n = int(math.ceil((self.length + 2 * _END_MARGIN_M) / _COARSE_STEP_M)) + 1
            s = np.linspace(-_END_MARGIN_M, self.length + _END_MARGIN_M, n)
            tab = (s, self.centre(s))
            self._cache["coarse"] = tab
        return tab

    def closest(
        self, points: ArrayLike, s_hint: ArrayLike | None = None, max_iter: int = 30
    ) -> FloatArray:
        """Centre-line parameter closest to each point, shape ``S`` for points ``S + (3,)``.

        Without ``s_hint`` a coarse table (2 cm) gives the start; with it, Newton starts there
        (a previous answer for a point that moved a little). Newton on
        ``g(s) = (p − c(s))·t(s)``, ``g' = −1 + (p − c)·k``.
        """
        P = np.asarray(points, dtype=np.float64)
        shp = P.shape[:-1]
        flat = P.reshape(-1, 3)
        if s_hint is None:
            s_tab, c_tab = self._coarse()
            s = np.empty(flat.shape[0])
            for lo in range(0, flat.shape[0], 2048):
                blk = flat[lo:lo + 2048]
                d2 = np.sum((blk[:, None, :] - c_tab[None, :, :]) ** 2, axis=-1)
                s[lo:lo + 2048] = s_tab[np.argmin(d2, axis=1)]
        else:
            s = np.array(np.broadcast_to(np.asarray(s_hint, float), shp), dtype=np.float64)
            s = s.reshape(-1)
        for _ in range(max_iter):
            c, t, k, _r, _dr = self._eval(s)
            w = flat - c
            g = _dot(w, t)
            gp = np.maximum(1.0 - _dot(w, k), 0.2)
            ds = np.clip(g / gp, -0.25, 0.25)
            s = s + ds
            if np.max(np.abs(ds), initial=0.0) < _NEWTON_TOL_M:
                break
        return s.reshape(shp)

    def surface_distance(self, points: ArrayLike, s_hint: ArrayLike | None = None) -> FloatArray:
        """Radial distance of each point to the surface (m): > 0 in the air, < 0 inside."""
        P = np.asarray(points, dtype=np.float64)
        s = self.closest(P, s_hint)
        ev = self.evaluate(s)
        rv = P - ev.centre
        rho = np.linalg.norm(rv, axis=-1)
        rs = ev.radius
        if self.roughness_amplitude > 0.0:
            n1, n2 = self.normal_frame_from_tangent(ev.tangent)
            phi = np.arctan2(_dot(rv, n2), _dot(rv, n1))
            rs = rs + self.roughness(s, phi)
        return rho - rs

    def plane_crossing(
        self, origin: ArrayLike, normal: ArrayLike, s_hint: ArrayLike | None = None,
        max_iter: int = 30,
    ) -> FloatArray:
        """Parameter ``s`` where the centre line crosses the plane through ``origin`` with unit
        ``normal`` (each ``S + (3,)``), nearest ``s_hint`` (default: closest to the origin)."""
        o = np.asarray(origin, dtype=np.float64)
        n = np.asarray(normal, dtype=np.float64)
        shp = o.shape[:-1]
        o2, n2 = o.reshape(-1, 3), np.broadcast_to(n, o.shape).reshape(-1, 3)
        s = (self.closest(o, s_hint) if s_hint is None else
             np.array(np.broadcast_to(np.asarray(s_hint, float), shp), dtype=np.float64))
        s = s.reshape(-1)
        for _ in range(max_iter):
            c, t, _k, _r, _dr = self._eval(s)
            f = _dot(c - o2, n2)
            fp = _dot(t, n2)
            fp = np.where(np.abs(fp) < 0.2, np.copysign(0.2, fp), fp)
            ds = np.clip(-f / fp, -0.25, 0.25)
            s = s + ds
            if np.max(np.abs(ds), initial=0.0) < _NEWTON_TOL_M:
                break
        return s.reshape(shp)

    def cross_section(
        self, p: ArrayLike, R: ArrayLike, s_hint: ArrayLike | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """The centre line's crossing of the ring plane of pose ``(p, R)`` (ring centre and axes
        in the world), in ring coordinates ``(x, y, z≈0)`` (m), and its parameter ``s``.

        ``hypot(x, y)`` is the ring's true centring error."""
        p_arr = np.asarray(p, dtype=np.float64)
        R_arr = np.asarray(R, dtype=np.float64)
        s = self.plane_crossing(p_arr, R_arr[..., :, 2], s_hint)
        c = self.centre(s)
        local = np.einsum("...ji,...j->...i", R_arr, c - p_arr)
        return local, s

    def local_tube(self, s0: float) -> LocalTube:
        """The second-order local model anchored at ``s0`` (see :class:`LocalTube`)."""
        c, t, k, r, dr = self._eval(np.array([float(s0)]))
        n1, n2 = self.normal_frame_from_tangent(t[0])
        return LocalTube(structure=self, s0=float(s0), c0=c[0], t0=t[0], k0=k[0],
                         r0=float(r[0]), dr0=float(dr[0]), n1=n1, n2=n2)

    def sample_range(self, step_m: float = 0.01) -> FloatArray:
        n = int(math.ceil(self.length / step_m)) + 1
        return np.linspace(0.0, self.length, n)

    def radius_range(self) -> tuple[float, float]:
        """Smallest and largest smooth radius over ``[0, length]`` (m)."""
        r = self.radius(self.sample_range())
        return float(r.min()), float(r.max())

    def min_curvature_radius(self) -> float:
        """Smallest radius of curvature of the centre line over ``[0, length]`` (m; inf if
        straight)."""
        kap = float(np.max(self.curvature(self.sample_range(0.005))))
        return math.inf if kap < 1e-12 else 1.0 / kap


# --------------------------------------------------------------------------------------------
# Local second-order model
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LocalTube:
    """The structure near ``s0``: centre line ``C(u) = c0 + t0 u + k0 u²/2`` (``u = s − s0``),
    radius ``r0 + dr0 u`` plus the structure's roughness, with the bark angle φ measured in the
    normal frame ``(n1, n2)`` at ``s0`` (the frame twists by < 10⁻⁴ rad over a sensor footprint
    on the palm, so this matches :meth:`Structure.surface_distance`).

    Points are mapped to ``u`` by projecting on ``t0`` and one Newton step on
    ``(x − C(u))·C'(u) = 0`` (their radial distance is then exact to second order in the step).
    """

    structure: Structure
    s0: float
    c0: FloatArray
    t0: FloatArray
    k0: FloatArray
    r0: float
    dr0: float
    n1: FloatArray
    n2: FloatArray
    _kk: float = field(init=False, repr=False, compare=False)
    _smooth: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        kk = float(self.k0 @ self.k0)
        object.__setattr__(self, "_kk", kk)
        object.__setattr__(self, "_smooth", self.dr0 == 0.0 and kk == 0.0
                           and self.structure.roughness_amplitude == 0.0)

    @property
    def smooth_cylinder(self) -> bool:
        """True when the model is exactly a circular cylinder (straight, constant, no bark)."""
        return self._smooth

    def radial(self, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(u, radial vector x − C(u), its length)`` for points ``(..., 3)``."""
        t0, k0 = self.t0, self.k0
        w = x - self.c0
        u0 = w @ t0
        kk = self._kk
        if kk == 0.0:
            rv = w - u0[..., None] * t0
            return u0, rv, np.sqrt(np.einsum("...i,...i->...", rv, rv))
        wk = w @ k0
        u2 = u0 * u0
        u = u0 + u0 * (wk - 0.5 * kk * u2) / np.maximum(1.0 + 1.5 * kk * u2 - wk, 0.2)
        rv = w - u[..., None] * (t0 + (0.5 * u)[..., None] * k0)
        return u, rv, np.sqrt(np.einsum("...i,...i->...", rv, rv))

    def surface_radius(self, u: FloatArray, rv: FloatArray) -> FloatArray:
        """Radius of the surface at ``u`` in the direction of the radial vector ``rv``."""
        r = self.r0 + self.dr0 * u
        st = self.structure
        if st.roughness_amplitude > 0.0:
            phi = np.arctan2(rv @ self.n2, rv @ self.n1)
            r = r + st.roughness(self.s0 + u, phi)
        return r

    def signed_distance(self, x: ArrayLike, bark: bool = True) -> FloatArray:
        """Radial distance to the surface (m), > 0 in the air; points ``(..., 3)``. With
        ``bark=False`` to the smooth surface (radius ``r0 + dr0 u``)."""
        X = np.asarray(x, dtype=np.float64)
        u, rv, rho = self.radial(X)
        if not bark:
            return rho - (self.r0 + self.dr0 * u)
        return rho - self.surface_radius(u, rv)

    def cylinder_hit(self, q: FloatArray, D: FloatArray) -> FloatArray:
        """First hit of unit rays ``q + t D`` on the tangent cylinder (axis ``c0 + t0 u``,
        radius ``r0``) in closed form; NaN where a ray misses, 0 for a ray starting inside."""
        t0 = self.t0
        w = q - self.c0
        wp = w - (w @ t0) * t0 if w.ndim == 1 else w - (w @ t0)[..., None] * t0
        Dp = D - (D @ t0)[..., None] * t0
        a = np.einsum("...i,...i->...", Dp, Dp)
        b = Dp @ wp if wp.ndim == 1 else np.einsum("...i,...i->...", wp, Dp)
        c = np.einsum("...i,...i->...", wp, wp) - self.r0 * self.r0
        disc = b * b - a * c
        with np.errstate(invalid="ignore", divide="ignore"):
            t = (-b - np.sqrt(disc)) / a
        ok = (disc >= 0.0) & (a > 1e-12) & (t >= 0.0)
        return np.where(c <= 0.0, 0.0, np.where(ok, t, np.nan))

    def refine_hit(self, q: FloatArray, D: FloatArray, t: FloatArray,
                   newton_steps: int = 2) -> FloatArray:
        """Newton along the rays on the local model's signed distance, from ray distances
        ``t`` (a tangent-cylinder hit); steps limited to 10 mm, NaN stays NaN."""
        for _ in range(newton_steps):
            x = q + t[..., None] * D
            u, rv, rho = self.radial(x)
            g = rho - self.surface_radius(u, rv)
            with np.errstate(invalid="ignore", divide="ignore"):
                dg = np.einsum("...i,...i->...", rv, D) / rho
            step = np.where(dg < -0.05, -g / np.where(dg < -0.05, dg, -1.0), 0.0)
            t = np.maximum(t + np.clip(step, -0.01, 0.01), 0.0)
        return t

    def ray_hit(self, q: ArrayLike, D: ArrayLike, newton_steps: int = 2) -> FloatArray:
        """Distance along unit rays ``q + t D`` to the first surface crossing (m), NaN where a ray
        misses; 0 for a ray starting inside the material. ``q`` ``(3,)`` or ``(..., 3)``,
        ``D`` ``(..., 3)``: the tangent-cylinder hit refined by :meth:`refine_hit` (exact, no
        refinement, on a smooth straight tube)."""
        q_arr = np.asarray(q, dtype=np.float64)
        D_arr = np.asarray(D, dtype=np.float64)
        t = self.cylinder_hit(q_arr, D_arr)
        if self.smooth_cylinder:
            return t
        return self.refine_hit(q_arr, D_arr, t, newton_steps)


# --------------------------------------------------------------------------------------------
# Piecewise lines and arcs
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Segment:
    length: float
    curvature: float  # 1/m; 0 for a straight
    bend_dir: FloatArray | None = None  # unit, normal to the tangent: toward the arc's centre


class _Path:
    """Lines and arcs joined with continuous tangents, evaluated in closed form."""

    def __init__(self, start: FloatArray, direction: FloatArray, segments: list[_Segment]) -> None:
        P = np.asarray(start, dtype=np.float64)
        T = _unit(np.asarray(direction, dtype=np.float64))
        starts, kap, Ps, Ts, Ns = [], [], [], [], []
        s = 0.0
        # A normal for the straights (any, unused: curvature 0).
        aux = np.array([1.0, 0.0, 0.0]) if abs(T[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        for seg in segments:
            if seg.curvature > 0.0:
                assert seg.bend_dir is not None
                N = _unit(seg.bend_dir - (seg.bend_dir @ T) * T)
            else:
                N = _unit(aux - (aux @ T) * T)
            starts.append(s)
            kap.append(seg.curvature)
            Ps.append(P)
            Ts.append(T)
            Ns.append(N)
            c, t = self._local(P, T, N, seg.curvature, seg.length)
            P, T = c, _unit(t)
            s += seg.length
        self.starts = np.array(starts)
        self.kap = np.array(kap)
        self.P = np.array(Ps)
        self.T = np.array(Ts)
        self.N = np.array(Ns)
        self.length = s
        self.end = P
        self.end_tangent = T

    @staticmethod
    def _local(
        P: FloatArray, T: FloatArray, N: FloatArray, kap: float, u: float
    ) -> tuple[FloatArray, FloatArray]:
        if kap == 0.0:
            return P + u * T, T
        return (P + math.sin(kap * u) / kap * T + (1.0 - math.cos(kap * u)) / kap * N,
                math.cos(kap * u) * T + math.sin(kap * u) * N)

    def eval(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.starts.size == 1:
            idx = np.zeros(s.shape, dtype=np.intp)
        else:
            idx = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0,
                          self.starts.size - 1)
        u = s - self.starts[idx]
        kap = self.kap[idx]
        P, T, N = self.P[idx], self.T[idx], self.N[idx]
        ku = kap * u
        a = u * np.sinc(ku / np.pi)
        h = np.sinc(ku / (2.0 * np.pi))
        b = 0.5 * kap * u * u * h * h
        cs, sn = np.cos(ku), np.sin(ku)
        c = P + a[:, None] * T + b[:, None] * N
        t = cs[:, None] * T + sn[:, None] * N
        k = kap[:, None] * (cs[:, None] * N - sn[:, None] * T)
        return c, t, k


def _horizontal(azimuth_deg: float) -> FloatArray:
    a = math.radians(azimuth_deg)
    return np.array([math.cos(a), math.sin(a), 0.0])


def _tilted_axis(tilt_deg: float, azimuth_deg: float) -> FloatArray:
    """World z tilted by ``tilt_deg`` toward the horizontal direction at ``azimuth_deg``."""
    a, t = math.radians(azimuth_deg), math.radians(tilt_deg)
    return np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t)])


@dataclass(frozen=True)
class _PathStructure(Structure):
    """A structure of constant radius whose centre line is a :class:`_Path`."""

    def _path(self) -> _Path:
        path = self._cache.get("path")
        if path is None:
            path = self._build_path()
            self._cache["path"] = path
        return path

    @abstractmethod
    def _build_path(self) -> _Path: ...

    @property
    def length(self) -> float:
        return self._path().length

    def _eval(self, s: FloatArray) -> tuple[FloatArray, ...]:
        c, t, k = self._path().eval(s)
        r = np.full(s.shape, self.radius_m)  # type: ignore[attr-defined]
        return c, t, k, r, np.zeros(s.shape)

    def min_curvature_radius(self) -> float:
        kap = float(self._path().kap.max())
        return math.inf if kap == 0.0 else 1.0 / kap


RADIUS_DOC = "tube radius (the pads must reach it and the ring must clear it)"


@dataclass(frozen=True)
class StraightTube(_PathStructure):
    """A vertical tube."""

    kind: ClassVar[str] = "straight_tube"
    radius_m: float = param(0.15, lo=0.0, lo_open=True, unit="m", doc=RADIUS_DOC)
    length_m: float = param(6.0, lo=1.0, hi=100.0, unit="m", doc="tube length")

    def _build_path(self) -> _Path:
        return _Path(np.zeros(3), np.array([0.0, 0.0, 1.0]), [_Segment(self.length_m, 0.0)])

    def describe(self) -> str:
        return f"straight tube r = {self.radius_m * 1e3:.0f} mm, {self.length_m:.1f} m"


@dataclass(frozen=True)
class TiltedTube(_PathStructure):
    """A straight tube leaning ``tilt_deg`` from vertical toward ``azimuth_deg`` (i.e. rotated by
    the tilt about the horizontal axis at ``azimuth_deg + 90°``)."""

    kind: ClassVar[str] = "tilted_tube"
    radius_m: float = param(0.15, lo=0.0, lo_open=True, unit="m", doc=RADIUS_DOC)
    length_m: float = param(6.0, lo=1.0, hi=100.0, unit="m", doc="tube length")
    tilt_deg: float = param(20.0, lo=0.0, hi=90.0, unit="deg", doc="angle from vertical")
    azimuth_deg: float = param(0.0, lo=-360.0, hi=360.0, unit="deg",
                               doc="horizontal direction the tube leans toward (from world x)")

    def _build_path(self) -> _Path:
        return _Path(np.zeros(3), _tilted_axis(self.tilt_deg, self.azimuth_deg),
                     [_Segment(self.length_m, 0.0)])

    def describe(self) -> str:
        return (f"tilted tube r = {self.radius_m * 1e3:.0f} mm, {self.tilt_deg:g}° toward "
                f"{self.azimuth_deg:g}°, {self.length_m:.1f} m")


@dataclass(frozen=True)
class Bend(_PathStructure):
    """Vertical straight, an arc of ``bend_deg`` and ``bend_radius_m`` bending toward the
    horizontal direction ``azimuth_deg``, then a straight."""

    kind: ClassVar[str] = "bend"
    radius_m: float = param(0.15, lo=0.0, lo_open=True, unit="m", doc=RADIUS_DOC)
    bend_deg: float = param(30.0, lo=0.0, hi=90.0, lo_open=True, unit="deg", doc="bend angle")
    bend_radius_m: float = param(2.0, lo=0.0, lo_open=True, unit="m",
                                 doc="radius of curvature of the bend's centre line")
    straight_before_m: float = param(1.5, lo=0.0, hi=50.0, unit="m", doc="straight below the bend")
    straight_after_m: float = param(3.0, lo=0.0, hi=50.0, unit="m", doc="straight above the bend")
    azimuth_deg: float = param(0.0, lo=-360.0, hi=360.0, unit="deg",
                               doc="horizontal direction the tube bends toward")

    @property
    def arc_length_m(self) -> float:
        return self.bend_radius_m * math.radians(self.bend_deg)

    def _build_path(self) -> _Path:
        n = _horizontal(self.azimuth_deg)
        return _Path(np.zeros(3), np.array([0.0, 0.0, 1.0]), [
            _Segment(self.straight_before_m, 0.0),
            _Segment(self.arc_length_m, 1.0 / self.bend_radius_m, n),
            _Segment(self.straight_after_m, 0.0),
        ])

    def describe(self) -> str:
        return (f"{self.bend_deg:g}° bend, bend radius {self.bend_radius_m:g} m, "
                f"r = {self.radius_m * 1e3:.0f} mm")


@dataclass(frozen=True)
class SBend(_PathStructure):
    """Vertical straight, an arc toward ``azimuth_deg``, an optional straight, an arc of the same
    angle back (the tube ends parallel to where it started, offset sideways), a straight."""

    kind: ClassVar[str] = "s_bend"
    radius_m: float = param(0.15, lo=0.0, lo_open=True, unit="m", doc=RADIUS_DOC)
    bend_deg: float = param(20.0, lo=0.0, hi=90.0, lo_open=True, unit="deg",
                            doc="angle of each arc")
    bend_radius_m: float = param(2.0, lo=0.0, lo_open=True, unit="m",
                                 doc="radius of curvature of both arcs")
    straight_before_m: float = param(1.5, lo=0.0, hi=50.0, unit="m", doc="straight below")
    straight_between_m: float = param(0.3, lo=0.0, hi=50.0, unit="m",
                                      doc="straight between the arcs")
    straight_after_m: float = param(2.0, lo=0.0, hi=50.0, unit="m", doc="straight above")
    azimuth_deg: float = param(0.0, lo=-360.0, hi=360.0, unit="deg",
                               doc="horizontal direction of the first arc")

    @property
    def arc_length_m(self) -> float:
        return self.bend_radius_m * math.radians(self.bend_deg)

    def _build_path(self) -> _Path:
        n = _horizontal(self.azimuth_deg)
        k = 1.0 / self.bend_radius_m
        return _Path(np.zeros(3), np.array([0.0, 0.0, 1.0]), [
            _Segment(self.straight_before_m, 0.0),
            _Segment(self.arc_length_m, k, n),
            _Segment(self.straight_between_m, 0.0),
            _Segment(self.arc_length_m, k, -n),
            _Segment(self.straight_after_m, 0.0),
        ])

    def describe(self) -> str:
        return (f"S-bend 2 × {self.bend_deg:g}°, bend radius {self.bend_radius_m:g} m, "
                f"r = {self.radius_m * 1e3:.0f} mm")


# --------------------------------------------------------------------------------------------
# Helix
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Helix(Structure):
    """A tube whose centre line is a right-handed helix about a vertical axis, after a straight
    lead-in of ``straight_before_m`` along the helix's starting tangent (so a robot can be set
    up on a straight piece). With ``σ = s − straight_before_m ≥ 0``:
    ``c = c0 + (a cos ωσ − a, a sin ωσ, b ω σ)``, ``a`` the helix radius, ``b = pitch/2π``,
    ``ω = 1/√(a² + b²)``. Curvature ``a/(a² + b²)`` (radius 3.34 m for the defaults), torsion
    ``b/(a² + b²)``; the tangent leans ``atan(a/b)`` (17.4°) from vertical all along."""

    kind: ClassVar[str] = "helix"
    radius_m: float = param(0.15, lo=0.0, lo_open=True, unit="m", doc=RADIUS_DOC)
    helix_radius_m: float = param(0.3, lo=0.0, lo_open=True, hi=10.0, unit="m",
                                  doc="radius of the helix the centre line winds on")
    pitch_m: float = param(6.0, lo=0.0, lo_open=True, hi=100.0, unit="m",
                           doc="rise per turn of the centre line")
    length_m: float = param(6.0, lo=1.0, hi=100.0, unit="m", doc="arc length of the helix")
    straight_before_m: float = param(1.0, lo=0.0, hi=50.0, unit="m",
                                     doc="straight lead-in along the helix's first tangent")

    @property
    def length(self) -> float:
        return self.straight_before_m + self.length_m

    def _consts(self) -> tuple[float, float, float]:
        a = self.helix_radius_m
        b = self.pitch_m / (2.0 * math.pi)
        return a, b, 1.0 / math.hypot(a, b)

    def _eval(self, s: FloatArray) -> tuple[FloatArray, ...]:
        a, b, w = self._consts()
        sig = s - self.straight_before_m
        lead = sig < 0.0
        th = w * np.maximum(sig, 0.0)
        cs, sn = np.cos(th), np.sin(th)
        c = np.stack([a * cs - a, a * sn, b * th], axis=-1)
        t = np.stack([-a * w * sn, a * w * cs, np.full(s.shape, b * w)], axis=-1)
        k = np.stack([-a * w * w * cs, -a * w * w * sn, np.zeros(s.shape)], axis=-1)
        if lead.any():
            c = np.where(lead[:, None], sig[:, None] * t, c)
            k = np.where(lead[:, None], 0.0, k)
        c = c + self._origin()
        return c, t, k, np.full(s.shape, self.radius_m), np.zeros(s.shape)

    def _origin(self) -> FloatArray:
        """Where the helix starts, so that the lead-in starts at the world origin."""
        a, b, w = self._consts()
        return self.straight_before_m * np.array([0.0, a * w, b * w])

    def min_curvature_radius(self) -> float:
        a, b, _ = self._consts()
        return (a * a + b * b) / a

    def describe(self) -> str:
        return (f"helix a = {self.helix_radius_m:g} m, pitch {self.pitch_m:g} m "
                f"(curvature radius {self.min_curvature_radius():.2f} m) after a "
                f"{self.straight_before_m:g} m lead-in, r = {self.radius_m * 1e3:.0f} mm")


# --------------------------------------------------------------------------------------------
# Palm trunk
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PalmTrunk(Structure):
    """A palm trunk: taper, lean, bow and bark roughness.

    Along the lean axis ``d`` (world z tilted by ``lean_deg`` toward ``lean_azimuth_deg``) at
    height ``h``: ``c(h) = h d + bow_m sin(π h / bow_length_m) e`` with ``e`` the horizontal
    direction ``bow_azimuth_deg`` made normal to ``d`` (one half-wave over ``bow_length_m``: a
    smooth sideways curve; radius of curvature ``bow_length²/(π² bow_m)`` = 16 m for the
    defaults). The arc length ``s(h)`` is tabulated (Simpson, 1 cm) and inverted by cubic
    Hermite interpolation (exact slopes at the nodes: |c'(s)| = 1 to ~1e-10).

    Radius ``r = radius_base_m`` at h = 0 tapering linearly to ``radius_top_m`` at
    ``taper_height_m`` and constant above. Bark: ``δr(s, φ) = Σ_k a_k cos(m_k φ + 2π s/λ_k + ψ_k)``
    with ``roughness_modes`` terms drawn from ``roughness_seed``: wavelengths around (``2π r/m_k``)
    and along (``λ_k``) log-uniform in ``[roughness_wavelength_min_mm, ..._max_mm]``, amplitudes
    proportional to the shorter wavelength of each mode (a rough surface is gentler at short
    wavelengths) and scaled so that ``Σ a_k = roughness_mm``: ``|δr|`` never exceeds it.
    """

    kind: ClassVar[str] = "palm_trunk"
    length_m: float = param(5.0, lo=1.0, hi=60.0, unit="m", doc="trunk length along its lean axis")
    radius_base_m: float = param(0.18, lo=0.0, lo_open=True, unit="m", doc="radius at the base")
    radius_top_m: float = param(0.14, lo=0.0, lo_open=True, unit="m",
                                doc="radius at taper_height_m and above")
    taper_height_m: float = param(4.0, lo=0.0, lo_open=True, hi=60.0, unit="m",
                                  doc="height over which the radius tapers")
    lean_deg: float = param(4.0, lo=0.0, hi=45.0, unit="deg", doc="lean from vertical")
    lean_azimuth_deg: float = param(0.0, lo=-360.0, hi=360.0, unit="deg",
                                    doc="horizontal direction of the lean")
    bow_m: float = param(0.10, lo=0.0, hi=2.0, unit="m", doc="sideways bow amplitude")
    bow_length_m: float = param(4.0, lo=0.5, hi=100.0, unit="m",
                                doc="half-wavelength of the bow (one sine hump over it)")
    bow_azimuth_deg: float = param(90.0, lo=-360.0, hi=360.0, unit="deg",
                                   doc="horizontal direction of the bow")
    roughness_mm: float = param(3.0, lo=0.0, hi=20.0, unit="mm",
                                doc="bark roughness: bound on the radial perturbation")
    roughness_wavelength_min_mm: float = param(8.0, lo=1.0, hi=1000.0, unit="mm",
                                               doc="shortest bark wavelength")
    roughness_wavelength_max_mm: float = param(60.0, lo=1.0, hi=1000.0, unit="mm",
                                               doc="longest bark wavelength")
    roughness_modes: int = param(12, lo=1, hi=200, doc="number of sinusoidal bark modes")
    roughness_seed: int = param(1, lo=0, hi=2**63 - 1, doc="seed of the bark pattern")

    def __post_init__(self) -> None:
        if self.roughness_wavelength_min_mm > self.roughness_wavelength_max_mm:
            raise ValueError(
                f"roughness_wavelength_min_mm ({self.roughness_wavelength_min_mm:g}) must not "
                f"exceed roughness_wavelength_max_mm ({self.roughness_wavelength_max_mm:g})")

    @property
    def length(self) -> float:
        return self.length_m

    def _axes(self) -> tuple[FloatArray, FloatArray, float]:
        d = _tilted_axis(self.lean_deg, self.lean_azimuth_deg)
        e = _horizontal(self.bow_azimuth_deg)
        e = e - (e @ d) * d
        n = float(np.linalg.norm(e))
        if n < 1e-9:  # the bow direction is along the lean: bow sideways to it instead
            e = np.cross(d, _horizontal(self.lean_azimuth_deg + 90.0))
            n = float(np.linalg.norm(e))
        return d, e / n, math.pi / self.bow_length_m

    def _speed(self, h: FloatArray) -> FloatArray:
        """``|dc/dh|``."""
        _, _, w = self._axes()
        return np.sqrt(1.0 + (self.bow_m * w * np.cos(w * h)) ** 2)

    def _table(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Nodes ``(s_k, h_k, dh/ds_k)`` every 1 cm of height (Simpson per interval)."""
        tab = self._cache.get("arc")
        if tab is None:
            lo, hi = -_END_MARGIN_M, self.length_m + _END_MARGIN_M
            n = int(math.ceil((hi - lo) / 0.01)) + 1
            h = np.linspace(lo, hi, n)
            dh = h[1] - h[0]
            sp = self._speed
            seg = dh / 6.0 * (sp(h[:-1]) + 4.0 * sp(h[:-1] + 0.5 * dh) + sp(h[1:]))
            s_of_h = np.concatenate([[0.0], np.cumsum(seg)])
            k0 = int(np.argmin(np.abs(h)))  # the node at h = 0
            s_of_h -= s_of_h[k0]
            tab = (s_of_h, h, 1.0 / sp(h))
            self._cache["arc"] = tab
        return tab

    def height_of(self, s: ArrayLike) -> FloatArray:
        """Height ``h`` along the lean axis at arc length ``s`` (cubic Hermite interpolation of
        the tabulated inverse, with the exact slopes ``dh/ds = 1/|dc/dh|`` at the nodes)."""
        s_tab, h_tab, m_tab = self._table()
        s_arr = np.asarray(s, dtype=np.float64)
        k = np.clip(np.searchsorted(s_tab, s_arr, side="right") - 1, 0, s_tab.size - 2)
        s0, s1 = s_tab[k], s_tab[k + 1]
        d = s1 - s0
        t = (s_arr - s0) / d
        t2, t3 = t * t, t * t * t
        return ((2 * t3 - 3 * t2 + 1) * h_tab[k] + (t3 - 2 * t2 + t) * d * m_tab[k]
                + (-2 * t3 + 3 * t2) * h_tab[k + 1] + (t3 - t2) * d * m_tab[k + 1])

    def _eval(self, s: FloatArray) -> tuple[FloatArray, ...]:
        d, e, w = self._axes()
        h = self.height_of(s)
        A = self.bow_m
        sn, cs = np.sin(w * h), np.cos(w * h)
        c = h[:, None] * d + (A * sn)[:, None] * e
        cu = d + (A * w * cs)[:, None] * e
        cuu = (-A * w * w * sn)[:, None] * e
        speed = np.sqrt(1.0 + (A * w * cs) ** 2)
        t = cu / speed[:, None]
        k = (cuu - _dot(cuu, t)[:, None] * t) / (speed * speed)[:, None]
        slope = (self.radius_top_m - self.radius_base_m) / self.taper_height_m
        frac = np.clip(h / self.taper_height_m, 0.0, 1.0)
        r = self.radius_base_m + (self.radius_top_m - self.radius_base_m) * frac
        dr = np.where((h > 0.0) & (h < self.taper_height_m), slope, 0.0) / speed
        return c, t, k, r, dr

    def _modes(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        modes = self._cache.get("modes")
        if modes is None:
            rng = np.random.default_rng(self.roughness_seed)
            n = self.roughness_modes
            lo = math.log(self.roughness_wavelength_min_mm * 1e-3)
            hi = math.log(self.roughness_wavelength_max_mm * 1e-3)
            lam_along = np.exp(rng.uniform(lo, hi, n))
            lam_around = np.exp(rng.uniform(lo, hi, n))
            m = np.maximum(1.0, np.rint(2.0 * math.pi * self.radius_base_m / lam_around))
            sign = rng.choice([-1.0, 1.0], n)
            phase = rng.uniform(0.0, 2.0 * math.pi, n)
            weight = np.minimum(lam_along, 2.0 * math.pi * self.radius_base_m / m)
            amp = self.roughness_mm * 1e-3 * weight / weight.sum()
            modes = (amp, m, sign * 2.0 * math.pi / lam_along, phase)
            self._cache["modes"] = modes
        return modes

    @property
    def roughness_amplitude(self) -> float:
        return self.roughness_mm * 1e-3

    def roughness(self, s: ArrayLike, phi: ArrayLike) -> FloatArray:
        s_arr = np.asarray(s, dtype=np.float64)
        phi_arr = np.asarray(phi, dtype=np.float64)
        if self.roughness_mm == 0.0:
            return np.zeros(np.broadcast_shapes(s_arr.shape, phi_arr.shape))
        amp, m, kz, ph = self._modes()
        arg = phi_arr[..., None] * m + s_arr[..., None] * kz + ph
        return np.cos(arg) @ amp

    def min_curvature_radius(self) -> float:
        if self.bow_m == 0.0:
            return math.inf
        return super().min_curvature_radius()

    def describe(self) -> str:
        return (f"palm trunk r {self.radius_base_m * 1e3:.0f}→{self.radius_top_m * 1e3:.0f} mm "
                f"over {self.taper_height_m:g} m, lean {self.lean_deg:g}°, bow "
                f"{self.bow_m * 1e3:.0f} mm, bark ±{self.roughness_mm:g} mm")


STRUCTURE_KINDS: dict[str, type[Structure]] = {
    cls.kind: cls for cls in (StraightTube, TiltedTube, Bend, SBend, Helix, PalmTrunk)
}


def structure_fields(cls: type[Structure]) -> list[dataclasses.Field[Any]]:
    """The scenario parameters of a structure kind (its init fields)."""
    return [f for f in dataclasses.fields(cls) if f.init]


def ring_frame_on(structure: Structure, s: float, yaw_deg: float = 0.0) -> tuple[FloatArray,
                                                                               FloatArray]:
    """A ring centred on the centre line at ``s`` with its normal along the tangent: ``(p, R)``
    in the world. ``x`` is the structure's ``n1`` rotated by ``yaw_deg`` about the tangent."""
    ev = structure.evaluate(np.array(s))
    t = ev.tangent
    n1, _ = structure.normal_frame_from_tangent(t)
    x = axis_angle_deg(t, yaw_deg) @ n1
    R = np.stack([x, np.cross(t, x), t], axis=-1)
    return ev.centre.copy(), R
