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
model (a real filter does not retune itself to the errors present; tests/test_budget.py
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
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.alignment import WHITE_TERMS, alignment_sources, split_prior
from insdesign.analyses.covariance import (
    angle_sensor_attitude,
    linear_validity,
    propagate_covariance,
)
from insdesign.analyses.mission import alignment_settings, mission_setup
from insdesign.core.errors import ArgumentError
from insdesign.core.files import Progress
from insdesign.core.statistics import cep_from_covariance
from insdesign.core.tables import Tabular
from insdesign.models.error_model.engine import block_attitude, discretize_windows

__all__ = ["SOURCES", "PHASES", "GROUPINGS", "BudgetResult", "error_budget",
           "source_colors"]

#: Source codes of the budget, in display order.
SOURCES = ("bias", "gauss-markov", "rate-random-walk", "angle-random-walk",
           "velocity-random-walk",
           "scale-factor", "asymmetry", "misalignment", "angle-sensor", "prior", "zupt")

#: The phases of a contribution: through the alignment's initial error, or in the mission.
PHASES = ("alignment", "mission")

#: How contributions can be grouped: by source, by sensor axis, one by one, or by phase.
GROUPINGS = ("source", "axis", "term", "phase")

#: Term-name prefix -> (source, sensor): the registry of the budget's sources (a new
#: sensor-error state of the layout needs a line here, and its words in
#: :mod:`insdesign.presentation.budget`).
_PREFIX = {"ba": ("bias", "accel"), "bg": ("bias", "gyro"),
           "gma": ("gauss-markov", "accel"), "gmg": ("gauss-markov", "gyro"),
           "rwa": ("rate-random-walk", "accel"), "rwg": ("rate-random-walk", "gyro"),
           "sfa": ("scale-factor", "accel"), "sfg": ("scale-factor", "gyro"),
           "asg": ("asymmetry", "gyro"), "ma": ("misalignment", "accel"),
           "mg": ("misalignment", "gyro"), "ang": ("angle-sensor", "angle"),
           "vrw": ("velocity-random-walk", "accel"), "arw": ("angle-random-walk", "gyro"),
           "prior": ("prior", "-"), "zupt": ("zupt", "-")}

#: White-noise inputs, in the order of the engine's sensor-frame inputs.
_WHITE = WHITE_TERMS


def _classify(name: str) -> tuple[str, str, str]:
    """(source, sensor, axis) of a term name (an unknown prefix is its own source, its
    sensor read from its last letter: ``...g`` gyro, ``...a`` accelerometer)."""
    prefix, _, sub = name.partition("_")
    if prefix in _PREFIX:
        source, sensor = _PREFIX[prefix]
    else:
        source = prefix
        sensor = {"g": "gyro", "a": "accel"}.get(prefix[-1:], "-")
    if sensor == "-":
        return source, "-", "-"
    return source, sensor, sub if sensor == "angle" else sub[:1]


@dataclass
class BudgetResult(Tabular):
    """Result of :func:`error_budget`: the contribution of each source, over time.

    Attributes
    ----------
    t : ndarray (M,)
        Output times [s].
    names : tuple of str
        The term of each contribution: the layout's sensor states (``bg_x``, ``sfa_y``,
        ``mg_xz``, ``gmg_z``, ``ang_inner``, ...), the white-noise inputs (``arw_x`` ...
        ``vrw_z``), the alignment's prior (``prior_tilt``, ``prior_heading``, ...) and
        measurement noise (``zupt``). A term appears once per phase it acts in.
    source, sensor, axis : tuple of str
        Of each contribution: its source code (:data:`SOURCES`), ``"gyro"``,
        ``"accel"``, ``"angle"`` or ``"-"``, and ``"x"``, ``"y"``, ``"z"``,
        ``"inner"``, ``"outer"`` or ``"-"`` (the sensing axis of a misalignment).
    phase : tuple of str
        Of each contribution: ``"alignment"`` (through the navigation error the alignment
        leaves) or ``"mission"`` (directly during the mission); see the module docstring.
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
        :func:`~insdesign.analyses.covariance.covariance_analysis`).
    heading_var_total : ndarray (M,)
        The total body azimuth variance [rad^2].
    settings : dict
        As :attr:`CovarianceResult.settings <insdesign.analyses.covariance.CovarianceResult>`,
        with ``budget`` ``"exact-additive"`` and ``phases``
        ``"alignment-mission-shapley"`` (codes worded by
        :mod:`insdesign.presentation.budget`).
    P : ndarray (nc, M, nn, nn) or None
        Each contribution's full navigation covariance (``error_budget(full=True)``).
    """

    t: NDArray
    names: tuple
    source: tuple
    sensor: tuple
    axis: tuple
    phase: tuple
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

    def groups(self, by: str = "source", phase: str | None = None) -> dict[str, list[int]]:
        """Group label -> indices of its contributions, in display order.

        Labels are codes: a source (:data:`SOURCES`), ``"<sensor> <axis>"`` (``"gyro
        x"``, ``"angle inner"``; ``"prior"`` and ``"zupt"`` for the alignment's own), a
        term name, or a phase (:data:`PHASES`). ``phase`` keeps the contributions of that
        phase only.
        """
        if by not in GROUPINGS:
            raise ArgumentError(f"by must be one of {', '.join(GROUPINGS)}, got {by!r}")
        if phase is not None and phase not in PHASES:
            raise ArgumentError(f"phase must be one of {', '.join(PHASES)} or None, got "
                                f"{phase!r}")
        keep = [i for i in range(len(self.names)) if phase is None or self.phase[i] == phase]
        if by == "term":
            labels, order = self.names, list(dict.fromkeys(self.names))
        elif by == "source":
            labels = self.source
            order = [x for x in SOURCES] + [x for x in dict.fromkeys(self.source)
                                             if x not in SOURCES]
        elif by == "phase":
            labels, order = self.phase, list(PHASES)
        else:
            labels = [src if s == "-" else f"{s} {a}"
                      for src, s, a in zip(self.source, self.sensor, self.axis)]
            order = [f"{s} {a}" for s in ("gyro", "accel") for a in "xyz"] + \
                ["angle inner", "angle outer", "prior", "zupt"]
            order += [x for x in dict.fromkeys(labels) if x not in order]
        out: dict[str, list[int]] = {}
        for g in order:
            idx = [i for i in keep if labels[i] == g]
            if idx:
                out[g] = idx
        return out

    def grouped(self, what: str = "horizontal", by: str = "source",
                phase: str | None = None) -> dict[str, NDArray]:
        """Group label -> its variance (M,) of ``what`` (see :meth:`quantity`)."""
        c, _ = self.quantity(what)
        return {g: c[idx].sum(axis=0) for g, idx in self.groups(by, phase).items()}

    def shares(self, what: str = "horizontal", by: str = "source", at: int = -1,
               phase: str | None = None) -> dict[str, float]:
        """Group label -> its fraction of the total variance of ``what`` at output ``at``
        (the mission end by default); the fractions sum to 1 (over both phases; with
        ``phase``, the fractions of that phase alone, of the whole total)."""
        _, tot = self.quantity(what)
        total = float(tot[at])
        return {g: (float(v[at]) / total if total > 0 else 0.0)
                for g, v in self.grouped(what, by, phase).items()}

    def dominant(self, by: str = "source", what: str = "horizontal"
                 ) -> tuple[str, float]:
        """The group with the largest share of ``what`` at the mission end, and its share;
        ``(None, 0.0)`` when the total is zero (an IMU without errors: nothing dominates)."""
        sh = self.shares(what, by)
        if not sh or float(self.quantity(what)[1][-1]) <= 0:
            return None, 0.0
        g = max(sh, key=sh.get)
        return g, sh[g]

    def group_sigma(self, group: str, by: str = "source", what: str = "horizontal",
                    at: int = -1) -> float:
        """The root of a group's variance of ``what`` at output ``at`` (SI): the sigma it
        would give alone (for ``"horizontal"`` [m])."""
        v = self.grouped(what, by).get(group)
        if v is None:
            raise ArgumentError(f"no {by} group {group!r}; the groups are "
                                f"{', '.join(self.groups(by))}")
        return float(math.sqrt(max(float(v[at]), 0.0)))

    def phase_table(self, by: str = "source", what: str = "horizontal", at: int = -1
                    ) -> list[dict]:
        """The source x phase table at output ``at``: one row per group with
        ``group``, ``alignment_share``, ``mission_share``, ``share`` (their sum),
        ``alignment_variance``, ``mission_variance``, ``variance`` (SI, of ``what``) and
        ``sigma`` (the root of the group's variance). The shares of all rows and both
        phases sum to 1."""
        _, tot = self.quantity(what)
        total = float(tot[at])
        ph = {p: self.grouped(what, by, p) for p in PHASES}
        rows = []
        for g in self.groups(by):
            va = float(ph["alignment"][g][at]) if g in ph["alignment"] else 0.0
            vm = float(ph["mission"][g][at]) if g in ph["mission"] else 0.0
            f = (lambda v: v / total) if total > 0 else (lambda v: 0.0)  # noqa: E731
            rows.append({"group": g, "alignment_share": f(va), "mission_share": f(vm),
                         "share": f(va + vm), "alignment_variance": va,
                         "mission_variance": vm, "variance": va + vm,
                         "sigma": float(math.sqrt(max(va + vm, 0.0)))})
        return rows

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
        ``velocity_share``, ``heading_sigma`` [rad], ``heading_share``,
        ``alignment_share`` and ``mission_share`` (the phases of ``share``)."""
        ph = {r["group"]: r for r in self.phase_table(by, "horizontal", at)}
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
                 "heading_sigma": root(a[g][at]), "heading_share": sha[g],
                 "alignment_share": ph[g]["alignment_share"],
                 "mission_share": ph[g]["mission_share"]}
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

    def plot(self, axes=None, by: str = "source", labels: dict | None = None,
             kind: str = "ranked", legend_ax=None):
        """The budget as a figure.

        ``kind="ranked"`` (default): the ranked contribution bar chart at the mission end,
        by source and by sensor axis, largest at the top, each bar split into its phases
        (hatched: through the alignment; solid: in the mission) and, by axis, into its
        sources, each source in one colour (:func:`source_colors`) in both panels, each
        bar labelled with its share and its own sigma [nmi] (``by`` is not used;
        ``labels`` maps the source and axis codes, and ``"source:<code>"`` for the legend,
        to words: :func:`insdesign.presentation.budget.ranked_figure` gives them).
        ``kind="time"``: the stacked horizontal position variance [nmi^2] and heading
        variance [arcmin^2] by group against time; the parts add up to the total.

        Parameters
        ----------
        axes : sequence of 2 matplotlib Axes, optional
            Draw on these instead of a new figure.
        by : {'source', 'axis', 'term', 'phase'}
        labels : dict, optional
            Group code -> legend text (e.g. :func:`insdesign.presentation.budget.group_label`).
        kind : {'ranked', 'time'}
        legend_ax : matplotlib Axes, optional
            With ``kind="ranked"``: where the legend goes (turned off as an axis); default:
            below the panels of a new figure, or in the second panel of ``axes``.

        Returns
        -------
        matplotlib.figure.Figure
        """
        if kind == "ranked":
            return _ranked_chart(self, axes, labels or {}, legend_ax)
        if kind != "time":
            raise ArgumentError(f"kind must be 'ranked' or 'time', got {kind!r}")
        from insdesign.core.figures import Panel, Series, plot_panels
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
    white = {_WHITE[i]: i for i in range(6) if qw[i] > 0}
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
    cls = [_classify(n) for n in names]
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


#: Phase -> bar hatch in the ranked chart (the colour is the source's).
PHASE_HATCH = {"alignment": "////", "mission": ""}


def source_colors(codes) -> dict:
    """Source code -> its colour in the ranked chart, the same in every panel and every
    report: :data:`SOURCES` in order on ``tab10``, any other source on ``tab20``."""
    import matplotlib
    base = matplotlib.colormaps["tab10"].colors
    extra = matplotlib.colormaps["tab20"].colors[1::2]
    out = {s: base[i % len(base)] for i, s in enumerate(SOURCES)}
    others = [c for c in dict.fromkeys(codes) if c not in out]
    out.update({c: extra[i % len(extra)] for i, c in enumerate(others)})
    return out


def _ranked_chart(b: BudgetResult, axes, labels: dict, legend_ax, top: int = 10):
    """The ranked chart of :meth:`BudgetResult.plot` (``kind="ranked"``)."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    below = axes is None and legend_ax is None
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(12.0, 5.6), layout="constrained")
    axes = list(np.ravel(axes))
    fig = axes[0].figure
    c, tot = b.quantity("horizontal")
    total = float(tot[-1])
    colors = source_colors(b.source)
    frac = c[:, -1] / total if total > 0 else np.zeros(len(b.names))
    used = set()
    for ax, by, title, ylabel in ((axes[0], "source", "by source", "error source"),
                                  (axes[1], "axis", "by sensor axis", "sensor axis")):
        groups = b.groups(by)
        share = {g: float(frac[idx].sum()) for g, idx in groups.items()}
        order = sorted((g for g in groups if share[g] != 0.0), key=lambda g: share[g],
                       reverse=True)
        rows = [(g, groups[g]) for g in order[:top]]
        if order[top:]:
            rows.append(("others", [i for g in order[top:] for i in groups[g]]))
        y = np.arange(len(rows))[::-1]
        for yi, (g, idx) in zip(y, rows):
            pos, neg = 0.0, 0.0
            for src in dict.fromkeys(b.source[i] for i in idx):
                for ph in PHASES:
                    part = float(sum(frac[i] for i in idx
                                     if b.source[i] == src and b.phase[i] == ph))
                    if part == 0.0:
                        continue
                    ax.barh(yi, 100 * part, left=100 * (pos if part > 0 else neg),
                            color=colors[src], hatch=PHASE_HATCH[ph], edgecolor="white",
                            linewidth=0.6, height=0.7)
                    used.add(src)
                    pos, neg = (pos + part, neg) if part > 0 else (pos, neg + part)
            sig = math.sqrt(max(float(c[idx, -1].sum()), 0.0)) / 1852.0
            ax.text(100 * pos + 0.8, yi, f"{100 * sum(frac[i] for i in idx):.3g} %  "
                    f"({sig:.3g} nmi)", va="center", fontsize=7.5)
        ax.set_yticks(y)
        ax.set_yticklabels([labels.get(g, g) for g, _ in rows], fontsize=8)
        ax.axvline(0.0, color="0.3", linewidth=0.6)
        ax.set_xlabel("share of the horizontal position variance\nat the mission end [%]",
                      fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8.5)
        ax.set_title(f"{title} (sigma alone in brackets)", fontsize=9.5)
        ax.set_xlim(min(0.0, 100 * float(frac.min(initial=0.0))) - 2.0,
                    100 * max(share.values(), default=0.0) * 1.6 + 8.0)
        ax.tick_params(axis="x", labelsize=8)
        ax.grid(axis="x", color="0.9", linewidth=0.5)
        ax.set_axisbelow(True)
    handles = [Patch(facecolor=colors[s], label=labels.get(f"source:{s}", s))
               for s in dict.fromkeys(b.source) if s in used]
    handles += [Patch(facecolor="0.75", hatch=PHASE_HATCH["alignment"], edgecolor="white",
                      label="through the alignment"),
                Patch(facecolor="0.75", label="in the mission")]
    if below:
        fig.legend(handles=handles, fontsize=7.5, loc="outside lower center", ncol=6,
                   frameon=False)
    elif legend_ax is not None:
        legend_ax.axis("off")
        legend_ax.legend(handles=handles, fontsize=7, loc="center", ncol=4, frameon=False)
    else:
        axes[1].legend(handles=handles, fontsize=7, loc="lower right", framealpha=0.9)
    return fig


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
    src = _classify(term)[0]
    s = SOURCES.index(src) if src in SOURCES else len(SOURCES)
    if term in sensor_names:
        return s, sensor_names.index(term)
    return s, len(sensor_names) + (_WHITE.index(term) if term in _WHITE else 0), term


def _check_split(srcs, su) -> None:
    """The split by source must add up to the alignment the mission starts from (else
    the alignment given is not the design's own)."""
    P = srcs.P_nav.sum(axis=0)
    sc = np.sqrt(np.maximum(np.diag(su.P0), 0.0))
    scale = np.outer(sc, sc) + 1e-300
    if np.any(np.abs(P - su.P0) > 1e-6 * scale):
        raise ArgumentError("the alignment given is not the design's own: the error budget "
                            "splits the design's alignment by source (pass alignment=None)")
