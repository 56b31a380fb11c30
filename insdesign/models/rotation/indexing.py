"""Multi-position indexing: rotate-and-dwell tables, and the built-in schemes.

The law is evaluated by one compiled kernel (:func:`insdesign.kernels.rotation.indexing_law`,
or :func:`~insdesign.kernels.rotation.indexing_ramp_law` for smoothed turns).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.design.law_keys import LAW_KEYS, PROFILES
from insdesign.design.schemes import SCHEME_SOURCES, SCHEME_TIMINGS, SCHEMES
from insdesign.kernels.rotation import indexing_law, indexing_ramp_law
from insdesign.models.rotation.base import (
    _AXES,
    _D,
    _DEG,
    RotationLaw,
    _axis,
    _finite,
    _positive,
    register_law,
    run_kernel,
)

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["Indexing", "SCHEMES", "SCHEME_SOURCES", "SCHEME_TIMINGS", "PROFILES",
           "scheme_positions", "scheme_axes", "scheme_law"]


def _row(axis, deg, rotate_time, dwell):
    return {"axis": axis, "angle": deg * _DEG, "rotate_time": rotate_time, "dwell": dwell}


def scheme_positions(scheme: str, dwell: float = 60.0, rotate_time: float = 5.0
                     ) -> list[dict]:
    """The rows (axis, angle [rad], rotate_time [s], dwell [s]) of a built-in scheme.

    Parameters
    ----------
    scheme : str
        A name of :data:`SCHEMES`.
    dwell : float
        Dwell at each position [s].
    rotate_time : float
        Duration of each turn [s].
    """
    if scheme not in SCHEMES:
        raise DesignError(f"unknown indexing scheme {scheme!r}; choose one of "
                          f"{', '.join(SCHEMES)}", "rotation.scheme")
    return [_row(ax, deg, rotate_time, dwell) for ax, deg in SCHEMES[scheme]]


def scheme_law(scheme: str, dwell: float | None = None, rotate_time: float | None = None
               ) -> "Indexing":
    """The law of a built-in scheme: a sourced scheme (:data:`SCHEME_TIMINGS`) with its
    published timing and turn profile, unless ``dwell`` or ``rotate_time`` is given
    (then those, with the published profile and a lead of half the dwell); any other
    scheme with cycloidal turns (default dwell 60 s, rotate time 20 s, the schema's).

    Parameters
    ----------
    scheme : str
        A name of :data:`SCHEMES`.
    dwell, rotate_time : float, optional
        [s]
    """
    timing = SCHEME_TIMINGS.get(scheme)
    if timing is None:
        return Indexing(scheme_positions(scheme, 60.0 if dwell is None else dwell,
                                         20.0 if rotate_time is None else rotate_time),
                        scheme=scheme)
    dw = float(timing["dwell"] if dwell is None else dwell)
    rt = float(timing["rotate_time"] if rotate_time is None else rotate_time)
    lead = float(timing["lead"]) if dwell is None else 0.5 * dw
    return Indexing(scheme_positions(scheme, dw, rt), scheme=scheme,
                    profile=str(timing["profile"]), smoothing=float(timing["smoothing"]),
                    lead=lead)


def scheme_axes(scheme: str) -> tuple[str, ...]:
    """The axes a built-in scheme turns, in the package order (``("z",)`` or
    ``("z", "x")``).

    Parameters
    ----------
    scheme : str
        A name of :data:`SCHEMES`.

    Returns
    -------
    tuple of str
        The axes the scheme's rows turn, ``"z"`` before ``"x"``.

    Raises
    ------
    DesignError
        If ``scheme`` is not a built-in scheme (naming ``rotation.scheme``).
    """
    if scheme not in SCHEMES:
        raise DesignError(f"unknown indexing scheme {scheme!r}; choose one of "
                          f"{', '.join(SCHEMES)}", "rotation.scheme")
    used = {ax for ax, _ in SCHEMES[scheme]}
    return tuple(a for a in _AXES if a in used)


@register_law
class Indexing(RotationLaw):
    """Multi-position indexing: a table of rotate-then-dwell rows, repeated.

    Each row turns one axis through ``angle`` in ``rotate_time`` with the cycloidal
    (cosine-rate) profile ``phi = angle (u - sin(2 pi u) / 2 pi)``, ``u = s /
    rotate_time``, whose rate and acceleration start and end at zero (finite
    acceleration ``2 pi angle / rotate_time^2`` at most), then holds for ``dwell``.

    With ``profile="constant-rate"`` (the published PSINS schemes) a turn runs at the
    constant rate ``angle / rotate_time``, its angle ramp smoothed by a zero-phase
    first-order filter of time constant ``smoothing`` ``tau`` (the continuous form of
    PSINS' ``filtfilt`` of an ``ar1coefs`` filter: a convolution with
    ``exp(-|u|/tau) / (2 tau)``). The smoothed ramp is ``W [R(s) - R(s - T)]``, ``W =
    angle / T``, with ``R(x) = x + tau/2 exp(-x/tau)`` for ``x >= 0`` and ``tau/2
    exp(x/tau)`` for ``x < 0``: twice continuously differentiable, peak acceleration
    ``W / (2 tau)``. The filter is two-sided: a turn begins ``tau``-scale before its
    row starts (the end of the previous row's dwell carries it); what a turn leaves
    beyond the next row's start, ``W tau/2 exp(-dwell/tau)``, is left out (below 1e-13
    rad for the 30 s and longer dwells of the sources).

    Parameters
    ----------
    positions : sequence of dict
        Rows with ``axis`` ('z' or 'x'), ``angle`` [rad], ``rotate_time`` [s] (> 0) and
        ``dwell`` [s] (>= 0). The net turn of each axis over the table must be a
        multiple of 360 deg, so that the law is periodic.
    scheme : str, optional
        A name shown by :meth:`describe`.
    profile : {'cycloidal', 'constant-rate'}
        The turn profile.
    smoothing : float
        ``tau`` of the constant-rate profile [s] (> 0; at most a fifth of every dwell
        and rotate time).
    lead : float
        Rest before the first turn [s] (0 <= lead <= the last row's dwell): the law is
        the table delayed by ``lead``, the block resting meanwhile at the cycle's end
        position (which is its start).
    """

    name = "indexing"
    key = "rotation.positions"
    fields = LAW_KEYS["indexing"].fields
    required = LAW_KEYS["indexing"].required
    variants = LAW_KEYS["indexing"].variants
    untuned = ("an indexing table given row by row (rotation.positions) is not one of the "
               "built-in schemes")

    def __init__(self, positions: Sequence[dict], scheme: str | None = None,
                 profile: str = "cycloidal", smoothing: float = 1.0, lead: float = 0.0):
        if len(positions) == 0:
            raise DesignError("the indexing table is empty; give rows of axis, angle, "
                              "rotate_time, dwell or a built-in rotation.scheme",
                              "rotation.positions")
        rows = []
        for i, p in enumerate(positions):
            key = f"rotation.positions[{i}]"
            try:
                ax = _axis(p.get("axis", "z"), key + ".axis")
                ang = _finite(key + ".angle", p["angle"], "deg", _DEG)
                rt = _positive(key + ".rotate_time", p["rotate_time"], "s")
                dw = _finite(key + ".dwell", p.get("dwell", 0.0), "s", nonnegative=True)
            except KeyError as exc:
                raise DesignError(f"row needs {exc.args[0]!r}", key) from None
            rows.append((ax, ang, rt, dw))
        if profile not in PROFILES:
            raise DesignError(f"unknown turn profile {profile!r}; choose one of "
                              f"{', '.join(PROFILES)}", "rotation.scheme")
        self.profile = profile
        self.smoothing = _positive("rotation.smoothing", smoothing, "s")
        if profile == "constant-rate":
            short = min(min(r[2] for r in rows), min(r[3] for r in rows))
            if self.smoothing > short / 5:
                raise DesignError(f"a constant-rate turn smoothed over "
                                  f"{self.smoothing:g} s needs every rotate time and dwell "
                                  f"of at least 5 times that ({5 * self.smoothing:g} s); "
                                  f"the shortest is {short:g} s", "rotation.dwell")
        self.lead = _finite("rotation.lead", lead, "s", nonnegative=True)
        if self.lead > rows[-1][3] * (1 + 1e-12):
            raise DesignError(f"the rest before the first turn ({self.lead:g} s) must not "
                              f"exceed the last row's dwell ({rows[-1][3]:g} s)",
                              "rotation.dwell")
        self.scheme = scheme
        self.positions = [dict(axis=a, angle=g, rotate_time=r, dwell=d)
                          for a, g, r, d in rows]
        self.axes = tuple(a for a in _AXES if any(r[0] == a for r in rows))
        nax = len(self.axes)
        self._ax = np.array([self.axes.index(r[0]) for r in rows])
        self._turn = np.array([r[1] for r in rows])
        self._trot = np.array([r[2] for r in rows])
        dur = np.array([r[2] + r[3] for r in rows])
        self._dur = dur
        self._t0 = np.concatenate([[0.0], np.cumsum(dur)[:-1]])
        self.period = float(dur.sum())
        steps = np.zeros((len(rows), nax))
        steps[np.arange(len(rows)), self._ax] = self._turn
        self._start = np.vstack([np.zeros(nax), np.cumsum(steps, axis=0)[:-1]])
        self.net = steps.sum(axis=0)
        turns = self.net / (2 * math.pi)
        if np.any(np.abs(turns - np.round(turns)) > 1e-9):
            raise DesignError(
                "the table must bring each axis back to its start modulo 360 deg so that "
                "the law repeats; net turn per cycle "
                + ", ".join(f"{a}: {_D(n):.6g} deg" for a, n in zip(self.axes, self.net)),
                "rotation.positions")

    @classmethod
    def from_design(cls, design: "Design") -> "Indexing":
        r = design.rotation
        if r.positions:
            rows = [dict(axis=p.get("axis", "z"), angle=p.get("angle"),
                         rotate_time=p.get("rotate_time", r.rotate_time),
                         dwell=p.get("dwell", r.dwell)) for p in r.positions]
            for i, p in enumerate(rows):
                if p["angle"] is None:
                    raise DesignError("row needs 'angle'", f"rotation.positions[{i}]")
            law = cls(rows)
            law.row_keys = [(f"rotation.positions[{i}].rotate_time" if "rotate_time" in p
                             else "rotation.rotate_time",
                             f"rotation.positions[{i}].dwell" if "dwell" in p
                             else "rotation.dwell") for i, p in enumerate(r.positions)]
            return law
        explicit = getattr(design, "explicit", set())
        timing = SCHEME_TIMINGS.get(r.scheme)
        published = timing is not None and not ({"rotation.dwell", "rotation.rotate_time"}
                                                & set(explicit))
        if published:
            law = scheme_law(r.scheme)
            keys = ("rotation.scheme", "rotation.scheme")     # the source's own timing
        else:
            dwell = _finite("rotation.dwell", r.dwell, "s", nonnegative=True)
            rt = _positive("rotation.rotate_time", r.rotate_time, "s")
            law = scheme_law(r.scheme, dwell, rt)
            keys = ("rotation.rotate_time", "rotation.dwell")
        law.key = "rotation.scheme"
        law.row_keys = [keys] * len(law.positions)
        return law

    @classmethod
    def variant(cls, design: "Design") -> tuple[str, str] | None:
        """The variant that turns the axes of the design's built-in scheme (``indexing``
        on z, ``indexing-dual`` on z and x), the scheme its option; None for a table given
        row by row (``rotation.positions``)."""
        r = design.rotation
        if r.positions:
            return None
        axes = scheme_axes(r.scheme)
        return next(v.name for v in cls.variants if v.axes == axes), r.scheme

    def _evaluate(self, t):
        if self.lead:
            t = t - self.lead
        if self.profile == "constant-rate":
            return run_kernel(indexing_ramp_law, t, len(self.axes), self.period, self._t0,
                              self._trot, self._turn, self._ax, self._start, self.net,
                              self._dur, self.smoothing)
        return run_kernel(indexing_law, t, len(self.axes), self.period, self._t0,
                          self._trot, self._turn, self._ax, self._start, self.net)

    def breakpoints(self):
        bp = np.concatenate([self._t0, self._t0 + self._trot])
        if self.lead:
            bp = np.mod(bp + self.lead, self.period)
        return np.unique(np.concatenate([bp, [0.0, self.period]]))

    def time_scales(self):
        keys = getattr(self, "row_keys", None)
        out = []
        for i, p in enumerate(self.positions):
            kt, kd = keys[i] if keys else (f"rotation.positions[{i}].rotate_time",
                                           f"rotation.positions[{i}].dwell")
            out.append((kt, p["rotate_time"], "cycle"))
            out.append((kd, p["dwell"], "dwell"))
        return out

    def swing(self):
        ends = np.vstack([self._start, self._start[-1] + np.bincount(
            [self._ax[-1]], minlength=len(self.axes)) * self._turn[-1]])
        if np.any(self.net != 0):           # keeps turning one way: unbounded
            lo = np.where(self.net != 0, -math.inf, ends.min(axis=0))
            hi = np.where(self.net != 0, math.inf, ends.max(axis=0))
            return np.stack([lo, hi], axis=1)
        return np.stack([ends.min(axis=0), ends.max(axis=0)], axis=1)

    def describe(self) -> str:
        head = f"{self.scheme} indexing" if self.scheme else "indexing"
        steps = " ".join(f"{p['axis']}{_D(p['angle']):+.4g}" for p in self.positions)
        how = (f", constant-rate turns (smoothed over {self.smoothing:.3g} s)"
               if self.profile == "constant-rate" else "")
        lead = f", first turn at {self.lead:.4g} s" if self.lead else ""
        return (f"{head}, {len(self.positions)} turns ({steps} deg), period "
                f"{self.period:.5g} s{how}{lead}")
