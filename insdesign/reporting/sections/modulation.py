"""The modulation section: residual fractions of constant sensor errors (eq. 11), and the
residual of the sinusoidal law against its amplitude (eq. 13)."""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.modulation import J0_ZERO, sinusoidal_residual
from insdesign.core.format import fmt, fmt_entry
from insdesign.reporting import figures
from insdesign.reporting.document import FigureBlock, Paragraph, Table
from insdesign.reporting.sections.common import Section


def modulation_section(design, ctx) -> Section:
    """Residual fractions of constant sensor errors, and residual against amplitude.

    The residual fractions are the entries of the period mean of ``C_ns`` (eq. 11); the
    sinusoidal law's against its amplitude is ``J0(phi_m)`` (eq. 13).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose gyro scale factor, its asymmetry and the misalignment
        (``imu.gyro``, the largest over the axes) scale the rectified drifts [rad/s]
        the law leaves, and whose sinusoid amplitude (``rotation.amplitude`` [rad], when
        ``rotation.law = "sinusoidal"``) is marked on the residual curve.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"modulation"`` and
        ``"residual_sweep"``; each missing one is said on the page.

    Returns
    -------
    Section
        Key ``"modulation"``: the residual table and curve, and the numbers
        (``horizontal_residual_fraction`` [1], ``mean_rate`` [rad/s], ...).
    """
    s = Section("modulation", "Modulation of constant sensor errors")
    s.blocks.append(Paragraph(
        "A constant sensor error e_s enters the navigation frame as C_ns(t) e_s (eq. 7). "
        "Its mean over a period of the law, mean(C_ns) e_s, is what survives the "
        "modulation (eq. 11); the entries of mean(C_ns) are the residual fractions."))
    mod, reason = ctx.try_get("modulation")
    if mod is None:
        s.missing("the modulation analysis of this law", reason)
    else:
        for k in ("horizontal_residual_fraction", "vertical_residual_fraction"):
            s.put(k, float(mod[k]), "1")
        for k in ("mean_rate", "peak_rate"):
            s.put(k, float(mod[k]), "rad/s")
        s.put("swing", float(mod["swing"]), "rad")
        rbs = np.asarray(mod["residual_by_sensor_axis"], float)
        s.put("residual_by_sensor_axis", rbs, "1")
        M = s.put("mean_C_ns", np.asarray(mod["mean_C_ns"], float), "1")
        err = mod["abserr"]      # the precision of each average: below it, a zero
        nav = ("east", "north", "up")
        rows = [[nav[i]] + [fmt_entry(M[i, j], err["mean_C_ns"]) for j in range(3)]
                for i in range(3)]
        rows.append(["horizontal residual (column norm)"]
                    + [fmt_entry(x, err["residual_by_sensor_axis"]).lstrip("+") for x in rbs])
        s.blocks.append(Table(["navigation axis", "sensor x", "sensor y", "sensor z"],
                              rows, widths=[3, 1.5, 1.5, 1.5],
                              caption="Residual fractions mean(C_ns) over one period: the "
                                      "fraction of a constant error on each sensor axis "
                                      "(column) that survives on each navigation axis (row)."))
        g = design.imu.gyro
        sf, asym = float(np.max(g.scale_factor)), float(np.max(g.scale_factor_asymmetry))
        mis = float(np.max(g.misalignment))
        rect = {"scale_factor": (mod["scale_factor_horizontal"], sf),
                "asymmetry": (mod["asymmetry_horizontal"], asym),
                "misalignment": (mod["misalignment_horizontal"], mis)}
        rows = [["horizontal residual fraction (largest, any bias direction)",
                 fmt(mod["horizontal_residual_fraction"], "1",
                     atol=err["horizontal_residual_fraction"]), ""],
                ["vertical residual fraction", fmt(mod["vertical_residual_fraction"], "1",
                                                   atol=err["vertical_residual_fraction"]),
                 ""],
                ["mean rate", fmt(mod["mean_rate"], "deg/s"), ""],
                ["peak rate", fmt(mod["peak_rate"], "deg/s"), ""],
                ["swing", fmt(mod["swing"], "deg"),
                 "slip rings needed" if mod["needs_slip_rings"] else "a cable will do"]]
        for name, (per_unit, spec) in rect.items():
            drift = per_unit * spec
            s.put(f"{name}_rectified_drift_per_unit", float(per_unit), "rad/s")
            s.put(f"{name}_rectified_drift", float(drift), "rad/s")
            rows.append([f"rectified horizontal drift from gyro {name.replace('_', ' ')}",
                         fmt(drift, "deg/h", 3, atol=err[f"{name}_horizontal"] * spec),
                         f"{fmt(spec, 'arcsec' if name == 'misalignment' else 'ppm', 3)} "
                         f"of this IMU"])
        # what persists through the dwells: the cycle-mean of the rectified turn steps
        for name, (_, spec) in rect.items():
            for plane, what in (("horizontal", "tilt"), ("vertical", "heading")):
                key = f"{name}_offset_{plane}"
                if key not in mod:
                    continue
                per_unit = float(mod[key])
                s.put(f"{key}_per_unit", per_unit, "rad")
                s.put(f"{name}_persistent_{what}", per_unit * spec, "rad")
                rows.append([f"persistent {what} from gyro {name.replace('_', ' ')} (cycle "
                             f"mean of the turn steps)",
                             fmt(per_unit * spec, "arcsec", 3,
                                 atol=err.get(key, 0.0) * spec),
                             "held through the dwells; zero mean drift does not remove "
                             "it"])
        s.blocks.append(Table(["quantity", "value", "note"], rows, widths=[4.4, 1.6, 2.2],
                              caption="Modulation of the design's law over one period "
                                      f"({mod['quadrature']}). A persistent tilt gives a "
                                      "Schuler oscillation of about R times it; a "
                                      "persistent heading error a position error that "
                                      "grows at about R Omega cos(L) times it.",
                              align=["l", "r", "l"]))
    amp = np.linspace(0.0, 360.0, 721)
    zero = math.degrees(s.put("j0_first_zero", J0_ZERO, "rad"))
    numeric_amp = numeric = None
    sweep, why = ctx.try_get("residual_sweep")
    if sweep is not None:
        numeric_amp, numeric = sweep
        s.put("residual_sweep_amplitude", np.radians(numeric_amp), "rad")
        s.put("residual_sweep_fraction", np.asarray(numeric), "1")
    design_amp = (math.degrees(design.rotation.amplitude)
                  if design.rotation.law == "sinusoidal" else None)
    s.blocks.append(FigureBlock(
        figures.residual_curve(amp, sinusoidal_residual(np.radians(amp)), numeric_amp,
                               numeric, design_amp, zero), height=3.6,
        caption="Residual fraction of a constant horizontal bias under the sinusoidal law "
                "phi_m sin(2 pi t/T) (eq. 12) against its amplitude: the closed form J0 "
                "(eq. 13)" + (" and the numeric period average of insdesign.analyses.modulation"
                              if numeric is not None else "")
                + f"; the first zero, {zero:.2f} deg, is the compensating amplitude."))
    if sweep is None:
        s.missing("the numeric residual sweep (an independent check of eq. 13)", why)
    return s
