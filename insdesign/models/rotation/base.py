"""The base class of rotation laws and the law registry.

The registry
------------
:data:`LAWS` maps each design name (``rotation.law = "sinusoidal"``) to its class, in
the manner of scipy's ``solve_ivp`` ``METHODS``. A law class declares everything the
rest of the package needs to know about it:

``name``
    its design name;
``fields``
    the :class:`~insdesign.design.schema.Field` of each ``rotation.*`` key it reads (unit,
    default, bounds, one-line doc), keyed by the part after ``rotation.``;
``required``
    the keys a design must set for it;
``variants``
    the parametrisations :mod:`insdesign.optimization` tunes (its law families: the
    design keys each frees, the axes it drives; :class:`~insdesign.design.law_keys.Variant`),
    :meth:`RotationLaw.variant` (which one a design's law is) and ``untuned`` (why a law
    without one is not tuned);
:meth:`RotationLaw.from_design`
    how it is built from a design's ``[rotation]`` section (and
    :meth:`RotationLaw.check_design` for checks that involve more than one key).

Decorating the class with :func:`register_law` is all it takes to add a law: the design
schema (:func:`design_fields`), the ``rotation.law`` choices, the keys each law needs
and the optimiser's families (:func:`optimizable_laws`) are derived from the registry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.units import DEG
from insdesign.design.law_keys import AXES as _AXES
from insdesign.design.law_keys import (
    DEFAULT_LAW,
    LAW_KEYS,
    LawKeys,
    Variant,
    design_fields,
    register_keys,
)
from insdesign.design.schema import Field
from insdesign.models.rotation.geometry import C_bs_from_angles, table_rate_s

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["RotationLaw", "LAWS", "DEFAULT_LAW", "register_law", "design_fields",
           "optimizable_laws"]

_D = math.degrees
_DEG = DEG

# ------------------------------------------------------------------ validation helpers

def _positive(name: str, value: float, unit_name: str, scale: float = 1.0) -> float:
    """A strictly positive finite number, else DesignError naming ``name``."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise DesignError(f"must be a positive number of {unit_name}, got {value!r}",
                          name) from None
    if not math.isfinite(value) or value <= 0:
        raise DesignError(f"must be a positive, finite number of {unit_name}, got "
                          f"{value / scale:g} {unit_name}", name)
    return value


