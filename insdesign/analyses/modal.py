"""Modal analysis of the SINS error model (5): poles, the Schuler, Foucault and Earth-rate
modes, and the frequency response from a sensor-frame gyro bias to the position error.

At rest, the horizontal part of the Pinson model has the characteristic polynomial
``s (s^2 + W^2) [(s^2 + w_s^2)^2 + 4 s^2 W^2 sin^2(lat)]`` (W the Earth rate, ``w_s`` the
Schuler frequency). The Schuler pair is split by the Foucault frequency into
``w_+- = sqrt(w_s^2 + W^2 sin^2 lat) +- W sin lat``, so the model's poles give *exactly*

* the Schuler frequency as the geometric mean ``sqrt(w_+ w_-)`` (not the arithmetic mean,
  which is larger by ``W^2 sin^2 lat / (2 w_s^2)``, about 0.1% at 55 deg);
* the Foucault frequency from the half difference ``(w_+ - w_-) / 2``; on the ellipsoid
  the north and east Schuler loops differ slightly (``g/(M+h)`` against ``g/(N+h)``), and the
  half split is ``sqrt((W sin lat)^2 + ((w_N - w_E)/2)^2)``; the Foucault rate is
  separated with ``w_N``, ``w_E`` read from the model matrix (0.3% at 20 deg otherwise);
* the Earth-rate (24 h sidereal) frequency as the remaining oscillatory pair.

With speed the transport rate adds to the Earth rate in the split; the identification by
proximity still holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core import earth
from insdesign.models.error_model.pinson import nav_state_names
from insdesign.models.error_model.systems import error_model

__all__ = ["Mode", "ModalResult", "modal_analysis", "modal_periods", "modal_table",
           "FrequencyResponseResult", "gyro_bias_frequency_response",
           "plot_frequency_response"]


@dataclass
class Mode:
    """One pole (or conjugate pair) of the error model.

    Attributes
    ----------
    pole : complex
        The pole with non-negative imaginary part [1/s].
    frequency : float
        ``|Im(pole)|`` [rad/s].
    period : float
        ``2 pi / frequency`` [s] (``inf`` for a real pole).
    time_constant : float
        ``-1 / Re(pole)`` [s] (``inf`` for an undamped pole; negative when unstable).
    label : str
        Schuler+Foucault, Schuler-Foucault, Earth rate, longitude (neutral), vertical.
    """

    pole: complex
    frequency: float
    period: float
    time_constant: float
    label: str


@dataclass
class ModalResult:
    """Modes of the error model at one navigation state (see :func:`modal_analysis`).

    Attributes
    ----------
    poles : ndarray
        All poles [1/s].
    modes : list of Mode
    schuler_period, foucault_period, earth_rate_period : float
        Identified from the poles [s] (see the module docstring).
    schuler_period_closed_form, foucault_period_closed_form, earth_rate_period_closed_form
        :func:`insdesign.core.earth.schuler_period`, :func:`insdesign.core.earth.foucault_period`,
        ``2 pi / RATE`` [s].
    lat, alt, V_n
        The navigation state [rad, m, m/s].
    """

    poles: NDArray
    modes: list
    schuler_period: float
    foucault_period: float
    earth_rate_period: float
    schuler_period_closed_form: float
    foucault_period_closed_form: float
    earth_rate_period_closed_form: float
    lat: float
    alt: float
    V_n: NDArray

    def periods(self) -> dict:
        """The identified periods [s] as a dict."""
        return {"schuler": self.schuler_period, "foucault": self.foucault_period,
                "earth_rate": self.earth_rate_period}


def modal_analysis(lat: float, alt: float = 0.0, speed: float = 0.0, heading: float = 0.0,
                   vertical: str = "baro-damped") -> ModalResult:
    """Poles and modes of the error model (5) at a latitude and ground speed.

    Parameters
    ----------
    lat : float
        Latitude [rad] (|lat| <= 89.99 deg).
    alt : float
        Altitude [m].
    speed : float
        Ground speed [m/s], level flight.
    heading : float
        Track, clockwise from north [rad].
    vertical : {'baro-damped', 'free', 'none'}

    Returns
    -------
    ModalResult
    """
    V_n = speed * np.array([math.sin(heading), math.cos(heading), 0.0])
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sys = error_model(lat, alt, V_n, vertical=vertical)
    p = np.asarray(sys.poles())
    # horizontal poles from the model without the vertical channel, to label them
    horiz = np.asarray(error_model(lat, alt, V_n, vertical="none").poles())
    osc = np.sort(np.abs(horiz.imag[horiz.imag > 1e-9]))
    W = earth.RATE
    i_e = int(np.argmin(np.abs(osc - W)))
    w_e = osc[i_e]
    rest = np.delete(osc, i_e)
    ws_guess = 2 * math.pi / float(earth.schuler_period(lat, alt))
    near = rest[np.argsort(np.abs(rest - ws_guess))[:2]]
    w_lo, w_hi = float(near.min()), float(near.max())
    schuler = 2 * math.pi / math.sqrt(w_lo * w_hi)
    # the half split combines the Foucault rate with half the difference of the north and
    # east Schuler frequencies (g/(M+h) and g/(N+h) on the ellipsoid, read from the model):
    # ((w_+ - w_-)/2)^2 = (W sin lat)^2 + ((w_N - w_E)/2)^2
    F = sys.A
    iv = nav_state_names(vertical)
    vE, vN, pE, pN = (iv.index(k) for k in ("dVE", "dVN", "phiE", "phiN"))
    w_N = math.sqrt(max(-F[vN, pE] * F[pE, vN], 0.0))
    w_E = math.sqrt(max(-F[vE, pN] * F[pN, vE], 0.0))
    split = 0.5 * (w_hi - w_lo)
    rate = math.sqrt(max(split ** 2 - (0.5 * (w_N - w_E)) ** 2, 0.0))
    foucault = 2 * math.pi / rate if rate > 1e-12 else math.inf
    # the vertical channel's poles: the len(p) - len(horiz) poles farthest from any pole
    # of the horizontal model (at speed it couples weakly, so its poles move a little)
    dist = np.min(np.abs(p[:, None] - horiz[None, :]), axis=1) if horiz.size else \
        np.full(p.size, np.inf)
    vertical_pole = np.zeros(p.size, bool)
    vertical_pole[np.argsort(-dist, kind="stable")[:p.size - horiz.size]] = True
    modes = []
    for q, is_vertical in zip(p, vertical_pole):
        if q.imag < -1e-15:
            continue
        f = abs(q.imag)
        # a horizontal pole is named by the pole of the horizontal model it continues
        h = horiz[np.argmin(np.abs(horiz - q))] if horiz.size else q
        fh = abs(h.imag)
        if is_vertical:
            label = "vertical channel"
        elif abs(h) < 1e-12:
            label = "longitude (neutral)"
        elif fh > 0 and abs(fh - w_e) < 1e-9 * w_e:
            label = "Earth rate"
        elif fh > 0 and abs(fh - w_hi) < 1e-9 * w_hi:
            label = "Schuler + Foucault"
        elif fh > 0 and abs(fh - w_lo) < 1e-9 * w_lo:
            label = "Schuler - Foucault"
        else:
            label = "horizontal (aperiodic)"
        modes.append(Mode(complex(q), f, 2 * math.pi / f if f > 0 else math.inf,
                          -1.0 / q.real if abs(q.real) > 1e-15 else math.inf, label))
    return ModalResult(p, modes, schuler, foucault, 2 * math.pi / w_e,
                       float(earth.schuler_period(lat, alt)),
                       float(earth.foucault_period(lat)), 2 * math.pi / W,
                       float(lat), float(alt), V_n)


def modal_periods(lat: float, alt: float = 0.0, speed: float = 0.0,
                  heading: float = 0.0) -> dict:
    """Schuler, Foucault and Earth-rate periods [s] from the model's poles."""
    return modal_analysis(lat, alt, speed, heading).periods()


