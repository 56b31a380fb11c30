"""The global stage's grids: cells, local zoom grids, basins, the feasibility search of the
whole box, IPOPT's trust box and the spacing records a result states
(:mod:`insdesign.optimization.problem`)."""

from __future__ import annotations

import math

import numpy as np

from insdesign.optimization.families.base import Family

#: Zoom levels of the global stage: around its best basins, local grids of half the
#: previous cell (5 points a variable for up to two variables, else 3).
ZOOM_LEVELS = 2
#: Basins zoomed on at each level.
ZOOM_BASINS = (2, 1)
#: Half-width of IPOPT's box around its start, in the family's trust cells: the global
#: stage picks the basin, IPOPT refines within it (the landscape is multimodal in the
#: period: the table's phase at each manoeuvre and at the end).
TRUST_CELLS = 1.5
#: Points of the feasibility search over the whole box when no point of the coarse scan
#: meets the limits (about this many in all, spread over the free variables).
FEASIBILITY_BUDGET = 400


def _cells(fam: Family, lo, hi) -> list:
    """The family's cells (:meth:`~insdesign.optimization.families.base.Family.cells`)."""
    return fam.cells()


def _around(x0, cells, frac: float, lo, hi, points: int) -> list[np.ndarray]:
    """A local grid of ``points`` a variable within ``frac`` cells of ``x0``."""
    axes = []
    for i, c in enumerate(cells):
        if c is None:
            axes.append(np.array([x0[i]]))
            continue
        u = np.linspace(-frac, frac, points)
        vals = x0[i] * c[1] ** u if c[0] == "log" else x0[i] + u * c[1]
        axes.append(np.unique(np.clip(vals, lo[i], hi[i])))
    mesh = np.meshgrid(*axes, indexing="ij")
    return [np.array(p) for p in np.stack([m.ravel() for m in mesh], 1)]


def _zoom(fam: Family, lim: dict, pts, vals, lo, hi, sigmas):
    """The global stage's zoom: around the best points in distinct basins, local grids
    of half the previous cell, :data:`ZOOM_LEVELS` times. Returns the points, their
    objectives and the finest spacing reached (:func:`_spacing`'s records)."""
    cells = _cells(fam, lo, hi)
    free = sum(c is not None for c in cells)
    n = 5 if free <= 2 else 3
    pts, vals = list(pts), np.asarray(vals, float)
    frac, fine = 1.0, 1.0
    for level in range(ZOOM_LEVELS):
        k = ZOOM_BASINS[min(level, len(ZOOM_BASINS) - 1)]
        new = []
        for i in _basins(pts, vals, lo, hi, fam, k):
            new += [p for p in _around(pts[i], cells, frac, lo, hi, n)
                    if fam.feasible(p, lim)]
        if not new:
            break
        pts += new
        vals = np.concatenate([vals, sigmas(new)])
        fine = 2 * frac / (n - 1)
        frac *= 2.0 / (n - 1)
    return pts, vals, _spacing(fam, None, fine)


def _spacing(fam: Family, shape, fraction: float = 1.0) -> list[dict]:
    """The grid spacing of each free variable: ``variable``, ``scale`` (``"log"``: the
    step is a ratio, ``step`` its excess over 1; ``"lin"``: ``step`` in the variable's SI
    unit). ``shape`` None: the family's cells (the coarse scan) times ``fraction``."""
    lo, hi = fam.bounds()
    out = []
    for i, v in enumerate(fam.variables):
        if hi[i] <= lo[i]:
            continue
        if shape is None:
            c = fam.cells()[i]
            if c is None:
                continue
            kind, step = c
        else:
            n = shape[i] if i < len(shape) else 2
            if n <= 1:
                continue
            if v in fam.log_scale and lo[i] > 0:
                kind, step = "log", (hi[i] / lo[i]) ** (1.0 / (n - 1))
            else:
                kind, step = "lin", (hi[i] - lo[i]) / (n - 1)
        if kind == "log":
            out.append({"variable": v, "scale": "log",
                        "step": float(step ** fraction - 1.0), "unit": "1"})
        else:
            out.append({"variable": v, "scale": "lin", "step": float(step * fraction),
                        "unit": fam.units.get(v, "1")})
    return out


def _trust_box(fam: Family, x0, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The global box cut to :data:`TRUST_CELLS` trust cells around ``x0``
    (:meth:`~insdesign.optimization.families.base.Family.trust_cells`: log cells for the family's
    log-scaled variables)."""
    a, b = lo.copy(), hi.copy()
    for i, c in enumerate(fam.trust_cells()):
        if c is None:
            continue
        if c[0] == "log":
            r = c[1] ** TRUST_CELLS
            a[i], b[i] = max(lo[i], x0[i] / r), min(hi[i], x0[i] * r)
        else:
            r = TRUST_CELLS * c[1]
            a[i], b[i] = max(lo[i], x0[i] - r), min(hi[i], x0[i] + r)
    return a, b


def _basins(pts, vals, lo, hi, fam: Family, k: int) -> list[int]:
    """The indices of the ``k`` best points in distinct basins: a point is skipped when
    it lies within 1.5 grid cells (in the normalised, log where the family's scale is
    log, coordinates) of a better one already picked."""
    X = np.array(pts, float)
    u = np.zeros_like(X)
    shape = fam.coarse_shape
    for i, v in enumerate(fam.variables):
        a, b = lo[i], hi[i]
        if v in fam.log_scale and a > 0:
            u[:, i] = np.log(np.maximum(X[:, i], a) / a) / max(math.log(b / a), 1e-12)
        else:
            u[:, i] = (X[:, i] - a) / max(b - a, 1e-12)
        n = shape[i] if i < len(shape) else 2
        u[:, i] *= max(n - 1, 1)
    order = np.argsort(vals)
    picked: list[int] = []
    for i in order:
        if all(np.max(np.abs(u[i] - u[j])) > 1.5 for j in picked):
            picked.append(int(i))
        if len(picked) == k:
            break
    return picked


def feasible_points(fam: Family, lim: dict) -> list[np.ndarray]:
    """Feasibility over the whole box: a grid of about :data:`FEASIBILITY_BUDGET` points
    (log-spaced where the family's scale is), every one of its points kept that meets the
    limits ``(limit, axis) -> value``."""
    lo, hi = fam.bounds()
    free = sum(h > l for l, h in zip(lo, hi))
    n = max(3, int(round(FEASIBILITY_BUDGET ** (1.0 / max(free, 1)))))
    axes = []
    for i, v in enumerate(fam.variables):
        if hi[i] <= lo[i]:
            axes.append(np.array([lo[i]]))
        elif lo[i] > 0 and (v in fam.log_scale or hi[i] / lo[i] > 10):
            axes.append(np.geomspace(lo[i], hi[i], n))
        else:
            axes.append(np.linspace(lo[i], hi[i], n))
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = [np.array(p) for p in np.stack([m.ravel() for m in mesh], 1)]
    return [p for p in pts if fam.feasible(p, lim)]
