"""Responses of the linear error model: to constant sensor-frame errors, to given error
signals, and the fitted growth of an error history.

Both responses run on the engine (:func:`~insdesign.models.error_model.engine.discretize`) and
return named signals: :class:`ConstantErrorResponse` (with ``to_response()``) and
python-control's ``TimeResponseData``.

Examples
--------
>>> import math, numpy as np
>>> from insdesign.models.error_model import error_model, constant_error_response
>>> from insdesign.models.rotation import Sinusoidal
>>> sys = error_model(math.radians(55))                 # 9 states, named signals
>>> sub = sys["dN", "bgx"]                              # python-control indexing
>>> t = np.arange(0.0, 3 * 3600.0 + 1.0)
>>> r = constant_error_response(t, Sinusoidal(math.radians(137.79), 120.0),
...                             lat=math.radians(55), gyro_bias_s=(4.8e-8, 0.0, 0.0))
>>> r.position_error_n.shape
(10801, 3)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError
from insdesign.models.error_model.engine import discretize
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.error_model.pinson import SENSOR_INPUTS
from insdesign.models.error_model.propagation import propagate, propagate_states

if TYPE_CHECKING:  # pragma: no cover - python-control is imported where it is used
    import control as ct

__all__ = ["ConstantErrorResponse", "constant_error_response", "error_response",
           "fitted_slope"]


@dataclass
class ConstantErrorResponse:
    """Navigation errors caused by constant sensor-frame errors.

    Attributes
    ----------
    t : ndarray (N,)
        Times [s].
    position_error_n : ndarray (N, 3)
        ``dE, dN, dU`` [m] (computed minus true; ``dU`` is zero with ``vertical='none'``).
    velocity_error_n : ndarray (N, 3)
        ``dVE, dVN, dVU`` [m/s].
    attitude_error_n : ndarray (N, 3)
        ``phiE, phiN, phiU`` [rad] (Groves sign, see the module docstring).
    states : ndarray (N, nn)
        The navigation states in the order of ``state_names``.
    state_names : tuple of str
        Names of the columns of ``states``
        (:func:`~insdesign.models.error_model.pinson.nav_state_names`).
    """

    t: NDArray
    position_error_n: NDArray
    velocity_error_n: NDArray
    attitude_error_n: NDArray
    states: NDArray
    state_names: tuple

    def to_response(self, inputs: NDArray | None = None) -> ct.TimeResponseData:
        """The same as a python-control ``TimeResponseData`` with named signals.

        Parameters
        ----------
        inputs : ndarray (6, N), optional
            The sensor-frame errors to attach as the response's inputs, named
            :data:`~insdesign.models.error_model.pinson.SENSOR_INPUTS` ([m/s^2], then
            [rad/s]); default none.

        Returns
        -------
        control.TimeResponseData
            Outputs and states :attr:`states`, named :attr:`state_names`.
        """
        import control as ct  # on first use: covariance and fitted_slope do not need it
        return ct.TimeResponseData(
            self.t, self.states.T, self.states.T, inputs,
            output_labels=list(self.state_names), state_labels=list(self.state_names),
            input_labels=list(SENSOR_INPUTS) if inputs is not None else None,
            issiso=False, sysname="sins_error")


def _full3(states, names, which):
    out = np.zeros(states.shape[:-1] + (3,))
    for i, s in enumerate(which):
        if s in names:
            out[..., i] = states[..., names.index(s)]
    return out


def constant_error_response(t: ArrayLike, law, *, lat: float | None = None,
                            alt: float = 0.0, gyro_bias_s: ArrayLike = (0, 0, 0),
                            accel_bias_s: ArrayLike = (0, 0, 0), trajectory=None,
                            vertical: str = "baro-damped") -> ConstantErrorResponse:
    """Response of the linear model (5)-(7) to constant sensor-frame errors under a law.

    Parameters
    ----------
    t : array_like (N,)
        Uniform time grid [s] starting at the initial time (errors are zero there).
    law : RotationLaw
        Rotation law of the block (``C_bs(t)``).
    lat, alt : float
        Latitude [rad] and altitude [m] of a stationary IMU (when ``trajectory`` is None).
    gyro_bias_s : array_like (3,)
        Constant gyro errors, sensor frame [rad/s].
    accel_bias_s : array_like (3,)
        Constant accelerometer errors, sensor frame [m/s^2].
    trajectory : Trajectory, optional
        ``insdesign.models.trajectory`` object; ``C_ns = C_nb(t) C_bs(t)``.
    vertical : {'baro-damped', 'free', 'none'}
        Vertical-channel option (:mod:`insdesign.models.error_model.pinson`); default
        ``"baro-damped"``.

    Returns
    -------
    ConstantErrorResponse
        Errors are computed minus true; position in ENU metres (see the module docstring).
    """
    layout = ErrorStateLayout(terms=(), vertical=vertical)
    disc = discretize(t, law, trajectory, lat=lat, alt=alt, layout=layout)
    u = np.concatenate([np.asarray(accel_bias_s, float), np.asarray(gyro_bias_s, float)])
    X = propagate_states(disc, np.zeros(layout.n_nav), u=u)
    names = layout.names
    return ConstantErrorResponse(
        disc.t, _full3(X, names, ("dE", "dN", "dU")), _full3(X, names, ("dVE", "dVN", "dVU")),
        _full3(X, names, ("phiE", "phiN", "phiU")), X, names)


def error_response(t: ArrayLike, law, sensor_errors: ArrayLike, *, lat: float | None = None,
                   alt: float = 0.0, trajectory=None, vertical: str = "baro-damped",
                   initial_state: ArrayLike | None = None) -> ct.TimeResponseData:
    """Response to given sensor-frame errors ``u(t)``, as ``control.TimeResponseData``.

    Parameters
    ----------
    t : array_like (N+1,)
        Uniform grid [s].
    law : RotationLaw
        Rotation law of the block (``C_bs(t)``, eq. 9).
    sensor_errors : array_like (6,) or (N+1, 6)
        ``bax, bay, baz`` [m/s^2], ``bgx, bgy, bgz`` [rad/s], sensor frame; time series are
        held constant over each step (zero-order hold, the value at the step start).
    lat, alt : float
        Latitude [rad] and altitude [m] of a stationary IMU (when ``trajectory`` is None;
        ``alt`` default 0).
    trajectory : Trajectory, optional
        ``insdesign.models.trajectory`` object; ``C_ns = C_nb(t) C_bs(t)``.
    vertical : {'baro-damped', 'free', 'none'}
        Vertical-channel option (:mod:`insdesign.models.error_model.pinson`); default
        ``"baro-damped"``.
    initial_state : array_like (nn,), optional
        Initial navigation errors (default zero).

    Returns
    -------
    control.TimeResponseData
        Outputs and states named :func:`nav_state_names`; inputs named
        :data:`SENSOR_INPUTS`.

    Raises
    ------
    ArgumentError
        If ``sensor_errors`` has another shape, or as :func:`discretize` does.
    """
    layout = ErrorStateLayout(terms=(), vertical=vertical)
    disc = discretize(t, law, trajectory, lat=lat, alt=alt, layout=layout)
    N = disc.t.size - 1
    u = np.asarray(sensor_errors, float)
    if u.shape == (6,):
        U = np.broadcast_to(u, (N + 1, 6))
    elif u.shape == (N + 1, 6):
        U = u
    else:
        raise ArgumentError(f"sensor_errors must have shape (6,) or ({N + 1}, 6), got "
                            f"{u.shape}")
    x0 = np.zeros(layout.n_nav) if initial_state is None else np.asarray(initial_state, float)
    drive = np.einsum("kab,kb->ka", disc.Gam[disc.index], U[:-1])
    X = propagate(disc.A, drive, x0, np.arange(N))
    import control as ct
    return ct.TimeResponseData(disc.t, X.T, X.T, U.T, output_labels=list(layout.names),
                               state_labels=list(layout.names),
                               input_labels=list(SENSOR_INPUTS), sysname="sins_error")


def fitted_slope(t: NDArray, y: NDArray, axis: int = -1) -> NDArray:
    """Least-squares slope of a straight line ``a + b t`` fitted to ``y(t)`` [units/s].

    Parameters
    ----------
    t : ndarray (N,)
        Times [s].
    y : ndarray
        Values at ``t`` along ``axis`` (any other axes are fitted independently), in
        any unit.
    axis : int
        The axis of ``y`` that runs over ``t``; default the last.

    Returns
    -------
    ndarray
        The slope ``b`` [unit of ``y`` / s], of the shape of ``y`` without ``axis``.
    """
    t = np.asarray(t, float)
    tc = t - t.mean()
    y = np.moveaxis(np.asarray(y, float), axis, -1)
    return (y @ tc) / (tc @ tc)
