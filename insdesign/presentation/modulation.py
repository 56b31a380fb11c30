"""The modulation analysis (:class:`insdesign.analyses.modulation.ModulationResult`) for people:
the text table of ``insdesign modulation`` and its ``--json`` object.

Values below the analysis' own rounding bound (``ModulationResult.abserr``) are shown as
0: e.g. the vertical drift that a scale-factor error rectifies under a rotation about the
vertical is zero in exact arithmetic, and its computed 1e-17 rad/s is rounding.
"""

from __future__ import annotations

import math
from typing import Any

from insdesign.core.format import fmt, number

_NAV = ("E", "N", "U")
_PPM = 1e-6


def _err(res: Any, name: str, scale: float = 1.0) -> float:
    """Precision of ``name`` [SI], times ``scale`` (0 when the result states none)."""
    return float(getattr(res, "abserr", {}).get(name, 0.0)) * scale


def modulation_table(res: Any) -> list[str]:
    """A readable table with units (angles in deg, rates in deg/s, drifts in deg/h)."""
    L = [f"# modulation analysis: {res.law}",
         f"# averaged over one period, {number(res.period, '.6g')} s ({res.quadrature})",
         "",
         "mean projection mean(C_ns): fraction of a constant sensor-axis bias "
         "surviving into each nav axis",
         "            sensor x    sensor y    sensor z"]
    e = _err(res, "mean_C_ns")
    for n, row in zip(_NAV, res.mean_C_ns):
        L.append(f"  nav {n}   " + "".join(f"{number(v, '+11.6f', atol=e)} " for v in row))
    h_frac = number(res.horizontal_residual_fraction, "10.6f",
                    atol=_err(res, "horizontal_residual_fraction"))
    v_frac = number(res.vertical_residual_fraction, "10.6f",
                    atol=_err(res, "vertical_residual_fraction"))
    L += ["",
          f"horizontal residual fraction  {h_frac}   (largest, over bias directions)",
          f"vertical residual fraction    {v_frac}",
          "horizontal residual by sensor axis  " + "  ".join(
              f"{a} {number(v, '.6f', atol=_err(res, 'residual_by_sensor_axis'))}"
              for a, v in zip("xyz", res.residual_by_sensor_axis)),
          "",
          "rectified drift per unit gyro error, horizontal / vertical [deg/h per ppm]:"]
    for label, key, note in (("scale factor ", "scale_factor", ""),
                             ("asymmetry    ", "asymmetry", ""),
                             ("misalignment ", "misalignment", "   (per urad)")):
        h, v = f"{key}_horizontal", f"{key}_vertical"
        L.append(f"  {label} "
                 f"{number(getattr(res, h) * _PPM, '11.4g', 'deg/h', _err(res, h, _PPM))} / "
                 f"{number(getattr(res, v) * _PPM, '11.4g', 'deg/h', _err(res, v, _PPM))}"
                 + note)
    L += ["", "persistent attitude error per unit gyro error (cycle-mean of the turn steps "
              "held through the dwells),", "horizontal / vertical [arcsec per ppm]:"]
    for label, key, note in (("scale factor ", "scale_factor", ""),
                             ("asymmetry    ", "asymmetry", ""),
                             ("misalignment ", "misalignment", "   (per urad)")):
        h, v = f"{key}_offset_horizontal", f"{key}_offset_vertical"
        L.append(f"  {label} "
                 f"{number(getattr(res, h) * _PPM, '11.4g', 'arcsec', _err(res, h, _PPM))} / "
                 f"{number(getattr(res, v) * _PPM, '11.4g', 'arcsec', _err(res, v, _PPM))}"
                 + note)
    L += ["", "axis  mean rate   peak rate   peak acc.    swing min   swing max",
          "      [deg/s]     [deg/s]     [deg/s^2]    [deg]       [deg]"]
    for i, a in enumerate(res.axes):
        L.append(f"  {a}   {number(res.mean_rate[i], '9.4f', 'deg/s')}   "
                 f"{number(res.peak_rate[i], '9.4f', 'deg/s')}   "
                 f"{number(res.peak_acceleration[i], '9.4f', 'deg/s^2')}   "
                 f"{number(res.swing[i, 0], '9.3f', 'deg')}   "
                 f"{number(res.swing[i, 1], '9.3f', 'deg')}")
    L.append("")
    L.append("slip rings needed: " + ("yes" if res.needs_slip_rings else
                                      "no (a cable will do)"))
    if res.angle_range is not None:
        rng = ", ".join(f"{a} {fmt(r, 'deg')}" if math.isfinite(r) else f"{a} unlimited"
                        for a, r in zip(res.axes, res.angle_range))
        L.append(f"turntable angle range: {rng}; swing fits: "
                 + ("yes" if res.cable_ok else "NO"))
    return L


