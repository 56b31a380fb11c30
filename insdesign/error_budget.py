"""Error budget: what each error source contributes to the navigation error of a design.

In the linear error model (5)-(8) the navigation error is a sum of the responses to
independent sources, so their covariances add **exactly**: the budget splits the total
covariance of :func:`insdesign.covariance_analysis.covariance_analysis` into one term per source
and sensor axis, and the terms sum to it (to rounding, about 1e-15 relative; tested to
1e-9 at every output time).

How each kind of source is computed
-----------------------------------
* **Random constants** (turn-on bias, scale factor, asymmetry, misalignment, angle-sensor
  bias) need no extra run. With independent constants ``z_j`` of sigma ``sigma_j``, the
  cross covariance ``P_nz(t)`` that the covariance engine propagates anyway holds each
  constant's response: the contribution of constant ``j`` is
  ``P_nz[:, j] P_nz[:, j]^T / sigma_j^2``.
* **Gauss-Markov biases** and **rate random walks** (the driven bias states, per sensor
  axis) and **white noise** (ARW, VRW, per sensor axis) each get a small propagation of
  the 9-state navigation block with that input's process noise only
  (:func:`~insdesign.error_model.discretize` with ``split_noise``: the step matrices are
  computed once and shared by every propagation).
* **Initial alignment.** The mission starts from the alignment's joint covariance
  (:mod:`insdesign.alignment`): ``x0 = A z + e`` with ``A = P_nz(0) diag(sigma)^-2``
  and ``e`` independent of the sensor errors ``z``. A sensor error's contribution
  therefore includes its effect through the alignment (``A_j z_j``, e.g. the heading error
  that an east gyro bias leaves after gyrocompassing); the ``alignment`` term is what the
  alignment leaves independent of the mission's sensor errors: ``cov(e)``, from its
  measurement noise, its prior, and the white and Gauss-Markov driving noise during the
  alignment. With a perfect alignment it is zero; with ``given`` sigmas it is all of the
  initial covariance.

The exactness is that of linearity: the covariance recursion is linear in the initial
covariance and the process noise, and these split into the terms above with no
remainder (the Gauss-Markov state ``j`` starts with its part ``v_j v_j^T sigma_j^2`` of
the initial joint covariance, ``v_j = [A_j; e_j]``).

Contributions are variances. The horizontal position variance ``P_EE + P_NN``, the
horizontal velocity variance and the heading (body azimuth ``psi_U``, with the turntable
angle sensor) variance add; a sigma does not, and neither does the CEP: the budget gives,
for each group, the CEP it would give alone and the CEP of the others without it.

Examples
--------
>>> from insdesign.design import load_design
>>> from insdesign.error_budget import error_budget
>>> b = error_budget(load_design(None))
>>> label, share = b.dominant("source")            # doctest: +SKIP
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray

from .covariance_analysis import (angle_sensor_attitude, cep_from_covariance, linear_validity,
                         mission_setup, propagate_covariance)
from .covariance_analysis import WINDOW_STEPS, alignment_settings
from .error_model.engine import block_attitude, discretize_windows
from .errors import ArgumentError
from .output import Progress
from .results import Tabular

__all__ = ["SOURCES", "GROUPINGS", "BudgetResult", "error_budget"]

#: Source codes of the budget, in display order.
SOURCES = ("bias", "gauss-markov", "rate-random-walk", "white-noise", "scale-factor",
           "asymmetry",
           "misalignment", "angle-sensor", "alignment")

#: How contributions can be grouped: by source, by sensor axis, or one by one.
GROUPINGS = ("source", "axis", "term")

#: State-name prefix of the layout -> (source, sensor)
_PREFIX = {"ba": ("bias", "accel"), "bg": ("bias", "gyro"),
           "gma": ("gauss-markov", "accel"), "gmg": ("gauss-markov", "gyro"),
           "rwa": ("rate-random-walk", "accel"), "rwg": ("rate-random-walk", "gyro"),
           "sfa": ("scale-factor", "accel"), "sfg": ("scale-factor", "gyro"),
           "asg": ("asymmetry", "gyro"), "ma": ("misalignment", "accel"),
           "mg": ("misalignment", "gyro"), "ang": ("angle-sensor", "angle"),
           "vrw": ("white-noise", "accel"), "arw": ("white-noise", "gyro")}

#: White-noise inputs, in the order of the engine's sensor-frame inputs.
_WHITE = ("vrw_x", "vrw_y", "vrw_z", "arw_x", "arw_y", "arw_z")


def _classify(name: str) -> tuple[str, str, str]:
    """(source, sensor, axis) of a contribution name."""
    if name == "alignment":
        return "alignment", "-", "-"
    prefix, _, sub = name.partition("_")
    source, sensor = _PREFIX[prefix]
    return source, sensor, sub if sensor == "angle" else sub[0]


@dataclass
class BudgetResult(Tabular):
    """Result of :func:`error_budget`: the contribution of each source, over time.

    Attributes
    ----------
    t : ndarray (M,)
        Output times [s].
    names : tuple of str
        The contributions: the layout's sensor states (``bg_x``, ``sfa_y``, ``mg_xz``,
        ``gmg_z``, ``ang_inner``, ...), the white-noise inputs (``arw_x`` ... ``vrw_z``)
        and ``alignment``.
    source, sensor, axis : tuple of str
        Of each contribution: its source code (:data:`SOURCES`), ``"gyro"``,
        ``"accel"``, ``"angle"`` or ``"-"``, and ``"x"``, ``"y"``, ``"z"``,
        ``"inner"``, ``"outer"`` or ``"-"`` (the sensing axis of a misalignment).
    state_names : tuple of str
        Navigation states.
    var : ndarray (nc, M, nn)
        Each contribution's variance of each navigation state (SI).
    cov_EN : ndarray (nc, M)
        Its east-north covariance [m^2].
    heading_var : ndarray (nc, M)
        Its variance of the body azimuth error ``psi_U`` [rad^2] (the aircraft heading
        output ``D = A C``, eq. 3, which also holds the angle-sensor error).
    P_total : ndarray (M, nn, nn)
        The total navigation covariance (that of
        :func:`~insdesign.covariance_analysis.covariance_analysis`).
    heading_var_total : ndarray (M,)
        The total body azimuth variance [rad^2].
    settings : dict
        As :attr:`CovarianceResult.settings <insdesign.covariance_analysis.CovarianceResult>`,
        with ``budget`` ``"exact-additive"`` and ``alignment_term``
        ``"independent-of-sensor-errors"`` (codes worded by
        :mod:`insdesign.presentation.budget`).
    P : ndarray (nc, M, nn, nn) or None
        Each contribution's full navigation covariance (``error_budget(full=True)``).
    """

    t: NDArray
    names: tuple
    source: tuple
    sensor: tuple
    axis: tuple
    state_names: tuple
    var: NDArray
    cov_EN: NDArray
    heading_var: NDArray
    P_total: NDArray
    heading_var_total: NDArray
    settings: dict = field(default_factory=dict)
    P: NDArray | None = None

    # ------------------------------------------------------------------ quantities
    def _i(self, name: str) -> int:
        return self.state_names.index(name)

    def quantity(self, what: str = "horizontal") -> tuple[NDArray, NDArray]:
        """Contributions (nc, M) and total (M,) of a variance that adds.

        Parameters
        ----------
        what : {'horizontal', 'velocity', 'heading'} or a navigation state name
            ``P_EE + P_NN`` [m^2], ``P_VEVE + P_VNVN`` [m^2/s^2], the body azimuth
            variance [rad^2], or the variance of one state.
        """
        tot = np.diagonal(self.P_total, axis1=1, axis2=2)
        if what == "horizontal":
            i, j = self._i("dE"), self._i("dN")
            return self.var[:, :, i] + self.var[:, :, j], tot[:, i] + tot[:, j]
        if what == "velocity":
            i, j = self._i("dVE"), self._i("dVN")
            return self.var[:, :, i] + self.var[:, :, j], tot[:, i] + tot[:, j]
        if what == "heading":
            return self.heading_var, self.heading_var_total
        if what in self.state_names:
            return self.var[:, :, self._i(what)], tot[:, self._i(what)]
        raise ArgumentError(f"unknown budget quantity {what!r} (what); use 'horizontal', "
                            f"'velocity', 'heading' or one of {', '.join(self.state_names)}")

    def groups(self, by: str = "source") -> dict[str, list[int]]:
        """Group label -> indices of its contributions, in display order.

        Labels are codes: a source (:data:`SOURCES`), ``"<sensor> <axis>"`` (``"gyro
        x"``, ``"angle inner"``, ``"alignment"``), or the contribution's name.
        """
        if by not in GROUPINGS:
            raise ArgumentError(f"by must be one of {', '.join(GROUPINGS)}, got {by!r}")
        out: dict[str, list[int]] = {}
        if by == "term":
            return {n: [i] for i, n in enumerate(self.names)}
        if by == "source":
            for s in SOURCES:
                idx = [i for i, x in enumerate(self.source) if x == s]
                if idx:
                    out[s] = idx
            return out
        order = [f"{s} {a}" for s in ("gyro", "accel") for a in "xyz"] + \
            ["angle inner", "angle outer", "alignment"]
        lab = ["alignment" if s == "-" else f"{s} {a}" for s, a in zip(self.sensor, self.axis)]
        for g in order:
            idx = [i for i, x in enumerate(lab) if x == g]
            if idx:
                out[g] = idx
        return out

    def grouped(self, what: str = "horizontal", by: str = "source") -> dict[str, NDArray]:
        """Group label -> its variance (M,) of ``what`` (see :meth:`quantity`)."""
        c, _ = self.quantity(what)
        return {g: c[idx].sum(axis=0) for g, idx in self.groups(by).items()}

    def shares(self, what: str = "horizontal", by: str = "source", at: int = -1
               ) -> dict[str, float]:
        """Group label -> its fraction of the total variance of ``what`` at output ``at``
        (the mission end by default); the fractions sum to 1."""
        _, tot = self.quantity(what)
        total = float(tot[at])
        return {g: (float(v[at]) / total if total > 0 else 0.0)
                for g, v in self.grouped(what, by).items()}

    def dominant(self, by: str = "source", what: str = "horizontal"
                 ) -> tuple[str, float]:
        """The group with the largest share of ``what`` at the mission end, and its share;
        ``(None, 0.0)`` when the total is zero (an IMU without errors: nothing dominates)."""
        sh = self.shares(what, by)
        if not sh or float(self.quantity(what)[1][-1]) <= 0:
            return None, 0.0
        g = max(sh, key=sh.get)
        return g, sh[g]

    def _P2(self, idx, at: int) -> NDArray:
        i, j = self._i("dE"), self._i("dN")
        e = self.var[idx, at, i].sum()
        n = self.var[idx, at, j].sum()
        en = self.cov_EN[idx, at].sum()
        return np.array([[e, en], [en, n]])

    def cep_alone(self, by: str = "source", at: int = -1) -> dict[str, float]:
        """Group label -> the CEP [m] it would give alone (at output ``at``)."""
        return {g: float(cep_from_covariance(self._P2(idx, at)))
                for g, idx in self.groups(by).items()}

    def cep_without(self, by: str = "source", at: int = -1) -> dict[str, float]:
        """Group label -> the CEP [m] of all the other groups (at output ``at``)."""
        iE, iN = self._i("dE"), self._i("dN")
        P2 = self.P_total[at][np.ix_([iE, iN], [iE, iN])]
        return {g: float(cep_from_covariance(P2 - self._P2(idx, at)))
                for g, idx in self.groups(by).items()}

    @property
    def final_cep(self) -> float:
        """CEP [m] of the total at the mission end."""
        iE, iN = self._i("dE"), self._i("dN")
        return float(cep_from_covariance(self.P_total[-1][np.ix_([iE, iN], [iE, iN])]))

    @property
    def final_horizontal_sigma(self) -> float:
        """Total horizontal sigma [m] at the mission end."""
        return float(math.sqrt(max(self.quantity("horizontal")[1][-1], 0.0)))

    def table(self, by: str = "source", at: int = -1) -> list[dict]:
        """One row per group at output ``at``: ``group``, ``horizontal_variance`` [m^2],
        ``horizontal_sigma`` [m] (the root of its variance), ``share`` (of the horizontal
        variance), ``cep_alone``, ``cep_without`` [m], ``velocity_sigma`` [m/s],
        ``velocity_share``, ``heading_sigma`` [rad], ``heading_share``."""
        h = self.grouped("horizontal", by)
        v = self.grouped("velocity", by)
        a = self.grouped("heading", by)
        sh, shv, sha = (self.shares(w, by, at) for w in ("horizontal", "velocity",
                                                           "heading"))
        ca, cw = self.cep_alone(by, at), self.cep_without(by, at)
        root = lambda x: float(math.sqrt(max(float(x), 0.0)))  # noqa: E731
        return [{"group": g, "horizontal_variance": float(h[g][at]),
                 "horizontal_sigma": root(h[g][at]), "share": sh[g],
                 "cep_alone": ca[g], "cep_without": cw[g],
                 "velocity_sigma": root(v[g][at]), "velocity_share": shv[g],
                 "heading_sigma": root(a[g][at]), "heading_share": sha[g]}
                for g in h]

    # ------------------------------------------------------------------ tables, plot
    def _columns(self):
        c, tot = self.quantity("horizontal")
        cols = {"t": self.t, "horizontal_variance_total": tot}
        units = {"t": "s", "horizontal_variance_total": "m^2"}
        for g, idx in self.groups("source").items():
            cols[f"horizontal_variance_{g}"] = c[idx].sum(axis=0)
            units[f"horizontal_variance_{g}"] = "m^2"
        return cols, units

    def plot(self, axes=None, by: str = "source", labels: dict | None = None):
        """Stacked horizontal position variance [nmi^2] and heading variance [arcmin^2]
        by group against time: the parts add up to the total variance.

        Parameters
        ----------
        axes : sequence of 2 matplotlib Axes, optional
            Draw on these instead of a new figure.
        by : {'source', 'axis', 'term'}
        labels : dict, optional
            Group code -> legend text (e.g. :func:`insdesign.presentation.budget.group_label`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .presentation.plotting import Panel, Series, plot_panels
        labels = labels or {}
        panels = []
        for what, si, unit, title in (("horizontal", "m^2", "nmi^2",
                                       "horizontal position variance"),
                                      ("heading", "rad^2", "arcmin^2", "heading variance")):
            grp = self.grouped(what, by)
            panels.append(Panel(title, si, [Series(labels.get(g, g), np.maximum(v, 0.0))
                                            for g, v in grp.items() if np.any(v > 0)],
                                unit=unit, kind="stack"))
        return plot_panels(self.t, "s", "time", panels, ncols=1, axes=axes,
                           title=None if axes is not None else
                           f"error budget by {by}: {self.settings.get('rotation_law', '')}")


# ====================================================================== the budget

def _part(disc, layout, cols, Qnn=None, Qnz=None, Qzz=None):
    """A view of ``disc`` with the sensor states ``cols`` and the process noise given,
    for :func:`~insdesign.covariance_analysis.propagate_covariance`."""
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
        As for :func:`insdesign.covariance_analysis.covariance_analysis` (the same defaults: the
        budget splits exactly that analysis' covariance).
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
    sz0 = su.sz0
    # driven states (Gauss-Markov, rate random walk: a rate random walk starts at zero
    # without an alignment, so it is kept for its driving noise alone)
    q_drive = layout.driving_density(su.spec)
    gm = (layout.sensor_dynamics() < 0) | (q_drive > 0)
    Pnz0 = np.zeros((nn, nz)) if su.Pnz0 is None else su.Pnz0
    const = [c for c in range(nz) if not gm[c] and sz0[c] > 0]
    gms = [c for c in range(nz) if gm[c] and (sz0[c] > 0 or q_drive[c] > 0)]
    qw = np.concatenate([su.noise["vrw"], su.noise["arw"]]) ** 2
    white = [i for i in range(6) if qw[i] > 0]
    A = np.where(sz0 > 0, Pnz0 / np.where(sz0 > 0, sz0, 1.0) ** 2, 0.0)
    P_res = su.P0 - (A * sz0 ** 2) @ A.T
    P_res = 0.5 * (P_res + P_res.T)
    has_res = bool(np.any(P_res != 0))
    names = [layout.names[nn + c] for c in const + gms] + [_WHITE[i] for i in white]
    angle = [n for n in layout.names[nn:] if n.startswith("ang_")]
    names += [n for n in angle if n not in names] + (["alignment"] if has_res else [])
    nc, M = len(names), idx.size
    Pc = np.empty((nc, M, nn, nn))
    Pc[len(const) + len(gms) + len(white):nc - has_res] = 0.0   # angle sensor: no nav
    P_total = np.empty((M, nn, nn))
    # the propagations' running states: (P_nn, P_nz, sigma_z)
    full_state = (su.P0, su.Pnz0, sz0)
    gm_state = {c: (np.outer(Pnz0[:, c], Pnz0[:, c]) / sz0[c] ** 2 if sz0[c] > 0 else
                    np.zeros((nn, nn)), Pnz0[:, [c]], sz0[[c]]) for c in gms}
    zero = (np.zeros((nn, nn)), None, np.zeros(0))
    white_state = {i: zero for i in white}
    res_state = (P_res, None, np.zeros(0))
    n0 = len(const)
    n_steps = t.size - 1
    with Progress(1.0, "error budget", quiet) as prog:
        # the covariance analysis' windows (one period of step matrices for a stationary
        # periodic law), keeping the covariances at the output steps only
        for a, b, disc in discretize_windows(t, su.law, su.traj, window=WINDOW_STEPS,
                                             layout=layout, noise=su.noise,
                                             attitude=False, split_noise=True):
            sel = (idx >= a) & (idx <= b)
            rows = idx[sel] - a
            cross = np.empty((rows.size, nn, nz))
            P, _, full_state = propagate_covariance(disc, full_state[0], full_state[2],
                                                    Pnz0=full_state[1], return_state=True,
                                                    cross_out=cross, record=rows)
            P_total[sel] = P
            X = cross[:, :, const]                              # (m, nn, n0)
            Pc[:n0, sel] = np.einsum("mic,mjc->cmij", X, X) / (sz0[const] ** 2)[:, None,
                                                                                None, None]
            for k, c in enumerate(gms):
                part = _part(disc, layout, [c], disc.gm_noise(c), disc.Qnz[:, :, [c]],
                             disc.Qzz[[c]])
                s0 = gm_state[c]
                Pk, _, gm_state[c] = propagate_covariance(part, s0[0], s0[2], Pnz0=s0[1],
                                                          return_state=True, record=rows)
                Pc[n0 + k, sel] = Pk
            for k, i in enumerate(white):
                part = _part(disc, layout, [], disc.Qw[:, i])
                s0 = white_state[i]
                Pk, _, white_state[i] = propagate_covariance(part, s0[0], s0[2],
                                                             return_state=True, record=rows)
                Pc[n0 + len(gms) + k, sel] = Pk
            if has_res:
                Pk, _, res_state = propagate_covariance(_part(disc, layout, []),
                                                        res_state[0], res_state[2],
                                                        return_state=True, record=rows)
                Pc[-1, sel] = Pk
            prog.update((b - a) / n_steps)
    iU = layout.index("phiU")
    heading = Pc[:, :, iU, iU].copy()
    heading_total = P_total[:, iU, iU].copy()
    if angle:
        C_rec, J_rec = block_attitude(su.law, su.traj, t[idx])
        for name in angle:
            ax = 0 if name == "ang_inner" else 1
            extra = angle_sensor_attitude(layout, su.spec, C_rec, J_rec, axis=ax)[:, 2, 2]
            heading[names.index(name)] += extra
            heading_total += extra
    cls = [_classify(n) for n in names]
    iE, iN = layout.index("dE"), layout.index("dN")
    k = layout.index("phiE")
    settings = {"step_s": su.step, "output_step_s": su.output_step,
                "duration_s": float(t[-1]), "n_states": layout.n,
                "states": list(layout.names), "terms": list(layout.terms),
                "vertical_channel": su.vertical, **alignment_settings(su),
                "trajectory": getattr(su.traj, "profile", "stationary" if su.stationary
                                      else "flight"),
                "rotation_law": su.law.describe(), "process_noise": "arw-vrw-gauss-markov",
                "cep": "exact", "budget": "exact-additive",
                "alignment_term": "independent-of-sensor-errors",
                "linear_model": linear_validity(P_total[:, k:k + 3, k:k + 3]),
                "design_digest": design.digest()}
    var = np.diagonal(Pc, axis1=2, axis2=3).copy()
    return BudgetResult(t[idx], tuple(names), tuple(c[0] for c in cls),
                        tuple(c[1] for c in cls), tuple(c[2] for c in cls),
                        tuple(layout.names[:nn]), var, Pc[:, :, iE, iN].copy(), heading,
                        P_total, heading_total, settings, Pc if full else None)