def modal_table(result: ModalResult) -> str:
    """A readable table of the modes, with units."""
    lines = [f"# modes of the error model at latitude {math.degrees(result.lat):.4g} deg, "
             f"altitude {result.alt:.6g} m, speed {np.linalg.norm(result.V_n):.6g} m/s",
             f"{'mode':<22} {'pole [1/s]':>26} {'period [min]':>13} {'time const [h]':>15}"]
    for m in result.modes:
        per = m.period / 60 if math.isfinite(m.period) else math.inf
        tc = m.time_constant / 3600 if math.isfinite(m.time_constant) else math.inf
        lines.append(f"{m.label:<22} {m.pole.real:>12.4e}{m.pole.imag:+12.4e}j "
                     f"{per:>13.5g} {tc:>15.5g}")
    lines += [f"Schuler period   {result.schuler_period / 60:10.4f} min "
              f"(closed form {result.schuler_period_closed_form / 60:.4f} min)",
              f"Foucault period  {result.foucault_period / 3600:10.4f} h   "
              f"(closed form {result.foucault_period_closed_form / 3600:.4f} h)",
              f"Earth-rate period {result.earth_rate_period / 3600:9.4f} h   "
              f"(closed form {result.earth_rate_period_closed_form / 3600:.4f} h)"]
    return "\n".join(lines)