_BAND_NAMES = {"schuler": "Schuler", "earth-rate": "Earth-rate (sidereal day)",
               "foucault": "Foucault"}


def _ordinal(n: int) -> str:
    return f"{n}{'th' if 10 <= n % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(n % 10, 'th')}"


def resonance_warnings(m: Any) -> list[str]:
    """One warning per harmonic of the modulation near a natural period of the INS
    (:class:`insdesign.analyses.modulation.ModulationMetrics`)."""
    out = []
    for r in m.resonances:
        which = "fundamental" if r.harmonic == 1 else f"{_ordinal(r.harmonic)} harmonic"
        out.append(f"WARNING: the {which} of the modulation (period "
                   f"{number(r.period, '.5g')} s) is {number(100 * abs(r.detuning), '.2g')}% "
                   f"from the {_BAND_NAMES[r.band]} period {number(r.band_period, '.5g')} s, "
                   f"with {number(r.amplitude, '.2g')} of a unit bias: the error it "
                   f"leaves is driven near resonance; change the period (dwell, rotate "
                   f"time) so that no strong harmonic falls in the band")
    return out


def schuler_cycle_lines(m: Any) -> list[str]:
    """One warning per harmonic of the law's cycle that the Schuler loop integrates over
    the mission (:func:`insdesign.analyses.modulation.schuler_cycle_resonances`)."""
    out = []
    for r in getattr(m, "schuler_cycles", []):
        which = "fundamental" if r.harmonic == 1 else f"{_ordinal(r.harmonic)} harmonic"
        band = 100 * (r.detuning_band if hasattr(r, "detuning_band") else math.nan)
        out.append(f"WARNING: the indexing cycle of {number(r.period_over_schuler, '.4g')} "
                   f"Schuler periods puts its {which} ({number(r.amplitude, '.2g')} of a unit "
                   f"bias) near the Schuler frequency: over the "
                   f"{number(r.duration / 3600, '.3g')} h mission the Schuler loop "
                   f"integrates it, bringing back about {number(100 * r.fraction, '.2g')}% of "
                   f"the error growth of an unmodulated bias (R |c_k| b S / 2); make the "
                   f"cycle length differ from {r.harmonic} Schuler periods by more than "
                   f"{number(band, '.2g')}%")
    return out


def metrics_lines(m: Any) -> list[str]:
    """The metrics beyond the mean residual: resonances, cycle-mean offset, manoeuvres."""
    L = ["", "beyond the mean residual:"]
    L += ["  " + w for w in resonance_warnings(m)] or [
        "  no strong harmonic of the modulation within "
        "25% of the Schuler, Earth-rate or Foucault period"]
    L += ["  " + w for w in schuler_cycle_lines(m)]
    L.append(f"  cycle-mean attitude offset per unit bias: {number(m.offset_horizontal, '.4g')} s"
             + (f"; with this IMU {fmt(m.attitude_offset, 'arcsec', 3)} of attitude (about "
                f"{number(m.attitude_offset_position, '.3g')} m of Schuler oscillation) and "
                f"{number(m.velocity_offset, '.3g')} m/s of velocity (about "
                f"{number(m.velocity_offset_position, '.3g')} m)"
                if math.isfinite(m.attitude_offset) else ""))
    if math.isfinite(m.cycle_residual):
        L.append(f"  coupling with manoeuvres: the largest residual over a cycle of the "
                 f"mission is {number(m.cycle_residual, '.3g')} of a bias (cycle from t = "
                 f"{number(m.cycle_residual_time, '.0f')} s), against "
                 f"{number(m.level_residual, '.3g', atol=1e-15)} in level flight")
    return L


def modulation_text(res: Any, design: Any, heading: float, metrics: Any = None) -> str:
    """The text of ``insdesign modulation``: the design, the body attitude and the table,
    and the metrics beyond the mean residual when given."""
    return "\n".join([f"# design {design.name!r} ({design.source}); body level, heading "
                      f"{fmt(heading, 'deg')}"] + modulation_table(res)
                     + (metrics_lines(metrics) if metrics is not None else []))


def modulation_json(res: Any, design: Any, heading: float, metrics: Any = None) -> dict:
    """The body of ``insdesign modulation --json`` (SI, with ``units``; the design's
    identity is the envelope's, :mod:`.envelope`), with the metrics beyond the mean
    residual when given (their resonance warnings go to the envelope's ``warnings``)."""
    data = res.to_dict()
    data["heading"] = heading
    data["units"]["heading"] = "rad"
    data["units"]["abserr"] = {k: data["units"][k] for k in data["abserr"]}
    if metrics is not None:
        m = metrics.to_dict()
        data["units"]["metrics"] = m.pop("units")
        data["metrics"] = m
    return data