def _finite(name: str, value: float, unit_name: str, scale: float = 1.0,
            nonnegative: bool = False) -> float:
    """A finite (optionally non-negative) number, else DesignError naming ``name``."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise DesignError(f"must be a number of {unit_name}, got {value!r}", name) from None
    if not math.isfinite(value) or (nonnegative and value < 0):
        what = "a finite, non-negative" if nonnegative else "a finite"
        raise DesignError(f"must be {what} number of {unit_name}, got "
                          f"{value / scale:g} {unit_name}", name)
    return value


def _axis(axis: str, key: str = "rotation.axis") -> str:
    """``'z'`` or ``'x'``, else DesignError naming ``key``."""
    if axis not in _AXES:
        raise DesignError(f"must be 'z' (inner, vertical) or 'x' (outer), got {axis!r}",
                          key)
    return axis


def _times(t: ArrayLike) -> NDArray:
    """``t`` as a float array of times [s], else ArgumentError naming ``t``."""
    try:
        return np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentError(f"t must be times in s (numbers or an array of numbers), got "
                            f"{type(t).__name__} {t!r}"[:200]) from None


def run_kernel(kernel: Callable, t: NDArray, nax: int, *params
               ) -> tuple[NDArray, NDArray, NDArray]:
    """Angle, rate and acceleration, each ``(nax, t.size)``, from a compiled law kernel.

    ``kernel(t, *params, angle, rate, acceleration)`` fills the three output arrays; it
    is compiled in :mod:`insdesign.kernels.rotation` (the package's one numba policy).
    """
    out = (np.empty((nax, t.size)), np.empty((nax, t.size)), np.empty((nax, t.size)))
    kernel(np.ascontiguousarray(t, dtype=float), *params, *out)
    return out


# ------------------------------------------------------------------ the base class

class RotationLaw:
    """Base class of rotation laws.

    Subclasses set :attr:`axes` and :attr:`period` and implement :meth:`_evaluate`. A
    law that a design can name also sets :attr:`name`, :attr:`fields` and
    :attr:`required`, implements :meth:`from_design`, and is registered with
    :func:`register_law`.

    Attributes
    ----------
    axes : tuple of str
        The turntable axes the law drives, ``("z",)``, ``("x",)`` or ``("z", "x")``.
    period : float
        Period of the law [s] (``inf`` for a law that never repeats, e.g. ``none``).
    name : str
        The design-file name of the law (``rotation.law``).
    fields : dict of str to Field
        The design keys the law reads, without the ``rotation.`` prefix, in the order
        ``insdesign check`` shows them.
    required : tuple of str
        The keys of :attr:`fields` that a design must set (named when missing).
    variants : tuple of Variant
        The parametrisations of the law that :mod:`insdesign.optimization` tunes, each a
        law family (:class:`~insdesign.design.law_keys.Variant`: its name, the design keys
        it frees, the axes it drives); empty for a law the optimiser does not tune.
    untuned : str
        Why the optimiser does not tune a design's law of this class (when it has no
        variants, or :meth:`variant` gives None), in words.
    impulsive : bool
        True for an ideal law whose rate jumps (infinite acceleration at an instant);
        its :meth:`accelerations` are then zero between the jumps.
    key : str
        The design key that sets the law's swing (used in error messages).
    """

    name = "base"
    axes: tuple[str, ...] = ("z",)
    period: float = math.inf
    impulsive = False
    key = "rotation.law"
    fields: dict[str, Field] = {}
    required: tuple[str, ...] = ()
    variants: tuple[Variant, ...] = ()
    untuned = "it has no family"

    @classmethod
    def from_design(cls, design: "Design") -> "RotationLaw":
        """The law of a design's ``[rotation]`` section (``design.rotation.<key>``, SI).

        Raises
        ------
        DesignError
            If a parameter is invalid; the message names its key.
        """
        raise NotImplementedError(f"{cls.__name__} does not implement from_design")

    @classmethod
    def check_design(cls, design: "Design") -> None:
        """Checks of the law's keys that involve more than one key.

        Called by design validation after the :attr:`required` keys are found set and
        before the mission checks; :meth:`from_design` checks each parameter later.
        The base implementation checks nothing.
        """

    @classmethod
    def variant(cls, design: "Design") -> tuple[str, str | None] | None:
        """The variant (law family) of a design's law of this class, and its discrete
        option (an indexing scheme, else None); None when the optimiser cannot tune it
        (:attr:`untuned` says why). The base implementation gives the first of
        :attr:`variants`.
        """
        return (cls.variants[0].name, None) if cls.variants else None

    def _evaluate(self, t: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Angle, rate and acceleration, each of shape (len(axes), len(t))."""
        raise NotImplementedError

    def evaluate(self, t: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
        """Angle [rad], rate [rad/s] and acceleration [rad/s^2] at times ``t`` [s].

        Parameters
        ----------
        t : array_like
            Times [s] since the start of the law, any shape (a scalar too).

        Returns
        -------
        angle, rate, acceleration : ndarray, each shape ``(len(self.axes),) + t.shape``

        Raises
        ------
        ArgumentError
            If ``t`` is not numeric.
        """
        t = _times(t)
        a, r, c = self._evaluate(t.ravel())
        shape = (len(self.axes),) + t.shape
        return a.reshape(shape), r.reshape(shape), c.reshape(shape)

    def angles(self, t: ArrayLike) -> NDArray:
        """Angles [rad], shape ``(len(axes),) + t.shape``.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        ndarray, shape ``(len(self.axes),) + t.shape``
            Row ``i`` for the axis ``self.axes[i]`` [rad] (``evaluate(t)[0]``).
        """
        return self.evaluate(t)[0]

    def rates(self, t: ArrayLike) -> NDArray:
        """Rates [rad/s], shape ``(len(axes),) + t.shape``.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        ndarray, shape ``(len(self.axes),) + t.shape``
            Row ``i`` for the axis ``self.axes[i]`` [rad/s] (``evaluate(t)[1]``).
        """
        return self.evaluate(t)[1]

    def accelerations(self, t: ArrayLike) -> NDArray:
        """Angular accelerations [rad/s^2], shape ``(len(axes),) + t.shape``.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        ndarray, shape ``(len(self.axes),) + t.shape``
            Row ``i`` for the axis ``self.axes[i]`` [rad/s^2] (``evaluate(t)[2]``).
        """
        return self.evaluate(t)[2]

    def _split(self, arr: NDArray, shape) -> tuple[NDArray, NDArray | None]:
        inner = arr[self.axes.index("z")] if "z" in self.axes else np.zeros(shape)
        outer = arr[self.axes.index("x")] if "x" in self.axes else None
        return inner, outer

    def inner_outer(self, t: ArrayLike) -> tuple[NDArray, NDArray | None]:
        """Inner (z) and outer (x) angles [rad] at ``t``; outer is None without an x axis.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        inner : ndarray, shape ``t.shape``
            The inner angle alpha [rad]; zeros for a law that does not drive ``"z"``.
        outer : ndarray, shape ``t.shape``, or None
            The outer angle beta [rad]; None for a law that does not drive ``"x"``.
        """
        t = _times(t)
        return self._split(self.angles(t), t.shape)

    def C_bs(self, t: ArrayLike) -> NDArray:
        """Sensor-block-to-body DCM ``C_bs`` at ``t``, shape ``t.shape + (3, 3)`` (eq. 9).

        See :func:`C_bs_from_angles`.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        ndarray, shape ``t.shape + (3, 3)``
            ``C_bs = R_x(beta) @ R_z(alpha)`` at each time.
        """
        t = _times(t)
        return C_bs_from_angles(*self.inner_outer(t))

    def C_ns(self, t: ArrayLike, C_nb: ArrayLike | None = None) -> NDArray:
        """Sensor-block attitude ``C_ns = C_nb @ C_bs`` (eq. 9; the paper's A).

        Parameters
        ----------
        t : array_like
            Times [s].
        C_nb : array_like, optional
            Body attitude, shape (3, 3) or ``t.shape + (3, 3)``; identity by default
            (a level aircraft heading north).

        Raises
        ------
        ArgumentError
            If ``t`` is not numeric or ``C_nb`` has another shape.
        """
        C_bs = self.C_bs(t)
        if C_nb is None:
            return C_bs
        C_nb = np.asarray(C_nb, float)
        if C_nb.shape not in ((3, 3), C_bs.shape):
            raise ArgumentError(f"C_nb must have shape (3, 3) or {C_bs.shape} (t.shape + "
                                f"(3, 3)), got {C_nb.shape}")
        return C_nb @ C_bs

    def omega_bs_s(self, t: ArrayLike) -> NDArray:
        """Turntable rate of the block relative to the body, in block axes [rad/s].

        See :func:`table_rate_s`.

        Parameters
        ----------
        t : array_like
            Times [s], any shape.

        Returns
        -------
        ndarray, shape ``t.shape + (3,)``
            ``omega_bs_s = [beta' cos(alpha), -beta' sin(alpha), alpha']`` [rad/s].
        """
        t = _times(t)
        ang, rate, _ = self.evaluate(t)
        alpha, _ = self._split(ang, t.shape)
        dalpha, dbeta = self._split(rate, t.shape)
        return table_rate_s(alpha, dalpha, dbeta)

    def breakpoints(self) -> NDArray:
        """Times in ``[0, period]`` [s] between which the law is smooth (C-infinity).

        ``[0, period]`` for a smooth periodic law; the modulation analysis integrates
        each piece by Gauss-Legendre quadrature, which is then exact to rounding.
        """
        return np.array([0.0, self.period])

    def swing(self) -> NDArray:
        """Minimum and maximum angle per axis [rad], shape ``(len(axes), 2)``.

        The base implementation samples one period densely, with the breakpoints;
        laws with a closed form override it.
        """
        if not math.isfinite(self.period):
            a = self.angles(np.zeros(1))[:, 0]
            return np.stack([a, a], axis=1)
        bp = self.breakpoints()
        t = np.union1d(np.linspace(0.0, self.period, 20001), bp)
        a = self.angles(t)
        return np.stack([a.min(axis=1), a.max(axis=1)], axis=1)

    def time_scales(self) -> list[tuple[str, float, str]]:
        """The intervals the law must be resolved over: ``(design key, duration [s],
        kind)``, kind ``"cycle"`` (a period, a turn, a sweep between reversals, a lag:
        the law changes through it) or ``"dwell"`` (a rest, which may be zero). See
        :func:`insdesign.models.rotation.check_resolution`. The base implementation gives the
        period, when finite, under :attr:`key`.
        """
        return [(self.key, float(self.period), "cycle")] if math.isfinite(self.period) \
            else []

    def describe(self) -> str:
        """One line naming the law and its parameters, with units."""
        return self.name

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self.describe()}>"



