"""The indexing families: rotate-and-dwell on a built-in scheme, one axis or two.

=================  ==============================================  ==========
family             variables                                       axes
=================  ==============================================  ==========
``indexing``       rotate_time, dwell; the scheme among the        z
                   single-axis built-ins (2-, 4-, 8-position)
``indexing-dual``  rotate_time, dwell; the scheme among the        z and x
                   dual-axis built-ins (8-position-dual,
                   16-position)
=================  ==============================================  ==========

A family with a discrete choice (the scheme) is one :class:`Family` per option. An
indexing turn is the cycloid ``theta (u - sin(2 pi u) / 2 pi)``, a smooth profile whose
rotate time is bounded below by the torque (``2 pi J theta / t_r^2``) and the rate
(``2 theta / t_r``).
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.core.errors import AnalysisUnavailableError
from insdesign.models.rotation import SCHEME_TIMINGS, SCHEMES, scheme_axes, scheme_positions
from insdesign.optimization.families.base import Family, num_max
from insdesign.optimization.result import Infeasibility


class IndexingFamily(Family):
    """Rotate-and-dwell on a built-in scheme (the option): rotate time ``t_r`` [s] and
    dwell [s], the same for every position, each turn a cycloid."""

    name = "indexing"
    law_name = "indexing"
    units = {"rotate_time": "s", "dwell": "s"}
    coarse_shape = (6, 24)
    dense_shape = (30, 48)
    log_scale = ("rotate_time", "dwell")
    trust = (("log", 1.1), ("log", 1.1))
    simultaneous = False

    @classmethod
    def options(cls) -> tuple[str, ...]:
        """The schemes the family chooses among: the package's own sequences on the
        variant's axes (a published scheme with its own timing,
        :data:`insdesign.models.rotation.SCHEME_TIMINGS`, is tuned only when a design names
        it)."""
        return tuple(s for s in SCHEMES if scheme_axes(s) == cls.variant.axes
                     and s not in SCHEME_TIMINGS)

    def __init__(self, design, tt, motion=None, bounds=None, heading=None, option=None,
                 step=None):
        self.scheme = option or self.options()[0]
        if self.scheme not in SCHEMES or scheme_axes(self.scheme) != self.variant.axes:
            raise AnalysisUnavailableError(
                f"the {self.name} family chooses among the schemes "
                f"{', '.join(self.options())}; {self.scheme!r} turns "
                f"{'two axes' if len(self.variant.axes) == 1 else 'one axis'}")
        rows = scheme_positions(self.scheme)
        self.rows = rows
        self.turn_axis = [r["axis"] for r in rows]
        self.turns = np.array([r["angle"] for r in rows])
        super().__init__(design, tt, motion, bounds, heading, self.scheme, step)
        # swing of each axis, and the inner angle at each outer turn
        ang = {"z": 0.0, "x": 0.0}
        lo, hi = {"z": 0.0, "x": 0.0}, {"z": 0.0, "x": 0.0}
        self.inner_at_outer = []
        for ax, th in zip(self.turn_axis, self.turns):
            if ax == "x":
                self.inner_at_outer.append(ang["z"])
            ang[ax] += th
            lo[ax], hi[ax] = min(lo[ax], ang[ax]), max(hi[ax], ang[ax])
        self.swing = {ax: hi[ax] - lo[ax] for ax in self.axes}

    def _axes(self):
        return scheme_axes(self.scheme)

    def scales(self):
        return np.array([10.0, 100.0])

    def default_bounds(self):
        # a turn of at least 8 steps of the objective's grid (self.step), which resolves
        # it at the step midpoints to 1e-4 (tests/analyses/test_objective.py)
        dur = float(self.design.mission.duration)
        n = len(self.turns)
        return np.array([max(0.5, 8 * self.step), 1.0]), np.array([300.0, dur / (4 * n)])

    def base_law(self, x):
        return self.law_class()(scheme_positions(self.scheme, float(x[1]), float(x[0])),
                                scheme=self.scheme)

    def law_keys(self, x):
        return {"law": self.law_name, "scheme": self.scheme, "positions": "[]",
                "rotate_time": f'"{float(x[0])!r} s"', "dwell": f'"{float(x[1])!r} s"'}

    def axis_inertia(self, ax: str) -> float:
        """Inertia [kg*m^2] the axis turns at its turns (the outer one at its largest over
        the inner angles at its turns)."""
        if ax == "z":
            return float(self.tt.axis("z")["inertia"])
        return float(np.max(self.tt.outer_inertia(np.array(self.inner_at_outer))))

    def law_peaks(self, x):
        tr = x[0]
        u = np.linspace(0, 1, 65)
        out = {}
        for ax in self.axes:
            p = self.tt.axis(ax)
            th = float(np.max(np.abs(self.turns[[a == ax for a in self.turn_axis]])))
            J = self.axis_inertia(ax)
            tq = [J * th / tr ** 2 * 2 * math.pi * math.sin(2 * math.pi * s)
                  + p["viscous_friction"] * th / tr * (1 - math.cos(2 * math.pi * s))
                  + p["coulomb_friction"] for s in u]
            rate = [th / tr * (1 - math.cos(2 * math.pi * s)) for s in u]
            out[("torque", ax)] = tq
            out[("rate", ax)] = 2 * th / tr
            out[("power", ax)] = [a * b for a, b in zip(tq, rate)]
            out[("angle_range", ax)] = self.swing[ax]
            if ax == "x":
                out[("acceleration", ax)] = 2 * math.pi * th / tr ** 2
        return out

    def report(self, x):
        out = super().report(x)
        out["period"] = float(len(self.turns) * (x[0] + x[1]))
        return out

    def mean_rate(self, x):
        per_axis = [float(np.sum(np.abs(self.turns[[a == ax for a in self.turn_axis]])))
                    for ax in self.axes]
        return max(per_axis) / (len(self.turns) * (x[0] + x[1]))

    def least_demanding(self):
        # the slowest admissible turn; a scheme that swings wider than the cable allows
        # cannot be helped by any timing
        for ax in self.axes:
            p = self.tt.axis(ax)
            if self.swing[ax] > p["angle_range"] * (1 + 1e-12) + (
                    self._iso["span"] if self._iso is not None and ax == "z" else 0.0):
                raise Infeasibility("scheme_swing", self.name, "angle_range",
                                    self.swing[ax], p["angle_range"],
                                    {"scheme": self.scheme}).error()
        lo, hi = self.bounds()
        pk = {k: num_max(v) for k, v in self.peaks(np.array([hi[0], lo[1]])).items()}
        return pk, {"scheme": self.scheme, "rotate_time": float(hi[0])}


class DualIndexingFamily(IndexingFamily):
    """Rotate-and-dwell on a built-in dual-axis scheme (``8-position-dual``,
    ``16-position``)."""

    name = "indexing-dual"


#: Variant (family) name -> class, of the indexing law's variants.
VARIANT_CLASSES = {c.name: c for c in (IndexingFamily, DualIndexingFamily)}
