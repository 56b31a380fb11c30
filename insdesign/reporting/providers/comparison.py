"""The provider of the comparison of rotation laws: the standard laws
(:data:`COMPARISON_LAWS`) and the optimum on the design's turntable and IMU, each with its
load, its modulation and its covariance with the error budget.

The covariance of each law (:func:`variant_covariance`) is independent of the rest of the
report: :mod:`insdesign.reporting.background` starts those of the laws that do not need the
optimum in the worker processes, and :func:`comparison` takes a row's back (or computes it
here) when it gets to it.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.budget import error_budget
from insdesign.analyses.modulation import J0_ZERO, analyze
from insdesign.core.errors import InsDesignError
from insdesign.models.rotation import law_from_design
from insdesign.models.turntable import Turntable
from insdesign.models.turntable_load import turntable_load
from insdesign.reporting.context import UNAVAILABLE, ReportContext, Unavailable
from insdesign.reporting.effort import report_effort
from insdesign.reporting.providers.navigation import covariance_view

#: The laws of the comparison: (name, overrides of the design's [rotation]).
#: The reversing laws use the paper's case: 6 deg/s through 360 deg, tau = 10 s,
#: reversal on reaching the angle limits.
COMPARISON_LAWS = (
    ("none", ["rotation.law=none"]),
    ("ideal reversing", ["rotation.law=reversing", 'rotation.rate="6 deg/s"',
                         'rotation.sweep="360 deg"']),
    ("lagged reversing", ["rotation.law=lagged-reversing", 'rotation.rate="6 deg/s"',
                          'rotation.sweep="360 deg"', 'rotation.tau="10 s"',
                          "rotation.reversal=angle"]),
    ("sinusoidal at the J0 zero", None),     # amplitude insdesign.analyses.modulation.J0_ZERO
    ("this design's law", []),               # the design itself, beside its optimum
    ("optimum", None),                       # from insdesign.optimization
    ("4-position indexing", ["rotation.law=indexing", "rotation.scheme=4-position"]),
)


def _variant(design, overrides):
    """The design with ``overrides``; (variant, None) or (None, reason)."""
    try:
        d = design.with_overrides(overrides)
        return d, law_from_design(d), None
    except InsDesignError as exc:
        return None, None, str(exc)


def law_overrides(design) -> dict[str, list[str]]:
    """The overrides of every comparison law that does not need the optimum."""
    period = design.rotation.period if design.rotation.period is not None else 120.0
    out = {}
    for name, ov in COMPARISON_LAWS:
        if name == "optimum":
            continue
        if name == "sinusoidal at the J0 zero":
            ov = ["rotation.law=sinusoidal",
                  f'rotation.amplitude="{math.degrees(J0_ZERO):.6f} deg"',
                  f'rotation.period="{period:.6g} s"']
        out[name] = ov
    return out


def law_load(design, lw, motion=None) -> dict:
    """Peak torque and exceeded limits of any law on the design's turntable, with the
    vehicle's manoeuvres when given.

    ``violations`` is the list of :class:`~insdesign.models.turntable_load.Margin` that the law
    exceeds (empty when it is feasible).
    """
    load = turntable_load(lw, Turntable.from_design(design), motion=motion)
    return {"peak_torque": max(load.margin("torque", a).peak for a in lw.axes),
            "feasible": load.feasible, "violations": load.violations}


def law_modulation(design, lw) -> dict:
    """Modulation summary of any law on the design's turntable."""
    return analyze(lw).to_dict()


def variant_covariance(design, overrides, perfect_alignment: bool = False) -> dict | None:
    """Final horizontal sigma and CEP [m] of the design under a law given by overrides,
    with its error budget: ``dominant`` (the source with the largest share of the
    horizontal variance at the end) and ``shares`` (each source's share).

    A law that the turntable's cable cannot carry is analysed with slip rings (the
    comparison says so). None when even that is not a valid design. With
    ``perfect_alignment`` also ``final_horizontal_sigma_perfect_alignment`` [m] and
    ``perfect_alignment_history`` (its times [s] and horizontal sigmas [m]), since the
    optimiser's objective assumes a perfect alignment.
    """
    d, lw, _ = _variant(design, overrides)
    if lw is None:
        d, lw, _ = _variant(design, list(overrides) + ['turntable.angle_range="unlimited"'])
    if lw is None:
        return None
    b = error_budget(d, law=lw, output_step=report_effort(d).output_step)
    src, share = b.dominant("source")
    out = {"final_horizontal_sigma": b.final_horizontal_sigma, "cep": b.final_cep,
           "dominant": src, "dominant_share": share,
           "shares": b.shares("horizontal", "source")}
    if perfect_alignment:
        # the optimiser's objective starts from the design's alignment, as this budget
        out["objective_history"] = (b.t, np.sqrt(np.maximum(b.quantity("horizontal")[1],
                                                            0.0)))
        if design.alignment.mode == "perfect":
            t, hs = b.t, np.sqrt(np.maximum(b.quantity("horizontal")[1], 0.0))
        else:
            v = covariance_view(d.with_overrides(["alignment.mode=perfect"]), lw)
            t, hs = v["t"], v["horizontal_sigma"]
        out["final_horizontal_sigma_perfect_alignment"] = float(hs[-1])
        out["perfect_alignment_history"] = (t, hs)
    return out


