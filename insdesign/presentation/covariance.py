"""The covariance analysis (:class:`insdesign.analyses.covariance.CovarianceResult`) for people:
its settings in words, the sigmas in display units, the text of ``insdesign covariance``
and its ``--json`` object.

The result's ``settings`` hold codes (``"initial_alignment": "perfect"``);
:func:`covariance_settings` turns them into the sentences a reader needs (the CLI's JSON
and the report show those).
"""

from __future__ import annotations

from typing import Any

from insdesign.core.display import state_unit
from insdesign.core.format import fmt, in_unit, number

#: Setting -> code -> what it means.
SETTING_TEXTS = {
    "initial_alignment": {
        "perfect": "perfect (zero initial position, velocity and attitude error)",
        "given": "given sigmas (independent of the sensor errors)",
        "gyrocompass": "stationary gyrocompass"},
    "process_noise": {
        "arw-vrw-gauss-markov": "gyro ARW, accel VRW (white, sensor frame), "
                                "Gauss-Markov and rate-random-walk driving"},
    "cep": {"exact": "exact for the 2x2 horizontal covariance"},
    "growth": {"least-squares": "least-squares slope of sigma_h(t) over the whole mission"},
}


def alignment_text(settings: dict) -> str:
    """The initial alignment assumption of a covariance analysis, in words."""
    code = settings.get("initial_alignment")
    if code == "attitude":
        return (f"attitude sigma {list(settings['initial_attitude_sigma'])} rad, zero "
                f"position/velocity")
    al = settings.get("alignment") or {}
    init = settings.get("initial_sigma") or {}
    if code == "gyrocompass":
        turn = ("the block turning by the design's law" if al.get("rotation") == "law"
                else "the block held")
        text = (f"stationary gyrocompass of {fmt(al.get('duration_s'), 'min')}, {turn}, "
                f"zero-velocity updates ({fmt(al.get('velocity_noise'), 'm/s')} 1 sigma); "
                f"the navigation state is reset, the sensor errors are not recalibrated, so "
                f"the initial errors are correlated with them")
    elif code == "given":
        text = SETTING_TEXTS["initial_alignment"]["given"]
    else:
        return SETTING_TEXTS["initial_alignment"].get(code, str(code))
    if init:
        tilt = max(init.get("phiE", 0.0), init.get("phiN", 0.0))
        text += (f"; initial tilt sigma {fmt(tilt, 'arcmin')}, heading sigma "
                 f"{fmt(init.get('phiU', 0.0), 'arcmin')}")
    return text


def validity_notes(settings: dict) -> list[dict]:
    """:func:`validity_warnings` as entries of the JSON ``warnings`` (code
    ``linear_model``)."""
    from insdesign.presentation.envelope import warning
    return [warning("linear_model", w) for w in validity_warnings(settings)]


def validity_warnings(settings: dict) -> list[str]:
    """Warnings about the linear model's validity, from ``settings["linear_model"]``: the
    small-angle error model (5)-(7) is not to be trusted when the attitude sigma leaves the
    small-angle range (its numbers are then shown, but not as if they meant something)."""
    lm = settings.get("linear_model")
    if not lm or lm.get("small_angle", True):
        return []
    return [f"the attitude sigma reaches {fmt(lm['max_attitude_sigma'], 'deg')}, beyond "
            f"the small-angle range of the linear error model ({fmt(lm['limit'], 'deg')}): "
            f"its covariance, CEP and budget are not reliable here; use the nonlinear "
            f"Monte Carlo (insdesign montecarlo)"]


def covariance_settings(settings: dict) -> dict:
    """``settings`` with each code replaced by what it means (:data:`SETTING_TEXTS`)."""
    out = dict(settings)
    for key, texts in SETTING_TEXTS.items():
        if key in out:
            out[key] = texts.get(out[key], out[key])
    if "initial_alignment" in settings:
        out["initial_alignment"] = alignment_text(settings)
    return out


