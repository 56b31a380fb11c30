"""The rotation-law section: angle, rate and required torque against the turntable's limits."""

from __future__ import annotations

import math

import numpy as np

from insdesign.core.format import fmt, fmt_pct
from insdesign.models.limits import load_verdict
from insdesign.presentation.modulation import metrics_lines, resonance_warnings
from insdesign.reporting import figures
from insdesign.reporting.document import FAIL_COLOR, PASS_COLOR, FigureBlock, Paragraph, Table
from insdesign.reporting.sections.common import Section


def rotation_law_section(design, ctx) -> Section:
    """Angle, rate and required torque over two periods, with the turntable limits.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``[turntable]`` limits (half the ``angle_range`` [rad],
        ``max_rate`` [rad/s], ``max_torque`` [N*m]) are drawn over the law, and whose
        ``mission.duration`` [s] bounds the plot of a law without a period (at most
        600 s).
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"law"``,
        ``"turntable"`` (the required torque and its margins) and ``"metrics"`` (the
        modulation metrics); each missing one is said on the page.

    Returns
    -------
    Section
        Key ``"rotation_law"``: the angle, rate and torque figure, the margins, and the
        numbers (``period`` [s], ``peak_torque`` [N*m], ...).
    """
    s = Section("rotation_law", "The rotation law")
    law, why = ctx.try_get("law")
    if law is None:
        s.missing("the rotation law", why)
        return s
    s.blocks.append(Paragraph(f"Law: {law.describe()}. Axes driven: "
                              f"{', '.join(law.axes)} (z: inner, vertical; x: outer)."))
    T = law.period
    span = 2 * T if math.isfinite(T) and T > 0 else min(600.0, float(design.mission.duration))
    s.put("period", T, "s")
    s.put("plot_span", span, "s")
    t = np.linspace(0.0, span, 2001)
    ang, rate, _ = law.evaluate(t)
    tt, reason = ctx.try_get("turntable")
    torque = band = None
    if tt is not None:
        torque = tt["torque_fn"](t)
        band = list(tt["vehicle_bound"])
    tab = design.turntable
    idx = [0 if a == "z" else 1 for a in law.axes]
    limits = {"angle": [math.degrees(float(tab.angle_range[i]) / 2) for i in idx],
              "rate": [math.degrees(float(tab.max_rate[i])) for i in idx],
              "torque": [float(tab.max_torque[i]) for i in idx]}
    s.blocks.append(FigureBlock(
        figures.law_panels(t, np.degrees(ang), np.degrees(rate), torque, limits, law.axes,
                           torque_band=band),
        height=5.4 if torque is not None else 4.0,
        caption=f"Rotation law over two periods ({fmt(span, 's')}): turntable angle, rate"
                + (" and required torque on a still vehicle (Euler's equations of the "
                   "gimbal bodies: inertia, coupling, viscous and Coulomb friction), dotted "
                   "with the bound of the vehicle's rates and accelerations at the worst "
                   "manoeuvre of the mission at any phase of the law (the optimiser's "
                   "torque constraint)" if torque is not None else "")
                + "; dashed lines are the turntable limits, one pair per value where the "
                  "axes differ (the cable range is drawn as +/- half the allowed swing)."))
    rows = []
    for k, a in enumerate(law.axes):
        rows.append([f"{a}", fmt(float(np.max(np.abs(ang[k]))), "deg"),
                     fmt(float(np.ptp(ang[k])), "deg"), fmt(tab.angle_range[idx[k]], "deg"),
                     fmt(float(np.max(np.abs(rate[k]))), "deg/s"),
                     fmt(tab.max_rate[idx[k]], "deg/s")])
        s.put(f"peak_angle_{a}", float(np.max(np.abs(ang[k]))), "rad")
        s.put(f"swing_{a}", float(np.ptp(ang[k])), "rad")
        s.put(f"peak_rate_{a}", float(np.max(np.abs(rate[k]))), "rad/s")
    s.blocks.append(Table(["axis", "peak angle", "swing", "allowed swing", "peak rate",
                           "rate limit"], rows, caption="Kinematics of the law against "
                          "the turntable limits (over the plotted span)."))
    if tt is None:
        s.missing("required torque, power and margins", reason)
    else:
        rows = []
        for k, a in enumerate(law.axes):
            rows.append([a, fmt(tt["still_peak_torque"][k], "N*m"),
                         fmt(tt["peak_torque"][k], "N*m"),
                         fmt(tt["still_peak_torque"][k] + tt["vehicle_bound"][k], "N*m"),
                         fmt(tab.max_torque[idx[k]], "N*m"),
                         fmt(tt["peak_power"][k], "W"), fmt(tab.max_power[idx[k]], "W")])
        s.put("peak_torque", float(np.max(tt["peak_torque"])), "N*m")
        s.put("still_peak_torque", float(np.max(tt["still_peak_torque"])), "N*m")
        s.put("vehicle_torque_bound", np.asarray(tt["vehicle_bound"], float), "N*m")
        s.put("torque_margin", float(tt["torque_margin"]), "1")
        s.put("peak_power", float(np.max(tt["peak_power"])), "W")
        s.blocks.append(Table(["axis", "peak torque, still vehicle",
                               "peak torque, mission", "worst case (bound)",
                               "torque limit", "peak power", "power limit"], rows,
                              caption=f"Turntable loads, on a still vehicle and at the "
                                      f"mission's manoeuvres (the body's angular "
                                      f"acceleration and rates, Euler's equations of the "
                                      f"gimbal bodies); torque margin "
                                      f"{fmt_pct(tt['torque_margin'])} of the limit."))
        s.blocks.append(Paragraph(load_verdict(tt["load"].margins),
                                  color=PASS_COLOR if tt["feasible"] else FAIL_COLOR))
    m, why = ctx.try_get("metrics")
    if m is None:
        s.missing("the modulation metrics beyond the mean residual", why)
        return s
    s.put("cycle_offset", float(m.offset_horizontal), "s")
    s.put("attitude_offset", float(m.attitude_offset), "rad")
    s.put("attitude_offset_position", float(m.attitude_offset_position), "m")
    s.put("velocity_offset_position", float(m.velocity_offset_position), "m")
    s.put("cycle_residual", float(m.cycle_residual), "1")
    s.put("level_residual", float(m.level_residual), "1")
    s.numbers["resonances"] = [r.__dict__ for r in m.resonances]
    for w in resonance_warnings(m):
        s.blocks.append(Paragraph(w, color=FAIL_COLOR))
    s.blocks.append(Paragraph(" ".join(line.strip() for line in metrics_lines(m)[2:]),
                              size=8.5))
    return s
