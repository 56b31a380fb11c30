"""The initial-alignment section: how the system was aligned, what that leaves, and what it
does to the mission's CEP and verdict."""

from __future__ import annotations

import math

from insdesign.analyses.alignment import gyrocompass_heading_sigma
from insdesign.core import earth
from insdesign.core.format import fmt
from insdesign.presentation.covariance import alignment_text
from insdesign.reporting.document import (
    FAIL_COLOR,
    PASS_COLOR,
    FigureBlock,
    Paragraph,
    Table,
    subaxes,
)
from insdesign.reporting.sections.common import Section

#: The assumption every alignment mode makes, in words.
ASSUMPTION = ("The alignment resets the navigation state and does not recalibrate the IMU "
              "(the sensor-error estimates are not fed back), so the mission starts from "
              "the joint covariance of the navigation errors and the true sensor errors: "
              "the filter's navigation block and its navigation-sensor cross covariance, "
              "with the sensor errors at their specification. That keeps the cancellation "
              "a real alignment makes (levelling leaves a tilt of -b_a / g, gyrocompassing "
              "a heading error of eps_E / (Omega cos L)), which holds while the block does "
              "not turn and is lost when it does: a block aligned held and turned in the "
              "mission keeps the heading error while its gyro bias is modulated away. A "
              "rotating INS therefore aligns with its block turning by its law "
              "(alignment.rotation = \"auto\", the default, means \"law\" when the law "
              "turns). The taxi and take-off between the alignment and the mission are not "
              "modelled.")


def closed_forms(design, al) -> dict:
    """The gyrocompass's closed forms for the design's spec (held block, level): tilt
    ``b / g``, heading ``eps_E / (Omega cos L)`` with the levelling term and the ARW term
    of :func:`insdesign.analyses.alignment.gyrocompass_heading_sigma` [rad]."""
    from insdesign.models.imu.spec import ImuSpec
    spec = ImuSpec.from_design(design)
    lat = float(design.mission.latitude)
    g = float(earth.gravity(lat, float(design.mission.altitude)))
    a = earth.RATE * math.cos(lat)
    b = float(max(spec.accel.bias[:2]))
    eps = float(max(spec.gyro.bias[:2]))
    arw = gyrocompass_heading_sigma(float(max(spec.gyro.noise_density[:2])), lat,
                                    al.settings["duration_s"]) \
        if al.settings.get("duration_s") and max(spec.gyro.noise_density[:2]) > 0 else 0.0
    return {"tilt": b / g, "heading_bias": math.hypot(eps / a, math.tan(lat) * b / g),
            "heading_arw": arw}


def alignment_section(design, ctx) -> Section:
    """The initial alignment: the assumption, the sigmas it leaves against the closed
    forms, and the mission's CEP and verdict with it, perfect and turning meanwhile.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose IMU spec, ``mission.latitude`` [rad] and ``mission.altitude``
        [m] give the gyrocompass's closed forms (:func:`closed_forms`), and whose
        ``requirements.cep`` [m], when set, judges each alignment's CEP.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"alignment"`` (the
        alignment and the mission's CEP with it, a perfect one, and the block held or
        turning); when it gave no result the page says why.

    Returns
    -------
    Section
        Key ``"alignment"``: the sigmas the alignment leaves [rad] against the closed
        forms, the CEP [m] of each alignment, and those numbers.
    """
    s = Section("alignment", "The initial alignment")
    view, reason = ctx.try_get("alignment")
    if view is None:
        s.missing("the initial alignment", reason)
        return s
    al = view["result"]
    s.put("mode", al.mode, "")
    if al.mode == "gyrocompass":
        s.put("rotation", al.settings.get("rotation"), "")
        s.put("rotation_setting", al.settings.get("rotation_setting"), "")
    s.blocks.append(Paragraph(f"Initial alignment: {alignment_text(view['settings'])}."))
    s.blocks.append(Paragraph(ASSUMPTION, size=8.5))
    rows = []
    for name, label, unit in (("phiE", "tilt about east", "arcmin"),
                              ("phiN", "tilt about north", "arcmin"),
                              ("phiU", "heading (azimuth phi_U)", "arcmin"),
                              ("dVN", "north velocity", "m/s"),
                              ("dN", "north position", "m")):
        if name in al.state_names:
            v = s.put(f"final_sigma_{name}", al.final_sigma(name), "rad" if unit ==
                      "arcmin" else "m/s" if unit == "m/s" else "m")
            rows.append([label, fmt(v, unit)])
    s.blocks.append(Table(["at the end of the alignment", "1 sigma"], rows,
                          widths=[3.2, 1.4], caption="What the alignment leaves.",
                          align=["l", "r"]))
    if al.mode == "gyrocompass":
        cf = closed_forms(design, al)
        held = al.settings.get("rotation") != "law"
        s.put("closed_form_tilt", cf["tilt"], "rad")
        s.put("closed_form_heading_bias", cf["heading_bias"], "rad")
        s.put("closed_form_heading_arw", cf["heading_arw"], "rad")
        s.blocks.append(Paragraph(
            f"Closed forms of a gyrocompass of a held, level block: tilt b_a / g = "
            f"{fmt(cf['tilt'], 'arcmin')}; heading from the east gyro bias and the "
            f"levelling, sqrt((eps_E / (Omega cos L))^2 + (tan L b / g)^2) = "
            f"{fmt(cf['heading_bias'], 'arcmin')}, and from the angle random walk "
            f"(Kalman-Bucy, about N / (Omega cos L sqrt(T))) "
            f"{fmt(cf['heading_arw'], 'arcmin')}"
            + (". The filter's values above include every other error of the IMU."
               if held else "; turning the block by the law during the alignment "
                            "averages the gyro bias out of the heading, leaving about the "
                            "angle random walk's part."), size=8.5))
        fig_al = al

        def draw(fig, rect):
            axs = subaxes(fig, rect, 1, 1)
            fig_al.plot(axes=axs)
        s.blocks.append(FigureBlock(draw, height=2.6, caption=(
            "Tilt and heading 1-sigma during the alignment (zero-velocity updates every "
            "covariance step).")))
    # what the alignment does to the mission
    eff = view.get("effect") or {}
    if eff:
        _effect_table(s, design, al, eff)
    return s


