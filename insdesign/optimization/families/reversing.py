"""The rotating and reversing families: continuous rotation, and the trapezoidal-rate
reversing law.

=========================  ==============================================  ===============
family                     variables                                       axes
=========================  ==============================================  ===============
``continuous``             rate ``v`` (needs slip rings)                   ``rotation.axis``
``trapezoidal-reversing``  rate ``v``, accel_fraction ``r``, sweep ``S``   ``rotation.axis``
=========================  ==============================================  ===============
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.optimization.families.base import Family, num_max
from insdesign.optimization.result import Infeasibility


class ContinuousFamily(Family):
    """Continuous rotation at a rate ``v`` [rad/s] (one turn per ``2 pi / v``); the
    table turns without end, so it needs slip rings (``turntable.angle_range =
    "unlimited"``)."""

    name = "continuous"
    law_name = "continuous"
    units = {"rate": "rad/s"}
    coarse_shape = (40,)
    dense_shape = (400,)
    log_scale = ("rate",)
    trust = (("log", 1.03),)

    def scales(self):
        return np.array([self.tt.axis(self.axes[0])["max_rate"]])

    def default_bounds(self):
        p = self.tt.axis(self.axes[0])
        dur = float(self.design.mission.duration)
        return np.array([max(8 * math.pi / dur, 1e-4 * p["max_rate"])]), \
            np.array([p["max_rate"]])

    def base_law(self, x):
        return self.law_class()(float(x[0]), self.axes[0])

    def law_keys(self, x):
        return {"law": self.law_name, "axis": self.axes[0], "rate": f'"{float(x[0])!r} rad/s"'}

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        v = x[0]
        tq = p["viscous_friction"] * v + p["coulomb_friction"]
        return {("torque", ax): tq, ("rate", ax): v, ("power", ax): tq * v,
                ("angle_range", ax): math.inf}

    def mean_rate(self, x):
        return float(x[0])

    def least_demanding(self):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        if math.isfinite(p["angle_range"]):
            raise Infeasibility("scheme_swing", self.name, "angle_range", math.inf,
                                p["angle_range"], {"scheme": "continuous rotation"}).error()
        lo, _ = self.bounds()
        pk = {k: num_max(v) for k, v in self.peaks(lo).items()}
        return pk, {"rate": float(lo[0])}


class TrapezoidalFamily(Family):
    """Trapezoidal-rate reversing law, parametrised by the peak rate ``v``, the fraction
    ``r = v^2 / (a S)`` of each half-cycle's swing spent accelerating and decelerating
    (``r = 1``: a triangular rate profile, no cruise) and the sweep ``S``; the
    acceleration is ``a = v^2 / (r S)``. This keeps the box ``0 < r <= 1`` in place of
    the constraint ``v^2 <= a S`` and scales well."""

    name = "trapezoidal-reversing"
    law_name = "trapezoidal-reversing"
    variables = ("rate", "accel_fraction", "sweep")
    units = {"rate": "rad/s", "accel_fraction": "1", "sweep": "rad"}
    coarse_shape = (16, 3, 3)
    dense_shape = (60, 8, 8)
    log_scale = ("rate",)
    trust = (("log", 1.05), ("lin", 0.05), ("lin", 0.2))

    def scales(self):
        return np.array([self.tt.axis(self.axes[0])["max_rate"], 1.0, math.pi])

    def default_bounds(self):
        p = self.tt.axis(self.axes[0])
        rng = min(p["angle_range"], 4 * math.pi)
        return (np.array([1e-3 * p["max_rate"], 0.005, 0.25 * min(rng, math.pi)]),
                np.array([p["max_rate"], 1.0, rng]))

    @staticmethod
    def _vas(x):
        v, r, S = x[0], x[1], x[2]
        return v, v * v / (r * S), S

    def base_law(self, x):
        v, a, S = self._vas(x)
        return self.law_class()(float(v), float(S), float(a), self.axes[0])

    def law_keys(self, x):
        v, a, S = self._vas(x)
        return {"law": self.law_name, "axis": self.axes[0],
                "rate": f'"{float(v)!r} rad/s"', "sweep": f'"{float(S)!r} rad"',
                "acceleration": f'"{float(a)!r} rad/s^2"'}

    def x_of_keys(self, values):
        v, a, S = values["rate"], values["acceleration"], values["sweep"]
        return np.array([v, min(1.0, v ** 2 / (a * S)), S], float)

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        v, a, S = self._vas(x)
        tq = p["inertia"] * a + p["viscous_friction"] * v + p["coulomb_friction"]
        return {("torque", ax): tq, ("rate", ax): v, ("power", ax): tq * v,
                ("angle_range", ax): S}

    def shape(self, x) -> dict:
        """The ramps last at least 8 steps of the objective's grid (``v / a >= 8 dt``),
        which resolves them at the step midpoints: ``8 dt a / v <= 1``."""
        v, a, _ = self._vas(x)
        return {"ramp": 8 * self.step * a / v}

    def report(self, x):
        v, a, S = self._vas(np.asarray(x, float))
        return {"rate": float(v), "acceleration": float(a), "sweep": float(S),
                "accel_fraction": float(x[1]), "period": float(2 * (S / v + v / a))}

    def mean_rate(self, x):
        v, a, S = self._vas(np.asarray(x, float))
        return S / (S / v + v / a)

    def least_demanding(self):
        # the slowest triangular reversal: the widest sweep needs the least torque, the
        # narrowest the least swing; each limit is tested at its own extreme
        lo, hi = self.bounds()
        xs = [np.array([lo[0], 1.0, S]) for S in (lo[2], hi[2])]
        pks = [{k: num_max(v) for k, v in self.peaks(x).items()} for x in xs]
        pk = {k: min(p[k] for p in pks) for k in pks[0]}
        x = xs[1]
        v, a, _ = self._vas(x)
        return pk, {"rate": float(v), "acceleration": float(a)}


#: Variant (family) name -> class, of the continuous and trapezoidal-reversing laws' variants.
VARIANT_CLASSES = {c.name: c for c in (ContinuousFamily, TrapezoidalFamily)}
