"""The objective as a CasADi :class:`~casadi.Callback` for IPOPT: ``sigma(z) / sigma_ref``
of the scaled variables, cached, with a batched central-difference gradient and an
evaluation budget per run (:mod:`insdesign.optimization.nlp`)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

#: Relative step of the central differences of the objective (scaled variables).
FD_STEP = 1e-5


class _Objective(ca.Callback):
    """``sigma(z) / sigma_ref`` of the scaled variables ``z``, with a batched central
    difference gradient (:class:`_Gradient`)."""

    def __init__(self, fn, n: int, lo, hi, budget: int | None = None):
        ca.Callback.__init__(self)
        self.fn, self.n = fn, n
        self.budget, self.spent = budget, False
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)
        self.cache: dict = {}
        self.evaluations = 0
        self._jac = None
        self.construct("objective", {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(1, 1)

    def values(self, zs) -> np.ndarray:
        """Objective at several points, from the cache or in one batch."""
        keys = [np.asarray(z, float).tobytes() for z in zs]
        todo = [i for i, k in enumerate(keys) if k not in self.cache]
        if todo and self.budget is not None and self.evaluations + len(todo) > self.budget:
            # the run's evaluation budget is spent: NaN stops IPOPT
            # (Invalid_Number_Detected); its last iterate is kept when it is feasible
            # and better than the start
            self.spent = True
            return np.array([self.cache.get(k, math.nan) for k in keys])
        if todo:
            vals = self.fn([np.asarray(zs[i], float) for i in todo])
            self.evaluations += len(todo)
            for i, v in zip(todo, vals):
                self.cache[keys[i]] = float(v)
        if len(self.cache) > 4096:
            self.cache = {k: self.cache[k] for k in keys}
        return np.array([self.cache[k] for k in keys])

    def eval(self, arg):
        return [float(self.values([np.asarray(arg[0], float).ravel()])[0])]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _Gradient(self, name, opts)
        return self._jac


class _Gradient(ca.Callback):
    """Central differences of :class:`_Objective` (one-sided at a bound), one batch."""

    def __init__(self, parent: _Objective, name, opts):
        ca.Callback.__init__(self)
        self.parent = parent
        self.construct(name, {})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.parent.n, 1) if i == 0 else ca.Sparsity.dense(1, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(1, self.parent.n)

    def eval(self, arg):
        p = self.parent
        z = np.asarray(arg[0], float).ravel()
        pts, steps = [z], []
        for i in range(p.n):
            h = FD_STEP * max(1.0, abs(z[i]))
            up, dn = z.copy(), z.copy()
            a, b = min(h, max(p.hi[i] - z[i], 0.0)), min(h, max(z[i] - p.lo[i], 0.0))
            if a + b == 0:
                a = b = h
            up[i] += a
            dn[i] -= b
            pts += [up, dn]
            steps.append(a + b)
        v = p.values(pts)
        g = np.array([(v[1 + 2 * i] - v[2 + 2 * i]) / steps[i] for i in range(p.n)])
        return [ca.DM(g).T]


