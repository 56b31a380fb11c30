"""The error-model section: modal periods against closed forms, poles, frequency response."""

from __future__ import annotations

import math

import numpy as np

from insdesign.core import earth
from insdesign.core.format import fmt, fmt_pct
from insdesign.reporting import figures
from insdesign.reporting.document import FigureBlock, Paragraph, Table
from insdesign.reporting.sections.common import Section


def error_model_section(design, ctx) -> Section:
    """Modal table (Schuler, Foucault, Earth rate) and the frequency response.

    Of the linearised error model (5)-(7) at the mission's start, against the closed
    forms ``2 pi sqrt(R/g)``, ``2 pi / (Omega sin L)`` and ``2 pi / Omega``.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``mission.latitude`` [rad] and ``mission.altitude`` [m] give
        the closed-form periods, and whose heading and vertical channel are named.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"modal"`` (the model's
        periods, poles and frequency response); when it gave no result the page says
        why and shows the closed forms alone.

    Returns
    -------
    Section
        Key ``"error_model"``: the modal table and figures, and the periods [s].
    """
    s = Section("error_model", "The error model")
    lat = float(design.mission.latitude)
    alt = float(design.mission.altitude)
    s.blocks.append(Paragraph(
        f"Linearised error model (5)-(7) at the mission's start, latitude "
        f"{fmt(lat, 'deg')}, altitude {fmt(alt, 'm')}. Closed forms: Schuler period "
        f"2 pi sqrt(R/g), Foucault period 2 pi / (Omega sin(lat)), Earth rate period "
        f"2 pi / Omega."))
    closed = {"schuler": float(earth.schuler_period(lat, alt)),
              "foucault": float(earth.foucault_period(lat)),
              "earth_rate": 2 * math.pi / earth.RATE}
    modal, reason = ctx.try_get("modal")
    rows = []
    for key, label in (("schuler", "Schuler"), ("foucault", "Foucault"),
                       ("earth_rate", "Earth rate (sidereal day)")):
        s.put(f"{key}_period_closed_form", closed[key], "s")
        model = modal["periods"].get(key) if modal is not None else None
        if model is not None:
            s.put(f"{key}_period_model", float(model), "s")
        rows.append([label, fmt(closed[key], "min", 5), fmt(closed[key], "h", 5),
                     fmt(model, "min", 5) if model is not None else "-",
                     fmt_pct((model - closed[key]) / closed[key], 2)
                     if model is not None else "-"])
    s.blocks.append(Table(["mode", "closed form", "closed form", "model poles",
                           "difference"], rows, widths=[2.4, 1.5, 1.5, 1.5, 1.2],
                          caption="Modal periods of the error model at rest at the "
                                  "mission's latitude and altitude: closed forms and the "
                                  "periods identified from the model's poles."))
    if modal is None:
        s.missing("periods from the model's poles, and the frequency response", reason)
        return s
    s.put("speed", modal["speed"], "m/s")
    rows = []
    for i, m in enumerate(modal["modes"]):
        for k, u in (("pole_real", "1/s"), ("pole_imag", "1/s"), ("period", "s"),
                     ("time_constant", "s")):
            s.put(f"mode_{i}_{k}", m[k], u)
        rows.append([m["mode"], f"{m['pole_real']:+.4e}", f"{m['pole_imag']:+.4e}",
                     fmt(m["period"], "min", 5, inf="inf"),
                     fmt(m["time_constant"], "h", 4, inf="inf")])
    s.blocks.append(Table(["mode", "pole, real part [1/s]", "imaginary part [1/s]",
                           "period", "time constant"], rows, widths=[2.2, 1.7, 1.7, 1.3, 1.3],
                          caption=f"Poles of the error model (5) at the mission start, "
                                  f"in flight (speed {fmt(modal['speed'], 'm/s')}, heading "
                                  f"{fmt(design.mission.heading, 'deg')}, vertical channel "
                                  f"{design.analysis.vertical_channel}): the transport rate "
                                  f"shifts the Foucault and Earth-rate modes; an infinite "
                                  f"time constant is an undamped mode, a negative one a "
                                  f"growing mode. These are frozen-time poles of a moving-base "
                                  f"model: a small positive real part, of the order of "
                                  f"v tan(lat) / R, comes from the transport-rate and metric "
                                  f"terms and does not by itself mean the error dynamics "
                                  f"along the route diverge.", size=7.5))
    fr = modal["frequency_response"]
    ys = {f"{fr['input']} -> {o}": fr["magnitude"][i] * math.pi / 180.0 / 3600.0
          for i, o in enumerate(fr["outputs"])}
    s.put("frequency_response_omega", fr["omega"], "rad/s")
    s.put("frequency_response_magnitude", fr["magnitude"], "m/(rad/s)")
    vl = [(fr["schuler_frequency"], "Schuler frequency")]
    if fr["modulation_frequency"] is not None:
        s.put("modulation_frequency", fr["modulation_frequency"], "rad/s")
        s.put("gain_at_modulation", fr["gain_at_modulation"], "m/(rad/s)")
        vl.append((fr["modulation_frequency"],
                   f"modulation 2 pi/T = "
                   f"{fr['modulation_frequency'] / fr['schuler_frequency']:.3g} x Schuler"))
    s.blocks.append(FigureBlock(
        figures.xy_curve(fr["omega"], ys, "frequency [rad/s]",
                         "position error per gyro bias [m per deg/h]", logx=True, logy=True,
                         vlines=vl), height=3.6,
        caption="Frequency response of the error model from a constant-amplitude gyro bias "
                "on sensor axis x (block at zero table angle) to the east and north "
                "position errors. Above the Schuler frequency the gain falls as w^-3: a "
                "bias modulated well above it is averaged out."))
    if fr["gain_at_modulation"] is not None:
        g = np.asarray(fr["gain_at_modulation"]) * math.pi / 180.0 / 3600.0
        s.blocks.append(Paragraph(
            "Gain at the modulation frequency: " + ", ".join(
                f"{o} {g[i]:.4g} m per deg/h" for i, o in enumerate(fr["outputs"]))
            + " (per unit amplitude of a bias oscillating at 2 pi/T)."))
    return s
