"""The mission section: position error from the covariance analysis, the nonlinear
simulation and the Monte Carlo runs."""

from __future__ import annotations

import numpy as np

from insdesign.core.format import fmt
from insdesign.presentation.report_command import effort_sentences
from insdesign.reporting import figures
from insdesign.reporting.document import FigureBlock, Paragraph, Table
from insdesign.reporting.sections.common import Section


def mission_section(design, ctx) -> Section:
    """Position error over the mission: covariance envelopes, simulation, Monte Carlo.

    The covariance analysis (8), the nonlinear simulation (1)-(4) and the Monte Carlo
    runs of the linear model.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose mission (``duration`` [s], ``profile``, ``latitude`` [rad]) the
        page describes.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"effort"`` (a long
        mission's coarser steps), ``"covariance"``, ``"simulation"`` and
        ``"montecarlo"``; each missing one is said on the page.

    Returns
    -------
    Section
        Key ``"mission"``: the error figure and table, and the numbers (``cep``,
        ``final_horizontal_sigma`` [m], ``horizontal_sigma_growth`` [m/s], ...).
    """
    s = Section("mission", "The mission")
    eff, _ = ctx.try_get("effort")
    notes = []
    if eff is not None:
        s.numbers["effort"] = eff.to_dict()
        s.units["effort"] = dict(s.numbers["effort"]["units"])
        notes = effort_sentences(eff, "mission")
    s.blocks.append(Paragraph(" ".join([
        f"Mission of {fmt(design.mission.duration, 'h')} ({design.mission.profile}), "
        f"starting at latitude {fmt(design.mission.latitude, 'deg')}. The covariance "
        f"analysis (8) gives the 1-sigma envelopes; the nonlinear simulation (1)-(4) and "
        f"the Monte Carlo runs of the linear model draw sensor errors from the IMU "
        f"specification with the seeds listed under Reproducibility. All start from the "
        f"initial alignment's errors (see 'The initial alignment'). The one nonlinear draw "
        f"shown here is an illustration, not a statistic: the ensemble of nonlinear runs "
        f"and the statistics a requirement is judged on are in 'Monte Carlo statistics'."]
        + notes)))
    cov, r_cov = ctx.try_get("covariance")
    sim, r_sim = ctx.try_get("simulation")
    mc, r_mc = ctx.try_get("montecarlo")
    nmi = 1852.0

    def in_nmi(d, keys):
        if d is None:
            return None
        out = {"t_h": np.asarray(d["t"]) / 3600.0}
        for k in keys:
            out[k] = np.asarray(d[k]) / nmi
        return out

    if cov is not None:
        for k in ("cep", "final_horizontal_sigma"):
            s.put(k, float(cov[k]), "m")
        s.put("horizontal_sigma_growth", float(cov["horizontal_sigma_growth"]), "m/s")
    if sim is not None:
        s.put("final_horizontal_error", float(sim["final_horizontal_error"]), "m")
        s.put("max_horizontal_error", float(sim["max_horizontal_error"]), "m")
    if mc is not None:
        s.put("monte_carlo_runs", int(mc["north"].shape[0]), "1")
        mc = dict(mc)
        mc["horizontal_rms"] = np.sqrt(np.mean(mc["north"] ** 2 + mc["east"] ** 2, axis=0))
        hz = np.hypot(mc["north"][:, -1], mc["east"][:, -1])
        s.put("monte_carlo_final_horizontal_rms", float(np.sqrt(np.mean(hz ** 2))), "m")
        s.put("monte_carlo_final_horizontal_median", float(np.median(hz)), "m")
    if cov is not None or sim is not None or mc is not None:
        s.blocks.append(FigureBlock(
            figures.mission_errors(
                None, in_nmi(cov, ("sigma_north", "sigma_east", "horizontal_sigma",
                                   "cep_history")),
                in_nmi(sim, ("north", "east")), in_nmi(mc, ("north", "east",
                                                            "horizontal_rms"))),
            height=6.2,
            caption="Position error over the mission: north and east errors with the "
                    "covariance envelopes (+/-1 and +/-3 sigma), the nonlinear simulation "
                    "(one draw of the sensor errors) and the Monte Carlo runs, on the same "
                    "axes; below, the horizontal error with the covariance sigma_h = "
                    "sqrt(P_EE + P_NN), the CEP and the Monte Carlo RMS."))
        rows = []
        if cov is not None:
            rows += [["CEP at mission end (covariance)", fmt(cov["cep"], "nmi"),
                      fmt(cov["cep"], "m", 5)],
                     ["horizontal sigma at mission end", fmt(cov["final_horizontal_sigma"],
                                                             "nmi"),
                      fmt(cov["final_horizontal_sigma"], "m", 5)],
                     ["growth of the horizontal sigma", fmt(cov["horizontal_sigma_growth"],
                                                            "nmi/h"),
                      fmt(cov["horizontal_sigma_growth"], "m/s", 4)]]
        if sim is not None:
            rows += [["final horizontal error, simulation (one draw)",
                      fmt(sim["final_horizontal_error"], "nmi"),
                      fmt(sim["final_horizontal_error"], "m", 5)],
                     ["max horizontal error, simulation (one draw)",
                      fmt(sim["max_horizontal_error"], "nmi"),
                      fmt(sim["max_horizontal_error"], "m", 5)]]
        if mc is not None:
            rows += [[f"RMS final horizontal error, {s.numbers['monte_carlo_runs']} "
                      f"Monte Carlo runs",
                      fmt(s.numbers["monte_carlo_final_horizontal_rms"], "nmi"),
                      fmt(s.numbers["monte_carlo_final_horizontal_rms"], "m", 5)]]
        s.blocks.append(Table(["quantity", "value [nmi, nmi/h]", "in SI [m, m/s]"], rows,
                              widths=[4, 1.6, 1.6], caption="Mission results."))
    if cov is None:
        s.missing("covariance analysis", r_cov)
    if sim is None:
        s.missing("nonlinear simulation", r_sim)
    if mc is None:
        s.missing("Monte Carlo", r_mc)
    return s
