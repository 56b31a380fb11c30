"""The sinusoid families: the paper's law (12) on one axis, and on both at once.

=====================  ==============================================  =================
family                 variables                                       axes
=====================  ==============================================  =================
``sinusoidal``         amplitude ``phi_m``, period ``T`` (12)          ``rotation.axis``
``sinusoidal-dual``    amplitude, period, outer_amplitude,             z and x
                       outer_period
=====================  ==============================================  =================

Their peaks are the closed forms of :func:`insdesign.models.turntable.sinusoid_load`, on
numbers and on the NLP's CasADi expressions alike.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.modulation import J0_ZERO
from insdesign.models.turntable import sinusoid_load
from insdesign.optimization.families.base import Family, num_max, sqrt_of

#: Smallest amplitude of a sinusoid's search box [rad] (1.15 deg): a slow, small sinusoid
#: fits a table whose rate, power or cable admits no larger one.
MIN_AMPLITUDE = 0.02


def _amplitude_max(angle_range: float) -> float:
    """The largest sinusoid amplitude [rad] a cable of total swing ``angle_range`` [rad]
    carries (half of it), at most one turn."""
    return float(min(2 * math.pi, angle_range / 2))


class SinusoidalFamily(Family):
    """The sinusoid (12) on one axis: amplitude ``phi_m`` [rad] and period ``T`` [s]."""

    name = "sinusoidal"
    law_name = "sinusoidal"
    units = {"amplitude": "rad", "period": "s"}
    coarse_shape = (3, 32)
    dense_shape = (15, 160)
    log_scale = ("period",)
    trust = (("lin", 0.1), ("log", 1.03))

    def scales(self):
        return np.array([1.0, 100.0])

    def default_bounds(self):
        dur = float(self.design.mission.duration)
        hi = _amplitude_max(self.tt.axis(self.axes[0])["angle_range"])
        return np.array([min(MIN_AMPLITUDE, hi), 20.0]), np.array([hi, dur / 4])

    def base_law(self, x):
        return self.law_class()(float(x[0]), float(x[1]), self.axes[0])

    def law_keys(self, x):
        return {"law": self.law_name, "axis": self.axes[0],
                "amplitude": f'"{float(x[0])!r} rad"', "period": f'"{float(x[1])!r} s"',
                "outer_amplitude": '"0 rad"'}

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        s = sinusoid_load(x[0], x[1], p["inertia"], p["viscous_friction"],
                          p["coulomb_friction"], sqrt_of(x[0], x[1]))
        return {("torque", ax): s["torque"], ("rate", ax): s["rate"],
                ("power", ax): s["power"], ("angle_range", ax): s["swing"]}

    def coarse(self):
        # the objective is smooth in the amplitude and multimodal in the period (the
        # table's phase at each manoeuvre): a dense scan of the period at the J0-zero
        # amplitude (or the widest swing the cable allows), plus a few other amplitudes
        pts = super().coarse()
        lo, hi = self.bounds()
        A = min(max(J0_ZERO, lo[0]), hi[0])
        n = self.dense_shape[1]
        return pts + [np.array([A, T]) for T in np.geomspace(lo[1], hi[1], n)]

    def cells(self):
        # zoom and trust cells: 0.1 rad of amplitude, one step of the period scan
        lo, hi = self.bounds()
        n = self.dense_shape[1]
        return [("lin", 0.1) if hi[0] > lo[0] else None,
                ("log", (hi[1] / lo[1]) ** (1.0 / (n - 1))) if hi[1] > lo[1] else None]

    def mean_rate(self, x):
        return 4 * x[0] / x[1]

    def least_demanding(self):
        # every peak grows with the amplitude and the rate: the smallest, slowest
        # sinusoid of the box is the least demanding on every limit
        lo, hi = self.bounds()
        A, T = lo[0], hi[1]
        pk = {k: num_max(v) for k, v in self.peaks(np.array([A, T])).items()}
        return pk, {"amplitude": A, "period": T}


class DualSinusoidalFamily(Family):
    """Sinusoids on both axes at once: inner amplitude and period, outer amplitude and
    period (the outer one modulates the vertical sensors' biases)."""

    name = "sinusoidal-dual"
    law_name = "sinusoidal"
    units = {"amplitude": "rad", "period": "s", "outer_amplitude": "rad",
             "outer_period": "s"}
    coarse_shape = (2, 8, 2, 4)
    dense_shape = (5, 28, 5, 14)
    log_scale = ("period", "outer_period")
    trust = (("lin", 0.1), ("log", 1.05), ("lin", 0.1), ("log", 1.05))

    def scales(self):
        return np.array([1.0, 100.0, 1.0, 100.0])

    def default_bounds(self):
        dur = float(self.design.mission.duration)
        hz = _amplitude_max(self.tt.axis("z")["angle_range"])
        hx = _amplitude_max(self.tt.axis("x")["angle_range"])
        return (np.array([min(MIN_AMPLITUDE, hz), 20.0, min(MIN_AMPLITUDE, hx), 20.0]),
                np.array([hz, dur / 4, hx, dur / 4]))

    def base_law(self, x):
        return self.law_class()(float(x[0]), float(x[1]), "z", float(x[2]), float(x[3]))

    def law_keys(self, x):
        return {"law": self.law_name, "axis": "z", "amplitude": f'"{float(x[0])!r} rad"',
                "period": f'"{float(x[1])!r} s"', "outer_amplitude": f'"{float(x[2])!r} rad"',
                "outer_period": f'"{float(x[3])!r} s"'}

    def law_peaks(self, x):
        pz, px = self.tt.axis("z"), self.tt.axis("x")
        I = self.tt.principal_inertia
        Jx = self.tt.outer_gimbal_inertia + max(I[0], I[1])
        z = sinusoid_load(x[0], x[1], pz["inertia"], pz["viscous_friction"],
                          pz["coulomb_friction"], sqrt_of(x[0], x[1]))
        o = sinusoid_load(x[2], x[3], Jx, px["viscous_friction"], px["coulomb_friction"],
                          sqrt_of(x[2], x[3]))
        return {("torque", "z"): z["torque"], ("rate", "z"): z["rate"],
                ("power", "z"): z["power"], ("angle_range", "z"): z["swing"],
                ("torque", "x"): o["torque"], ("rate", "x"): o["rate"],
                ("power", "x"): o["power"], ("angle_range", "x"): o["swing"],
                ("acceleration", "x"): o["acceleration"]}

    def coarse(self):
        pts = super().coarse()
        lo, hi = self.bounds()
        A = min(max(J0_ZERO, lo[0]), hi[0])
        B = min(max(J0_ZERO, lo[2]), hi[2])
        Ts = np.geomspace(lo[1], hi[1], 16)
        return pts + [np.array([A, T, B, Tx]) for T in Ts for Tx in Ts[::3]]

    def mean_rate(self, x):
        return max(4 * x[0] / x[1], 4 * x[2] / x[3])

    def least_demanding(self):
        lo, hi = self.bounds()
        x = np.array([lo[0], hi[1], lo[2], hi[3]])
        pk = {k: num_max(v) for k, v in self.peaks(x).items()}
        return pk, {"amplitude": x[0], "period": x[1], "outer_amplitude": x[2],
                    "outer_period": x[3]}


#: Variant (family) name -> class, of the sinusoidal law's variants.
VARIANT_CLASSES = {c.name: c for c in (SinusoidalFamily, DualSinusoidalFamily)}
