"""Navigation-error objective of a rotation law: the mission's own, from the linear error
model (5)-(8) and the design's alignment.

The objective is a statistic of the horizontal position error of the design's mission
under any rotation law, single- or dual-axis (``C_bs = R_x(outer) R_z(inner)``, eq. 9),
from the sensor errors of the design's IMU **and the initial state its alignment leaves**
(``[alignment]``, with its correlation with the sensor errors): the quantity that
``insdesign covariance`` prints, for the same law. It evaluates a batch of laws at once,
fast enough for a dense grid and for IPOPT (:mod:`insdesign.optimization`).

Which statistic (design key ``analysis.objective``, :data:`OBJECTIVES`)
------------------------------------------------------------------------
``"end-window"`` (the default)
    ``sqrt(E[sigma_h^2(t_e)])`` with the end time ``t_e`` uniform over the last
    ``analysis.objective_window`` (a fraction, default 10%) of the mission: the final
    sigma averaged over an uncertain end time. It is the default because it does not
    hinge on one instant (a law is not tuned to the phase of the table at the mission
    end) while it still measures what the mission delivers at its end.
``"final"``
    ``sigma_h`` at the mission end (the objective of version 0.1).
``"mission-rms"``
    ``sqrt(mean sigma_h^2)`` over the whole mission.
``"final-cep"``
    The CEP at the mission end, exactly, from the 2 x 2 horizontal covariance (the
    CEP ``insdesign covariance`` prints, :func:`insdesign.core.statistics.
    cep_from_covariance`).
``"peak"``
    ``max sigma_h`` over the end times of ``"mission-rms"`` (about every 3 min on a 3-h
    mission; a peak between them is not seen).

The weighted ones are ``sqrt(sum_j w_j sigma_h^2(t_j))`` over end times ``t_j`` with
weights ``w_j`` (:class:`EndTimes`; trapezoid weights on a grid of about 120 s).

A robust objective (``analysis.objective_phases``)
--------------------------------------------------
A law must not win by phase-locking its turns to those of one flight plan
(:mod:`insdesign.analyses.objective.phases`): with
``P = analysis.objective_phases`` (default 4; 1 is off) the law is evaluated started at
``P`` offsets ``p T / P`` over its period, and the P values are combined by
``analysis.objective_phase_statistic``: ``"mean"`` (default, ``sqrt(mean_p v_p^2)``:
the phase as one more uniform random variable of the mission) or ``"worst"``
(``max_p v_p``). :meth:`NavigationObjective.phase_values` gives the P values. No
turntable inertia or friction margin is averaged over: the objective does not depend
on them (they enter the limits, :mod:`insdesign.optimization`).

Method (exact for the linear model, an adjoint / convolution form of eq. 8)
---------------------------------------------------------------------------
The error state ``x = [dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` of
:func:`insdesign.models.error_model.pinson.nav_matrix` obeys eqs. (5)-(7), ``x' = F(t) x + G(t) r``,
with ``G = [[0, 0], [C_ns, 0], [0, C_ns]]`` and ``C_ns = C_nb(t) C_bs(t)``. ``F(t)``
depends on the path only, not on the law. So the horizontal rows of the transition
matrix to each end time, ``Lambda_j(t) = S Phi(t_j, t)``, are computed once by one
backward sweep of the exact step transition matrices, and the horizontal error at
``t_j`` is

    dp_j = Y_j x0 + sum_{k < j} W_jk C_bs,k u_k,     Y_j = S Phi(t_j, 0),
    W_jk = S Phi(t_j, t_k+1) Gamma_k B C_nb,k,

the initial state's response plus a convolution of the sensor-frame error signal
``u_k`` with the fixed kernel ``W_jk`` (2 x 3 per step, body frame). The law enters
only through ``C_bs`` and the sensed signals. The error sources
(:class:`insdesign.models.imu.spec.TriadSpec`) and their sensor-frame signatures are

* constant bias ``b_i``: ``u_i = 1``; scale factor ``k_i``: ``u_i = omega_i`` (gyro) or
  ``f_i`` (accel), the sensed rate or specific force of sensor axis ``i``, with
  ``omega_s = C_sb omega_ib_b + omega_bs_s`` and ``f_s = C_sb f_b``; scale-factor
  asymmetry: ``u_i = |omega_i|``; misalignment ``m_ij``: ``u_i = omega_j`` or ``f_j``.
  Each is a random constant ``z_c`` of response ``k_cj`` (a 2-vector per end time), so
  it adds ``sigma_c^2 k_cj k_cj^T`` to the 2 x 2 covariance at ``t_j``;
* Gauss-Markov instability (``sigma``, ``tau``): ``sigma^2 sum_kl a_jk a_jl^T
  rho^|k-l|``, ``rho = exp(-dt / tau)``, on block sums of ``L <= tau / 100`` steps
  (error below 1% of the Gauss-Markov term), by a first-order recursion;
* white noise (ARW, VRW) of density ``n``: ``(n^2 / dt) sum_k a_jk a_jk^T``;
* the initial state (:mod:`insdesign.analyses.objective.initial`): ``Y_j P_nn Y_j^T`` plus the
  cross terms ``Y_j P_nz[:, c] k_cj^T + transpose`` with every random constant and every
  Gauss-Markov state (whose response to its initial value is ``k_cj`` weighted by
  ``exp(-t / tau)``).

Evaluation: the kernels factor through the 9 error states at the end times,
``W_jk = P_s[j] Z_k`` with ``Z_k = Phi(t_e, t_k+1) Gamma_k B C_nb,k`` for the step ``k``
in the segment ``s`` that ends at the end time ``t_e``, so one compiled pass over the
grid (:func:`insdesign.kernels.objective.objective_sums`) accumulates 9-vectors per
source and law, mapped to the 2 x M rows only at the segment ends; it keeps the response
vectors of every sensor state (for the cross terms with the alignment) and the 2 x 2 forms
of the noise terms at every end time (for the CEP and the peak).
``tests/objective_reference.py`` evaluates the sensor sums by array products on the
unfactored kernels (the reference of the tests).

The intra-period ripple, the modulation of the slowly varying errors, the Schuler-loop
response and the rate-dependent errors are all in, with no averaging error; the only
approximations are the sampling of the law at the step midpoints (``substeps`` > 1 takes
the mean of each step's signal over Gauss-Legendre nodes), the Gauss-Markov blocks and a
rounded ``|omega|`` (``abs_smoothing``) in the asymmetry term. Validation: against
:func:`insdesign.analyses.covariance.covariance_analysis` (a P-propagation of the
augmented model with the same ``F``, started from the same alignment) for every
statistic, every alignment mode and rotation, single- and dual-axis laws
(``tests/analyses/test_objective.py``). The turntable angle-sensor error (the error of C in
eq. 3) enters only the aircraft attitude ``D = A C``, not the navigation solution.

The angles and rates of a law on the grid are :meth:`insdesign.models.rotation.RotationLaw.
evaluate`'s: the objective, the covariance engine and the simulation see the same table
angles (a heading-isolated law included).

Modules: :mod:`~insdesign.analyses.objective.path` (the reference path, the error model along
it, the end times), :mod:`~insdesign.analyses.objective.initial` (the alignment term),
:mod:`~insdesign.analyses.objective.gyrocompass` (the fast gyrocompass of a law),
:mod:`~insdesign.analyses.objective.phases` (start offsets),
:mod:`~insdesign.analyses.objective.terms` (each source's term),
:mod:`~insdesign.analyses.objective.evaluation` (the objective: the pass and the statistic).
"""

from insdesign.analyses.objective.evaluation import BATCH, NavigationObjective
from insdesign.analyses.objective.path import (
                                                     DEFAULT_WINDOW,
                                                     END_TIME_SPACING,
                                                     MAX_END_TIMES,
                                                     OBJECTIVES,
                                                     EndTimes,
                                                     ReferencePath,
                                                     end_times,
                                                     error_dynamics,
                                                     horizontal_kernel,
                                                     reference_path,
                                                     step_matrices,
)
from insdesign.analyses.objective.phases import (
                                                     PHASE_STATISTICS,
                                                     PhaseShifted,
                                                     phase_offsets,
                                                     shifted,
)
from insdesign.analyses.objective.terms import SOURCE_TERMS, SOURCES, Sums, gm_quadratic

__all__ = ["NavigationObjective", "SOURCES", "SOURCE_TERMS", "OBJECTIVES",
           "PHASE_STATISTICS", "Sums", "BATCH", "EndTimes", "ReferencePath", "end_times",
           "error_dynamics", "horizontal_kernel", "reference_path", "step_matrices",
           "gm_quadratic", "PhaseShifted", "phase_offsets", "shifted", "DEFAULT_WINDOW",
           "END_TIME_SPACING", "MAX_END_TIMES"]
