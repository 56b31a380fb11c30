"""Multi-position indexing: rotate-and-dwell tables, and the built-in schemes.

The law is evaluated by one compiled kernel (made with :func:`insdesign.kernels.jit`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..errors import DesignError
from ..kernels import jit
from ..schema import NONNEGATIVE, POSITIVE, Field, quantity
from .base import _AXES, RotationLaw, _axis, _D, _DEG, _finite, _positive, register_law, \
    run_kernel

if TYPE_CHECKING:  # pragma: no cover
    from ..design import Design

__all__ = ["Indexing", "SCHEMES", "SCHEME_SOURCES", "SCHEME_TIMINGS", "PROFILES",
           "scheme_positions", "scheme_axes", "scheme_law"]


@jit
def _k_indexing(t, P, t0, trot, turn, axk, start, net, ang, rate, acc):  # pragma: no cover
    """The indexing law at each time (see Indexing)."""
    n = t0.size
    nax = start.shape[1]
    for i in range(t.size):
        cyc = math.floor(t[i] / P)
        tau = t[i] - cyc * P
        lo, hi = 0, n                      # last row with t0 <= tau
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if t0[mid] <= tau:
                lo = mid
            else:
                hi = mid
        k = lo
        s = tau - t0[k]
        for a in range(nax):
            ang[a, i] = start[k, a] + cyc * net[a]
            rate[a, i] = 0.0
            acc[a, i] = 0.0
        a = axk[k]
        if s < trot[k]:
            u = s / trot[k]
            th = 2.0 * math.pi * u
            ang[a, i] += turn[k] * (u - math.sin(th) / (2.0 * math.pi))
            rate[a, i] = turn[k] / trot[k] * (1.0 - math.cos(th))
            acc[a, i] = turn[k] / (trot[k] * trot[k]) * 2.0 * math.pi * math.sin(th)
        else:
            ang[a, i] += turn[k]


@jit
def _k_indexing_ramp(t, P, t0, trot, turn, axk, start, net, dur, tau, ang, rate,
                     acc):  # pragma: no cover
    """The indexing law with constant-rate turns smoothed by a zero-phase first-order
    filter of time constant ``tau`` (see Indexing)."""
    n = t0.size
    nax = start.shape[1]
    for i in range(t.size):
        cyc = math.floor(t[i] / P)
        tt = t[i] - cyc * P
        lo, hi = 0, n
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if t0[mid] <= tt:
                lo = mid
            else:
                hi = mid
        k = lo
        s = tt - t0[k]
        for a in range(nax):
            ang[a, i] = start[k, a] + cyc * net[a]
            rate[a, i] = 0.0
            acc[a, i] = 0.0
        # this row's turn: W [R(s) - R(s - T)], R the ramp filtered by the kernel
        # exp(-|u|/tau)/(2 tau): R(x) = x + tau/2 e^(-x/tau) (x >= 0), tau/2 e^(x/tau)
        a = axk[k]
        w = turn[k] / trot[k]
        for j in range(2):
            x = s - j * trot[k]
            sg = 1.0 - 2.0 * j
            if x >= 0.0:
                e = math.exp(-x / tau)
                ang[a, i] += sg * w * (x + 0.5 * tau * e)
                rate[a, i] += sg * w * (1.0 - 0.5 * e)
            else:
                e = math.exp(x / tau)
                ang[a, i] += sg * w * 0.5 * tau * e
                rate[a, i] += sg * w * 0.5 * e
            acc[a, i] += sg * w * e / (2.0 * tau)
        # the next row's turn begins before its start (the filter is zero-phase)
        kn = (k + 1) % n
        x = s - dur[k]
        e = math.exp(x / tau)
        wn = turn[kn] / trot[kn]
        b = axk[kn]
        ang[b, i] += wn * 0.5 * tau * e
        rate[b, i] += wn * 0.5 * e
        acc[b, i] += wn * e / (2.0 * tau)


def _row(axis, deg, rotate_time, dwell):
    return {"axis": axis, "angle": deg * _DEG, "rotate_time": rotate_time, "dwell": dwell}


#: Built-in indexing schemes: sequences of (axis, turn [deg]). Single-axis schemes turn
#: about the inner (vertical) axis; the dual-axis schemes alternate inner (z) and outer
#: (x) turns. Where each comes from (:data:`SCHEME_SOURCES` holds the same, as data):
#:
#: - ``2-position``: 0 -> 180 -> 0 deg (+180, -180): the two-position rotation-stop
#:   scheme, the simplest that cancels a constant horizontal bias during its dwells.
#: - ``4-position``: the classic four-position rotation-stop sequence A(0) -> C(180)
#:   -> D(270) -> B(90) -> A: +180, +90, -180, -90 deg (the four-position scheme of
#:   single-axis ship RINS; rule: visit four headings 90 deg apart with reversing turns
#:   so that the cable unwinds). Its dwells cancel a constant horizontal bias exactly,
#:   but its turns do not: the two 180 deg turns are centred on 90 and 180 deg and leave
#:   a residual of order rotate_time / period (see :func:`insdesign.modulation.analyze`).
#: - ``8-position``: the 4-position sequence, then -180, +90, +180, -90 deg
#:   (0 -> 180 -> 270 -> 90 -> 0 -> -180 -> -90 -> 90 -> 0). The second half visits
#:   the same four headings with its 180 deg turns centred on 270 and 0 deg, which
#:   cancels the 4-position turn residual exactly (swing -180..270 deg, so a 450 deg
#:   cable or slip rings). Constructed here for that property (rule: repeat the
#:   sequence mirrored so that each turn's residual meets its opposite); it is one of
#:   several 8-position sequences in use.
#: - ``8-position-dual``: Z+ X+ Z- X-, then X- Z- X+ Z+ (each 180 deg): the first half
#:   of the 16-position scheme below, a dual-axis sequence that cancels the constant
#:   biases of all three axes (the vertical one by the outer turns) over eight
#:   positions, but not every rectification term of the turns.
#: - ``16-position``: the package's own dual-axis sixteen-turn sequence, built by the
#:   rule of Yuan, Liao & Han, "Error compensation of an optical gyro INS by multi-axis
#:   rotation", Meas. Sci. Technol. 23 (2012) 025102: 180 deg turns alternating inner
#:   (z) and outer (x) axes, in the orders Z+ X+ Z- X-, then X- Z- X+ Z+ (reversed
#:   order, opposite directions), then those eight with every direction reversed (it
#:   reverses within the cycle; the published sequence users compare against is
#:   ``psins-16``). It cancels the mean of the constant biases on all three axes and the
#:   mean *drift* of the scale-factor, asymmetry and misalignment rectification, but not
#:   what the turn steps leave through the dwells: a z-gyro scale factor ``k`` leaves a
#:   persistent heading error of ``2 pi k`` (1.3 arcsec per ppm, 60 s dwells), and the
#:   misalignments persistent tilts (see
#:   :attr:`insdesign.modulation.ModulationResult.rate_offset`).
#: - ``psins-16``, ``psins-16-original``, ``psins-1axis-4``: the published PSINS
#:   sequences, added below with their source's timing (:data:`SCHEME_TIMINGS`).
SCHEMES: dict[str, tuple[tuple[str, float], ...]] = {
    "2-position": (("z", 180.0), ("z", -180.0)),
    "4-position": (("z", 180.0), ("z", 90.0), ("z", -180.0), ("z", -90.0)),
    "8-position": (("z", 180.0), ("z", 90.0), ("z", -180.0), ("z", -90.0),
                   ("z", -180.0), ("z", 90.0), ("z", 180.0), ("z", -90.0)),
    "8-position-dual": (("z", 180.0), ("x", 180.0), ("z", -180.0), ("x", -180.0),
                        ("x", -180.0), ("z", -180.0), ("x", 180.0), ("z", 180.0)),
    "16-position": (("z", 180.0), ("x", 180.0), ("z", -180.0), ("x", -180.0),
                    ("x", -180.0), ("z", -180.0), ("x", 180.0), ("z", 180.0),
                    ("z", -180.0), ("x", -180.0), ("z", 180.0), ("x", 180.0),
                    ("x", 180.0), ("z", 180.0), ("x", -180.0), ("z", -180.0)),
}


#: The 16 rows of ``demos/test_RSINS_2_axis.m`` of PSINS (Gongmin Yan, github
#: WangShanpeng/PSINS, release 2024.11.09), as (axis, turn [deg]) about the axes of the
#: sensor block itself, before its "improved-16" reordering: ``z`` rows are its
#: ``0,0,1`` rows; ``y`` rows its ``1,0,0`` rows, which the demo turns about y
#: (``paras(:,2:3) = paras(:,[3,2])``, "change to Y-Z").
_PSINS_16_ROWS = (("z", 180.0), ("y", -180.0), ("z", 180.0), ("y", -180.0),
                  ("y", -180.0), ("z", 180.0), ("y", -180.0), ("z", 180.0),
                  ("z", -180.0), ("y", 180.0), ("z", -180.0), ("y", 180.0),
                  ("y", 180.0), ("z", -180.0), ("y", 180.0), ("z", -180.0))
#: The demo's "improved-16" reordering of rows 9-16: ``paras(9:16,:) =
#: paras([10,9,12,11,14,13,16,15],:)`` (1-based).
_PSINS_IMPROVED = (0, 1, 2, 3, 4, 5, 6, 7, 9, 8, 11, 10, 13, 12, 15, 14)


def _gimbal_rows(block_rows):
    """PSINS rows (turns about the block's own z and y axes) as turns of this package's
    table (inner z, outer x fixed in the body).

    The block frames are matched by a quarter turn about z (this package's block x is
    the PSINS block y, its y the PSINS -x), so a PSINS y turn is a turn about the block's
    own x. The inner axis carries the block, so a turn about the block's z is an inner
    turn; a turn through ``theta`` about the block's own x, made with the inner axis at
    ``alpha`` (a multiple of 180 deg here), is the outer turn ``theta cos(alpha)``.
    """
    alpha, out = 0.0, []
    for ax, deg in block_rows:
        if ax == "z":
            out.append(("z", deg))
            alpha += deg
        else:
            c = round(math.cos(math.radians(alpha)))
            if abs(c) != 1:   # pragma: no cover - a table of the source never does this
                raise DesignError("a block-axis turn needs the inner axis at a multiple "
                                  "of 180 deg", "rotation.scheme")
            out.append(("x", c * deg))
    return tuple(out)


SCHEMES.update({
    "psins-16": _gimbal_rows(tuple(_PSINS_16_ROWS[i] for i in _PSINS_IMPROVED)),
    "psins-16-original": _gimbal_rows(_PSINS_16_ROWS),
    "psins-1axis-4": (("z", 180.0), ("z", -180.0), ("z", -180.0), ("z", 180.0)),
})

#: The published timing of the sourced schemes: ``rotate_time`` and ``dwell`` (the rest
#: between two turns) [s], ``lead`` (the rest before the first turn) [s], the turn
#: ``profile`` and its ``smoothing`` [s] (see :class:`Indexing`). PSINS' rows rest
#: ``T0`` before and ``T1`` after each turn (``attrottt``), so the dwell between turns is
#: ``T1 + T0`` and the cycle begins with a rest of ``T0``; its turns run at a constant
#: rate (the angle a linear ramp) smoothed by ``filtfilt`` with a first-order filter of
#: time constant ``10 ts`` = 1 s (``ar1coefs(ts, 10*ts)``, ``ts`` = 0.1 s).
SCHEME_TIMINGS: dict[str, dict[str, float | str]] = {
    "psins-16": {"rotate_time": 315.6, "dwell": 315.6, "lead": 157.8,
                 "profile": "constant-rate", "smoothing": 1.0},
    "psins-16-original": {"rotate_time": 315.6, "dwell": 315.6, "lead": 157.8,
                          "profile": "constant-rate", "smoothing": 1.0},
    "psins-1axis-4": {"rotate_time": 30.0, "dwell": 60.0, "lead": 30.0,
                      "profile": "constant-rate", "smoothing": 1.0},
}

#: Where each built-in scheme comes from: ``"published"`` with its citation, or
#: ``"rule"`` with the rule it is derived from.
SCHEME_SOURCES: dict[str, dict[str, str]] = {
    "2-position": {"kind": "rule", "source": "two-position rotation-stop: dwell at 0 and "
                                             "180 deg, turning back and forth"},
    "4-position": {"kind": "rule", "source": "four-position rotation-stop of single-axis "
                                             "RINS: headings 0, 180, 270, 90 deg with "
                                             "reversing turns"},
    "8-position": {"kind": "rule", "source": "the 4-position sequence followed by its "
                                             "mirror, whose turns cancel its turn "
                                             "residual (constructed in insdesign)"},
    "8-position-dual": {"kind": "rule", "source": "first half of the 16-position rule "
                                                  "of Yuan, Liao & Han (2012)"},
    "16-position": {"kind": "rule", "source": "construction rule of Yuan, Liao & Han, "
                                              "Meas. Sci. Technol. 23 (2012) 025102 "
                                              "(the published table was not retrieved)"},
    "psins-16": {"kind": "published",
                 "source": "PSINS (Gongmin Yan), github WangShanpeng/PSINS, "
                           "demos/test_RSINS_2_axis.m with base/imu/attrottt.m",
                 "taken": "the 16 rows of paras (axis, +-180 deg) with the 'improved-16' "
                          "reordering of rows 9-16 and the y-z axis swap; RT = 20 s, "
                          "ST = 10 s with s = 6*1.315*2 s: 315.6 s turns at a constant "
                          "rate, 157.8 s rests before and after each; the 1-s zero-phase "
                          "smoothing of attrottt"},
    "psins-16-original": {"kind": "published",
                          "source": "PSINS, demos/test_RSINS_2_axis.m (as psins-16)",
                          "taken": "the same 16 rows in the demo's table order, before its "
                                   "'improved-16' reordering; the same timing"},
    "psins-1axis-4": {"kind": "published",
                      "source": "PSINS, demos/test_RSINS_1_axis.m with "
                                "base/imu/attrottt.m",
                      "taken": "+180, -180, -180, +180 deg about z; RT = 30 s turns at a "
                               "constant rate, ST = 30 s rests before and after each; the "
                               "1-s zero-phase smoothing of attrottt"},
}

#: The turn profiles of :class:`Indexing`.
PROFILES = ("cycloidal", "constant-rate")

#: The keys of each row of ``rotation.positions``.
POSITION_FIELDS: dict[str, Field] = {
    "axis": Field("choice", choices=_AXES, doc="turntable axis of this step"),
    "angle": quantity("deg", doc="angle to turn through in this step"),
    "rotate_time": quantity("s", **POSITIVE, doc="time to turn"),
    "dwell": quantity("s", **NONNEGATIVE, doc="dwell after the turn"),
}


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
    ``("z", "x")``)."""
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
    fields = {
        "scheme": Field("choice", default="4-position", choices=tuple(SCHEMES),
                        doc="built-in indexing scheme (when no positions are given)"),
        "positions": Field("table_list", default=[], item_schema=POSITION_FIELDS,
                           required=("axis", "angle"),
                           doc="indexing table: rows of axis, angle, rotate_time, dwell"),
        "dwell": quantity("s", "60 s", **NONNEGATIVE, hi=86400.0,
                          doc="indexing dwell per position"),
        "rotate_time": quantity("s", "20 s", **POSITIVE, hi=3600.0,
                                doc="indexing time per turn"),
    }
    required = ("dwell", "rotate_time")
    optimizable = True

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

    def _evaluate(self, t):
        if self.lead:
            t = t - self.lead
        if self.profile == "constant-rate":
            return run_kernel(_k_indexing_ramp, t, len(self.axes), self.period, self._t0,
                              self._trot, self._turn, self._ax, self._start, self.net,
                              self._dur, self.smoothing)
        return run_kernel(_k_indexing, t, len(self.axes), self.period, self._t0,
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
