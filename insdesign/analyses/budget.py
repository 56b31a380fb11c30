"""Error budget: what each error source contributes to the navigation error of a design.

In the linear error model (5)-(8) the navigation error is a sum of the responses to
independent sources, so their covariances add **exactly**: the budget splits the total
covariance of :func:`insdesign.analyses.covariance.covariance_analysis` into one term per source
and sensor axis, and the terms sum to it (to rounding, about 1e-12 relative; tested to
1e-9 at every output time).

Sources and phases
------------------
A source is an independent random quantity of the error model: a sensor state's value
(turn-on bias, scale factor, asymmetry, misalignment, angle-sensor bias, the Gauss-Markov
bias and the rate random walk with their driving noise), a white-noise input (gyro ARW,
accelerometer VRW, per sensor
axis), the prior the alignment starts from (``prior_position``, ``prior_velocity``,
``prior_tilt``, ``prior_heading``) and the alignment's zero-velocity measurement noise
(``zupt``). A sensor's noise during the alignment is that sensor's: the alignment is a
*phase*, not a source. Each source's contribution is split into two phases that add:

* ``alignment``: what it does through the navigation error the alignment leaves (the
  mission's initial error, propagated over the mission);
* ``mission``: what it does directly during the mission (the sensor error acting on the
  navigation, the white noise of the mission).

How it is computed (exact, by linearity)
----------------------------------------
The alignment filter's gains are fixed by the full model; with them held, the alignment's
end state is a linear function of the sources, so each source's part of the mission's
initial joint covariance (navigation, cross with the true sensor errors, sensor
variance) is exact and the parts add to the whole
(:func:`insdesign.analyses.alignment.alignment_sources`). Each source is then propagated over the
mission on its own: the navigation block with its own initial covariance, its own sensor
state (if any) and its own process noise (:func:`~insdesign.models.error_model.discretize` with
``split_noise``: the step matrices are computed once and shared by every propagation). By
linearity and independence the contributions add exactly to the covariance analysis'
total. (A random constant's responses are vectors: the transition applied to what the
alignment left of it, and its direct response, two propagations for all of them.) For a
source that acts in both phases (a random constant: the heading error the
gyrocompass leaves from an east gyro bias and the bias itself in the mission) the two
responses ``a`` (through the alignment) and ``b`` (direct) are correlated: its variance is
``a^2 + b^2 + 2ab``, and the cross term is shared equally between the phases
(``alignment = a^2 + ab``, ``mission = b^2 + ab``, the Shapley split of two parts), so a
phase can be negative when the alignment cancels a sensor error (a block that does not
turn). A source's total does not depend on this convention.

"One source at a time" is the reference this equals: a covariance analysis in which only
that source is non-zero in truth, the alignment filter keeping the gains of the full
model (a real filter does not retune itself to the errors present; tests/analyses/test_budget.py
computes it on its own path).

Contributions are variances. The horizontal position variance ``P_EE + P_NN``, the
horizontal velocity variance and the heading (body azimuth ``psi_U``, with the turntable
angle sensor) variance add; a sigma does not, and neither does the CEP: the budget gives,
for each group, the CEP it would give alone and the CEP of the others without it.

Examples
--------
>>> from insdesign.design import load_design
>>> from insdesign.analyses.budget import error_budget
>>> b = error_budget(load_design(None))
>>> label, share = b.dominant("source")            # doctest: +SKIP
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from insdesign.analyses.alignment import WHITE_TERMS, alignment_sources, split_prior
from insdesign.analyses.budget_result import PHASES, SOURCES, BudgetResult, classify_term
from insdesign.analyses.covariance import (
    angle_sensor_attitude,
    linear_validity,
    propagate_covariance,
)
from insdesign.analyses.mission import alignment_settings, mission_setup
from insdesign.core.errors import ArgumentError
from insdesign.core.files import Progress
from insdesign.models.error_model.block import block_attitude
from insdesign.models.error_model.engine import discretize_windows

__all__ = ["error_budget"]


def _part(disc, layout, cols, Qnn=None, Qnz=None, Qzz=None):
    """A view of ``disc`` with the sensor states ``cols`` and the process noise given,
    for :func:`~insdesign.analyses.covariance.propagate_covariance`."""
    cols = list(cols)
    return SimpleNamespace(
        t=disc.t, A=disc.A, Bz=np.ascontiguousarray(disc.Bz[:, :, cols]),
        d=np.asarray(disc.d)[cols], index=disc.index, Qnn=Qnn,
        Qnz=None if Qnz is None else np.ascontiguousarray(Qnz),
        Qzz=None if Qzz is None else np.asarray(Qzz, float),
        layout=SimpleNamespace(n_nav=layout.n_nav, n_sensor=len(cols),
                               vertical=layout.vertical))


def error_budget(design, trajectory=None, quiet: bool = True, *, law=None, terms=None,
                 step: float | None = None, output_step: float | None = None,
                 duration: float | None = None, alignment=None,
                 full: bool = False) -> BudgetResult:
    """The error budget of a design (and law): see the module docstring.

    Parameters
    ----------
    design : Design
    trajectory, law, terms, step, output_step, duration, alignment
        As for :func:`insdesign.analyses.covariance.covariance_analysis` (the same defaults: the
        budget splits exactly that analysis' covariance). An ``alignment`` given must be
        the design's own (its split by source is recomputed from the design).
    quiet : bool
        No progress output.
    full : bool
        Also keep each contribution's full navigation covariance (:attr:`BudgetResult.P`;
        memory ``nc * M * nn^2`` floats).

    Returns
    -------
    BudgetResult
    """
    su = mission_setup(design, trajectory, law=law, terms=terms, step=step,
                       output_step=output_step, duration=duration, alignment=alignment)
    layout, t, idx = su.layout, su.t, su.idx
    nn, nz = layout.n_nav, layout.n_sensor
    sensor_names = tuple(layout.names[nn:])
    sz0 = su.sz0
    # ---- the mission's initial joint covariance, by source
    init: dict[str, tuple] = {}           # term -> (P_nav0, P_nz0 (nn, nz), var_z0 (nz,))
    if su.alignment is not None and su.alignment.mode == "gyrocompass":
        srcs = alignment_sources(design, layout=layout, law=su.law, spec=su.spec,
                                 step=su.step)
        _check_split(srcs, su)
        init = {n: srcs.get(n) for n in srcs.names}
    elif np.any(su.P0):
        init = {n: (P, np.zeros((nn, nz)), np.zeros(nz))
                for n, P in split_prior(su.P0, layout.names[:nn]).items()}
    for c, n in enumerate(sensor_names):    # a sensor error not seen by an alignment
        if n not in init and sz0[c] > 0:
            vz = np.zeros(nz)
            vz[c] = sz0[c] ** 2
            init[n] = (np.zeros((nn, nn)), np.zeros((nn, nz)), vz)
    qw = np.concatenate([su.noise["vrw"], su.noise["arw"]]) ** 2
    white = {WHITE_TERMS[i]: i for i in range(6) if qw[i] > 0}
    # ---- the propagations: (term, kind, column, start)
    #   kind "t": the whole of the source's start (navigation, cross, its sensor state)
    #        "a": its navigation part alone (through the alignment)
    #        "b": its sensor state alone (direct)
    #        "w": the mission's process noise of the term, from zero
    # The random constants (no driving noise) are rank one: their responses are vectors,
    # ``a_j(t) = Phi(t) v_j`` (through the alignment, one propagation of the transition
    # applied to all of them) and ``b_j(t)`` (direct, from the cross covariance of one
    # propagation of all of them from a zero navigation error).
    col = {n: c for c, n in enumerate(sensor_names)}
    M = idx.size
    P_total = np.empty((M, nn, nn))
    full_state = (su.P0, su.Pnz0, sz0)
    iE, iN = layout.index("dE"), layout.index("dN")
    n_steps = t.size - 1
    runs = None

    def plan(disc):
        q = np.zeros(nz) if disc.Qzz is None else np.asarray(disc.Qzz, float)
        runs, const = [], []
        for n, (Pn, Pnz, vz) in init.items():
            c = col.get(n)
            has_nav = bool(np.any(Pn))
            if c is not None and n.startswith("ang_"):
                continue                     # the angle sensor: heading output only
            if c is not None and vz[c] > 0 and q[c] == 0:
                const.append((n, c, Pnz[:, c] / math.sqrt(vz[c]), math.sqrt(vz[c])))
            elif c is not None and vz[c] > 0:
                if has_nav:
                    runs.append((n, "t", c, (Pn, Pnz[:, [c]], np.sqrt(vz[[c]]))))
                    runs.append((n, "a", None, (Pn, None, np.zeros(0))))
                runs.append((n, "b", c, (np.zeros((nn, nn)), None, np.sqrt(vz[[c]]))))
            elif has_nav:
                runs.append((n, "a", None, (Pn, None, np.zeros(0))))
        for n, i in white.items():
            runs.append((n, "w", ("white", i), (np.zeros((nn, nn)), None, np.zeros(0))))
        for c in range(nz):
            if q[c] > 0:
                runs.append((sensor_names[c], "w", ("driven", c),
                             (np.zeros((nn, nn)), np.zeros((nn, 1)), np.zeros(1))))
        return runs, const

    with Progress(1.0, "error budget", quiet) as prog:
        for a, b, disc in discretize_windows(t, su.law, su.traj, window=su.window,
                                             layout=layout, noise=su.noise,
                                             attitude=False, split_noise=True):
            sel = (idx >= a) & (idx <= b)
            rows = idx[sel] - a
            if runs is None:
                runs, const = plan(disc)
                states = [r[3] for r in runs]
                var_r = np.zeros((len(runs), M, nn))
                en_r = np.zeros((len(runs), M))
                Pfull = np.zeros((len(runs), M, nn, nn)) if full else None
                kc = len(const)
                cc = [x[1] for x in const]
                V = np.array([x[2] for x in const]).T.reshape(nn, kc)   # v_j (nn, kc)
                sig_c = np.array([x[3] for x in const])
                alpha = np.empty((M, nn, kc))            # a_j(t)
                beta = np.empty((M, nn, kc))             # b_j(t) sigma_j
                phi_state = (np.zeros((nn, nn)), V, np.zeros(kc))
                dir_state = (np.zeros((nn, nn)), None, sig_c)
            P, _, full_state = propagate_covariance(disc, full_state[0], full_state[2],
                                                    Pnz0=full_state[1], return_state=True,
                                                    record=rows)
            P_total[sel] = P
            if kc:
                cross = np.empty((rows.size, nn, kc))
                _, _, phi_state = propagate_covariance(
                    _transition(disc, layout, kc), phi_state[0], phi_state[2],
                    Pnz0=phi_state[1], return_state=True, cross_out=cross, record=rows)
                alpha[sel] = cross
                cross = np.empty((rows.size, nn, kc))
                _, _, dir_state = propagate_covariance(
                    _part(disc, layout, cc), dir_state[0], dir_state[2],
                    Pnz0=dir_state[1], return_state=True, cross_out=cross, record=rows)
                beta[sel] = cross / sig_c
            for k, (n, kind, c, _) in enumerate(runs):
                if kind == "w" and c[0] == "white":
                    part = _part(disc, layout, [], disc.Qw[:, c[1]])
                elif kind == "w":
                    part = _part(disc, layout, [c[1]], disc.gm_noise(c[1]),
                                 disc.Qnz[:, :, [c[1]]], disc.Qzz[[c[1]]])
                else:
                    part = _part(disc, layout, [] if c is None else [c])
                s0 = states[k]
                Pk, _, states[k] = propagate_covariance(part, s0[0], s0[2], Pnz0=s0[1],
                                                        return_state=True, record=rows)
                var_r[k, sel] = np.diagonal(Pk, axis1=1, axis2=2)
                en_r[k, sel] = Pk[:, iE, iN]
                if full:
                    Pfull[k, sel] = Pk
            prog.update((b - a) / n_steps)
    # ---- the contributions: (term, phase) -> weighted runs, or a constant's vectors
    contrib: dict[tuple, list] = {}

    def add(key, w, k):
        contrib.setdefault(key, []).append((w, k))
    by_term: dict[str, dict[str, int]] = {}
    for k, (n, kind, _, _) in enumerate(runs):
        by_term.setdefault(n, {})[kind] = k
    for n, kinds in by_term.items():
        if "t" in kinds:                     # Shapley: alignment a + ab, mission b + ab
            kt, ka, kb = kinds["t"], kinds["a"], kinds["b"]
            for w, k in ((0.5, kt), (0.5, ka), (-0.5, kb)):
                add((n, "alignment"), w, k)
            for w, k in ((0.5, kt), (-0.5, ka), (0.5, kb)):
                add((n, "mission"), w, k)
        else:
            if "a" in kinds:
                add((n, "alignment"), 1.0, kinds["a"])
            if "b" in kinds:
                add((n, "mission"), 1.0, kinds["b"])
        if "w" in kinds:
            add((n, "mission"), 1.0, kinds["w"])
    vec = {}                                 # constant term -> its column j
    for j, (n, _, v, _) in enumerate(const):
        vec[n] = j
        if np.any(v):
            contrib.setdefault((n, "alignment"), [])
        contrib.setdefault((n, "mission"), [])
    angle = [n for n in sensor_names if n.startswith("ang_")]
    keys = sorted(contrib, key=lambda key: (_order(key[0], sensor_names),
                                            PHASES.index(key[1])))
    keys += [(n, "mission") for n in angle]
    nc = len(keys)
    var = np.zeros((nc, M, nn))
    cov_EN = np.zeros((nc, M))
    Pc = np.zeros((nc, M, nn, nn)) if full else None
    for j, key in enumerate(keys):
        for w, k in contrib.get(key, []):
            var[j] += w * var_r[k]
            cov_EN[j] += w * en_r[k]
            if full:
                Pc[j] += w * Pfull[k]
        if key[0] in vec:                    # a constant: a^2 + ab, b^2 + ab
            al, be = alpha[:, :, vec[key[0]]], beta[:, :, vec[key[0]]]
            x, y = (al, be) if key[1] == "alignment" else (be, al)
            var[j] = x * x + x * y
            cov_EN[j] = x[:, iE] * x[:, iN] + 0.5 * (x[:, iE] * y[:, iN] + x[:, iN] * y[:, iE])
            if full:
                xy = np.einsum("mi,mj->mij", x, y)
                Pc[j] = np.einsum("mi,mj->mij", x, x) + 0.5 * (xy + np.swapaxes(xy, 1, 2))
    iU = layout.index("phiU")
    heading = var[:, :, iU].copy()
    heading_total = P_total[:, iU, iU].copy()
    if angle:
        C_rec, J_rec = block_attitude(su.law, su.traj, t[idx])
        for name in angle:
            ax = 0 if name == "ang_inner" else 1
            extra = angle_sensor_attitude(layout, su.spec, C_rec, J_rec, axis=ax)[:, 2, 2]
            heading[keys.index((name, "mission"))] += extra
            heading_total += extra
    names = tuple(k[0] for k in keys)
    cls = [classify_term(n) for n in names]
    kphi = layout.index("phiE")
    settings = {"step_s": su.step, "output_step_s": su.output_step,
                "duration_s": float(t[-1]), "n_states": layout.n,
                "states": list(layout.names), "terms": list(layout.terms),
                "vertical_channel": su.vertical, **alignment_settings(su),
                "trajectory": getattr(su.traj, "profile", "stationary" if su.stationary
                                      else "flight"),
                "rotation_law": su.law.describe(), "process_noise": "arw-vrw-gauss-markov",
                "cep": "exact", "budget": "exact-additive",
                "phases": "alignment-mission-shapley",
                "linear_model": linear_validity(P_total[:, kphi:kphi + 3, kphi:kphi + 3]),
                "design_digest": design.digest()}
    return BudgetResult(t[idx], names, tuple(c[0] for c in cls),
                        tuple(c[1] for c in cls), tuple(c[2] for c in cls),
                        tuple(k[1] for k in keys), tuple(layout.names[:nn]), var, cov_EN,
                        heading, P_total, heading_total, settings, Pc)


def _transition(disc, layout, k: int):
    """A view of ``disc`` whose ``k`` sensor states do not act and do not move (``Bz =
    0``, ``d = 1``): the cross covariance it propagates from ``P_nz0 = V`` is
    ``Phi(t) V``, the navigation transition applied to the columns of ``V``."""
    return SimpleNamespace(
        t=disc.t, A=disc.A, Bz=np.zeros((disc.Bz.shape[0], layout.n_nav, k)),
        d=np.ones(k), index=disc.index, Qnn=None, Qnz=None, Qzz=None,
        layout=SimpleNamespace(n_nav=layout.n_nav, n_sensor=k, vertical=layout.vertical))


def _order(term: str, sensor_names) -> tuple:
    """Display order of a term: by source (:data:`SOURCES`), then the layout's order."""
    src = classify_term(term)[0]
    s = SOURCES.index(src) if src in SOURCES else len(SOURCES)
    if term in sensor_names:
        return s, sensor_names.index(term)
    white = WHITE_TERMS.index(term) if term in WHITE_TERMS else 0
    return s, len(sensor_names) + white, term


def _check_split(srcs, su) -> None:
    """The split by source must add up to the alignment the mission starts from (else
    the alignment given is not the design's own)."""
    P = srcs.P_nav.sum(axis=0)
    sc = np.sqrt(np.maximum(np.diag(su.P0), 0.0))
    scale = np.outer(sc, sc) + 1e-300
    if np.any(np.abs(P - su.P0) > 1e-6 * scale):
        raise ArgumentError("the alignment given is not the design's own: the error budget "
                            "splits the design's alignment by source (pass alignment=None)")