@dataclass
class FrequencyResponseResult:
    """Frequency response from a sensor-frame gyro bias to the position error.

    Attributes
    ----------
    response : control.FrequencyResponseData
        From ``input`` [rad/s] to ``outputs`` [m]: magnitude in m per rad/s.
    omega : ndarray
        Frequencies [rad/s].
    schuler_frequency : float
        [rad/s].
    modulation_frequency : float or None
        ``2 pi / T`` of the rotation law [rad/s].
    modulation_to_schuler : float or None
        Their ratio.
    gain_at_modulation : ndarray or None
        ``|H|`` at the modulation frequency per output [m per rad/s].
    """

    response: ct.FrequencyResponseData
    omega: NDArray
    schuler_frequency: float
    modulation_frequency: float | None
    modulation_to_schuler: float | None
    gain_at_modulation: NDArray | None
    input: str
    outputs: tuple


def gyro_bias_frequency_response(lat: float, omega: ArrayLike | None = None, *,
                                 alt: float = 0.0, modulation_period: float | None = None,
                                 input: str = "bgx", outputs=("dE", "dN"),
                                 vertical: str = "baro-damped") -> FrequencyResponseResult:
    """Frequency response (``control.frequency_response``) from a gyro bias to position.

    A sensor-frame gyro error modulated at ``w_m = 2 pi / T`` appears in the navigation
    frame at ``w_m`` (and its harmonics); the Schuler loop passes it to the position error
    with a gain falling as ``w^-3`` above the Schuler frequency, which is why modulation
    well above the Schuler frequency averages the bias out.

    Parameters
    ----------
    lat : float
        [rad].
    omega : array_like, optional
        Frequencies [rad/s]; default 200 points log-spaced from 1e-6 to 1 rad/s.
    modulation_period : float, optional
        ``T`` [s] of the rotation law, to mark.
    input : str
        One of ``bgx, bgy, bgz`` (block at zero table angle, ``C_ns = I``).
    outputs : tuple of str
        Position states.
    """
    if omega is None:
        omega = np.logspace(-6, 0, 200)
    omega = np.asarray(omega, float)
    sys = error_model(lat, alt, vertical=vertical)
    sub = sys[list(outputs), [input]]
    fr = ct.frequency_response(sub, omega)
    ws = 2 * math.pi / float(earth.schuler_period(lat, alt))
    wm = None if modulation_period is None else 2 * math.pi / float(modulation_period)
    gain = None
    if wm is not None:
        g = ct.frequency_response(sub, [wm])
        gain = np.abs(np.asarray(g.complex)).reshape(len(outputs))
    return FrequencyResponseResult(fr, omega, ws, wm, None if wm is None else wm / ws,
                                   gain, input, tuple(outputs))


def plot_frequency_response(result: FrequencyResponseResult, ax=None):
    """Magnitude plot [m per rad/s] with the Schuler and modulation frequencies marked."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    mag = np.abs(np.asarray(result.response.complex)).reshape(len(result.outputs), -1)
    for i, name in enumerate(result.outputs):
        ax.loglog(result.omega, mag[i], label=f"{result.input} -> {name}")
    ax.axvline(result.schuler_frequency, ls="--", c="k", lw=0.8, label="Schuler")
    if result.modulation_frequency is not None:
        ax.axvline(result.modulation_frequency, ls=":", c="r", lw=1.0,
                   label=f"modulation ({result.modulation_to_schuler:.3g} x Schuler)")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("position error per gyro bias [m / (rad/s)]")
    ax.legend()
    return ax