def _effect_table(s: Section, design, al, eff: dict) -> None:
    """The mission's CEP and final horizontal sigma with this alignment, a perfect one,
    and the block held against turning by the law during the gyrocompass, with the
    delta (turning - held): why a rotating INS aligns with its law."""
    cep_req = design.values.get("requirements.cep")
    own = "turning" if al.settings.get("rotation") == "law" else "held"
    mine = " (this design)"
    labels = {"design": f"this alignment ({al.mode})", "perfect": "perfect alignment",
              "held": "gyrocompass, block held" + (mine if own == "held" else ""),
              "turning": "gyrocompass, block turning by the law"
                         + (mine if own == "turning" else "")}
    keys = ["held", "turning", "perfect"] if "held" in eff and "turning" in eff \
        else ["design", "perfect"]
    rows, colors = [], {}
    for key in keys:
        if key not in eff:
            continue
        cep = s.put(f"cep_{key}", eff[key]["cep"], "m")
        sig = s.put(f"final_horizontal_sigma_{key}", eff[key]["final_horizontal_sigma"], "m")
        ok = None if cep_req is None else cep <= cep_req
        rows.append([labels[key], fmt(cep, "nmi"), fmt(sig, "nmi"),
                     "-" if ok is None else ("PASSED" if ok else "FAILED")])
        if ok is not None:
            colors[len(rows) - 1] = PASS_COLOR if ok else FAIL_COLOR
    s.put("cep_design", eff["design"]["cep"], "m")
    s.put("final_horizontal_sigma_design", eff["design"]["final_horizontal_sigma"], "m")
    if "held" in eff and "turning" in eff:
        dc = s.put("delta_cep", eff["turning"]["cep"] - eff["held"]["cep"], "m")
        ds = s.put("delta_final_horizontal_sigma", eff["turning"]["final_horizontal_sigma"]
                   - eff["held"]["final_horizontal_sigma"], "m")
        rows.insert(2, ["delta: turning - held", fmt(dc, "nmi"), fmt(ds, "nmi"), ""])
        colors = {(i + 1 if i >= 2 else i): c for i, c in colors.items()}
        ratio = eff["held"]["final_horizontal_sigma"] / eff["turning"][
            "final_horizontal_sigma"] if eff["turning"]["final_horizontal_sigma"] > 0 \
            else float("inf")
        s.put("held_over_turning_sigma", ratio, "1")
        s.blocks.append(Paragraph(
            f"Held during the gyrocompass, the block is aligned to a heading error that "
            f"cancels its east gyro bias only as long as it does not turn; the law then "
            f"modulates the bias away and the heading error stays. Turning the block by "
            f"the law during the alignment averages the bias out of the heading: the "
            f"final horizontal sigma is {fmt(eff['turning']['final_horizontal_sigma'], 'nmi')}"
            f" against {fmt(eff['held']['final_horizontal_sigma'], 'nmi')} held "
            f"(held: {ratio:.3g} times the sigma turning; CEP "
            f"{fmt(eff['turning']['cep'], 'nmi')} against {fmt(eff['held']['cep'], 'nmi')}).",
            size=9))
    s.blocks.append(Table(["initial alignment", "CEP at mission end",
                           "horizontal sigma", "requirements.cep"], rows,
                          widths=[3.0, 1.3, 1.3, 1.3], row_colors=colors,
                          caption="The mission's CEP and final horizontal sigma "
                                  "(covariance) with each alignment of the design's law.",
                          align=["l", "r", "r", "l"]))
