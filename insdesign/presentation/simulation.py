"""The nonlinear simulation (:class:`insdesign.analyses.simulation.SimulationResult`) for people:
its assumptions in words, the text of ``insdesign simulate`` and its ``--json`` object."""

from __future__ import annotations

from typing import Any

from insdesign.core.format import fmt, number

#: Setting of ``SimulationResult.info`` -> code -> what it means.
INFO_TEXTS = {
    "initial_alignment": {
        "perfect": "perfect (true initial attitude, velocity and position)",
        "gyrocompass": "initial errors drawn from the stationary gyrocompass, jointly "
                       "with the sensor errors",
        "given": "initial errors drawn from the given alignment sigmas",
        "given-errors": "the initial errors given"},
    "error_scenario": {
        "random": "sensor errors drawn from the 1-sigma spec",
        "nominal": "nominal sensor errors: the constant errors as given, with their signs; "
                   "noise terms drawn with the seed"},
}


def simulation_info(info: dict) -> dict:
    """``info`` with each code replaced by what it means (:data:`INFO_TEXTS`)."""
    out = dict(info)
    for key, texts in INFO_TEXTS.items():
        if key in out:
            out[key] = texts.get(out[key], out[key])
    return out


def simulation_json(res: Any) -> dict:
    """The body of ``insdesign simulate --json`` (SI, with ``units``; the design's
    identity is the envelope's, :mod:`.envelope`)."""
    data = res.summary()
    for key in ("law", "vertical_channel", "imu_rate", "steps"):
        data[key] = res.info[key]
    for key in ("error_scenario", "initial_alignment"):
        if key in res.info:
            data[key] = INFO_TEXTS[key].get(res.info[key], res.info[key])
    if "initial_errors" in res.info:
        names = ("dE", "dN", "dU", "dVE", "dVN", "dVU", "phiE", "phiN", "phiU")
        data["initial_errors"] = dict(zip(names, res.info["initial_errors"]))
        data["units"]["initial_errors"] = dict(zip(names, ("m",) * 3 + ("m/s",) * 3
                                                   + ("rad",) * 3))
    data["duration"] = float(res.t[-1])
    data["timings"] = res.info["timings"]
    data["units"].update({"imu_rate": "Hz", "duration": "s", "timings": "s", "steps": "1",
                          "seed": "1"})
    return data


def simulation_text(res: Any, design_name: str) -> str:
    """The text of ``insdesign simulate``: final and largest errors, with units."""
    s, info = res.summary(), res.info

    def triple(v, unit):
        return " ".join(number(x, "10.4g", unit) for x in v) + f" {unit}"

    where = (f"sensor errors drawn from the spec with seed {res.seed}"
             if info.get("error_scenario", "random") == "random" else
             "nominal sensor errors (signed, as given)"
             + (f", noise drawn with seed {res.seed}" if res.seed is not None else ""))
    lines = [
        f"# nonlinear SINS simulation of {design_name!r}: {info['law']}",
        f"# {info['steps']} steps at {number(info['imu_rate'], 'g')} Hz, "
        f"{fmt(res.t[-1], 'h')}, vertical channel {info['vertical_channel']}, {where}"]
    if info.get("initial_alignment") not in (None, "perfect"):
        lines.append(f"# initial alignment: "
                     f"{INFO_TEXTS['initial_alignment'].get(info['initial_alignment'])}"
                     + (f" (seed {info['alignment_seed']})"
                        if info.get("alignment_seed") is not None else ""))
    for label, key in (("final horizontal error", "final_horizontal_error"),
                       ("max horizontal error", "max_horizontal_error")):
        lines.append(f"{label:34s} {number(s[key], '12.4g')} m "
                     f"({fmt(s[key], 'nmi')})")
    lines += [
        f"{'final position error E, N, U':34s} {triple(s['final_position_error_n'], 'm')}",
        f"{'final velocity error E, N, U':34s} {triple(s['final_velocity_error_n'], 'm/s')}",
        f"{'final attitude error phi E, N, U':34s} "
        f"{triple(s['final_attitude_error_n'], 'arcsec')}",
        f"{'final heading, pitch, roll error':34s} "
        + triple([s["final_heading_error"], s["final_pitch_error"], s["final_roll_error"]],
                 "arcsec"),
        f"{'run time':34s} {number(info['timings']['total'], '12.3g')} s"]
    return "\n".join(lines)