def _covariance_of_row(ctx, name, design, overrides) -> dict | None:
    job = ctx.background.pop(f"comparison:{name}", None)
    if job is not None and not job.claim():   # running or done in the worker: wait
        try:
            return job.result()
        except Exception:  # noqa: BLE001 - a lost worker: compute it here
            pass
    # not started yet: do it here (the optimum also with the objective's alignment)
    return variant_covariance(design, overrides, perfect_alignment=name == "optimum")


def comparison(ctx: ReportContext) -> list[dict]:
    """The standard laws on the design's turntable and IMU (see :data:`COMPARISON_LAWS`).

    Each row: ``name``, ``law`` (description), ``feasible``, and why not as data:
    ``cable`` (the design check's message when the law's swing is beyond the cable, or
    the law cannot be made at all) and ``violations`` (the other exceeded limits, as
    :class:`~insdesign.models.turntable_load.Margin`); ``peak_torque`` [N*m], ``mean_rate`` [rad/s],
    ``swing`` [rad],
    ``horizontal_residual_abserr`` (the precision of the residual) [-],
    ``horizontal_residual_fraction`` [-] and, when the covariance analysis is available,
    ``final_horizontal_sigma`` and ``cep`` [m], with the law's budget: ``dominant``
    (source code), ``dominant_share``, ``shares`` (by source); for the optimum also
    ``final_horizontal_sigma_perfect_alignment``. A law the turntable cannot carry out is analysed
    on the same table with slip rings and unlimited torque, so that its numbers are
    still shown next to the reason.
    """
    design = ctx.design
    period = design.rotation.period if design.rotation.period is not None else 120.0
    rows = []
    for name, ov in COMPARISON_LAWS:
        if name == "sinusoidal at the J0 zero":
            ov = ["rotation.law=sinusoidal",
                  f'rotation.amplitude="{math.degrees(J0_ZERO):.6f} deg"',
                  f'rotation.period="{period:.6g} s"']
        if name == "optimum":
            opt, why = ctx.try_get("optimum")
            if opt is None:
                # "unavailable" when the design's law has no family to optimise;
                # "not_computed" when it ran and failed or found no feasible law
                key = "unavailable" if why.kind == UNAVAILABLE else "not_computed"
                rows.append({"name": name, "law": "-", key: why, "why_kind": why.kind})
                continue
            ov = list(opt["overrides"])
        row = {"name": name, "overrides": ov}
        d, lw, why = _variant(design, ov)
        if lw is None:
            row["cable"] = why
            d, lw, why2 = _variant(design, ov + ['turntable.angle_range="unlimited"'])
            if lw is None:
                row.update(law="-", feasible=False, cable=why2 or why, violations=[])
                rows.append(row)
                continue
        row["law"] = lw.describe()
        m = law_modulation(d, lw)
        row.update(horizontal_residual_fraction=m["horizontal_residual_fraction"],
                   horizontal_residual_abserr=m["abserr"]["horizontal_residual_fraction"],
                   mean_rate=m["mean_rate"], swing=m["swing"])
        load = law_load(design, lw, ctx.get("motion"))
        row["peak_torque"] = load["peak_torque"]
        over = load["violations"]
        if "cable" in row:   # the cable check already said so; keep the other limits
            over = [m for m in over if m.name != "angle_range"]
        row["violations"] = over
        row["feasible"] = not (over or "cable" in row)
        try:
            cov = _covariance_of_row(ctx, name, design, ov)
            if cov is not None:
                cov.pop("perfect_alignment_history", None)
                hist = cov.pop("objective_history", None)
                row.update(cov)
                if name == "optimum" and hist is not None:
                    # the optimiser's statistic of the same law at phase 0, from the
                    # design's alignment (the objective's own mission)
                    ob = ctx.get("rotation_problem").objective
                    ends = opt.get("ends") or ob.ends
                    sig = np.interp(ends.times, hist[0], hist[1])
                    row["objective_statistic"] = (
                        float(np.max(sig)) if ob.kind == "peak" else
                        float(cov["cep"]) if ob.kind == "final-cep" else
                        float(np.sqrt(ends.weights @ sig ** 2)))
        except Unavailable as exc:
            row["why_error"] = str(exc)
        rows.append(row)
    return rows
