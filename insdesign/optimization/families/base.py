"""The base of the optimiser's law families: a family's variables, box, law, peaks and grids.

A family (:class:`Family`) is one variant of a law of the registry
(:data:`insdesign.models.rotation.LAWS`; the law class declares its variants, the design
keys each tunes and the axes it drives): it maps its decision variables ``x`` (SI) to a
:class:`insdesign.models.rotation.RotationLaw` of that class (:meth:`Family.law`; the
objective evaluates the law itself, so the optimiser, the covariance engine and the
simulation see the same table angles), to the peaks that the turntable limits bound, as
closed forms that CasADi can differentiate (:meth:`Family.peaks`), and gives its search
box, its coarse scan (the global stage) and its dense grid (the certificate).

The torque of each axis is the law's own (``J q'' + b q' + T_c``, with the outer axis'
inertia at its largest over the inner angles it turns at) plus the bound of the vehicle's
and the coupling terms (:func:`insdesign.models.turntable.vehicle_torque_bounds`), so a law
that meets the constraint meets the limit at every manoeuvre and phase.

With heading isolation (``rotation.heading_isolation = "on"``) the inner axis also takes
out the vehicle's yaw: its rate, swing and friction grow by the yaw's, its inertial
torque loses the yaw acceleration (:mod:`insdesign.models.rotation.isolation`).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.design.law_keys import Variant
from insdesign.models.rotation import LAWS, RotationLaw
from insdesign.models.rotation.isolation import HeadingHistory, HeadingIsolated
from insdesign.models.turntable import Turntable, VehicleMotion, vehicle_torque_bounds


def _casadi():
    import casadi
    return casadi


def _is_symbolic(v) -> bool:
    """Whether ``v`` is a CasADi expression (without importing CasADi for numbers)."""
    ca = sys.modules.get("casadi")
    return ca is not None and isinstance(v, (ca.MX, ca.SX, ca.DM))


def sqrt_of(*args):
    """The square root for expressions of ``args``: CasADi's when one of them is a CasADi
    expression, else numpy's."""
    return _casadi().sqrt if any(_is_symbolic(a) for a in args) else np.sqrt


def num_max(v) -> float:
    """Largest entry of a numeric peak (float, DM, or a list/array of them)."""
    if isinstance(v, (list, tuple)):
        return max(num_max(e) for e in v)
    if isinstance(v, np.ndarray) and v.dtype == object:
        return max(num_max(e) for e in v.ravel())
    if _is_symbolic(v):
        v = _casadi().DM(v)
    return float(np.max(np.asarray(v, float)))


