"""The python-control face of the error model: ``StateSpace`` and ``NonlinearIOSystem``.

:func:`error_model` freezes the Pinson model (5)-(7) at one navigation state;
:func:`augmented_error_model` appends the sensor-error states of an
:class:`~insdesign.models.error_model.layout.ErrorStateLayout`; :func:`error_system` is the
time-varying augmented model as a python-control ``NonlinearIOSystem`` whose update function
evaluates ``F(t)``, ``G(t)`` along the trajectory and rotation law. All keep their signal
names (states, sensor-frame inputs ``bax .. bgz``, outputs) through python-control's
indexing and simulation.

**Pitfall:** simulate :func:`error_system` with ``solve_ivp_kwargs={"max_step": ...}`` well
below the rotation period (e.g. T/50); RK45's adaptive step otherwise steps over the
rotation and returns a silently wrong answer. :func:`insdesign.models.error_model.engine.discretize`
is the exact and fast alternative.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core import earth
from insdesign.models.error_model.block import block_state, resolve_trajectory
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.error_model.pinson import (
    SENSOR_INPUTS,
    UnstableVerticalWarning,
    baro_gains,
    input_matrix,
    nav_matrix,
    nav_state_names,
)

__all__ = ["ErrorModelInfo", "error_model", "augmented_error_model", "error_system"]


@dataclass
class ErrorModelInfo:
    """Facts about a model returned by :func:`error_model` (``sys.info``).

    Parameters
    ----------
    vertical : str
        The model's vertical-channel option
        (:data:`~insdesign.models.error_model.pinson.VERTICAL_CHANNELS`).
    unstable_poles : ndarray of complex
        The eigenvalues of ``F`` with a real part above 1e-9 [1/s]; with
        ``vertical="free"`` the vertical channel's real pole near ``+sqrt(2 g / R)``.
    baro_gains : tuple of float, or None
        ``(K1 [1/s], K2 [1/s^2])`` of the baro loop
        (:func:`~insdesign.models.error_model.pinson.baro_gains`) with
        ``vertical="baro-damped"``, else None.
    note : str
        A warning in words (the unstable vertical channel's pole and time constant with
        ``vertical="free"``); empty otherwise.
    """

    vertical: str
    unstable_poles: NDArray
    baro_gains: tuple | None
    note: str = ""


def error_model(lat: float, alt: float = 0.0, V_n: ArrayLike = (0.0, 0.0, 0.0),
                f_n: ArrayLike | None = None, C_ns: ArrayLike | None = None,
                vertical: str = "baro-damped", name: str = "sins_error") -> ct.StateSpace:
    """The Pinson error model (5)-(7) at one navigation state, as a ``control.StateSpace``.

    Parameters
    ----------
    lat : float
        Geodetic latitude [rad]; a latitude at a pole raises
        :class:`~insdesign.core.errors.ArgumentError`.
    alt : float
        Altitude [m].
    V_n : array_like (3,)
        Ground velocity, ENU [m/s].
    f_n : array_like (3,), optional
        Specific force, ENU [m/s^2]; default ``[0, 0, g(lat, alt)]`` (level, unaccelerated).
    C_ns : array_like (3, 3), optional
        Sensor-block attitude (the paper's A); identity by default.
    vertical : {'baro-damped', 'free', 'none'}
        Vertical-channel option (see :mod:`insdesign.models.error_model.pinson`); default
        ``"baro-damped"``.
    name : str
        The python-control system's name.

    Returns
    -------
    control.StateSpace
        States :func:`nav_state_names` (m, m/s, rad), inputs :data:`SENSOR_INPUTS`
        (sensor frame, m/s^2 and rad/s), outputs equal to the states. ``sys.info``
        (:class:`ErrorModelInfo`) lists the unstable poles; ``vertical='free'`` also warns.
    """
    if f_n is None:
        f_n = -earth.gravity_n(lat, alt)
    F = nav_matrix(float(lat), float(alt), V_n, f_n, vertical)
    G = input_matrix(np.eye(3) if C_ns is None else C_ns, vertical)
    names = nav_state_names(vertical)
    sys = ct.ss(F, G, np.eye(len(names)), np.zeros((len(names), 6)), states=list(names),
                inputs=list(SENSOR_INPUTS), outputs=list(names), name=name)
    poles = np.linalg.eigvals(F)
    unstable = poles[poles.real > 1e-9]
    info = ErrorModelInfo(vertical, unstable,
                          tuple(float(k) for k in baro_gains(lat, alt))
                          if vertical == "baro-damped" else None)
    if vertical == "free":
        info.note = (f"the free inertial vertical channel is unstable: real pole at "
                     f"{unstable.real.max():.4g} 1/s (time constant "
                     f"{1 / unstable.real.max():.0f} s)")
        warnings.warn(info.note, UnstableVerticalWarning, stacklevel=2)
    sys.info = info
    return sys


def augmented_error_model(layout: ErrorStateLayout, lat: float, alt: float = 0.0,
                          V_n: ArrayLike = (0, 0, 0), f_n: ArrayLike | None = None,
                          C_ns: ArrayLike | None = None,
                          omega_is_s: ArrayLike | None = None,
                          J: ArrayLike | None = None,
                          name: str = "sins_error_augmented") -> ct.StateSpace:
    """The augmented model frozen at one instant, as a ``control.StateSpace``.

    Parameters
    ----------
    layout : ErrorStateLayout
        The augmented state (its terms, vertical channel and Gauss-Markov times).
    lat, alt, V_n, f_n, C_ns
        As for :func:`error_model` [rad, m, m/s, m/s^2, -].
    omega_is_s : array_like (3,), optional
        Sensed rate of the block [rad/s]; default the Earth rate seen by the block at rest.
    J : array_like (3, 2), optional
        Angle-error map of the body-attitude output
        (:func:`insdesign.models.rotation.angle_jacobian_s`; default: zero table angle).
    name : str
        The python-control system's name.

    Returns
    -------
    control.StateSpace
        States ``layout.names``; inputs :data:`SENSOR_INPUTS` (additional sensor errors,
        e.g. white noise); outputs the navigation states plus ``psiE, psiN, psiU`` (body
        attitude error including the angle-sensor error, eq. 3).
    """
    if f_n is None:
        f_n = -earth.gravity_n(lat, alt)
    C = np.eye(3) if C_ns is None else np.asarray(C_ns, float)
    if omega_is_s is None:
        omega_is_s = C.T @ earth.rate_n(lat)
    F, L, Cout = _augmented_matrices(layout, float(lat), float(alt), np.asarray(V_n, float),
                                     np.asarray(f_n, float), C, np.asarray(omega_is_s, float),
                                     _default_J() if J is None else np.asarray(J, float))
    outs = list(nav_state_names(layout.vertical)) + ["psiE", "psiN", "psiU"]
    return ct.ss(F, L, Cout, np.zeros((len(outs), 6)), states=list(layout.names),
                 inputs=list(SENSOR_INPUTS), outputs=outs, name=name)


def _default_J() -> NDArray:
    J = np.zeros((3, 2))
    J[2, 0] = 1.0
    J[0, 1] = 1.0
    return J


def _augmented_matrices(layout, lat, alt, V_n, f_n, C_ns, omega_is_s, J):
    nn, n = layout.n_nav, layout.n
    F = np.zeros((n, n))
    F[:nn, :nn] = nav_matrix(lat, alt, V_n, f_n, layout.vertical)
    G = input_matrix(C_ns, layout.vertical)
    f_s = C_ns.T @ f_n
    F[:nn, nn:] = G @ layout.sensor_coupling(f_s, omega_is_s)
    F[nn:, nn:] = np.diag(layout.sensor_dynamics())
    L = np.zeros((n, 6))
    L[:nn] = G
    Cout = np.zeros((nn + 3, n))
    Cout[:nn, :nn] = np.eye(nn)
    k = list(nav_state_names(layout.vertical)).index("phiE")
    Cout[nn:, k:k + 3] = np.eye(3)
    if "angle" in layout.slices:
        sl = layout.slices["angle"]
        Cout[nn:, sl] = -(C_ns @ J)[:, :sl.stop - sl.start]
    return F, L, Cout


# ============================================================== time-varying nlsys

def error_system(law, trajectory=None, *, lat: float | None = None, alt: float = 0.0,
                 layout: ErrorStateLayout | None = None, vertical: str = "baro-damped",
                 name: str = "sins_error_tv") -> ct.NonlinearIOSystem:
    """The time-varying augmented error model as a python-control ``NonlinearIOSystem``.

    ``x' = F(t) x + L(t) u`` with ``F(t) = [[F_n(t), G(t) H(t)], [0, F_z]]`` and
    ``L = [[G(t)], [0]]`` (eqs. 5-7), ``G(t)`` from ``C_ns(t) = C_nb(t) C_bs(t)`` of the
    rotation ``law`` along ``trajectory`` (stationary at ``lat``, ``alt`` if None).

    Inputs are the additional sensor-frame errors :data:`SENSOR_INPUTS`; outputs the
    navigation states. **Pass** ``solve_ivp_kwargs={'max_step': law.period / 50}`` (or
    smaller) to ``control.input_output_response``: without it the adaptive step skips
    the rotation and the answer is silently wrong.

    Parameters
    ----------
    law : RotationLaw
        The rotation law of the block (:mod:`insdesign.models.rotation`), giving
        ``C_bs(t)`` (eq. 9) and the table rate.
    trajectory : Trajectory, optional
        The vehicle's path (:class:`insdesign.models.trajectory.Trajectory`, or any
        object with its ``sample(t)`` and ``stationary``); None for a vehicle at rest at
        ``lat``, ``alt``, heading north.
    lat : float, optional
        Latitude [rad] of the vehicle at rest; needed when ``trajectory`` is None.
    alt : float
        Altitude [m] of the vehicle at rest (without a trajectory); default 0.
    layout : ErrorStateLayout, optional
        The augmented state; default the navigation errors plus constant biases
        (``terms=("bias",)``) with the channel ``vertical``.
    vertical : {'baro-damped', 'free', 'none'}
        Vertical-channel option of the default layout (ignored when ``layout`` is
        given: its own is used); default ``"baro-damped"``.
    name : str
        The python-control system's name.

    Returns
    -------
    control.NonlinearIOSystem
        States ``layout.names``, inputs :data:`SENSOR_INPUTS` (m/s^2, rad/s), outputs
        the navigation states :func:`nav_state_names`.

    Raises
    ------
    ArgumentError
        If neither ``trajectory`` nor ``lat`` is given, or ``lat`` is at a pole.
    """
    if layout is None:
        layout = ErrorStateLayout(terms=("bias",), vertical=vertical)
    traj = resolve_trajectory(trajectory, lat, alt)
    nn = layout.n_nav
    Fz = layout.sensor_dynamics()

    s0 = Fn0 = None
    if traj.stationary:   # only the rotation varies: F_n once, the trajectory sampled once
        s0 = traj.sample(np.array([0.0]))
        Fn0 = nav_matrix(s0.lat[0], s0.alt[0], s0.V_n[0], s0.f_n[0], layout.vertical)

    def _mats(t):
        b = block_state(law, traj, np.array([float(t)]), s0)
        if Fn0 is None:
            ts = b.ts
            F = nav_matrix(ts.lat[0], ts.alt[0], ts.V_n[0], ts.f_n[0], layout.vertical)
        else:
            F = Fn0
        C_ns, omega_is_s, f_s = b.C_ns[0], b.omega_is_s[0], b.f_s[0]
        G = input_matrix(C_ns, layout.vertical)
        rows, vals = layout.sensor_coupling_sparse(f_s, omega_is_s)
        return F, G, G[:, rows] * vals

    def updfcn(t, x, u, params):
        F, G, B = _mats(t)
        dx = np.empty_like(x)
        dx[:nn] = F @ x[:nn] + B @ x[nn:] + G @ u
        dx[nn:] = Fz * x[nn:]
        return dx

    def outfcn(t, x, u, params):
        return x[:nn]

    return ct.nlsys(updfcn, outfcn, states=list(layout.names), inputs=list(SENSOR_INPUTS),
                    outputs=list(nav_state_names(layout.vertical)), name=name)
