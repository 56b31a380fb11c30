"""The nonlinear Monte Carlo (:class:`insdesign.analyses.montecarlo.NonlinearMonteCarloResult`) for
people: its statistics with their confidence, the comparison with the covariance, the
text of ``insdesign montecarlo`` and its ``--json`` object."""

from __future__ import annotations

from typing import Any

from insdesign.core.format import fmt, fmt_pct, fmt_seconds

#: Statistic code -> what a person reads.
STATISTIC_LABELS = {"cep50": "CEP50 (median)", "cep95": "CEP95 (95th percentile)",
                    "rms": "RMS"}


def interval_text(stat: dict, unit: str = "nmi") -> str:
    """``'1.23 nmi [1.01, 1.45]'``: a statistic and its confidence interval."""
    return (f"{fmt(stat['value'], unit)} [{fmt(stat['low'], unit, inf='inf')}, "
            f"{fmt(stat['high'], unit, inf='inf')}]")


def agreement_text(stats: dict) -> str:
    """Whether the covariance lies within the ensemble's sampling error, in words."""
    if "agrees" not in stats:
        return ("no covariance comparison: the nominal scenario's constant errors are "
                "not random")
    bad = [STATISTIC_LABELS.get(k, k) if k != "sigma_h" else "RMS (sigma_h)"
           for k, ok in stats["agrees"].items() if not ok]
    conf = fmt_pct(stats["final"]["cep50"]["confidence"])
    if not bad:
        return (f"the covariance agrees with the ensemble: its CEP, 95 % radius and "
                f"sigma_h lie within the {conf} confidence intervals")
    return (f"the covariance lies outside the {conf} confidence interval of: "
            f"{', '.join(bad)}")


def montecarlo_text(res: Any, design_name: str) -> str:
    """The text of ``insdesign montecarlo``."""
    s = res.settings
    st = res.statistics()
    ex = s["executor"]
    lines = [f"# nonlinear Monte Carlo of {design_name!r}: {res.runs} runs of "
             f"{fmt(res.t[-1], 'h')}, {s['law']}",
             f"# sensor errors: {s['error_scenario']} scenario; initial alignment: "
             f"{s['initial_alignment']}; seed {res.seed} (run i: run_seed(seed, i)); "
             f"{ex['kind']}, {ex['workers']} worker(s), {fmt_seconds(s['wall_time'])}",
             f"# intervals: distribution-free order statistics, "
             f"{fmt_pct(st['final']['cep50']['confidence'])} confidence"]
    for key, title in (("final", "final horizontal error"),
                       ("max", "max horizontal error over the mission")):
        lines.append(f"{title}:")
        for k in ("cep50", "cep95", "rms"):
            if k in st[key]:
                cov = st.get("covariance", {}).get("sigma_h" if k == "rms" else k)
                extra = f"   covariance {fmt(cov, 'nmi')}" if key == "final" and cov else ""
                lines.append(f"  {STATISTIC_LABELS[k]:24s} {interval_text(st[key][k])}"
                             f"{extra}")
    lines.append(agreement_text(st))
    return "\n".join(lines)


def montecarlo_json(res: Any) -> dict:
    """The ``--json`` object of ``insdesign montecarlo`` (SI, with ``units``)."""
    st = res.statistics()
    return {"runs": res.runs, "seed": res.seed, "duration": float(res.t[-1]),
            "statistics": st, "agreement": agreement_text(st),
            "final_horizontal_error": res.final_horizontal.tolist(),
            "max_horizontal_error": res.max_horizontal.tolist(),
            "run_seeds": [int(x) for x in res.run_seeds],
            "settings": {k: v for k, v in res.settings.items() if k != "design_digest"},
            "units": {"runs": "1", "seed": "1", "run_seeds": "1", "duration": "s",
                      "statistics": {key: {**{stat: dict(_INTERVAL_UNITS)
                                              for stat in ("cep50", "cep95", "rms")}}
                                     for key in ("final", "max")}
                      | {"covariance": "m"},
                      "final_horizontal_error": "m", "max_horizontal_error": "m",
                      "settings": {"executor": {"workers": "1"}, "imu_rate": "Hz",
                                   "confidence": "1", "wall_time": "s"}}}


#: The units of one statistic with its interval (the value and its ends in metres; the
#: order statistic's coverage, quantile p, run count n and confidence have none).
_INTERVAL_UNITS = {"value": "m", "low": "m", "high": "m", "coverage": "1", "p": "1",
                   "n": "1", "confidence": "1"}
