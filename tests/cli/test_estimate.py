"""The up-front estimate of ``optimize`` (:func:`insdesign.cli.estimate.optimize_estimate`):
said on a terminal before the work, recorded in the JSON with units, and within a
stated factor of the measured wall time on a small cheap case."""

from __future__ import annotations

import io
import json
import sys
import time

from insdesign.api import load_design
from insdesign.cli import estimate as E
from insdesign.cli import main

SMALL = ["--set", "mission.profile=stationary", "--set", "mission.duration=20 min"]


class _Tty(io.StringIO):
    """A stderr taken for a terminal (the estimate is said only there)."""

    def isatty(self):
        return True


def _run(monkeypatch, capsys, argv):
    """``main(argv)`` with stderr a terminal: (exit code, stdout, stderr, wall [s])."""
    err = _Tty()
    monkeypatch.setattr(sys, "stderr", err)
    t0 = time.perf_counter()
    code = main(argv)
    wall = time.perf_counter() - t0
    return code, capsys.readouterr().out, err.getvalue(), wall


def test_optimize_estimate_printed_in_json_and_near_the_measured_time(monkeypatch, capsys):
    code, out, err, wall = _run(monkeypatch, capsys, ["optimize", *SMALL, "--json"])
    assert code == 0
    data = json.loads(out)
    est = data["estimate"]
    units = data["units"]["estimate"]
    assert units["seconds"] == "s" and units["evaluations"] == "1"
    assert units["seconds_per_evaluation"] == "s"
    # said before the work: the first line on the terminal
    first = err.lstrip().splitlines()[0]
    assert first.startswith("insdesign: optimize: 1 family (1 scheme), about ")
    assert f"{est['evaluations']} objective evaluations" in first
    # the count against the search's own count of its evaluations (measured: 414
    # estimated, 410-430 made)
    made = data["search"]["evaluations"]
    assert 0.7 < est["evaluations"] / made < 1.4, (est["evaluations"], made)
    # the time (measured on 2 loaded cores: 15 s estimated, 11-16 s in the process,
    # ratio 0.9-1.3); two-sided and generous for a shared machine
    ratio = est["seconds"] / wall
    assert 0.2 < ratio < 5.0, (est["seconds"], wall)


def test_quiet_says_nothing_and_the_json_keeps_the_estimate(monkeypatch, capsys):
    short = ["--set", "mission.profile=stationary", "--set", "mission.duration=5 min"]
    code, out, err, _ = _run(monkeypatch, capsys, ["optimize", *short, "--json", "-q"])
    assert code == 0
    assert "insdesign: optimize" not in err and "%|" not in err
    assert json.loads(out)["estimate"]["seconds"] > 0


def test_trade_table_counts_every_family_and_the_freeform_row():
    d = load_design(None, [s for s in SMALL if s != "--set"])
    one = E.optimize_estimate(d)
    every = E.optimize_estimate(d, "all")
    assert one.rows == 1 and one.family == "sinusoidal"
    # a stationary mission does not turn: one row a family the single-axis table
    # carries, + freeform
    from insdesign.optimization.design_law import table_axes
    from insdesign.optimization.families import FAMILIES
    from insdesign.optimization.registry import family_axes
    carried = [f for f in FAMILIES if family_axes(f, d) <= table_axes(d)]
    assert every.rows == len(carried) + 1
    assert every.options >= len(carried)
    assert every.evaluations > 5 * one.evaluations
    assert every.evaluations >= E.FREEFORM_EVALUATIONS
    assert E.optimize_estimate(d, "freeform").evaluations == E.FREEFORM_EVALUATIONS
    # one evaluation of a 1200-step objective: a few ms to a few tenths of a second
    assert 1e-3 < one.seconds_per_evaluation < 1.0
