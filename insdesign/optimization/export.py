"""Take the optimum home: the design with the optimiser's law, as a design file.

``insdesign optimize ... --write-design PATH`` writes the design it optimised with the
chosen law in ``[rotation]`` (every family; the free-form law as a ``tabulated`` law of
its knots, ``rotation.sample_times`` / ``rotation.sample_angles`` / ``rotation.period``),
whole or not at all, with 12 significant digits of every quantity so that the written
law is the optimiser's to about 1e-12. ``insdesign check --strict``, ``covariance`` and
``report`` read it as they read any design.
"""

from __future__ import annotations

from pathlib import Path

from insdesign.core.errors import DesignError

__all__ = ["optimum_overrides", "write_design", "DIGITS"]

#: Significant digits of the quantities of a written design.
DIGITS = 12


def optimum_overrides(design, opt) -> list[str]:
    """``KEY=VALUE`` overrides that make ``design``'s own law the law of ``opt`` (a
    :class:`~insdesign.optimization.RotationOptimum` of any family)."""
    if opt.family == "freeform":
        ff = opt.freeform
        times = ", ".join(f'"{t!r} s"' for t in ff["knot_times"])
        angles = ", ".join(f'"{a!r} rad"' for a in ff["knot_angles"])
        keys = {"law": "tabulated", "axis": ff["axis"], "period": f'"{ff["period"]!r} s"',
                "sample_times": f"[{times}]", "sample_angles": f"[{angles}]",
                "heading_isolation": "off"}
    else:
        from insdesign.models.turntable import Turntable
        from insdesign.optimization.families import make_family
        fam = make_family(opt.family, design, Turntable.from_design(design),
                          option=opt.option)
        keys = dict(fam.law_keys(opt.x_vector))
        keys["heading_isolation"] = "on" if opt.isolated else "off"
    return [f"rotation.{k}={v}" for k, v in keys.items()]


def write_design(design, opt, path: str | Path):
    """Write ``design`` with the law of ``opt`` to ``path`` (TOML, atomically).

    Returns
    -------
    insdesign.design.Design
        The written design, loaded back from ``path``.

    Raises
    ------
    DesignError
        When ``opt`` has no law (a failed solve), or ``path`` cannot be written (key
        ``--write-design``; nothing is written then).
    """
    from insdesign.core.files import write_text_atomic
    from insdesign.design import load_design
    from insdesign.models.check import check_design
    if opt.get("law") is None:
        raise DesignError(f"the optimum has no law to write (status {opt.status}: "
                          f"{opt.message})", "--write-design")
    new = design.with_overrides(optimum_overrides(design, opt))
    head = (f"# {opt.label} optimum of insdesign optimize: objective {opt.objective:.6g} m "
            f"({opt.objective_kind}); design {design.source}\n")
    p = Path(path)
    if p.is_dir():
        raise DesignError(f"{str(path)!r} is a directory; give a file name",
                          "--write-design")
    try:
        write_text_atomic(p, head + new.to_toml(DIGITS))
    except OSError as exc:
        raise DesignError(f"cannot write {str(path)!r}: {exc.strerror or exc}; nothing "
                          f"was written", "--write-design") from None
    written = load_design(p)
    check_design(written)
    return written
