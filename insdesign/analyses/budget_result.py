"""The error budget's table: each source's contribution to the navigation error, by
source, sensor axis, error term and phase, and how it is drawn.

:class:`BudgetResult` is what :func:`insdesign.analyses.budget.error_budget` returns (see
that module for what a source and a phase are, and how the contributions are computed:
they are variances and add exactly to the covariance analysis' total, eq. 8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.alignment import WHITE_TERMS
from insdesign.analyses.covariance import (
    cep_from_covariance,
)
from insdesign.core.errors import ArgumentError
from insdesign.core.tables import Tabular

__all__ = ["SOURCES", "PHASES", "GROUPINGS", "BudgetResult", "source_colors"]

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


def classify_term(name: str) -> tuple[str, str, str]:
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
