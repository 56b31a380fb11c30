"""Study: best achievable navigation error against the turntable's torque limit and inertia.

For each law family of :mod:`insdesign.optimization` (the design's axes: sinusoidal,
trapezoidal reversing and indexing on the vertical axis, their dual-axis variants on slip
rings) the optimum is re-solved along a sweep of the motor torque limit and of the
inertia: one Pareto curve per family, which can only improve as the limit is relaxed
(each point starts from the previous optimum and keeps it if its own solve ends worse).
Two designs are swept: the built-in heavy-block example (a torque-limited indexing
design) and the default design. The study also tabulates how the optimum amplitude
leaves the J0 zero as the period grows (constant horizontal biases only), and compares
the error-optimal free-form law with the best sinusoid on the same limits.

Writes ``turntable_sizing.json`` and ``turntable_sizing.png`` under ``reports/studies/``.

    python studies/turntable_sizing.py [--fast]

``--fast`` (a 1-h mission, the heavy block's indexing family, 3 points of the torque
curve) finishes in well under a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paths import output, save_figure  # noqa: E402

from insdesign import __version__  # noqa: E402
from insdesign.analyses.modulation import J0_ZERO  # noqa: E402
from insdesign.analyses.objective import NavigationObjective  # noqa: E402
from insdesign.core.errors import InfeasibleDesignError  # noqa: E402
from insdesign.core.files import to_jsonable, write_text_atomic  # noqa: E402
from insdesign.design import load_design  # noqa: E402
from insdesign.optimization import RotationProblem, freeform_law, optimize_rotation, pareto_curve
from insdesign.presentation.optimum import relaxing_buys  # noqa: E402

DEG = math.pi / 180


def j0_shift(fast: bool) -> list[dict]:
    """Optimum amplitude against a fixed period, constant horizontal gyro biases only."""
    d = load_design(overrides=['mission.profile=stationary', 'mission.segments=[]',
                               'imu.gyro.bias=["0.05 deg/h","0.05 deg/h","0 deg/h"]']
                    + (['mission.duration=1 h'] if fast else []))
    ob = NavigationObjective(d, sources=["gyro.bias"])
    rows = []
    for T in ((60, 300, 900) if fast else (30, 60, 120, 300, 600, 1200, 2400, 3600)):
        try:
            r = optimize_rotation(d, "sinusoidal", objective=ob, bounds={"period": float(T)},
                                  max_rate=1.0)
        except Exception as exc:  # keep the row, with its reason
            rows.append({"period": T, "status": str(exc)})
            continue
        rows.append({"period": T, "amplitude": r.x["amplitude"],
                     "shift_deg": (r.x["amplitude"] - J0_ZERO) / DEG,
                     "objective": r.objective, "status": r.solver_status})
    return rows


def sweeps(design, families, n, label, sources=None, inertia=True):
    ob = NavigationObjective(design, sources=sources)
    out = {"label": label, "families": {}}
    for fam in families:
        try:
            prob = RotationProblem(design, fam, ob)
            best = prob.solve()
        except InfeasibleDesignError as exc:
            out["families"][fam] = {"infeasible": str(exc)}
            continue
        base = prob.tt.axis(prob.axes[0])
        tq = base["max_torque"] * np.geomspace(0.5, 4.0, n)
        J = base["inertia"] * np.geomspace(0.25, 2.0, n)
        c_t = pareto_curve(design, "max_torque", tq, problem=prob)
        c_j = pareto_curve(design, "inertia", J, problem=prob) if inertia else None
        out["families"][fam] = {"label": best.label, "torque": c_t.to_dict(),
                                "inertia": None if c_j is None else c_j.to_dict(),
                                "optimum": {"x": best.x, "objective": best.objective,
                                            "status": best.status,
                                            "solver_status": best.solver_status,
                                            "active_constraints": best.active_constraints,
                                            "buys": relaxing_buys(best), "peaks": best.peaks}}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="a small run in well under a minute")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    fast = args.fast
    n = 3 if fast else 8
    short = ['mission.duration=1 h', 'mission.segments=[]'] if fast else []
    families = ("indexing",) if fast else (
        "sinusoidal", "trapezoidal-reversing", "indexing", "sinusoidal-dual",
        "indexing-dual")
    slip = ["turntable.angle_range=unlimited"]
    designs = [(load_design("heavy-block", overrides=short), "heavy-block example", None)]
    if not fast:
        designs.append((load_design(overrides=slip), "default design on slip rings", None))
    results = {"insdesign": __version__, "fast": fast, "seed": None,
               "j0_shift": j0_shift(fast),
               "designs": [dict(sweeps(d, families, n, label, src, inertia=not fast),
                                digest=d.digest(), objective=NavigationObjective(d).kind,
                                sources=src or "all")
                           for d, label, src in designs]}
    ff = freeform_law(load_design(overrides=short + slip), evaluate=False)
    results["freeform"] = {k: ff[k] for k in ("period", "peaks", "objective", "status",
                                              "sinusoid", "gain", "knot_angles")}
    results["elapsed_s"] = time.perf_counter() - t0
    results["units"] = {"values": "N*m (torque) or kg*m^2 (inertia)", "objective": "m",
                        "period": "s", "amplitude": "rad", "shift_deg": "deg",
                        "peak_torque": "N*m", "mean_rate": "rad/s", "gain": "m",
                        "knot_angles": "rad", "peaks": "N*m, rad/s, W, rad (margin 1)"}
    path = output("turntable_sizing.json")
    write_text_atomic(path, json.dumps(to_jsonable(results), indent=1))
    _figure(results, output("turntable_sizing.png"))
    # ---- the readable summary
    print(f"turntable sizing study ({'fast' if fast else 'full'}), "
          f"{results['elapsed_s']:.1f} s -> {path}")
    print("optimum amplitude against the period (constant horizontal gyro biases only):")
    for r in results["j0_shift"]:
        if "amplitude" in r:
            print(f"  T = {r['period']:6g} s: {r['amplitude'] / DEG:8.3f} deg "
                  f"({r['shift_deg']:+.3f} deg from the J0 zero 137.79 deg)")
    for des in results["designs"]:
        print(f"{des['label']} (objective {des['objective']}):")
        for fam, v in des["families"].items():
            if "infeasible" in v:
                print(f"  {fam:<22} infeasible: {v['infeasible']}")
                continue
            o = v["optimum"]
            xs = ", ".join(f"{k} {val:.4g}" if not isinstance(val, str) else f"{k} {val}"
                           for k, val in o["x"].items())
            print(f"  {v['label']:<34} best {o['objective']:9.1f} m ({o['solver_status']}; "
                  f"{xs}; active: {', '.join(o['active_constraints']) or 'none'})")
            for what in ("torque", "inertia"):
                c = v[what]
                if c is None:
                    continue
                vals = " ".join(f"{x:.3g}:{y:.0f}" for x, y in zip(c["values"], c["objective"]))
                print(f"    vs {what} [{c['units']['values']}: m] {vals}")
    f = results["freeform"]
    print(f"error-optimal free-form law: T = {f['period']:.2f} s, peak torque "
          f"{f['peaks']['torque']:.3g} N*m, sigma {f['objective']:.1f} m; best sinusoid "
          f"(amplitude {np.degrees(f['sinusoid']['amplitude']):.2f} deg, T = "
          f"{f['sinusoid']['period']:.2f} s) sigma {f['sinusoid']['objective']:.1f} m; "
          f"gain {f['gain']:.1f} m")
    return 0


def _figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for des, ls in zip(results["designs"], ("-", "--", ":")):
        for fam, v in des["families"].items():
            if "infeasible" in v:
                continue
            for ax, what in zip(axes, ("torque", "inertia")):
                c = v[what]
                if c is None:
                    continue
                y = np.array([float(o) for o in c["objective"]])   # "nan" from the JSON
                ax.semilogx(np.array(c["values"], float), y, ls, marker="o", ms=3,
                            label=f"{v['label']}, {des['label']}")
    axes[0].set_xlabel("motor torque limit [N*m]")
    axes[1].set_xlabel("inertia [kg*m^2]")
    for ax in axes:
        ax.set_ylabel("best objective (horizontal sigma statistic) [m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=6)
    fig.suptitle(f"turntable sizing (insdesign {results['insdesign']})", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path.name)


if __name__ == "__main__":
    sys.exit(main())