def display_sigma(res: Any) -> dict[str, tuple[float, str]]:
    """Final 1-sigma of each navigation state in its display unit: ``name -> (value,
    unit)`` (attitude in arcmin, ...; :data:`.display.STATE_UNITS`)."""
    out = {}
    for i, (n, u) in enumerate(zip(res.state_names, res.state_units)):
        uu = state_unit(u)
        out[n] = (in_unit(res.sigma[-1, i], uu), uu)
    return out


def covariance_text(res: Any, periods: dict, latitude: float) -> str:
    """The text of ``insdesign covariance``: the headline sigmas, each state's final
    sigma and the modal periods at rest (``periods`` [s], at ``latitude`` [rad])."""
    s = res.settings
    lines = [f"# covariance analysis (8): {s.get('n_states')} states, step "
             f"{fmt(s.get('step_s'), 's')}, {fmt(res.t[-1], 'h')}",
             f"# initial alignment: {alignment_text(s)}"]
    for label, value, units in (
            ("final horizontal sigma ", res.final_horizontal_sigma, ("m", "nmi")),
            ("final CEP              ", res.final_cep, ("m", "nmi")),
            ("horizontal sigma growth", res.horizontal_sigma_growth, ("m/s", "nmi/h"))):
        lines.append(f"{label}  {fmt(value, units[0], 6)}  ({fmt(value, units[1], 6)})")
    lines.append("final 1-sigma per state:")
    for n, (v, u) in display_sigma(res).items():
        lines.append(f"  {n:<6} {number(v, '12.5g')} {u}")
    lines.append(f"modal periods (at rest, {fmt(latitude, 'deg')}): Schuler "
                 f"{number(periods['schuler'], '.4f', 'min')} min, Foucault "
                 f"{number(periods['foucault'], '.4f', 'h')} h, Earth rate "
                 f"{number(periods['earth_rate'], '.4f', 'h')} h")
    return "\n".join(lines)


def settings_units(state_names, state_units=None) -> dict:
    """The units of the ``settings`` of a covariance or budget ``--json`` (counts "1");
    the navigation states' units by their names (``d*`` m, ``dV*`` m/s, ``phi*`` rad)
    unless given."""
    if state_units is None:
        state_units = ["m/s" if n.startswith("dV") else "rad" if n.startswith("phi")
                       else "m" for n in state_names]
    return {"step_s": "s", "output_step_s": "s", "duration_s": "s",
            "initial_attitude_sigma": "rad", "n_states": "1",
            "alignment": {"duration_s": "s", "step_s": "s", "velocity_noise": "m/s",
                          "prior_tilt": "rad", "prior_heading": "rad",
                          "position_sigma": "m"},
            "initial_sigma": dict(zip(state_names, state_units)),
            "linear_model": {"max_attitude_sigma": "rad", "limit": "rad"}}


def covariance_json(res: Any, periods: dict) -> dict:
    """The body of ``insdesign covariance --json`` (SI, with ``units``; the design's
    identity is the envelope's, :mod:`.envelope`)."""
    final_sigma = {n: float(res.sigma[-1, i]) for i, n in enumerate(res.state_names)}
    units = {"final_horizontal_sigma": "m", "cep": "m", "horizontal_sigma_growth": "m/s",
             "duration": "s", "modal_periods": "s", "final_sigma": {
                 n: u for n, u in zip(res.state_names, res.state_units)},
             "final_body_attitude_sigma": "rad",
             "settings": settings_units(res.state_names, res.state_units)}
    return {
        "final_horizontal_sigma": res.final_horizontal_sigma,
        "cep": res.final_cep,
        "horizontal_sigma_growth": res.horizontal_sigma_growth,
        "duration": float(res.t[-1]),
        "modal_periods": periods,
        "modal_periods_note": "from the poles of the error model at rest at the initial "
                              "position",
        "final_sigma": final_sigma,
        "final_body_attitude_sigma": dict(zip(("psiE", "psiN", "psiU"),
                                              map(float, res.body_attitude_sigma[-1]))),
        "settings": {k: v for k, v in covariance_settings(res.settings).items()
                     if k != "design_digest"},     # the envelope's design.digest
        "units": units,
    }
