"""The providers of the rotation law and its turntable: the law, the vehicle's manoeuvres,
the table's load, the modulation of constant sensor errors and its metrics."""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.modulation import analyze, modulation_metrics
from insdesign.models.rotation import Sinusoidal, law_from_design
from insdesign.models.trajectory import build_trajectory
from insdesign.models.turntable import Turntable, design_motion, vehicle_torque_bounds
from insdesign.models.turntable_load import turntable_load
from insdesign.reporting.context import ReportContext, Unavailable

# ------------------------------------------------------------------ rotation and table

def law(ctx: ReportContext):
    return law_from_design(ctx.design)


def motion(ctx: ReportContext):
    """The vehicle's manoeuvres (:func:`insdesign.models.turntable.design_motion`)."""
    return design_motion(ctx.design)


def turntable(ctx: ReportContext) -> dict:
    """Torque, power and margins of the design's law (``insdesign.models.turntable``), over a
    period on a still vehicle and at the mission's manoeuvres.

    ``load`` is the :class:`~insdesign.models.turntable_load.TurntableLoad` itself, whose
    margins the sections read (and word through :func:`insdesign.models.limits.load_verdict`);
    ``torque_fn`` gives the gimbal torques on a still vehicle, ``vehicle_bound`` [N*m]
    per axis the bound of the vehicle's and coupling terms over the mission (the
    optimiser's worst case over the law's phase).
    """
    table = Turntable.from_design(ctx.design)
    lw = ctx.get("law")
    mo = ctx.get("motion")
    load = turntable_load(lw, table, motion=mo)

    def torque_fn(t):
        z = np.zeros(np.shape(t))
        ang, rate, acc = lw.evaluate(t)
        h = {ax: (ang[i], rate[i], acc[i]) for i, ax in enumerate(lw.axes)}
        inner, outer = h.get("z", (z, z, z)), h.get("x", (z, z, z))
        tq = dict(zip(("z", "x"), table.gimbal_torques(*inner, *outer)))
        return np.array([tq[a] for a in lw.axes])

    peak_t = [load.margin("torque", a).peak for a in lw.axes]
    peak_p = [load.margin("power", a).peak for a in lw.axes]
    margin = min(load.margin("torque", a).margin for a in lw.axes)
    rates = {a: load.margin("rate", a).peak for a in lw.axes}
    bound = vehicle_torque_bounds(table, mo, tuple(lw.axes), rates.get("z", 0.0),
                                  rates.get("x", 0.0))
    return {"torque_fn": torque_fn, "peak_torque": np.array(peak_t),
            "peak_power": np.array(peak_p), "torque_margin": margin,
            "still_peak_torque": np.array([load.still_peak_torque[a] for a in lw.axes]),
            "vehicle_bound": np.array([float(bound[a]) for a in lw.axes]),
            "feasible": load.feasible, "load": load}


def metrics(ctx: ReportContext):
    """The metrics beyond the mean residual (:func:`insdesign.analyses.modulation.
    modulation_metrics`): resonances, cycle-mean offset, coupling with manoeuvres."""
    lw = ctx.get("law")
    if not math.isfinite(lw.period):
        raise Unavailable("the law never repeats: it has no modulation spectrum")
    d = ctx.design
    return modulation_metrics(lw, float(d.mission.latitude), float(d.mission.altitude), d,
                              build_trajectory(d))


# ------------------------------------------------------------------ modulation

def modulation(ctx: ReportContext) -> dict:
    """``insdesign.analyses.modulation.analyze`` of the design's law, as a dict (SI)."""
    design = ctx.design
    lw = ctx.get("law")
    idx = [0 if a == "z" else 1 for a in lw.axes]
    r = analyze(lw, angle_range=design.turntable.angle_range[idx])
    return r.to_dict()


def residual_sweep(ctx: ReportContext):
    """Numeric residual of the sinusoidal law, mean(cos phi) (signed), at 25 amplitudes.

    An independent check of the closed form J0 (eq. 13): ``insdesign.analyses.modulation``
    averages ``C_ns`` numerically over a period.
    """
    amp = np.linspace(0.0, 360.0, 25)
    vals = [analyze(Sinusoidal(math.radians(a), 120.0)).mean_C_ns[0, 0] for a in amp]
    return amp, np.array(vals)
