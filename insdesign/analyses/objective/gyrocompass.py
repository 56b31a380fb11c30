"""The design's gyrocompass for a candidate law, fast (``alignment.rotation = "law"``).

The same filter as :func:`insdesign.analyses.alignment.align` (its ``_gyrocompass``: a Kalman
filter on the augmented error model, propagated on the engine's exact step matrices
with the spec's process noise and updated with a zero-velocity measurement every
``analysis.covariance_step``, in coordinates scaled by the prior sigmas), made fast for
one law after another:

* what does not depend on the law is computed once: the stationary navigation
  transition and the node matrices ``expm(F_n (h - tau_j))``, the white process noise
  of an isotropic triad, the priors, the Gauss-Markov step integrals;
* the law's step matrices ``Bz_k`` (and the rotating noise terms) come from the
  engine's own compiled quadrature (:func:`insdesign.models.error_model.engine.
  _step_integrals`, the core of :func:`~insdesign.models.error_model.discretize`);
* the filter is :func:`insdesign.kernels.gyrocompass.gyrocompass_filter`, a compiled loop
  on the blocks ``P_nn, P_nz, P_zz`` with ``Phi = [[A, Bz], [0, diag d]]`` (no dense n x n
  products), in the standard form ``P - U S^-1 U^T`` of the optimal update (the
  Joseph form of ``align`` equals it in exact arithmetic) and in SI (``align`` scales
  by the prior sigmas; the two agree to 3e-11 relative in ``P_nz`` on the default
  design, so no scaling is needed);
* sensor states whose ``Bz`` column and Gauss-Markov noise are zero over the whole
  alignment (e.g. the horizontal accelerometer scale factors of a level block turning
  about the vertical, the turntable angle sensor) are dropped: their cross covariance
  with the navigation error stays exactly zero (prior and propagation alike);
* random constants that drive the same sensor axis by proportional signals (a level
  block turning about the vertical senses a constant ``g``: each accelerometer's bias
  and the scale factor or misalignment that senses ``g``) enter ``Bz`` alike, so the
  filter carries their weighted sum ``w = sum_c lam_c z_c`` (prior variance
  ``sum_c lam_c^2 sigma_c^2``) and returns ``cov(x, z_c) = cov(x, w) lam_c sigma_c^2 /
  var w``, exactly (the rest of ``z_c`` is independent of everything the filter sees);
* the filter's dot products are compiled with reordered sums (``jit(reassociate=
  True)``), so that they vectorise.

Agreement with :func:`insdesign.analyses.alignment.align` is tested
(``tests/analyses/test_objective.py``: 6e-14 in ``P_nn``, 3e-11 in ``P_nz``, relative to
the largest entry). Cost on the
default design (a 10-min alignment at 1 s, 27 of 34 sensor states live for a sinusoid
about the vertical, 24 filter states after merging): about 7 ms CPU per law under load
(the filter about half of it, the step quadrature a fifth), against about 130 ms for
``align``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from insdesign.kernels.gyrocompass import gyrocompass_filter
from insdesign.models.error_model.block import block_state
from insdesign.models.error_model.engine import (
    QUADRATURE_NODES,
    _gm_step_integrals,
    _in_block,
    _of_block,
    _step_integrals,
    expm_steps,
    gauss_nodes,
    noise_densities,
)
from insdesign.models.error_model.pinson import nav_indices, nav_matrix

__all__ = ["FastGyrocompass"]


#: Largest relative departure from proportionality of two signals merged into one state.
MERGE_TOLERANCE = 1e-12
_PROJECTIONS: dict = {}


def _merge_proportional(rows, vals, live, const):
    """The filter's sensor states: the live states, with the random constants that drive
    the same sensor axis by proportional signals (e.g. an accelerometer's bias and the
    misalignment that senses the constant ``g`` of a level block) merged into one.

    Parameters
    ----------
    rows : ndarray of int (nz,)
        The sensor axis each state drives (:meth:`ErrorStateLayout.sensor_coupling_sparse`).
    vals : ndarray (n_nodes, nz)
        Its signal at the alignment's quadrature nodes.
    live, const : ndarray of bool (nz,)
        States that reach the navigation error; states that are random constants.

    Returns
    -------
    cols : ndarray of int (nl,)
        The representative state of each filter state (its signal is the filter's).
    owner : ndarray of int (nz,)
        The filter state of each state (-1: not live).
    lam : ndarray (nz,)
        ``signal_c = lam_c signal_rep`` (1 for a representative), so that the filter
        state is ``w = sum_c lam_c z_c`` over its states (exact: ``Bz`` is linear in
        the signal).
    """
    nz = rows.size
    owner = np.full(nz, -1, np.int64)
    lam = np.ones(nz)
    keep = live.copy()
    cand = np.flatnonzero(live & const)
    # two fixed projections of every signal screen the pairs (proportional signals have
    # proportional projections); a screened pair is then checked on every node
    n = vals.shape[0]
    r = _PROJECTIONS.get(n)
    if r is None:
        r = _PROJECTIONS[n] = np.cos(np.outer(np.arange(n) + 0.5, (1.0, 2.0 ** 0.5)))
    p = (vals[:, cand].T @ r).tolist() if cand.size else []
    row = rows[cand].tolist()
    kept = [True] * cand.size
    for i in range(1, cand.size):
        a0, a1 = p[i]
        for j in range(i):
            b0, b1 = p[j]
            if row[j] != row[i] or not kept[j] or b0 == 0.0 or abs(a0 * b1 - a1 * b0) > \
                    1e-9 * math.hypot(a0, a1) * math.hypot(b0, b1):
                continue
            ci, cj, x = cand[i], cand[j], a0 / b0
            if np.max(np.abs(vals[:, ci] - x * vals[:, cj])) <= \
                    MERGE_TOLERANCE * np.max(np.abs(vals[:, ci])):
                kept[i] = keep[ci] = False
                owner[ci], lam[ci] = cj, x
                break
    cols = np.flatnonzero(keep)
    pos = np.full(nz, -1, np.int64)
    pos[cols] = np.arange(cols.size)
    owner = np.where(owner >= 0, pos[np.maximum(owner, 0)], pos)
    lam[~live] = 0.0
    return cols, owner, lam


class FastGyrocompass:
    """The gyrocompass of ``design`` for any law (see the module docstring).

    Parameters
    ----------
    design : Design
    spec : ImuSpec
    vertical : str
        Vertical channel of the error model.
    step : float
        Filter step and measurement interval [s].
    """

    def __init__(self, design, spec, vertical: str, step: float):
        from insdesign.models.trajectory import stationary_trajectory
        a, m = design.alignment, design.mission
        self.design, self.spec, self.step = design, spec, float(step)
        self.n_steps = max(1, int(round(float(a.duration) / self.step)))
        h = self.step
        self.t = np.arange(self.n_steps + 1) * h
        self.traj = stationary_trajectory(float(m.latitude), float(m.altitude),
                                          float(self.t[-1]), float(m.heading),
                                          float(m.longitude))
        self.s0 = self.traj.sample(np.array([0.0]))
        self.keep = nav_indices(vertical)
        self.vertical = vertical
        self.tau, self.w = gauss_nodes(h, QUADRATURE_NODES)
        s0 = self.s0
        Fn = nav_matrix(s0.lat[0], s0.alt[0], s0.V_n[0], s0.f_n[0], vertical)
        self.E = expm_steps(_in_block(Fn[None], self.keep), np.r_[h, h - self.tau])
        self.A = np.ascontiguousarray(_of_block(self.E[:, 0], self.keep)[0])
        self.Ej = _of_block(self.E[0, 1:], self.keep)
        self.noise = noise_densities(spec)
        self.qw = np.concatenate([self.noise["vrw"], self.noise["arw"]]) ** 2
        self.iso = bool(np.ptp(self.qw[:3]) == 0 and np.ptp(self.qw[3:]) == 0)
        self.nodes_t = (self.t[:-1, None] + self.tau[None, :]).ravel()
        GQG = np.diag(np.concatenate([np.zeros(3), self.qw]))[:9, :9]
        GQG = GQG[np.ix_(self.keep, self.keep)]
        #: the white process noise of an isotropic IMU (it does not depend on the law)
        self.Q0 = np.einsum("j,jab,bc,jdc->ad", self.w, self.Ej, GQG, self.Ej)
        self._per_layout: dict = {}

    def _layout_terms(self, layout) -> dict:
        """What depends on the error-state layout only (cached per layout)."""
        key = tuple(layout.names)
        hit = self._per_layout.get(key)
        if hit is not None:
            return hit
        h, nn, nz = self.step, layout.n_nav, layout.n_sensor
        a = self.design.alignment
        Fz = layout.sensor_dynamics()
        d = np.exp(Fz * h)
        qgm = np.zeros(nz)
        o = nn
        if "gm_a" in layout.slices:
            qgm[layout.slices["gm_a"].start - o:layout.slices["gm_a"].stop - o] = \
                2 * self.noise["gm_sigma_a"] ** 2 / layout.gm_tau_accel
            qgm[layout.slices["gm_g"].start - o:layout.slices["gm_g"].stop - o] = \
                2 * self.noise["gm_sigma_g"] ** 2 / layout.gm_tau_gyro
        qzz = np.where(Fz < 0, qgm * (1 - d ** 2) / np.where(Fz < 0, -2 * Fz, 1.0), qgm * h)
        I1, I2 = _gm_step_integrals(np.where(Fz < 0, -1.0 / np.where(Fz < 0, Fz, -1.0),
                                             np.inf), h)
        names = layout.names
        nav = {"dE": a.position, "dN": a.position, "dU": a.position,
               "dVE": a.velocity_noise, "dVN": a.velocity_noise, "dVU": a.velocity_noise,
               "phiE": a.prior_tilt, "phiN": a.prior_tilt, "phiU": a.prior_heading}
        out = {"ez": np.exp(Fz[None, :] * self.tau[:, None]), "d": d, "qgm": qgm,
               "qzz": qzz, "qgm1": qgm * I1, "qgm2": qgm * I2,
               "prior_n": np.array([float(nav[names[i]]) for i in range(nn)]),
               "prior_z": layout.initial_sigma(self.spec),
               "iv": np.array([names.index(v) for v in ("dVE", "dVN", "dVU")
                               if v in names], np.int64)}
        self._per_layout[key] = out
        return out

    def align(self, law, layout) -> SimpleNamespace:
        """``P_nav``, ``P_nz``, ``sensor_names``, ``settings`` of the gyrocompass with
        the block turning by ``law`` (on ``layout``, the mission's error states)."""
        a = self.design.alignment
        h, N, nq = self.step, self.n_steps, QUADRATURE_NODES
        nn, nz = layout.n_nav, layout.n_sensor
        L = self._layout_terms(layout)
        qgm = L["qgm"]
        b = block_state(law, self.traj, self.nodes_t, self.s0)
        rows, vals = layout.sensor_coupling_sparse(b.f_s, b.omega_is_s)
        # the states that stay exactly uncorrelated with the navigation error: no signal
        # over the whole alignment (their Bz column is zero) and no driving noise
        live = np.any(vals != 0.0, axis=0) | (qgm > 0)
        cols, owner, lam = _merge_proportional(rows, vals, live, (qgm == 0) & (L["d"] == 1))
        nl = cols.size
        gm = bool(np.any(qgm))
        Bz = np.empty((N, nn, nl))
        Gam = np.empty((N, nn, 6))
        Qnz = np.zeros((N, nn, nl)) if gm else np.zeros((1, nn, nl))
        if self.iso:
            Qnn = np.repeat(self.Q0[None], N, axis=0) if gm else self.Q0[None].copy()
        else:
            Qnn = np.zeros((N, nn, nn))
        _step_integrals(self.E, b.C_ns.reshape(N, nq, 3, 3),
                        vals[:, cols].reshape(N, nq, nl), rows[cols],
                        np.ascontiguousarray(L["ez"][:, cols]), self.w, h, self.keep,
                        self.qw, L["qgm1"][cols], L["qgm2"][cols], True, not self.iso, gm,
                        Gam, Bz, Qnn, Qnz if gm else np.zeros((1, 1, 1)))
        # the prior of a merged state w_g = sum_c lam_c z_c: var sum_c lam_c^2 sigma_c^2
        var_z = L["prior_z"] ** 2
        mine = owner >= 0
        var_w = np.bincount(owner[mine], weights=lam[mine] ** 2 * var_z[mine],
                            minlength=nl)
        Pnn, Pnw = gyrocompass_filter(
            self.A, Bz, Qnn, Qnz, np.ascontiguousarray(L["d"][cols]),
            np.ascontiguousarray(L["qzz"][cols]), np.diag(L["prior_n"] ** 2),
            np.zeros((nn, nl)), np.diag(var_w), L["iv"], np.ones(L["iv"].size),
            float(a.velocity_noise) ** 2)
        # z_c = (lam_c sigma_c^2 / var w_g) w_g + a part independent of everything the
        # filter sees: cov(x, z_c) = cov(x, w_g) lam_c sigma_c^2 / var w_g
        P_nz = np.zeros((nn, nz))
        vw = var_w[owner[mine]]
        P_nz[:, mine] = Pnw[:, owner[mine]] * np.divide(
            lam[mine] * var_z[mine], vw, out=np.zeros(vw.size), where=vw > 0)
        P_nav = Pnn
        names = layout.names
        settings = {"mode": "gyrocompass", "feedback": "navigation-reset",
                    "duration_s": float(self.t[-1]), "step_s": h, "rotation": "law",
                    "law": law.describe(), "measurement": "zero-velocity",
                    "velocity_noise": float(a.velocity_noise),
                    "prior_tilt": float(a.prior_tilt),
                    "prior_heading": float(a.prior_heading),
                    "position_sigma": float(a.position), "filter": "compiled",
                    "states_dropped": int(nz - np.count_nonzero(mine)),
                    "states_merged": int(np.count_nonzero(mine) - nl)}
        return SimpleNamespace(P_nav=0.5 * (P_nav + P_nav.T), P_nz=P_nz,
                               sensor_names=tuple(names[nn:]), settings=settings)
