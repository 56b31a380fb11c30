"""Modulation metrics beyond the mean residual: the spectrum of a law's modulation near
the natural frequencies of the INS (resonances), the Schuler-cycle resonance of an
indexing cycle over a mission, the cycle-mean attitude offset of a constant bias, and the
coupling with manoeuvres. Re-exported by :mod:`insdesign.analyses.modulation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import ArgumentError
from insdesign.models.rotation import RotationLaw

__all__ = ["modulation_metrics", "ModulationMetrics", "Resonance", "BAND_WIDTH",
           "HARMONIC_THRESHOLD", "HARMONICS", "SchulerCycle", "schuler_cycle_resonances",
           "schuler_cycle_warnings", "SCHULER_ENVELOPE", "DEFAULT_DURATION"]


# ------------------------------------------------------------------ metrics beyond the mean

#: Relative half-width of the bands around the Schuler and Earth-rate frequencies in
#: which a modulation harmonic is a resonance (a harmonic within 25% of the band's
#: frequency).
BAND_WIDTH = 0.25
#: Amplitude (fraction of a unit bias) above which a harmonic counts.
HARMONIC_THRESHOLD = 0.01
#: Harmonics of the law's frequency examined.
HARMONICS = 64


@dataclass
class Resonance:
    """A harmonic of the law's modulation near a natural frequency of the INS.

    Attributes
    ----------
    band : str
        ``"schuler"``, ``"earth-rate"`` (sidereal day) or ``"foucault"``.
    harmonic : int
        ``n``: the harmonic's frequency is ``n / period``.
    period : float
        The harmonic's period ``period / n`` [s].
    band_period : float
        The natural period [s].
    amplitude : float
        Amplitude of the harmonic in the horizontal rows of ``C_ns`` (largest singular
        value of twice its complex Fourier coefficient; fraction of a unit bias).
    detuning : float
        ``period / band_period - 1``.
    """

    band: str
    harmonic: int
    period: float
    band_period: float
    amplitude: float
    detuning: float


#: Half-height of the resonant envelope (see :func:`schuler_cycle_resonances`): a
#: harmonic within ``|Delta| D <= 4`` of a Schuler-Foucault frequency restores at least
#: half of what exact resonance would over the mission.
SCHULER_ENVELOPE = 4.0
#: Mission length [s] assumed by :func:`modulation_metrics` when neither ``duration``
#: nor a design is given.
DEFAULT_DURATION = 86400.0


@dataclass
class SchulerCycle:
    """A harmonic of a law's cycle that the Schuler loop integrates over the mission.

    Attributes
    ----------
    harmonic : int
        ``k``: the harmonic's angular frequency is ``w_k = 2 pi k / P``.
    period_over_schuler : float
        ``P / T_s``: the cycle length in Schuler periods.
    amplitude : float
        Frobenius norm of the harmonic's (complex, two-sided) coefficient of the
        horizontal rows of ``C_ns``: the rms over bias directions of the modulated
        drift per unit bias, summed over the three sensor axes.
    detuning : float [rad/s]
        ``Delta``: the distance of ``w_k`` from the nearer of the Schuler-Foucault pair
        ``w_s +- w_f``.
    growth : float [s]
        ``S = 2 sin(min(|Delta| D, pi) / 2) / |Delta|`` (``D`` at ``Delta = 0``): the
        largest resonant growth over the mission ``D``.
    fraction : float
        ``amplitude S / (2 D)``: the fraction of the growth ``R b D`` of an unmodulated
        bias that the harmonic restores.
    duration : float [s]
        ``D``.
    detuning_band : float
        The relative band of cycle lengths ``|P / (k T_s) - 1|`` within which the
        harmonic warns: ``(w_f + SCHULER_ENVELOPE / D) / w_s``.
    """

    harmonic: int
    period_over_schuler: float
    amplitude: float
    detuning: float
    growth: float
    fraction: float
    duration: float
    detuning_band: float = math.nan


def schuler_cycle_resonances(law: RotationLaw, latitude: float, duration: float,
                             altitude: float = 0.0, samples: int = 8192
                             ) -> list[SchulerCycle]:
    """The harmonics of a law's cycle that resonate with the Schuler loop over a mission.

    A harmonic that warns is one the Schuler loop integrates for the whole mission (the
    criterion is in the Notes).

    Parameters
    ----------
    law : RotationLaw
        A periodic law.
    latitude, altitude : float
        [rad, m]
    duration : float
        The mission length ``D`` [s].
    samples : int
        Samples per period of the Fourier coefficients.

    Returns
    -------
    list of SchulerCycle
        The harmonics that warn, strongest first.

    Notes
    -----
    A constant bias ``b`` reaches the horizontal navigation axes as ``C_h(t) b``; its
    harmonic ``k``, ``c_k b exp(i w_k t)`` with ``w_k = 2 pi k / P``, drives the Schuler
    loop ``v'' + w_s^2 v = -g eps``, whose natural frequency the Earth rate splits into
    ``w_s +- w_f`` (``w_f = Omega sin L``, the Foucault frequency). Started from rest, the
    response at a detuning ``Delta = w_k - (w_s +- w_f)`` is a beat: the velocity envelope
    ``g |c_k| b |2 sin(Delta t / 2) / Delta| / (2 w_s)``, a position error of about ``R |c_k|
    b S / 2`` with ``S = max_{t <= D} |2 sin(Delta t / 2) / Delta|`` (``= D`` at exact
    resonance: ``|c_k| / 2`` of the ``R b D`` an unmodulated bias gives). The modulation
    cancels the bias on average, but a harmonic this close to the Schuler pair is
    integrated for the whole mission; the warning fires for a harmonic of amplitude at
    least :data:`HARMONIC_THRESHOLD` within the envelope's half height, ``|Delta| D <=``
    :data:`SCHULER_ENVELOPE` (4): in cycle length, ``|P / (k T_s) - 1| <= w_f / w_s + 4 /
    (w_s D)``, 7.0 % for a 24-h mission at 34 deg. The study ``studies/psins_schemes.py``
    and ``tests/analyses/test_metrics.py`` hold it against a sweep of the cycle length.
    """
    from insdesign.core import earth
    P = float(law.period)
    if not math.isfinite(P):
        return []
    Ts = float(earth.schuler_period(latitude, altitude))
    ws = 2 * math.pi / Ts
    wf = earth.RATE * abs(math.sin(latitude))
    n = int(samples)
    t = np.arange(n) * (P / n)
    Fc = np.fft.rfft(law.C_bs(t)[:, :2, :], axis=0) / n
    D = float(duration)
    out = []
    k_hi = int(math.ceil((ws + wf + SCHULER_ENVELOPE / D) * P / (2 * math.pi)))
    for k in range(1, min(k_hi, Fc.shape[0] - 1) + 1):
        wk = 2 * math.pi * k / P
        delta = min(abs(wk - ws - wf), abs(wk - ws + wf))
        if delta * D > SCHULER_ENVELOPE:
            continue
        amp = 2 * float(np.linalg.norm(Fc[k]))
        if amp < HARMONIC_THRESHOLD:
            continue
        S = D if delta == 0 else 2 * math.sin(min(delta * D, math.pi) / 2) / delta
        out.append(SchulerCycle(k, P / Ts, amp, delta, S, amp * S / (2 * D), D,
                                (wf + SCHULER_ENVELOPE / D) / ws))
    return sorted(out, key=lambda r: -r.fraction)


@dataclass
class ModulationMetrics:
    """What a law's mean residual does not show: its spectrum near the INS' natural
    frequencies, the cycle-mean attitude offset, and the coupling with manoeuvres.

    Attributes
    ----------
    law : str
    period : float
        [s]
    harmonics : ndarray (n,)
        Amplitudes of harmonics ``1..n`` of the horizontal rows of ``C_ns`` (a unit bias).
    resonances : list of Resonance
        Harmonics above :data:`HARMONIC_THRESHOLD` within :data:`BAND_WIDTH` of the
        Schuler, Earth-rate or Foucault frequency: each is a warning.
    offset : ndarray (3, 3) [s]
        ``O = mean_t int_0^t (C_ns - mean C_ns) dtau`` over a cycle: a constant
        sensor-frame gyro bias ``b`` leaves the cycle-mean attitude error ``O b`` [rad]
        (an accelerometer bias the cycle-mean velocity error ``O b_a`` [m/s]), which the
        mean residual does not show. ``offset_horizontal`` is the largest singular value
        of its horizontal rows [s].
    attitude_offset, velocity_offset : float
        ``offset_horizontal`` times the design's largest gyro bias [rad] and
        accelerometer bias [m/s] (when a design is given; NaN otherwise).
    attitude_offset_position, velocity_offset_position : float
        Their scale in position [m]: the Schuler oscillation ``R phi`` of the attitude
        offset and ``v / omega_s`` of the velocity offset.
    cycle_residual : float
        The largest horizontal residual fraction of ``mean C_nb C_bs`` over the law's
        cycles along the mission's trajectory (manoeuvres break the cancellation), NaN
        without a trajectory; ``cycle_residual_time`` the start of that cycle [s].
    level_residual : float
        The same for a level, straight vehicle (the mean residual).
    schuler_cycles : list of SchulerCycle
        Harmonics of the cycle that the Schuler loop integrates over the mission
        (:func:`schuler_cycle_resonances`): each is a warning.
    duration : float
        The mission length they are judged over [s].
    """

    law: str
    period: float
    harmonics: NDArray
    resonances: list
    offset: NDArray
    offset_horizontal: float
    attitude_offset: float = math.nan
    velocity_offset: float = math.nan
    attitude_offset_position: float = math.nan
    velocity_offset_position: float = math.nan
    cycle_residual: float = math.nan
    cycle_residual_time: float = math.nan
    level_residual: float = math.nan
    schuler_cycles: list = field(default_factory=list)
    duration: float = math.nan

    def to_dict(self) -> dict:
        """SI values (JSON-ready) with ``units``."""
        return {"law": self.law, "period": self.period, "harmonics": self.harmonics,
                "resonances": [r.__dict__ for r in self.resonances],
                "offset": self.offset, "offset_horizontal": self.offset_horizontal,
                "attitude_offset": self.attitude_offset,
                "velocity_offset": self.velocity_offset,
                "attitude_offset_position": self.attitude_offset_position,
                "velocity_offset_position": self.velocity_offset_position,
                "cycle_residual": self.cycle_residual,
                "cycle_residual_time": self.cycle_residual_time,
                "level_residual": self.level_residual,
                "schuler_cycles": [r.__dict__ for r in self.schuler_cycles],
                "duration": self.duration,
                "units": {"period": "s", "harmonics": "1", "offset": "s",
                          "offset_horizontal": "s", "attitude_offset": "rad",
                          "velocity_offset": "m/s", "attitude_offset_position": "m",
                          "velocity_offset_position": "m", "cycle_residual": "1",
                          "cycle_residual_time": "s", "level_residual": "1",
                          "resonances": {"harmonic": "1", "period": "s",
                                         "band_period": "s", "amplitude": "1",
                                         "detuning": "1"},
                          "schuler_cycles": {"harmonic": "1", "period_over_schuler": "1",
                                             "amplitude": "1", "detuning": "rad/s",
                                             "growth": "s", "fraction": "1",
                                             "duration": "s", "detuning_band": "1"},
                          "duration": "s"}}


def _natural_periods(lat: float, alt: float) -> dict[str, float]:
    from insdesign.core import earth
    return {"schuler": float(earth.schuler_period(lat, alt)),
            "earth-rate": 2 * math.pi / earth.RATE,
            "foucault": float(earth.foucault_period(lat)) if abs(math.sin(lat)) > 1e-6
            else math.inf}


def modulation_metrics(law: RotationLaw, latitude: float, altitude: float = 0.0,
                       design=None, trajectory=None, samples: int = 8192,
                       duration: float | None = None) -> ModulationMetrics:
    """Spectrum, resonances, cycle-mean offset and manoeuvre coupling of a periodic law.

    Parameters
    ----------
    law : RotationLaw
        A law with a finite period.
    latitude, altitude : float
        Where the natural frequencies are taken [rad, m] (Schuler and Foucault depend on
        them).
    design : insdesign.design.Design, optional
        Its IMU's biases scale the offsets into attitude, velocity and position.
    trajectory : insdesign.models.trajectory.Trajectory, optional
        The mission's path, for the coupling with manoeuvres (cycle by cycle).
    samples : int
        Samples per period (the spectrum and the offset are periodic trapezoid sums,
        spectrally accurate for a smooth law and second order at a piecewise law's
        breakpoints; 8192 samples per period keep a 5 s turn in a 1000 s cycle at 40
        samples).
    duration : float, optional
        The mission length [s] the Schuler-cycle resonances are judged over; the
        design's ``mission.duration`` by default, else :data:`DEFAULT_DURATION` (24 h).

    Raises
    ------
    ArgumentError
        For a law that never repeats.
    """
    P = float(law.period)
    if not math.isfinite(P):
        raise ArgumentError(f"the law {law.describe()} never repeats: it has no "
                            f"modulation spectrum")
    n = int(samples)
    t = np.arange(n) * (P / n)
    C = law.C_bs(t)                                   # (n, 3, 3), level, heading north
    mean = C.mean(axis=0)
    # spectrum of the horizontal rows
    Fc = np.fft.rfft(C[:, :2, :], axis=0) / n         # (n/2+1, 2, 3)
    m = min(HARMONICS, Fc.shape[0] - 1)
    amp = np.array([2 * float(np.linalg.svd(np.abs(Fc[k]), compute_uv=False)[0])
                    for k in range(1, m + 1)])
    res = []
    for band, Tn in _natural_periods(latitude, altitude).items():
        if not math.isfinite(Tn):
            continue
        for k in range(1, m + 1):
            d = (P / k) / Tn - 1
            if amp[k - 1] >= HARMONIC_THRESHOLD and abs(d) <= BAND_WIDTH:
                res.append(Resonance(band, k, P / k, Tn, float(amp[k - 1]), float(d)))
    # cycle-mean offset: mean over the cycle of the running integral of C - mean
    dev = C - mean
    run = np.cumsum(dev, axis=0) * (P / n) - 0.5 * dev * (P / n)   # trapezoid at t_k
    run -= 0.5 * dev[0] * (P / n)
    O = run.mean(axis=0)
    oh = float(np.linalg.svd(O[:2], compute_uv=False)[0])
    out = ModulationMetrics(law.describe(), P, amp, res, O, oh)
    if duration is None:
        duration = float(design.mission.duration) if design is not None else DEFAULT_DURATION
    out.duration = float(duration)
    out.schuler_cycles = schuler_cycle_resonances(law, latitude, out.duration, altitude,
                                                  samples)
    if design is not None:
        from insdesign.core import earth
        from insdesign.models.imu.spec import ImuSpec
        spec = ImuSpec.from_design(design)
        rm, rn = earth.principal_radii(latitude, altitude)
        R = float(np.sqrt(rm * rn)) + altitude
        ws = 2 * math.pi / float(earth.schuler_period(latitude, altitude))
        out.attitude_offset = oh * float(np.max(spec.gyro.bias))
        out.velocity_offset = oh * float(np.max(spec.accel.bias))
        out.attitude_offset_position = out.attitude_offset * R
        out.velocity_offset_position = out.velocity_offset / ws
    out.level_residual = float(np.linalg.svd(mean[:2], compute_uv=False)[0])
    if trajectory is not None:
        out.cycle_residual, out.cycle_residual_time = _cycle_residual(law, trajectory)
    return out


def schuler_cycle_warnings(m: ModulationMetrics) -> list[SchulerCycle]:
    """The Schuler-cycle resonances of a metrics result (each is a warning)."""
    return list(m.schuler_cycles)


def _cycle_residual(law: RotationLaw, trajectory, per_cycle: int = 2048
                    ) -> tuple[float, float]:
    """The largest horizontal residual fraction of ``mean C_nb C_bs`` over each whole
    cycle of the law within the trajectory, and that cycle's start [s]."""
    P = float(law.period)
    cycles = int(math.floor(float(trajectory.duration) / P + 1e-9))
    if cycles < 1:
        return math.nan, math.nan
    worst, when = -1.0, math.nan
    step = max(1, cycles // 256)                      # at most 256 cycles... of each
    for c0 in range(0, cycles, 1):
        if step > 1 and c0 % step:
            continue
        t = c0 * P + (np.arange(per_cycle) + 0.5) * (P / per_cycle)
        st = trajectory.sample(t)
        mean = np.einsum("kij,kjl->il", np.asarray(st.C_nb, float), law.C_bs(t)) / t.size
        r = float(np.linalg.svd(mean[:2], compute_uv=False)[0])
        if r > worst:
            worst, when = r, c0 * P
    return worst, when
