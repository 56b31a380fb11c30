"""The objective of a batch of laws: the compiled pass and the statistic.

:class:`NavigationObjective` runs the compiled pass over a batch of laws, adds the source
terms of :mod:`insdesign.analyses.objective.terms` (each source's contribution to the
2 x 2 horizontal covariance at every end time) and takes the statistic
(:data:`~insdesign.analyses.objective.path.OBJECTIVES`) of their sum.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.objective.bias_walk import walk_terms
from insdesign.analyses.objective.initial import (
    InitialAlignment,
    sensor_kernel_index,
)
from insdesign.analyses.objective.path import (
    DEFAULT_WINDOW,
    end_times,
    error_dynamics,
    reference_path,
    step_matrices,
)
from insdesign.analyses.objective.phases import check_phases, phase_offsets, shifted
from insdesign.analyses.objective.terms import (
    SOURCE_TERMS,
    SOURCES,
    SPEC_FIELD,
    Sums,
    triad,
)
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.statistics import cep_from_covariance
from insdesign.kernels.objective import objective_sums, segment_sweep
from insdesign.models.imu.spec import ImuSpec

__all__ = ["NavigationObjective", "BATCH"]

#: Laws evaluated together (memory ~ K x BATCH x 8 bytes per array).
BATCH = 8


# ----------------------------------------------------------------- the objective

class NavigationObjective:
    """A statistic of the horizontal position error over the mission [m], as a function
    of the rotation law (single- or dual-axis), evaluated for a batch of laws at once,
    from the design's alignment (see :mod:`insdesign.analyses.objective`).

    Parameters
    ----------
    design : insdesign.design.Design
        Mission, IMU, alignment and analysis settings (the rotation law is *not* read
        from it: every law is given to the methods).
    dt : float, optional
        Objective step [s]; default ``analysis.covariance_step``. It must resolve the
        fastest law to be evaluated (about 30 steps per period or more).
    sources : iterable of str, optional
        Source groups to include (names in :data:`SOURCES`); default all.
    kind : str, optional
        One of :data:`~insdesign.analyses.objective.OBJECTIVES`; default ``analysis.objective``.
    window : float, optional
        Fraction of the mission averaged by ``"end-window"``; default
        ``analysis.objective_window``.
    phases : int, optional
        Start offsets of the law over its period (:mod:`insdesign.analyses.objective.phases`);
        default ``analysis.objective_phases`` (1: off).
    phase_statistic : {'mean', 'worst'}, optional
        Default ``analysis.objective_phase_statistic``.
    abs_smoothing : float, optional
        ``eps`` [rad/s] of the smooth ``|w| ~ sqrt(w^2 + eps^2)`` in the asymmetry term
        of the gyros that sense a table rate (the others use ``eps / 1000``), so that the
        objective is smooth in the law's parameters (0.01% bias at the default 2e-4
        rad/s and the paper's law).
    substeps : int, optional
        Gauss-Legendre nodes per step at which the law's signals are averaged (1: the
        step midpoint).
    fast_alignment : bool, optional
        With ``alignment.rotation = "law"``: the compiled gyrocompass filter (default)
        or :func:`insdesign.analyses.alignment.align` itself.

    Attributes
    ----------
    t : ndarray (K,)
        Midpoint times of the grid [s].
    kind, window : str, float
        The statistic and its window.
    ends : EndTimes
        The end times and weights.
    phases, phase_statistic : int, str
        The robust objective's phases and how they are combined.
    alignment : InitialAlignment
        The design's alignment for each law.
    """

    def __init__(self, design, dt: float | None = None, sources=None,
                 kind: str | None = None, window: float | None = None,
                 phases: int | None = None, phase_statistic: str | None = None,
                 abs_smoothing: float = 2e-4, substeps: int = 1,
                 fast_alignment: bool = True):
        self.design = design
        dt = float(design.analysis.covariance_step if dt is None else dt)
        if not (math.isfinite(dt) and dt > 0):
            raise DesignError(f"the objective step must be positive, got {dt!r} s",
                              "analysis.covariance_step")
        srcs = tuple(SOURCES if sources is None else sources)
        bad = [s for s in srcs if s not in SOURCES]
        if bad:
            raise ArgumentError(f"unknown error sources {bad}; accepted: "
                                f"{', '.join(SOURCES)}")
        if int(substeps) != substeps or substeps < 1:
            raise ArgumentError(f"substeps must be a whole number >= 1, got {substeps!r}")
        self.sources = srcs
        self.substeps = int(substeps)
        self.abs_smoothing = float(abs_smoothing)
        a = design.analysis
        self.kind = kind or getattr(a, "objective", None) or "end-window"
        win = window if window is not None else getattr(a, "objective_window", None)
        self.phases, self.phase_statistic = check_phases(
            getattr(a, "objective_phases", 1) if phases is None else phases,
            getattr(a, "objective_phase_statistic", "mean") if phase_statistic is None
            else phase_statistic)
        self.spec = ImuSpec.from_design(design)
        self.path = reference_path(design, dt)
        self.t = self.path.t
        self.dt = dt = self.path.dt
        K = self.t.size
        self.ends = end_times(self.kind, K, dt, DEFAULT_WINDOW if win is None else win)
        self.window = self.ends.window
        self.vertical = design.analysis.vertical_channel or "baro-damped"
        F = error_dynamics(self.path, self.vertical)
        self._factor_kernels(F)
        self._V = np.ascontiguousarray(np.stack([self.path.omega_ib_b, self.path.f_b]),
                                       float)
        if self.substeps > 1:
            x, w = np.polynomial.legendre.leggauss(self.substeps)
            self._sub_t = (self.t[:, None] + 0.5 * dt * x[None, :]).ravel()
            self._sub_w = 0.5 * w
        self.alignment = InitialAlignment(design, self.spec, self.vertical,
                                          fast=fast_alignment)
        self.term_names = tuple(s for s in SOURCES if s in self.sources and self._has(s))
        self._walk = walk_terms(self, F)
        self._gm = self._gm_blocks()
        # white noise equal on the three axes of a triad does not depend on the law
        # (C diag(n^2) C^T = n^2 I): its form is taken once, with no rotation
        self._white_law = np.array([np.ptp(triad(self, t).noise_density) > 0
                                    for t in range(2)])
        self._white_const = [None, None]
        if not np.all(self._white_law):
            from insdesign.models.rotation import NoRotation
            s = self._sums(**self._batch([NoRotation()]), white_on=np.ones(2, bool))
            self._white_const = [s.white[t, 0] for t in range(2)]

    # ------------------------------------------------------------------ kernels
    def _factor_kernels(self, F: NDArray) -> None:
        """The kernels of the compiled pass, factored through the 9 error states at the
        end times (see :mod:`insdesign.kernels.objective`): ``W_jk = P_s[j] Z_k`` for step ``k``
        in the segment ``s`` that ends at the end time ``e_s``; and the initial
        response ``Y_j = S Phi(t_j, 0)``."""
        path, ends = self.path, self.ends
        Phi, Gam = step_matrices(F, path.dt)
        e = np.asarray(ends.index, np.int64)            # increasing, unique, >= 1
        lam = segment_sweep(Phi, e)                     # Phi(t_e, t_k+1), (K, 9, 9)
        LG = np.matmul(lam, Gam)
        # Z[t, k, m, :] = Phi(t_e, t_k+1) Gamma_k B C_nb[:, m]: gyro (t = 0), accel (1)
        self._Z = np.ascontiguousarray(np.stack(
            [np.matmul(LG[:, :, 6:9], path.C_nb), np.matmul(LG[:, :, 3:6], path.C_nb)]
        ).transpose(0, 1, 3, 2))
        M, n = e.size, F.shape[1]
        # T[s] = Phi(t_e[s+1], t_e[s]); the rows of segment s: S Phi(t_j, t_e[s])
        P = np.zeros((M, 2 * M, n))
        rows = np.zeros((0, n))
        for s in range(M - 1, -1, -1):
            if s < M - 1:
                rows = rows @ (lam[e[s]] @ Phi[e[s]])
            rows = np.vstack([np.eye(2, n), rows])
            P[s, 2 * s:] = rows
        self._P = P
        self._seg_end = e
        # Y_j = S Phi(t_j, 0) = P_0[j] Phi(t_e0, 0), Phi(t_e0, 0) = lam[0] Phi[0]
        Y0 = P[0] @ (lam[0] @ Phi[0])
        self._Y = np.ascontiguousarray(Y0.reshape(M, 2, n))

    def _gm_blocks(self):
        """Gauss-Markov blocks (2, 3) [steps], their correlation and ``dt / tau``."""
        K = self.t.size
        block = np.full((2, 3), K, dtype=np.int64)
        rho = np.zeros((2, 3))
        rate = np.zeros((2, 3))
        for t in range(2):
            tri = triad(self, t)
            for i in range(3):
                tau = float(tri.bias_correlation_time[i])
                if tri.bias_instability[i] > 0 and math.isfinite(tau) and tau > 0:
                    block[t, i] = int(max(1, math.floor(0.01 * tau / self.dt)))
                    rho[t, i] = math.exp(-block[t, i] * self.dt / tau)
                    rate[t, i] = self.dt / tau
        return block, rho, rate

    def _has(self, source: str) -> bool:
        if source == "alignment":
            return self.design.alignment.mode != "perfect"
        triad, term = source.split(".")
        tri = self.spec.gyro if triad == "gyro" else self.spec.accel
        return bool(np.any(np.asarray(getattr(tri, SPEC_FIELD[term])) > 0))

    # ------------------------------------------------------------------ signals
    def signals(self, law) -> tuple[tuple[str, ...], NDArray, NDArray]:
        """The law's axes, angles [rad] and rates [rad/s] on the grid, ``(n_axes, K)``
        (``(n_axes, K, substeps)`` with substeps).

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`), evaluated at the step
            midpoints :attr:`t` (or at the Gauss-Legendre nodes of each step, with
            ``substeps`` > 1) by its :meth:`~insdesign.models.rotation.RotationLaw.
            evaluate`.

        Returns
        -------
        axes : tuple of str
            ``law.axes``, the order of the rows.
        angles : ndarray (n_axes, K) or (n_axes, K, substeps)
            Turntable angles [rad].
        rates : ndarray, the shape of ``angles``
            Turntable rates [rad/s].
        """
        t = self.t if self.substeps == 1 else self._sub_t
        ang, rate, _ = law.evaluate(t)
        if self.substeps > 1:
            ang = ang.reshape(len(law.axes), -1, self.substeps)
            rate = rate.reshape(len(law.axes), -1, self.substeps)
        return tuple(law.axes), ang, rate

    def _batch(self, laws: Sequence) -> dict:
        """Stack the signals of laws with the same axes: alpha, dalpha, beta, dbeta."""
        out = {"alpha": None, "dalpha": None, "beta": None, "dbeta": None}
        axes = tuple(laws[0].axes)
        sig = [self.signals(lw) for lw in laws]
        for ax, (a, r) in (("z", ("alpha", "dalpha")), ("x", ("beta", "dbeta"))):
            if ax in axes:
                i = axes.index(ax)
                out[a] = np.stack([s[1][i] for s in sig], axis=-1)
                out[r] = np.stack([s[2][i] for s in sig], axis=-1)
        return out

    def _sums(self, alpha, dalpha, beta, dbeta, white_on=None) -> Sums:
        """The compiled pass for signals (K, N) (or (K, S, N) with substeps)."""
        K, S = self.t.size, self.substeps
        sub_w = self._sub_w if S > 1 else np.ones(1)
        dummy = np.zeros((1, 1, 1))

        def arr(x):
            return dummy if x is None else np.ascontiguousarray(
                np.asarray(x, float).reshape(K, S, -1))
        has_a, has_b = alpha is not None, beta is not None
        # |sig_i| is rounded by abs_smoothing where the table drives sensor axis i
        driven = (has_b, has_a and has_b, has_a)
        eps = np.array([self.abs_smoothing if d else 1e-3 * self.abs_smoothing
                        for d in driven])
        a, b = arr(alpha), arr(beta)
        block, rho, rate = self._gm
        on = self._white_law if white_on is None else white_on
        dp, dg, white, gm = objective_sums(
            self._Z, self._P, self._seg_end, self._V, np.cos(a), np.sin(a), arr(dalpha),
            np.cos(b), np.sin(b), arr(dbeta), has_a, has_b, sub_w, eps, block, rho, rate,
            np.asarray(on, np.bool_))
        return Sums(dp, dg, white, gm, [])

    # ------------------------------------------------------------------ the terms
    def covariances(self, laws: Sequence, initial: Sequence | None = None
                    ) -> dict[str, NDArray]:
        """The 2 x 2 horizontal covariance [m^2] that each source group adds at each end
        time, ``name -> (N, M, 2, 2)``, for laws started at their phase 0 (or as given:
        pass :func:`insdesign.analyses.objective.phases.shifted` laws). ``initial``: the initial
        state of each law (default: the design's alignment for it).

        Parameters
        ----------
        laws : sequence of RotationLaw
            ``N`` rotation laws (:mod:`insdesign.models.rotation`), evaluated as given
            (no phases are taken here); single- and dual-axis laws may be mixed.
        initial : sequence of InitialState, optional
            The initial state of each law
            (:class:`~insdesign.analyses.objective.initial.InitialState`), in the order
            of ``laws``; default the design's alignment for each law
            (:meth:`~insdesign.analyses.objective.initial.InitialAlignment.for_law`).

        Returns
        -------
        dict of str to ndarray (N, M, 2, 2)
            One entry per included, non-zero source group (:data:`SOURCES`, in that
            order): its covariance of ``(dp_E, dp_N)`` [m^2] at each of the ``M`` end
            times :attr:`ends`.
        """
        laws = list(laws)
        M = self.ends.index.size
        out = {k: np.zeros((len(laws), M, 2, 2)) for k in self.term_names}
        if initial is not None:
            init = list(initial)
        elif "alignment" in self.term_names:
            init = [self.alignment.for_law(lw) for lw in laws]
        else:
            init = [None] * len(laws)
        groups: dict[tuple, list[int]] = {}
        for i, lw in enumerate(laws):
            groups.setdefault(tuple(lw.axes), []).append(i)
        for idx in groups.values():
            for s in range(0, len(idx), BATCH):
                part = idx[s:s + BATCH]
                batch = self._batch([laws[i] for i in part])
                sums = self._sums(**batch)
                if self._walk is not None:
                    sums.walk = self._walk(batch["alpha"], batch["beta"])
                sums.initial = [init[i] for i in part]
                for k in self.term_names:
                    fn, tri = SOURCE_TERMS[k]
                    out[k][part] = fn(self, sums, tri)
        return out

    def _statistic(self, cov: dict[str, NDArray], N: int
                   ) -> tuple[NDArray, dict[str, NDArray]]:
        """The statistic's variance (N,) [m^2] and each term's part (N,) of it."""
        if not cov:
            return np.zeros(N), {}
        tr = {k: np.trace(v, axis1=-2, axis2=-1) for k, v in cov.items()}   # (N, M)
        total_tr = sum(tr.values())
        if self.kind == "final-cep":
            total = sum(cov.values())[:, -1]
            var = cep_from_covariance(total) ** 2
            return var, {k: v[:, -1] for k, v in tr.items()}
        if self.kind == "peak":
            j = np.argmax(total_tr, axis=1)
            n = np.arange(total_tr.shape[0])
            return total_tr[n, j], {k: v[n, j] for k, v in tr.items()}
        w = self.ends.weights
        parts = {k: v @ w for k, v in tr.items()}
        return total_tr @ w, parts

    def _phase_eval(self, laws: Sequence) -> tuple[NDArray, dict[str, NDArray]]:
        """Variance (N, P) and term parts (N, P) of each law at each phase (P the most
        phases of any law; laws with fewer phases repeat their last)."""
        laws = list(laws)
        offs = [phase_offsets(lw, self.phases) for lw in laws]
        P = max((o.size for o in offs), default=1)
        flat, init, where = [], [], []
        need = "alignment" in self.term_names
        for n, (lw, o) in enumerate(zip(laws, offs)):
            st = self.alignment.for_law(lw) if need else None
            for p in range(o.size):
                flat.append(shifted(lw, float(o[p])))
                init.append(st)
                where.append((n, p))
        var_f, parts_f = self._statistic(self.covariances(flat, init), len(flat))
        var = np.zeros((len(laws), P))
        parts = {k: np.zeros((len(laws), P)) for k in parts_f}
        for f, (n, p) in enumerate(where):
            var[n, p:] = var_f[f]
            for k in parts:
                parts[k][n, p:] = parts_f[k][f]
        return var, parts

    def _combine(self, var: NDArray, parts: dict) -> tuple[NDArray, dict]:
        if self.phase_statistic == "worst":
            j = np.argmax(var, axis=1)
            n = np.arange(var.shape[0])
            return var[n, j], {k: v[n, j] for k, v in parts.items()}
        return var.mean(axis=1), {k: v.mean(axis=1) for k, v in parts.items()}

    def terms(self, laws: Sequence) -> dict[str, NDArray]:
        """Each source group's part [m^2] of the objective's variance, ``name -> (N,)``:
        its share of ``sum_j w_j sigma_h^2(t_j)`` (``"final-cep"``: of ``sigma_h^2`` at
        the end; ``"peak"``: at the peak instant), combined over the phases. The
        ``"alignment"`` part may be negative (the alignment's correlation with the
        sensor errors cancels more than its own error adds).

        Parameters
        ----------
        laws : sequence of RotationLaw
            ``N`` rotation laws (:mod:`insdesign.models.rotation`), single- or dual-axis
            in any mix (they are batched by their axes), each started at its phase 0
            (the phases of the robust objective are taken here).

        Returns
        -------
        dict of str to ndarray (N,)
            Source group -> its part [m^2]. The parts sum to :meth:`variances` (with the
            ``"worst"`` phase statistic, the parts at the worst phase), except for
            ``"final-cep"``, whose parts sum to ``sigma_h^2`` at the end, not to the
            square of the CEP.
        """
        return self._combine(*self._phase_eval(laws))[1]

    # ------------------------------------------------------------------ results
    def variances(self, laws: Sequence) -> NDArray:
        """The objective's variance [m^2] of each law, (N,) (for ``"final-cep"`` the
        square of the CEP).

        Parameters
        ----------
        laws : sequence of RotationLaw
            ``N`` rotation laws (:mod:`insdesign.models.rotation`), single- or dual-axis
            in any mix (they are batched by their axes), each started at its phase 0
            (the phases of the robust objective are taken here).

        Returns
        -------
        ndarray (N,)
            The variance [m^2], combined over the phases (``phase_statistic``); empty for
            no laws.
        """
        laws = list(laws)
        if not laws:
            return np.zeros(0)
        return self._combine(*self._phase_eval(laws))[0]

    def sigmas(self, laws: Sequence) -> NDArray:
        """The objective [m] of each law (the root of :meth:`variances`), (N,).

        Parameters
        ----------
        laws : sequence of RotationLaw
            ``N`` rotation laws (:mod:`insdesign.models.rotation`), single- or dual-axis
            in any mix (they are batched by their axes), each started at its phase 0
            (the phases of the robust objective are taken here).

        Returns
        -------
        ndarray (N,)
            ``sqrt(max(variance, 0))`` [m].
        """
        return np.sqrt(np.maximum(self.variances(laws), 0.0))

    def variance(self, law) -> float:
        """The objective's variance [m^2] under ``law``.

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`), single- or dual-axis,
            started at its phase 0 at the mission start.

        Returns
        -------
        float
            ``variances([law])[0]`` [m^2].
        """
        return float(self.variances([law])[0])

    def sigma(self, law) -> float:
        """The objective [m] under ``law``.

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`), single- or dual-axis,
            started at its phase 0 at the mission start.

        Returns
        -------
        float
            The root of :meth:`variance` [m] (the CEP for ``"final-cep"``).
        """
        return math.sqrt(max(self.variance(law), 0.0))

    def phase_values(self, law) -> NDArray:
        """The statistic [m] of ``law`` started at each of its phase offsets (P,), the
        offsets of :func:`insdesign.analyses.objective.phases.phase_offsets` (offset 0 first:
        the mission of the covariance analysis).

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`).

        Returns
        -------
        ndarray (P,)
            The statistic [m] at each offset of :meth:`phase_offsets` (one value for a
            law that never repeats, or with ``phases`` = 1).
        """
        n = phase_offsets(law, self.phases).size
        return np.sqrt(np.maximum(self._phase_eval([law])[0][0, :n], 0.0))

    def phase_offsets(self, law) -> NDArray:
        """The start offsets [s] :meth:`phase_values` evaluates.

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`); its period sets the
            offsets.

        Returns
        -------
        ndarray (P,)
            ``p T / P`` [s], ``P`` = :attr:`phases` (``[0]`` for a law without a finite
            period).
        """
        return phase_offsets(law, self.phases)

    def breakdown(self, law) -> dict[str, float]:
        """Contribution of each source group [m]: the root of its part of the variance
        (signed for a negative part, e.g. ``"alignment"``).

        Parameters
        ----------
        law : RotationLaw
            A rotation law (:mod:`insdesign.models.rotation`), single- or dual-axis,
            started at its phase 0 at the mission start.

        Returns
        -------
        dict of str to float
            Source group -> ``sign(part) sqrt(|part|)`` [m] of its part of
            :meth:`terms`; the signed squares sum to :meth:`variance` (to ``sigma_h^2``
            at the end for ``"final-cep"``).
        """
        return {k: math.copysign(math.sqrt(abs(float(v[0]))), float(v[0]))
                for k, v in self.terms([law]).items()}

    def initial_state_terms(self, law) -> dict:
        """The pieces of the initial-state term, for a caller that builds the objective
        itself (e.g. a CasADi quadratic form of a free-form law).

        Parameters
        ----------
        law : RotationLaw
            The law whose alignment is taken (:meth:`~insdesign.analyses.objective.
            initial.InitialAlignment.for_law`: with ``alignment.rotation = "law"`` the
            block turns by it during the gyrocompass).

        Returns
        -------
        dict
            ``response`` (M, 2, 9): ``Y_j = S Phi(t_j, 0)``, the horizontal (E, N) rows
            of the transition matrix from the mission start to each end time ``times``
            [s] (weights ``weights``); ``P_nn`` (9, 9) [SI] and ``P_nz`` (9, nz): the
            alignment's covariance for ``law`` on the 9 navigation states
            ``state_names`` and the sensor states ``sensor_names``; ``kernel_index``:
            per sensor state ``(array, triad, row)`` of :class:`Sums` or None
            (:func:`~insdesign.analyses.objective.initial.sensor_kernel_index`). The initial
            term at end ``j`` is ``Y_j P_nn Y_j^T + sum_c (Y_j P_nz[:, c] k_cj^T +
            transpose)`` with ``k_cj`` the horizontal response to sensor state ``c``.
        """
        from insdesign.models.error_model.pinson import NAV_STATES
        st = self.alignment.for_law(law)
        return {"response": self._Y.copy(), "times": self.ends.times.copy(),
                "weights": self.ends.weights.copy(), "P_nn": st.P_nn.copy(),
                "P_nz": st.P_nz.copy(), "state_names": tuple(NAV_STATES),
                "sensor_names": st.sensor_names,
                "kernel_index": [sensor_kernel_index(n) for n in st.sensor_names]}

    def settings(self) -> dict:
        """Codes and numbers of the objective (worded by the presentation layer)."""
        a = self.design.alignment
        return {"kind": self.kind, "window": self.window, "step": self.dt,
                "end_times": self.ends.times, "weights": self.ends.weights,
                "sources": list(self.sources), "substeps": self.substeps,
                "alignment": a.mode,
                "alignment_rotation": a.rotation if a.mode == "gyrocompass" else "none",
                "phases": self.phases, "phase_statistic": self.phase_statistic}