# ------------------------------------------------------------------ the registry

#: Design name -> law class, in the order of the ``rotation.law`` choices (the built-in
#: laws' in :data:`~insdesign.design.law_keys.LAW_KEYS`, then the others as registered).
#: Add a law with :func:`register_law`.
LAWS: dict[str, type[RotationLaw]] = {}


def register_law(cls: type[RotationLaw]) -> type[RotationLaw]:
    """Register a law class under its :attr:`~RotationLaw.name` (a class decorator).

    The class must derive from :class:`RotationLaw`, implement
    :meth:`~RotationLaw.from_design`, and declare its design keys in
    :attr:`~RotationLaw.fields`. A key that another registered law also reads must be
    declared with the same :class:`~insdesign.design.schema.Field` (share the object). A
    law with :attr:`~RotationLaw.variants` is tuned by the optimiser when
    :mod:`insdesign.optimization.registry` has a family for each of them.

    Examples
    --------
    >>> import numpy as np
    >>> from insdesign.models.rotation import LAWS, RotationLaw, register_law
    >>> from insdesign.design.schema import quantity
    >>> @register_law
    ... class Still(RotationLaw):
    ...     name = "still-example"
    ...     fields = {"hold": quantity("s", "1 s", doc="how long to hold")}
    ...     @classmethod
    ...     def from_design(cls, design):
    ...         return cls()
    ...     def _evaluate(self, t):
    ...         z = np.zeros((1, t.size))
    ...         return z, z, z
    >>> "still-example" in LAWS
    True
    >>> del LAWS["still-example"]

    Raises
    ------
    ArgumentError
        If the class is not a law, its name is taken by another class, a field is not a
        :class:`~insdesign.design.schema.Field`, a required key has no field, a shared key
        is declared differently, or a variant is not a
        :class:`~insdesign.design.law_keys.Variant` of the law's keys.
    """
    if not (isinstance(cls, type) and issubclass(cls, RotationLaw)):
        raise ArgumentError(f"register_law takes a RotationLaw subclass, got {cls!r}")
    name = cls.name
    if not isinstance(name, str) or not name or name == RotationLaw.name:
        raise ArgumentError(f"{cls.__name__}.name must be the law's design name "
                            f"(rotation.law = \"...\"), got {name!r}")
    if LAWS.get(name, cls) is not cls:
        raise ArgumentError(f"the rotation law name {name!r} is taken by "
                            f"{LAWS[name].__qualname__}; choose another name")
    if cls.from_design.__func__ is RotationLaw.from_design.__func__:
        raise ArgumentError(f"{cls.__name__} must implement the classmethod from_design")
    register_keys(LawKeys(name, cls.fields, tuple(cls.required),
                          None if cls.check_design.__func__ is RotationLaw.check_design.__func__
                          else cls.check_design, tuple(cls.variants)))
    LAWS[name] = cls
    # the registry's order is that of the keys (the rotation.law choices), whatever the
    # order the law modules are imported in
    order = {n: i for i, n in enumerate(LAW_KEYS)}
    for n in sorted(LAWS, key=lambda n: order.get(n, len(order))):
        LAWS[n] = LAWS.pop(n)
    return cls


def _default_first() -> list[type[RotationLaw]]:
    """The registered law classes, the default law first, then in registration order."""
    first = [LAWS[DEFAULT_LAW]] if DEFAULT_LAW in LAWS else []
    return first + [c for n, c in LAWS.items() if n != DEFAULT_LAW]


def optimizable_laws() -> tuple[str, ...]:
    """Names of the registered laws that the optimiser can tune, the default law first."""
    return tuple(c.name for c in _default_first() if c.variants)
