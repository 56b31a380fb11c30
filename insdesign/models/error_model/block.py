"""The sensor block along a trajectory: the inputs of the error model (5)-(7) at given
times.

The turntable's motion from its law (:func:`table_motion`), the block attitude ``C_ns =
C_nb C_bs`` (eq. 9), the sensed rate and specific force in block axes and the map of the
angle-sensor errors (:func:`block_state`, :func:`block_attitude`), along a trajectory or
at rest (:func:`resolve_trajectory`). The engine (:mod:`insdesign.models.error_model.engine`)
evaluates them at its quadrature nodes; :mod:`insdesign.models.error_model.systems` in its
python-control systems.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError
from insdesign.models.error_model.pinson import check_latitude
from insdesign.models.rotation import angle_jacobian_s, table_rate_s
from insdesign.models.trajectory import stationary_trajectory

__all__ = ["resolve_trajectory", "table_motion", "block_state", "block_attitude"]


def resolve_trajectory(trajectory, lat: float | None, alt: float = 0.0,
                       duration: float = math.inf, heading: float = 0.0):
    """``trajectory`` if given, else :func:`insdesign.models.trajectory.stationary_trajectory` at
    ``lat`` [rad], ``alt`` [m] and ``heading`` [rad], lasting ``duration`` [s].

    A trajectory is any object with the :class:`~insdesign.models.trajectory.Trajectory`
    interface: ``sample(t)`` returning a :class:`~insdesign.models.trajectory.TrajectoryState`,
    and a boolean ``stationary`` (the navigation state does not change: the engine then
    computes ``F_n`` once).

    Parameters
    ----------
    trajectory : Trajectory or None
        Returned as it is when given (``lat``, ``alt``, ``duration`` and ``heading`` are
        then ignored).
    lat : float or None
        Latitude [rad] of the vehicle at rest; needed without a trajectory.
    alt : float
        Altitude [m] at rest; default 0.
    duration : float
        Length of the stationary profile [s]; default ``inf`` (no end).
    heading : float
        Heading at rest, clockwise from north [rad]; default 0 (north).

    Returns
    -------
    Trajectory
        ``trajectory``, or a stationary one.

    Raises
    ------
    ArgumentError
        If neither is given, or ``lat`` is not finite or at a pole
        (:func:`~insdesign.models.error_model.pinson.check_latitude`).
    """
    if trajectory is not None:
        return trajectory
    if lat is None:
        raise ArgumentError("give either a trajectory or the latitude (lat, rad) of a "
                            "stationary IMU")
    check_latitude(np.asarray(lat))
    return stationary_trajectory(lat, alt, duration, heading)


def table_motion(law, t: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """The turntable's motion at times ``t`` [s] from one evaluation of the ``law``.

    Parameters
    ----------
    law : RotationLaw
        The rotation law (:mod:`insdesign.models.rotation`).
    t : ndarray
        Times [s], any shape (an array: its ``shape`` is used).

    Returns
    -------
    omega_bs_s : ndarray (..., 3)
        Table rate in block axes [rad/s] (:func:`insdesign.models.rotation.table_rate_s`).
    J : ndarray (..., 3, 2)
        Angle-error map (:func:`insdesign.models.rotation.angle_jacobian_s`).
    inner : ndarray (...)
        Inner-axis angle [rad].
    """
    ang, rate, _ = law.evaluate(t)
    inner = ang[law.axes.index("z")] if "z" in law.axes else np.zeros(t.shape)
    di = rate[law.axes.index("z")] if "z" in law.axes else np.zeros(t.shape)
    do = rate[law.axes.index("x")] if "x" in law.axes else None
    return table_rate_s(inner, di, do), angle_jacobian_s(inner), inner


def block_state(law, trajectory, t: NDArray, fixed=None):
    """Trajectory and sensor-block quantities at times ``t`` [s] (1-D), as a namespace:
    ``ts`` (the trajectory state), ``C_ns`` (N, 3, 3) = ``C_nb C_bs`` (eq. 9),
    ``omega_is_s`` (N, 3) the sensed rate [rad/s] ``C_bs^T omega_ib_b + omega_bs_s``,
    ``f_s`` (N, 3) the specific force in ``s`` [m/s^2], and ``J`` (N, 3, 2).

    Parameters
    ----------
    law : RotationLaw
        The rotation law (:mod:`insdesign.models.rotation`): ``C_bs(t)`` (eq. 9) and the
        table rate ``omega_bs_s``.
    trajectory : Trajectory
        The vehicle's path (``sample(t)``); not read when ``fixed`` is given.
    t : ndarray, shape (N,)
        Times [s].
    fixed : TrajectoryState, optional
        A one-instant trajectory state (``trajectory.sample`` at one time) to use at
        every ``t``, the stationary case; None samples ``trajectory`` at ``t``. With it,
        ``ts`` holds only ``C_nb``, ``omega_ib_b`` and ``f_n``.

    Returns
    -------
    types.SimpleNamespace
        With ``ts``, ``C_ns``, ``omega_is_s``, ``f_s`` and ``J`` as above.
    """
    if fixed is not None:
        n = t.size
        ts = SimpleNamespace(C_nb=np.broadcast_to(fixed.C_nb[0], (n, 3, 3)),
                             omega_ib_b=np.broadcast_to(fixed.omega_ib_b[0], (n, 3)),
                             f_n=np.broadcast_to(fixed.f_n[0], (n, 3)))
        C_bs = law.C_bs(t)
        C_ns = fixed.C_nb[0] @ C_bs
        w_bs_s, J, _ = table_motion(law, t)
        omega_is_s = np.einsum("...ji,j->...i", C_bs, np.asarray(fixed.omega_ib_b[0])) + w_bs_s
        f_s = np.einsum("...ji,j->...i", C_ns, np.asarray(fixed.f_n[0]))
        return SimpleNamespace(ts=ts, C_ns=C_ns, omega_is_s=omega_is_s, f_s=f_s, J=J)
    ts = trajectory.sample(t)
    C_bs = law.C_bs(t)
    C_ns = np.asarray(ts.C_nb) @ C_bs
    w_bs_s, J, _ = table_motion(law, t)
    omega_is_s = np.einsum("...ji,...j->...i", C_bs, np.asarray(ts.omega_ib_b)) + w_bs_s
    f_s = np.einsum("...ji,...j->...i", C_ns, np.asarray(ts.f_n))
    return SimpleNamespace(ts=ts, C_ns=C_ns, omega_is_s=omega_is_s, f_s=f_s, J=J)


def block_attitude(law, trajectory, t: ArrayLike) -> tuple[NDArray, NDArray]:
    """Block attitude and angle-error map at times ``t`` [s] (1-D).

    Parameters
    ----------
    law : RotationLaw
        The rotation law (:mod:`insdesign.models.rotation`).
    trajectory : Trajectory
        The vehicle's path; a ``stationary`` one is sampled once, at ``t[0]``.
    t : array_like, shape (N,)
        Times [s] (a scalar is taken as one time).

    Returns
    -------
    C_ns : ndarray (N, 3, 3)
        ``C_nb(t) C_bs(t)``, the paper's A (eq. 3).
    J : ndarray (N, 3, 2)
        Map of the turntable angle-sensor errors (inner, outer) to the block-frame
        rotation error ``eps_s`` (:func:`insdesign.models.rotation.angle_jacobian_s`).
    """
    t = np.atleast_1d(np.asarray(t, float))
    fixed = trajectory.sample(t[:1]) if trajectory.stationary else None
    b = block_state(law, trajectory, t, fixed)
    return b.C_ns, b.J
