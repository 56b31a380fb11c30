"""Sea states and the sea-state motion of a ship's hull (the ship profile's sea).

:data:`SEA_STATES` names the WMO sea states with their wave heights and periods, and
their sources; :class:`SeaMotion` is the roll, pitch, yaw and heave of a hull, given
directly or from a named sea state (:meth:`SeaMotion.from_sea_state`);
:func:`sea_motion` reads a design's ``mission.sea`` keys. The ship's trajectory, on which
this motion rides, is :class:`insdesign.models.trajectory.ShipTrajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from insdesign.core import earth
from insdesign.core.errors import DesignError

__all__ = ["SEA_STATES", "SEA_DIRECTION", "SeaMotion", "sea_motion"]

#: Named sea states: WMO sea-state code -> (description, significant wave height Hs [m],
#: modal wave period Tp [s]).
#:
#: * Hs: WMO code table 3700 (WMO-No. 306, *Manual on Codes*, vol. I.1, part A, "state
#:   of the sea"; the Douglas wind-sea scale), the middle of each band (code 9, "over
#:   14 m": its lower bound).
#: * Tp: the most probable modal period of each sea state in the open-ocean North
#:   Atlantic, S. L. Bales, W. T. Lee and J. M. Voelker, *Standardized wave and wind
#:   environments for NATO operational areas*, DTNSRDC/SPD-0919-01 (1981), the table
#:   adopted by NATO STANAG 4194 for seakeeping assessment. (Codes 0 and 1 have no
#:   modal period there: calm, no motion.)
SEA_STATES: dict[int, tuple[str, float, float]] = {
    0: ("calm (glassy)", 0.0, 0.0),
    1: ("calm (rippled)", 0.05, 0.0),
    2: ("smooth (wavelets)", 0.3, 7.5),
    3: ("slight", 0.875, 7.5),
    4: ("moderate", 1.875, 8.8),
    5: ("rough", 3.25, 9.7),
    6: ("very rough", 5.0, 12.4),
    7: ("high", 7.5, 15.0),
    8: ("very high", 11.5, 16.4),
    9: ("phenomenal", 14.0, 20.0),
}

#: Wave direction relative to the bow assumed by a named sea state [rad] (a bow-quartering
#: sea: the wave slope splits equally between pitch and roll).
SEA_DIRECTION = math.radians(45.0)
@dataclass(frozen=True)
class SeaMotion:
    """Sea-state motion of a ship's hull about its mean track: roll, pitch, yaw, heave.

    Each is a sinusoid: roll ``A_r cos(2 pi t / T_r)``, pitch ``A_p cos(2 pi t / T_p)``,
    yaw (about the course) ``A_y sin(2 pi t / T_y)``, heave ``A_h sin(2 pi t / T_h)``, so
    that with equal periods the hull tilts with the slope of the wave that lifts it
    (slope in quadrature with the elevation). All SI: amplitudes [rad] (heave [m]),
    periods [s].

    Attributes
    ----------
    roll_amplitude, roll_period, pitch_amplitude, pitch_period : float
    yaw_amplitude, yaw_period, heave_amplitude, heave_period : float
    sea_state : int or None
        The WMO code of :data:`SEA_STATES` the values came from (None: given directly).
    """

    roll_amplitude: float = 0.0
    roll_period: float = 10.0
    pitch_amplitude: float = 0.0
    pitch_period: float = 10.0
    yaw_amplitude: float = 0.0
    yaw_period: float = 10.0
    heave_amplitude: float = 0.0
    heave_period: float = 10.0
    sea_state: int | None = None

    @classmethod
    def from_sea_state(cls, code: int, **given) -> "SeaMotion":
        """The motion of a named sea state (:data:`SEA_STATES`), with ``given`` fields
        overriding it.

        A ship short against the waves follows them (the long-wave limit of its response
        operators): it heaves by ``Hs / 2`` and tilts by the wave slope
        ``k Hs / 2 = 2 pi^2 Hs / (g Tp^2)`` (deep water, ``lambda = g Tp^2 / 2 pi``),
        split between pitch and roll by :data:`SEA_DIRECTION`, all at the modal period
        ``Tp``; no yaw. This is an envelope of the motion an INS sees, not a seakeeping
        prediction for a particular hull: give a ship's own amplitudes and periods (its
        natural roll period, its autopilot's yaw) as design keys, which override these.
        """
        if code not in SEA_STATES:
            raise DesignError(f"sea state {code!r} is not a WMO sea-state code; choose one "
                              f"of 0..9", "mission.sea.state")
        _, hs, tp = SEA_STATES[code]
        base = {}
        if tp > 0:
            slope = 2.0 * math.pi ** 2 * hs / (earth.G0 * tp * tp)
            base = dict(roll_amplitude=slope * math.sin(SEA_DIRECTION), roll_period=tp,
                        pitch_amplitude=slope * math.cos(SEA_DIRECTION), pitch_period=tp,
                        yaw_period=tp, heave_amplitude=0.5 * hs, heave_period=tp)
        base.update({k: v for k, v in given.items() if v is not None})
        return cls(**base, sea_state=int(code))

    @property
    def moves(self) -> bool:
        return bool(self.roll_amplitude or self.pitch_amplitude or self.yaw_amplitude
                    or self.heave_amplitude)

    def evaluate(self, t: NDArray):
        """``(roll, pitch, yaw, heave)`` at ``t`` [s], each as (value, rate, acceleration):
        [rad, rad/s, rad/s^2], heave [m, m/s, m/s^2]."""
        out = []
        for amp, per, cosine in ((self.roll_amplitude, self.roll_period, True),
                                 (self.pitch_amplitude, self.pitch_period, True),
                                 (self.yaw_amplitude, self.yaw_period, False),
                                 (self.heave_amplitude, self.heave_period, False)):
            if amp == 0:
                z = np.zeros(t.shape)
                out.append((z, z, z))
                continue
            w = 2.0 * math.pi / per
            c, s_ = np.cos(w * t), np.sin(w * t)
            if cosine:
                out.append((amp * c, -amp * w * s_, -amp * w * w * c))
            else:
                out.append((amp * s_, amp * w * c, -amp * w * w * s_))
        return out

    def describe(self) -> str:
        if not self.moves:
            return "calm sea"
        d = math.degrees
        name = "" if self.sea_state is None else \
            f"sea state {self.sea_state} ({SEA_STATES[self.sea_state][0]}): "
        return (f"{name}roll {d(self.roll_amplitude):.3g} deg / {self.roll_period:g} s, "
                f"pitch {d(self.pitch_amplitude):.3g} deg / {self.pitch_period:g} s, "
                f"yaw {d(self.yaw_amplitude):.3g} deg / {self.yaw_period:g} s, "
                f"heave {self.heave_amplitude:.3g} m / {self.heave_period:g} s")


def sea_motion(design) -> SeaMotion:
    """The :class:`SeaMotion` of a design's ``mission.sea`` keys (a named sea state, the
    amplitudes and periods given, or both: the given ones override the named state)."""
    sea = getattr(design.mission, "sea", None)
    keys = ("roll_amplitude", "roll_period", "pitch_amplitude", "pitch_period",
            "yaw_amplitude", "yaw_period", "heave_amplitude", "heave_period")
    given = {k: (None if sea is None else getattr(sea, k, None)) for k in keys}
    state = None if sea is None else getattr(sea, "state", None)
    if state is not None:
        return SeaMotion.from_sea_state(int(state), **given)
    return SeaMotion(**{k: v for k, v in given.items() if v is not None})