class Family:
    """Parametrisation of one law family: variables, bounds, law, peaks, grids.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose mission duration sizes the box (e.g. periods up to a quarter
        of it) and whose ``rotation.axis`` is the axis of a single-axis family.
    tt : Turntable
        The turntable whose inertia and friction enter the peaks and whose cable range
        bounds the amplitudes.
    motion : VehicleMotion or None
        The vehicle's manoeuvres (their torques enter the torque constraint).
    bounds : dict, optional
        Variable -> (lo, hi) in SI, or a scalar to fix it.
    heading : HeadingHistory, optional
        The vehicle's heading, for a heading-isolated family.
    option : str, optional
        The discrete choice (indexing scheme).
    step : float, optional
        The objective's time step [s]; default ``analysis.covariance_step``. Turns and
        ramps of the family's laws last at least 8 steps, so that the objective resolves
        them.

    Attributes
    ----------
    name : str
        Family name (:data:`~insdesign.optimization.registry.FAMILIES`): a variant of its
        law (:attr:`variant`).
    law_name : str
        The name of the family's law in :data:`insdesign.models.rotation.LAWS`.
    variant : Variant
        The law's :class:`~insdesign.design.law_keys.Variant` that the family is: the
        design keys it tunes (the decision variables, unless the family names its own)
        and the axes it drives.
    axes : tuple of str
        The turntable axes the family's laws drive.
    variables : tuple of str
        Decision variables (SI units in :attr:`units`).
    isolated : bool
        Heading-isolated (the inner axis in the navigation frame).
    """

    name = ""
    law_name = ""
    variant: Variant | None = None
    variables: tuple = ()
    units: dict = {}
    simultaneous = True         # both axes turn at once (False: indexing)

    def __init_subclass__(cls, **kwargs):
        """A family of a law: its :attr:`variant` from the law registry (the law and the
        variant must be registered), its variables the variant's keys unless it names its
        own."""
        super().__init_subclass__(**kwargs)
        if not cls.law_name:
            return
        law = LAWS.get(cls.law_name)
        variants = {v.name: v for v in (law.variants if law is not None else ())}
        if cls.name not in variants:
            raise ArgumentError(f"family {cls.__qualname__}: {cls.name!r} is not a variant "
                                f"of a registered law {cls.law_name!r} (its variants: "
                                f"{', '.join(variants) or 'none'})")
        cls.variant = variants[cls.name]
        if "variables" not in vars(cls):
            cls.variables = cls.variant.keys

    @classmethod
    def law_class(cls) -> type[RotationLaw]:
        """The class of the family's laws (:data:`insdesign.models.rotation.LAWS`)."""
        return LAWS[cls.law_name]

    @classmethod
    def options(cls) -> tuple:
        """The family's discrete options (none by default: ``(None,)``)."""
        return (None,)

    def __init__(self, design, tt: Turntable, motion: VehicleMotion | None = None,
                 bounds: dict | None = None, heading: HeadingHistory | None = None,
                 option: str | None = None, step: float | None = None):
        self.design, self.tt, self.motion = design, tt, motion
        self.option = option
        #: The objective's time step [s] (default ``analysis.covariance_step``): turns and
        #: ramps last at least 8 of them.
        self.step = float(design.analysis.covariance_step if step is None else step)
        self.heading = heading
        self.isolated = heading is not None
        self.axes = self._axes()
        if self.isolated and "z" not in self.axes:
            raise DesignError(f"heading isolation turns the inner (z) axis; the {self.name} "
                              f"family on axis {', '.join(self.axes)} cannot take out the "
                              f"yaw", "rotation.heading_isolation")
        self.user_bounds = bounds or {}
        unknown = sorted(set(self.user_bounds) - set(self.variables))
        if unknown:
            raise DesignError(f"unknown variables {unknown} of the {self.name} family; its "
                              f"variables are {', '.join(self.variables)}", "bounds")
        self._iso = self._isolation_peaks() if self.isolated else None

    # ------------------------------------------------------------------ identity
    @property
    def label(self) -> str:
        """``name``, with the option and isolation: ``"indexing (4-position, heading-
        isolated)"``."""
        extra = [e for e in (self.option, "heading-isolated" if self.isolated else None)
                 if e]
        return self.name + (f" ({', '.join(extra)})" if extra else "")

    def _axes(self) -> tuple[str, ...]:
        return self.variant.axes or (self.design.rotation.axis,)

    # ------------------------------------------------------------------ box
    def scales(self) -> np.ndarray:
        """Scale of each variable (the NLP works on ``x / scale``)."""
        lo, hi = self.default_bounds()
        return np.maximum(np.abs(hi), 1e-3)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the variables (SI), with the user's bounds."""
        lo, hi = self.default_bounds()
        for i, v in enumerate(self.variables):
            if v in self.user_bounds:
                b = self.user_bounds[v]
                b = (b, b) if np.isscalar(b) else b
                lo[i], hi[i] = float(b[0]), float(b[1])
        return lo, hi

    def x_of_keys(self, values: dict) -> np.ndarray:
        """The decision variables of the law whose :attr:`variant` keys have ``values``
        (key -> SI value; all set): by default the values of :attr:`variables`.

        Parameters
        ----------
        values : dict
            ``[rotation]`` key of the variant -> its value [SI] (e.g. ``amplitude``
            [rad], ``period`` [s], ``rate`` [rad/s]).

        Returns
        -------
        ndarray
            ``x`` in the order of :attr:`variables` [SI, :attr:`units`].
        """
        return np.array([values[k] for k in self.variables], float)

    def report(self, x) -> dict:
        """The law's parameters (SI) from the decision variables.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        dict
            Variable -> value [SI], and ``scheme`` for a family with an option.
        """
        out = {k: float(v) for k, v in zip(self.variables, x)}
        if self.option:
            out["scheme"] = self.option
        return out

    # ------------------------------------------------------------------ the law
    def base_law(self, x):
        """The :class:`~insdesign.models.rotation.RotationLaw` of ``x`` before heading
        isolation (:meth:`law` adds it); each family implements it.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        RotationLaw
            A law of :meth:`law_class`.
        """
        raise NotImplementedError

    def law_keys(self, x) -> dict:
        """The ``[rotation]`` keys (and values with units) of the law of ``x``.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        dict
            Key -> its value as design-file text, e.g. ``{"period": '"60.0 s"'}``.
        """
        raise NotImplementedError

    def overrides(self, x) -> list[str]:
        """``KEY=VALUE`` overrides that make a design's own law the law of ``x``
        (``design.with_overrides(...)``; ``law_from_design`` then gives :meth:`law`).

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        list of str
            ``"rotation.KEY=VALUE"``, the keys of :meth:`law_keys` and
            ``heading_isolation``.
        """
        keys = dict(self.law_keys(np.asarray(x, float)))
        keys["heading_isolation"] = "on" if self.isolated else "off"
        return [f"rotation.{k}={v}" for k, v in keys.items()]

    def law(self, x):
        """The :class:`~insdesign.models.rotation.RotationLaw` of ``x`` (SI), heading-isolated
        when the family is.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        RotationLaw
            :meth:`base_law`, wrapped in
            :class:`~insdesign.models.rotation.isolation.HeadingIsolated` when the family
            is heading-isolated.
        """
        law = self.base_law(np.asarray(x, float))
        return HeadingIsolated(law, self.heading) if self.isolated else law

    # ------------------------------------------------------------------ grids
    def coarse(self) -> list[np.ndarray]:
        """The global stage's scan: a coarse grid of the box."""
        return self.grid(self.coarse_shape)

    def dense(self) -> list[np.ndarray]:
        """The certificate's dense grid of the box."""
        return self.grid(self.dense_shape)

    coarse_shape: tuple = ()
    dense_shape: tuple = ()
    log_scale: tuple = ()

    def cells(self) -> list:
        """The cell of each variable for the global stage's zoom and IPOPT's trust box:
        ``("log", ratio)`` or ``("lin", width)``, None for a fixed variable; by default
        one step of the coarse grid."""
        lo, hi = self.bounds()
        out = []
        for i, v in enumerate(self.variables):
            n = self.coarse_shape[i] if i < len(self.coarse_shape) else 2
            if hi[i] <= lo[i] or n <= 1:
                out.append(None)
            elif v in self.log_scale and lo[i] > 0:
                out.append(("log", (hi[i] / lo[i]) ** (1.0 / (n - 1))))
            else:
                out.append(("lin", (hi[i] - lo[i]) / (n - 1)))
        return out

    #: IPOPT's trust cells: ``("log", ratio)`` or ``("lin", width)`` per variable (None:
    #: a quarter of the coarse cell), about the scale on which the objective ripples
    trust: tuple = ()

    def trust_cells(self) -> list:
        """The cell of each variable for IPOPT's trust box (see :attr:`trust`)."""
        lo, hi = self.bounds()
        out = []
        for i, c in enumerate(self.cells()):
            t = self.trust[i] if i < len(self.trust) else None
            if c is None:
                out.append(None)
            elif t is not None:
                out.append(t)
            else:
                out.append((c[0], c[1] ** 0.25 if c[0] == "log" else c[1] / 4))
        return out

    def grid(self, shape) -> list[np.ndarray]:
        """A tensor grid of the box, ``shape[i]`` points on variable ``i`` (log-spaced
        for the variables in :attr:`log_scale`).

        Parameters
        ----------
        shape : sequence of int
            Points per variable, in the order of :attr:`variables` (e.g.
            :attr:`coarse_shape`, :attr:`dense_shape`). A fixed variable takes its
            value; a free one with ``shape[i] <= 1`` its lower bound.

        Returns
        -------
        list of ndarray
            The grid's points ``x`` [SI], ``prod(shape)`` of them.
        """
        lo, hi = self.bounds()
        axes = []
        for i, n in enumerate(shape):
            if hi[i] <= lo[i] or n <= 1:
                axes.append(np.array([0.5 * (lo[i] + hi[i]) if n > 1 else hi[i]
                                      if hi[i] <= lo[i] else lo[i]]))
            elif self.variables[i] in self.log_scale and lo[i] > 0:
                axes.append(np.geomspace(lo[i], hi[i], n))
            else:
                axes.append(np.linspace(lo[i], hi[i], n))
        mesh = np.meshgrid(*axes, indexing="ij")
        return [np.array(p) for p in np.stack([m.ravel() for m in mesh], 1)]

    # ------------------------------------------------------------------ peaks
    def law_peaks(self, x) -> dict:
        """The law's own peaks on a still vehicle: ``(limit, axis) -> expression``
        (torque, rate, power, angle_range), and, for a family that turns both axes at
        once, ``("acceleration", "x")`` (the outer axis' peak acceleration [rad/s^2],
        which :meth:`peaks` takes for the coupling of heading isolation); each family
        implements it.

        Parameters
        ----------
        x : array_like or casadi.MX
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`]: numbers, or the NLP's CasADi symbols.

        Returns
        -------
        dict
            ``(limit, axis) -> expression``: torque [N*m], rate [rad/s], power [W],
            angle_range [rad] (numbers or CasADi expressions of ``x``).
        """
        raise NotImplementedError

    def peaks(self, x) -> dict:
        """Peaks that the turntable limits bound, ``(limit, axis) -> expression`` (a
        number, a CasADi expression of ``x``, or a list of them): the law's own, plus the
        bounds of the vehicle's and the coupling terms, and the cost of heading
        isolation.

        Parameters
        ----------
        x : array_like or casadi.MX
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`]: numbers, or the NLP's CasADi symbols.

        Returns
        -------
        dict
            ``(limit, axis) -> expression``: torque [N*m], rate [rad/s], power [W],
            angle_range [rad], each bounded by the turntable's limit of that name.
        """
        pk = self.law_peaks(x)
        acc_x = pk.pop(("acceleration", "x"), 0.0)
        dual = "x" in self.axes
        rx = pk.get(("rate", "x"), 0.0)
        d = self._iso
        if d is not None:
            # the inner axis also takes out the yaw: alpha = alpha_cmd + cos(beta) dpsi
            pk[("rate", "z")] = pk[("rate", "z")] + d["rate"] + (rx * d["swing"] if dual
                                                                 else 0.0)
            pk[("angle_range", "z")] = pk[("angle_range", "z")] + d["span"]
        rz = pk.get(("rate", "z"), 0.0)
        add = vehicle_torque_bounds(self.tt, self.motion, self.axes, rz, rx,
                                    self.simultaneous)
        if d is not None:
            I = self.tt.principal_inertia
            b = self.tt.axis("z")["viscous_friction"]
            if not dual:
                # I_z (psi'' + omega_dot_z) replaces I_z omega_dot_z: the block no longer
                # follows the yaw; the friction sees the yaw rate
                add["z"] = d["resid"] + b * d["rate"]
            else:
                add["z"] = (I[2] * (d["resid_dual"] + 2 * rx * d["rate"]
                                    + (rx * rx + acc_x) * d["swing"] + rx * d["w_yz"])
                            + abs(I[1] - I[0]) * (rx + d["w"]) ** 2 / 2
                            + b * (d["rate"] + rx * d["swing"]))
        for ax in self.axes:
            tq = pk[("torque", ax)]
            pk[("torque", ax)] = [e + add[ax] for e in tq] if isinstance(tq, list) \
                else tq + add[ax]
            pw = pk.get(("power", ax))
            if pw is not None:
                extra = add[ax] * pk[("rate", ax)]
                pk[("power", ax)] = [e + extra for e in pw] if isinstance(pw, list) \
                    else pw + extra
        return pk

    def _isolation_peaks(self) -> dict:
        """Peaks of the heading terms over the mission (yaw rate [rad/s], the largest
        heading change and its span [rad]) and the inner axis' torque bounds of the
        isolated law [N*m, or rad/s^2 for ``resid_dual``]."""
        dur = self.heading.duration
        t = np.linspace(0.0, dur, int(min(200_000, max(2000, dur / 0.25))))
        d, dd, _ = self.heading(t)
        I = self.tt.principal_inertia
        out = {"rate": float(np.max(np.abs(dd))), "swing": float(np.max(np.abs(d))),
               "span": float(np.ptp(d)), "resid": 0.0, "resid_dual": 0.0, "w_yz": 0.0,
               "w": 0.0}
        m = self.motion
        if m is not None and m.t.size:
            _, dd_m, ddd_m = self.heading(m.t)
            wd, w = m.omega_dot_ib_b, m.omega_ib_b
            out["rate"] = max(out["rate"], float(np.max(np.abs(dd_m))))
            out["resid"] = float(np.max(I[2] * np.abs(ddd_m + wd[:, 2]) + abs(I[1] - I[0])
                                        * (w[:, 0] ** 2 + w[:, 1] ** 2) / 2))
            out["resid_dual"] = float(np.max(np.abs(ddd_m + wd[:, 2]) + np.abs(wd[:, 1])))
            out["w_yz"] = float(np.max(np.hypot(w[:, 1], w[:, 2])))
            out["w"] = m.peak_rate
        return out

    def shape(self, x) -> dict:
        """Constraints of the family's own (``name -> expression <= 1``), beyond its box
        and the turntable's limits; none by default.

        Parameters
        ----------
        x : array_like or casadi.MX
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`]: numbers, or the NLP's CasADi symbols.

        Returns
        -------
        dict
            Constraint name -> expression [1], met when at most 1.
        """
        return {}

    def feasible(self, x, limits: dict) -> bool:
        """Whether ``x`` meets every limit (``(limit, axis) -> value``) and the family's
        shape constraints numerically.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].
        limits : dict
            ``(limit, axis) -> value`` [SI] (:meth:`RotationProblem.limits
            <insdesign.optimization.RotationProblem.limits>`); a missing or infinite
            limit is not checked.

        Returns
        -------
        bool
            True when every peak (:meth:`peaks`) is within its limit and every
            :meth:`shape` constraint at most 1, to a relative 1e-9.
        """
        x = np.asarray(x, float)
        if any(num_max(e) > 1 + 1e-9 for e in self.shape(x).values()):
            return False
        for key, expr in self.peaks(x).items():
            lim = limits.get(key)
            if lim is None or not math.isfinite(lim):
                continue
            if num_max(expr) > lim * (1 + 1e-9):
                return False
        return True

    def mean_rate(self, x) -> float:
        """Mean table rate [rad/s] (the largest over the axes), for the least-wear pick;
        each family implements it.

        Parameters
        ----------
        x : array_like
            The decision variables, in the order of :attr:`variables` [SI,
            :attr:`units`].

        Returns
        -------
        float
            The mean of ``|rate|`` over a period [rad/s], the largest over the axes.
        """
        raise NotImplementedError

    def least_demanding(self) -> tuple[dict, dict]:
        """The family's least demanding law within the bounds that still cancels the
        mean projection of the horizontal biases (eq. 11): ``(need, law)`` with
        ``need`` ``(limit, axis) -> value`` [SI] and the law's parameters (SI)."""
        raise NotImplementedError
