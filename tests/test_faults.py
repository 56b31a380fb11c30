"""Faults an operator meets: signals, cluster faults, a damaged kernel cache, run counts
and output paths (issue 21). Every test drives a real process (``python -m insdesign``)
or a real socket / dask scheduler on 127.0.0.1 (ports chosen by the OS), and every loop
in it is bounded."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from insdesign.interrupt import descendants

ROOT = Path(__file__).resolve().parents[1]


def _env(**extra) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg",
               OPENBLAS_NUM_THREADS="1")
    env.pop("INSDESIGN_REPORT_SERIAL", None)
    env.update(extra)
    return env


def _group(pgid: int) -> list[int]:
    """Live (not zombie) processes of the process group ``pgid``."""
    out = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            stat = Path(f"/proc/{name}/stat").read_bytes()
        except OSError:
            continue
        fields = stat[stat.rfind(b")") + 2:].split()
        if int(fields[2]) == pgid and fields[0] != b"Z":
            out.append(int(name))
    return out


def _start(args, cwd, **env) -> subprocess.Popen:
    """``python -m insdesign ARGS`` in its own session (process group = its pid)."""
    return subprocess.Popen([sys.executable, "-m", "insdesign", *args], cwd=cwd,
                            env=_env(**env), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _wait_for(cond, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.05)


def _interrupt(p: subprocess.Popen, sig: int, *, group: bool = False) -> tuple[float, str]:
    """Send ``sig`` (to the whole group with ``group``); the seconds to exit and stderr.
    Kills whatever is left afterwards, so that a failing test leaves nothing behind."""
    t0 = time.monotonic()
    os.killpg(p.pid, sig) if group else p.send_signal(sig)
    try:
        _, err = p.communicate(timeout=30)
    finally:
        dt = time.monotonic() - t0
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    return dt, err


def _orphans(p: subprocess.Popen) -> list[int]:
    """What is left of the process group 0.5 s after its leader exited (the kernel needs
    a moment to deliver the parent-death signals); killed, then returned."""
    time.sleep(0.5)
    left = _group(p.pid)
    for pid in left:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    return left


def _files(folder: Path) -> list[str]:
    return sorted(str(q.relative_to(folder)) for q in folder.rglob("*"))


# ---------------------------------------------------------------- signals

@pytest.mark.parametrize("sig, group, code", [(signal.SIGTERM, False, 143),
                                              (signal.SIGINT, True, 130)])
def test_signal_stops_the_monte_carlo_pool(tmp_path, sig, group, code):
    """SIGTERM to the command, or Ctrl-C to its whole process group, while two pool
    workers fly their runs: exit 143 / 130 within 2 s, no worker left, no file."""
    p = _start(["montecarlo", "--runs", "40", "--workers", "2", "-q",
                "--timeseries", str(tmp_path / "out" / "mc.csv")], tmp_path)
    _wait_for(lambda: len(descendants(p.pid)) >= 2 or p.poll() is not None, 120,
              "the two workers")
    time.sleep(0.5)
    dt, err = _interrupt(p, sig, group=group)
    assert p.returncode == code, err
    assert dt < 2.0, dt                         # measured 0.5-1.0 s
    assert _orphans(p) == []
    assert _files(tmp_path) == []
    assert "Traceback" not in err and "interrupted" in err, err


def test_sigint_during_the_report_optimiser_is_an_interrupt_not_a_failure(tmp_path):
    """Ctrl-C while the report's main process optimises (its compiled objective) and its
    worker computes: exit 130 at once, never "optimum analysis failed" and a report
    that runs on; the worker is gone and no report file or folder is left."""
    p = _start(["report", "-q", "-o", str(tmp_path / "out" / "r.pdf")], tmp_path)
    _wait_for(lambda: len(descendants(p.pid)) >= 1 or p.poll() is not None, 120,
              "the report's worker")
    time.sleep(3.0)                               # in the optimiser (measured 3-6 s in)
    dt, err = _interrupt(p, signal.SIGINT)
    assert p.returncode == 130, err
    assert dt < 2.0, dt                           # measured 0.2-1.2 s
    # (casadi itself may print that a callback failed: "nlp_grad_f failed")
    assert "analysis failed" not in err and "Traceback" not in err, err
    assert _orphans(p) == []
    assert _files(tmp_path) == []


def test_sigterm_during_the_reports_nonlinear_monte_carlo_leaves_no_grandchild(tmp_path):
    """SIGTERM while the report's worker runs the nonlinear Monte Carlo on its own pool
    (grandchildren of the command): all three processes end with it."""
    p = _start(["report", "-q", "-o", str(tmp_path / "r.pdf"),
                "--set", "mission.profile=stationary", "--set", "mission.duration=40 min"],
               tmp_path)
    _wait_for(lambda: len(descendants(p.pid)) >= 3 or p.poll() is not None, 180,
              "the Monte Carlo pool of the report's worker")
    dt, err = _interrupt(p, signal.SIGTERM)
    assert p.returncode == 143, err
    assert dt < 2.0, dt
    assert _orphans(p) == []
    assert _files(tmp_path) == []
