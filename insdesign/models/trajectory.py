"""Mission profiles: the true position, velocity, attitude, rate and specific force.

A profile is built from the design's ``[mission]``: an aircraft's straight and level
flight, coordinated turns, climbs (descents) and speed changes, one after the other, each
of them blended in and out smoothly, so that the angular rate and the specific force are
continuous; a stationary vehicle; or a ship (:class:`ShipTrajectory`): speed and course
legs, plus the roll, pitch, yaw and heave of a sea state (:class:`insdesign.models.sea.SeaMotion`,
the named sea states of :data:`insdesign.models.sea.SEA_STATES` with their sources).

Kinematics (all analytic except the position)
---------------------------------------------
Every manoeuvre of duration ``T`` distributes its change (heading ``dpsi``, altitude
``dh``, or speed ``dv``) with the same shape ``s(tau)``: a plateau with raised-cosine
ramps of length ``r = min(T/4, RAMP_MAX)``, ``integral_0^T s = 1``. So

* heading ``psi = psi0 + dpsi S(tau)``, turn rate ``psi' = dpsi s(tau)``;
* vertical speed ``v_U = dh s(tau)`` during a climb, horizontal speed
  ``v_H = sqrt(v^2 - v_U^2)`` (``v`` is the speed along the path);
* speed ``v = v0 + dv S(tau)``;
* ``V_n = [v_H sin psi, v_H cos psi, v_U]`` (ENU);
* pitch = flight-path angle ``atan2(v_U, v_H)`` (no angle of attack), roll = the bank
  of a coordinated turn ``atan(v_H psi' / g0)`` (no sideslip);
* ``C_nb = R_z(-psi) R_x(pitch) R_y(roll)`` (package convention),
  ``omega_nb_b`` from the Euler rates,
  ``omega_ib_b = omega_nb_b + C_bn (omega_ie_n + omega_en_n)``,
  ``f_n = dV_n/dt + (2 omega_ie_n + omega_en_n) x V_n - g_n`` (eq. 1 solved for ``A a``),
  ``f_b = C_bn f_n``.

The position (latitude, longitude, altitude) is the only integrated quantity:
``lat' = v_N / (M + h)``, ``lon' = v_E / ((N + h) cos lat)``, ``h' = v_U``, solved once
by classical RK4 (compiled: :mod:`insdesign.kernels.trajectory`) on a 0.25 s grid (at most
:data:`MAX_POSITION_NODES` nodes: a coarser grid beyond 73 h) and interpolated by cubic
Hermite polynomials with the exact derivatives at the nodes (interpolation error below
1e-5 m, and below 2e-5 m/s in its derivative during the steepest turn). The IMU-rate samples
(``sample(t, full=False)``) are computed by a compiled kernel
(:func:`insdesign.kernels.trajectory.kinematics`); the full state by numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.frames import C_ne_from_position, dcm_from_euler
from insdesign.kernels.trajectory import hermite, kinematics, rk4_position
from insdesign.models.sea import SeaMotion, sea_motion

#: Longest raised-cosine ramp at either end of a manoeuvre [s].
RAMP_MAX = 10.0
#: Grid step of the position integration [s].
POSITION_STEP = 0.25
#: Most nodes of the position grid (about 73 h at :data:`POSITION_STEP`; longer missions
#: get a coarser grid, so that a 30-day route keeps 50 MB, not 600 MB).
MAX_POSITION_NODES = 1 << 20
#: Grid nodes integrated at once (bounds the work arrays of the integration).
POSITION_CHUNK = 1 << 16
#: Lowest speed a turn or a climb may be flown at [m/s].
MIN_SPEED = 1.0


@dataclass(frozen=True)
class Segment:
    """One manoeuvre of the flight, in SI units.

    Attributes
    ----------
    kind : {'straight', 'turn', 'climb', 'speed'}
    start, duration : float
        Start time and duration [s].
    change : float
        Heading change [rad, positive to the right], altitude change [m] or speed
        change [m/s]; 0 for ``straight``.
    """

    kind: str
    start: float
    duration: float
    change: float = 0.0

    @property
    def end(self) -> float:
        return self.start + self.duration


@dataclass
class TrajectoryState:
    """The true state at an array of times (N = ``len(t)``), SI units, ``n`` = ENU.

    Attributes
    ----------
    t : (N,) [s]; lat, lon : (N,) [rad]; alt : (N,) [m]
    V_n : (N, 3) ground velocity [m/s]
    heading, pitch, roll : (N,) Euler angles of ``C_nb`` [rad]
    C_nb : (N, 3, 3) body-to-navigation DCM (the paper's D)
    omega_nb_b, omega_ib_b : (N, 3) body rates [rad/s]
    omega_in_n : (N, 3) rate of ``n`` relative to inertial space [rad/s]
    f_b, f_n : (N, 3) specific force [m/s^2]
    """

    t: NDArray
    lat: NDArray
    lon: NDArray
    alt: NDArray
    V_n: NDArray
    heading: NDArray
    pitch: NDArray
    roll: NDArray
    C_nb: NDArray
    omega_nb_b: NDArray
    omega_ib_b: NDArray
    omega_in_n: NDArray
    f_b: NDArray
    f_n: NDArray

    @property
    def C_ne(self) -> NDArray:
        """Earth-to-navigation DCM (the paper's B), shape (N, 3, 3)."""
        return C_ne_from_position(self.lat, self.lon)


#: Largest |latitude| a route may reach [rad] (the design's start limit, 89 deg).
MAX_LATITUDE = math.radians(89.0)


class Trajectory:
    """A flight profile: segments plus the integrated position.

    Build it with :func:`build_trajectory` or :func:`stationary_trajectory`; sample it
    with :meth:`sample`.

    Parameters
    ----------
    lat, lon, alt : float
        Start position [rad, rad, m].
    speed : float
        Initial speed along the path [m/s] (0 for a stationary profile).
    heading : float
        Initial heading, clockwise from north [rad].
    duration : float
        Length of the profile [s]; ``math.inf`` is accepted for a stationary profile (no
        speed, no segments), which can then be sampled at any time ``t >= 0``.
    segments : list of Segment
        Manoeuvres in time order; gaps are straight and level flight.
    """

    #: The profile's name (``mission.profile``): "flight", "stationary" or "ship".
    profile = "flight"

    def __init__(self, lat: float, lon: float, alt: float, speed: float, heading: float,
                 duration: float, segments: list[Segment] = ()):
        self.lat0, self.lon0, self.alt0 = float(lat), float(lon), float(alt)
        self.speed0, self.heading0 = float(speed), float(heading)
        self.duration = float(duration)
        # straight segments are the default between manoeuvres: only the others are kept,
        # with their position in the given list (the design key of an error message)
        kept = [(i, s) for i, s in enumerate(segments) if s.kind != "straight"]
        self.segments = [s for _, s in kept]
        self._given_index = [i for i, _ in kept]
        self.stationary = self.speed0 == 0.0 and not self.segments
        if self.stationary:
            self.profile = "stationary"
        self._check()
        # cumulative heading, speed at each manoeuvre start
        self._t0 = np.array([s.start for s in self.segments] + [math.inf])
        psi, v = self.heading0, self.speed0
        self._psi0, self._v0 = [], []
        for s in self.segments:
            self._psi0.append(psi)
            self._v0.append(v)
            if s.kind == "turn":
                psi += s.change
            elif s.kind == "speed":
                v += s.change
        self._psi0.append(psi)
        self._v0.append(v)
        self._psi0 = np.array(self._psi0)
        self._v0 = np.array(self._v0)
        self._integrate_position()

    # ------------------------------------------------------------ validation
    def _check(self) -> None:
        v = self.speed0
        for i, s in zip(self._given_index, self.segments):
            key = f"mission.segments[{i}]"
            r = min(s.duration / 4.0, RAMP_MAX)
            if s.kind == "speed":
                v_new = v + s.change
                if v_new < MIN_SPEED:
                    raise DesignError(
                        f"speed change of {s.change:g} m/s takes the speed from {v:g} m/s "
                        f"to {v_new:g} m/s; the speed must stay at or above {MIN_SPEED:g} m/s",
                        key)
                v = v_new
            elif v < MIN_SPEED:
                raise DesignError(f"a {s.kind} needs a speed of at least {MIN_SPEED:g} m/s, "
                                  f"the speed is {v:g} m/s", key)
            if s.kind == "climb":
                vu = abs(s.change) / (s.duration - r)
                if vu >= 0.5 * v:
                    raise DesignError(
                        f"climb of {s.change:g} m in {s.duration:g} s needs a vertical speed "
                        f"of {vu:.3g} m/s, more than half the speed {v:g} m/s (a flight-path "
                        f"angle above 30 deg); lengthen the climb", key)
            if s.kind == "turn":
                rate = abs(s.change) / (s.duration - r)
                bank = math.degrees(math.atan(v * rate / earth.G0))
                if bank > 75.0:
                    # the shortest turn that passes: T - min(T/4, RAMP_MAX) = the plateau
                    # time at the 75-deg rate
                    x = abs(s.change) * v / (earth.G0 * math.tan(math.radians(75.0)))
                    t_min = x / 0.75 if x / 0.75 <= 4 * RAMP_MAX else x + RAMP_MAX
                    raise DesignError(
                        f"turn of {math.degrees(s.change):g} deg in {s.duration:g} s at "
                        f"{v:g} m/s needs a bank of {bank:.3g} deg (limit 75 deg); lengthen "
                        f"the turn to at least {math.ceil(t_min * 10) / 10:g} s", key)
            if s.end > self.duration * (1 + 1e-12):
                raise DesignError(f"segment ends at {s.end:g} s, after the mission's end "
                                  f"({self.duration:g} s)", key)

    # ------------------------------------------------------------ kinematics
    def _state(self, t: NDArray, rates: bool = True):
        """:func:`insdesign.kernels.trajectory.kinematics` of this profile at ``t`` (1-D):
        ``V_n`` and the rows of ``out`` (heading, pitch, roll, and with ``rates`` the speeds
        and rates)."""
        kinds = np.array([{"turn": 1, "climb": 2, "speed": 3}[s.kind]
                          for s in self.segments], dtype=np.int64)
        V, psi, theta, phi, out = kinematics(
            np.ascontiguousarray(t, dtype=float), self._t0[:-1].copy(),
            np.array([s.duration for s in self.segments], float), kinds,
            np.array([s.change for s in self.segments], float), self._psi0, self._v0,
            earth.G0, RAMP_MAX, rates)
        return (V, psi, theta, phi, *out) if rates else (V, psi, theta, phi)

    # ------------------------------------------------------------ position
    def _rhs(self, lat, alt, V_n):
        rm, rn = earth.principal_radii(lat, alt)
        return np.stack([V_n[..., 1] / rm, V_n[..., 0] / (rn * np.cos(lat)), V_n[..., 2]],
                        axis=-1)

    def _position_grid(self) -> int:
        """Steps of the position grid: :data:`POSITION_STEP` apart, but at most
        :data:`MAX_POSITION_NODES` nodes (a coarser grid for missions longer than
        about 73 h)."""
        return min(max(int(math.ceil(self.duration / POSITION_STEP)), 1),
                   MAX_POSITION_NODES - 1)

    def _integrate_position(self) -> None:
        if self.stationary:          # the position is constant: nothing to integrate
            self._grid = self._pos = self._dpos = None
            return
        n = self._position_grid()
        self._grid = np.linspace(0.0, self.duration, n + 1)
        # V_n at the grid nodes and half steps (the values of np.linspace(0, duration,
        # 2 n + 1)), then RK4 (compiled) along the grid, in chunks of nodes so that the
        # work arrays stay small
        half = self.duration / (2 * n)
        h = float(self._grid[1] - self._grid[0])
        pos = np.empty((n + 1, 3))
        pos[0] = (self.lat0, self.lon0, self.alt0)
        for i0 in range(0, n, POSITION_CHUNK):
            i1 = min(n, i0 + POSITION_CHUNK)
            tt = np.arange(2 * i0, 2 * i1 + 1, dtype=float) * half + 0.0
            if i1 == n:
                tt[-1] = self.duration
            V_half = self._state(tt, rates=False)[0]
            pos[i0:i1 + 1] = rk4_position(pos[i0].copy(), V_half, h)
        beyond = ~(np.abs(pos[:, 0]) <= MAX_LATITUDE)      # NaN counts as beyond
        if beyond.any():
            k = int(np.argmax(beyond))
            raise DesignError(
                f"the route passes latitude {math.degrees(MAX_LATITUDE):g} deg "
                f"{'north' if pos[k, 0] > 0 else 'south'} at t = {self._grid[k] / 3600:.2f} h; "
                f"the north-pointing ENU navigation frame cannot be used within "
                f"{90 - math.degrees(MAX_LATITUDE):g} deg of a pole. Start further from the "
                f"pole, shorten the mission or change the headings", "mission.segments")
        self._pos = pos
        # the position rates at the nodes, in chunks of nodes (per node: the same values
        # as over the whole grid at once, with bounded work arrays)
        self._dpos = np.empty_like(pos)
        for i0 in range(0, n + 1, POSITION_CHUNK):
            s = slice(i0, min(n + 1, i0 + POSITION_CHUNK))
            V_n = self._state(self._grid[s], rates=False)[0]
            self._dpos[s] = self._rhs(pos[s, 0], pos[s, 2], V_n)

    def _position(self, t: NDArray):
        if self.stationary:
            return (np.full(t.shape, self.lat0), np.full(t.shape, self.lon0),
                    np.full(t.shape, self.alt0))
        p = hermite(self._grid, self._pos, self._dpos, np.ascontiguousarray(t))
        return p[:, 0], p[:, 1], p[:, 2]

    # ------------------------------------------------------------ public
    def _checked_times(self, t: ArrayLike) -> NDArray:
        t = np.atleast_1d(np.asarray(t, float))
        if t.ndim != 1:
            raise ArgumentError(f"t must be a 1-D array of times in s, got shape {t.shape}")
        if t.size and (t.min() < -1e-9 or t.max() > self.duration * (1 + 1e-12) + 1e-9):
            raise ArgumentError(f"times must lie in [0, {self.duration:g}] s (the trajectory's "
                                f"duration), got [{t.min():g}, {t.max():g}] s")
        return t

    def sample(self, t: ArrayLike, full: bool = True) -> TrajectoryState:
        """The true state at times ``t`` [s] (1-D array within [0, duration]).

        With ``full=False`` only ``t, lat, lon, alt, V_n, heading, pitch, roll`` are
        computed (what the IMU synthesis needs); the other fields are None.

        Raises
        ------
        ArgumentError
            If a time lies outside ``[0, duration]``.
        """
        t = self._checked_times(t)
        lat, lon, alt = self._position(t)
        if not full:
            V_n, psi, theta, phi = self._state(t, rates=False)
            return TrajectoryState(t=t, lat=lat, lon=lon, alt=alt, V_n=V_n,
                                   heading=psi, pitch=theta, roll=phi, C_nb=None,
                                   omega_nb_b=None, omega_ib_b=None, omega_in_n=None,
                                   f_b=None, f_n=None)
        V_n, psi, theta, phi, v, vh, dv, dpsi, ddpsi, dvu = self._state(t)
        vu = V_n[:, 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            dvh = np.where(vh > 0, (v * dv - vu * dvu) / np.where(vh > 0, vh, 1.0), 0.0)
        sp, cp = np.sin(psi), np.cos(psi)
        dV_n = np.stack([dvh * sp + vh * cp * dpsi, dvh * cp - vh * sp * dpsi, dvu], axis=-1)
        g0 = earth.G0
        # attitude rates: pitch = flight-path angle, roll = coordinated bank
        with np.errstate(invalid="ignore", divide="ignore"):
            dtheta = np.where(v > 0, (dvu * vh - vu * dvh) / np.where(v > 0, v * v, 1.0), 0.0)
        a = vh * dpsi / g0
        dphi = (dvh * dpsi + vh * ddpsi) / g0 / (1.0 + a * a)
        return _full_state(t, lat, lon, alt, V_n, dV_n, psi, theta, phi, dpsi, dtheta, dphi)

    def __repr__(self) -> str:
        kinds = ", ".join(f"{s.kind}@{s.start:g}s" for s in self.segments) or "no manoeuvres"
        return f"<Trajectory {self.duration:g} s, {kinds}>"


def _full_state(t, lat, lon, alt, V_n, dV_n, psi, theta, phi, dpsi, dtheta, dphi
                ) -> TrajectoryState:
    """The full :class:`TrajectoryState` from the position, the velocity and its rate, and
    the Euler angles (heading ``psi``, pitch ``theta``, roll ``phi``) and their rates: the
    one implementation of the rigid-body kinematics of the module docstring, for every
    profile."""
    C_nb = dcm_from_euler(psi, theta, phi)
    ct, st, cf, sf = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    omega_nb_b = np.stack([cf * dtheta + sf * ct * dpsi,
                           dphi - st * dpsi,
                           sf * dtheta - cf * ct * dpsi], axis=-1)
    w_ie = earth.rate_n(lat)
    w_en = earth.transport_rate_n(lat, alt, V_n)
    w_in = w_ie + w_en
    omega_ib_b = omega_nb_b + np.einsum("nji,nj->ni", C_nb, w_in)
    f_n = dV_n + np.cross(2 * w_ie + w_en, V_n) - earth.gravity_n(lat, alt)
    f_b = np.einsum("nji,nj->ni", C_nb, f_n)
    return TrajectoryState(t=t, lat=lat, lon=lon, alt=alt, V_n=V_n,
                           heading=np.mod(psi, 2 * np.pi), pitch=theta, roll=phi,
                           C_nb=C_nb, omega_nb_b=omega_nb_b, omega_ib_b=omega_ib_b,
                           omega_in_n=w_in, f_b=f_b, f_n=f_n)


def stationary_trajectory(lat: float, alt: float = 0.0, duration: float = 3 * 3600.0,
                          heading: float = 0.0, lon: float = 0.0) -> Trajectory:
    """A vehicle at rest, level, at latitude ``lat`` [rad] and altitude ``alt`` [m].

    Parameters
    ----------
    lat : float
        Latitude [rad].
    alt : float
        Altitude [m].
    duration : float
        Length [s] (``math.inf``: no end).
    heading : float
        Heading of the body y axis, clockwise from north [rad].
    lon : float
        Longitude [rad].
    """
    return Trajectory(lat, lon, alt, 0.0, heading, duration, [])


# ================================================================ the ship profile

#: Grid step of a ship's position integration [s] (its horizontal motion is slow; the
#: heave is analytic).
SHIP_POSITION_STEP = 1.0


class ShipTrajectory(Trajectory):
    """A ship: speed and course legs, plus sea-state motion of the hull.

    The mean track is the flight profile's kinematics without climbs (straight legs,
    course changes blended in and out, speed changes), level; its position is integrated
    as a flight's (on a :data:`SHIP_POSITION_STEP` grid). On it the hull rolls, pitches,
    yaws about the course and heaves (:class:`SeaMotion`), all analytic: heading = course
    + yaw, pitch and roll the sea motion, altitude = start altitude + heave, ``v_U`` the
    heave rate, and the rates, the angular rate ``omega_ib_b`` and the specific force from
    the same formulas as every profile (:func:`_full_state`). The horizontal position is
    integrated at the start altitude (the heave changes the radii by heave / R, a
    zero-mean effect below 1e-5 m).

    Parameters
    ----------
    lat, lon, alt, speed, heading, duration, segments
        As for :class:`Trajectory` (``segments`` of kind straight, turn or speed).
    motion : SeaMotion
    """

    def __init__(self, lat: float, lon: float, alt: float, speed: float, heading: float,
                 duration: float, segments: list[Segment] = (),
                 motion: SeaMotion = SeaMotion()):
        for i, seg in enumerate(segments):
            if seg.kind == "climb":
                raise DesignError("a ship does not climb: use straight, turn (course "
                                  "change) or speed segments", f"mission.segments[{i}]")
        self.motion = motion
        super().__init__(lat, lon, alt, speed, heading, duration, segments)
        self._at_rest = self.stationary        # no horizontal motion
        self.stationary = self.stationary and not motion.moves
        self.profile = "stationary" if self.stationary else "ship"

    def _position_grid(self) -> int:
        return min(max(int(math.ceil(self.duration / SHIP_POSITION_STEP)), 1),
                   MAX_POSITION_NODES - 1)

    def _position(self, t: NDArray):
        if self._at_rest:
            lat, lon = np.full(t.shape, self.lat0), np.full(t.shape, self.lon0)
        else:
            p = hermite(self._grid, self._pos, self._dpos, np.ascontiguousarray(t))
            lat, lon = p[:, 0], p[:, 1]
        heave = self.motion.evaluate(t)[3][0]
        return lat, lon, self.alt0 + heave

    def sample(self, t: ArrayLike, full: bool = True) -> TrajectoryState:
        """The true state at times ``t`` [s] (see :meth:`Trajectory.sample`)."""
        t = self._checked_times(t)
        lat, lon, alt = self._position(t)
        (roll, droll, _), (pitch, dpitch, _), (yaw, dyaw, _), (_, dheave, ddheave) = \
            self.motion.evaluate(t)
        if not full:
            V_n, course = self._state(t, rates=False)[:2]
            V_n[:, 2] = dheave
            return TrajectoryState(t=t, lat=lat, lon=lon, alt=alt, V_n=V_n,
                                   heading=course + yaw, pitch=pitch, roll=roll, C_nb=None,
                                   omega_nb_b=None, omega_ib_b=None, omega_in_n=None,
                                   f_b=None, f_n=None)
        V_n, course, _, _, v, vh, dv, dpsi, _, _ = self._state(t)
        V_n[:, 2] = dheave
        sp, cp = np.sin(course), np.cos(course)
        dV_n = np.stack([dv * sp + vh * cp * dpsi, dv * cp - vh * sp * dpsi, ddheave],
                        axis=-1)
        return _full_state(t, lat, lon, alt, V_n, dV_n, course + yaw, pitch, roll,
                           dpsi + dyaw, dpitch, droll)

    def __repr__(self) -> str:
        kinds = ", ".join(f"{s.kind}@{s.start:g}s" for s in self.segments) or "no legs"
        return f"<ShipTrajectory {self.duration:g} s, {kinds}; {self.motion.describe()}>"


def _segments(m) -> list[Segment]:
    """The :class:`Segment` list of a design's ``mission.segments``, in order."""
    segs = []
    t = 0.0
    for s in m.segments or []:
        kind = s["kind"]
        change = {"turn": "heading_change", "climb": "altitude_change",
                  "speed": "speed_change"}.get(kind)
        value = float(s.get(change) or 0.0) if change else 0.0
        segs.append(Segment(kind, t, float(s["duration"]), value))
        t += float(s["duration"])
    return segs


def build_trajectory(design) -> Trajectory:
    """The flight profile of a design's ``[mission]`` section.

    ``mission.profile = "stationary"`` gives :func:`stationary_trajectory` at the start
    position and heading; ``"flight"`` flies ``mission.segments`` in order from the
    start, at ``mission.speed`` and ``mission.heading``, straight and level in between and
    after the last segment until ``mission.duration``; ``"ship"`` sails them (no climbs)
    as a :class:`ShipTrajectory`, with the sea-state motion of ``mission.sea``
    (:func:`sea_motion`).

    Raises
    ------
    DesignError
        If a manoeuvre cannot be flown (speed below 1 m/s, a bank above 75 deg, a
        flight-path angle above 30 deg, or segments beyond the mission's end).
    """
    m = design.mission
    if m.profile == "stationary":
        return stationary_trajectory(m.latitude, m.altitude, m.duration, m.heading,
                                     m.longitude)
    segs = _segments(m)
    if m.profile == "ship":
        return ShipTrajectory(m.latitude, m.longitude, m.altitude, m.speed, m.heading,
                              m.duration, segs, sea_motion(design))
    if m.speed == 0 and not [s for s in segs if s.kind != "straight"]:
        return stationary_trajectory(m.latitude, m.altitude, m.duration, m.heading,
                                     m.longitude)
    return Trajectory(m.latitude, m.longitude, m.altitude, m.speed, m.heading, m.duration,
                      segs)
