"""Tests of ``insdesign report`` as a process: its worker process, Ctrl-C, and what it
leaves behind (files, their modes, matplotlib figures).

The worker runs the covariance analysis, the simulation, the Monte Carlo runs and the
comparison's covariances while the main process runs the optimiser
(:func:`insdesign.reporting.background.start`, on :mod:`insdesign.runtime.executor`). The Ctrl-C tests drive a real
``insdesign report`` process in its own process group.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import subprocess
import sys
import time
from pathlib import Path

import pypdf
import pytest
from _report_support import (  # noqa: F401
    LEFT_OUT,
    SHORT,
    STRICT_WARNINGS,
    alive,
    executor_threads,
    needs_fork,
    quick_analyses,
)

from insdesign.api import load_design
from insdesign.reporting import write_report
from insdesign.reporting.context import ReportContext, Unavailable

pytestmark = STRICT_WARNINGS


@needs_fork
def test_design_error_in_the_worker_process_aborts_the_report(tmp_path, monkeypatch):
    """The covariance analysis runs in a forked worker; its DesignError comes back whole."""
    from insdesign.core.errors import DesignError
    from insdesign.reporting import background, providers
    real = providers.register_all
    started = []

    def register(ctx):
        real(ctx)
        for name in ("rotation_problem", "optimum", "pareto", "simulation", "montecarlo",
                     "comparison", "modal"):
            ctx.register(name, lambda c, name=name: (_ for _ in ()).throw(
                Unavailable(f"{name} is left out in this test")))

        def pole(c):
            raise DesignError("the route passes latitude 90 deg at t = 0.1 h",
                              "mission.segments")
        ctx.register("covariance", pole)

    def start(ctx):
        real_start(ctx)
        started.append(dict(ctx.background))

    real_start = background.start
    monkeypatch.setattr(providers, "register_all", register)
    monkeypatch.setattr(background, "start", start)
    with pytest.raises(DesignError, match="passes latitude 90 deg"):
        write_report(load_design(None, SHORT), tmp_path / "r.pdf", quiet=True)
    assert started and "covariance" in started[0]     # it was sent to the worker
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ the worker process

@needs_fork
def test_the_worker_and_its_pool_thread_are_gone_when_the_report_returns(tmp_path,
                                                                         monkeypatch):
    """Issue 14: 1 report in 15 ended with 'Exception ignored ... [Errno 9] Bad file
    descriptor'. The pool was shut down with wait=False, so its manager thread still
    closed its wake-up pipe while the interpreter's exit hook wrote to it. Now the pool
    is shut down with wait=True: nothing of it is left when write_report returns, also
    with comparison covariances still queued or running in the worker (terminated)."""
    from insdesign.reporting import background, providers
    real = providers.register_all
    started = []

    def register(ctx):
        real(ctx)
        for name in LEFT_OUT:
            ctx.register(name, lambda c, name=name: (_ for _ in ()).throw(
                Unavailable(f"{name} is left out in this test")))

    def start(ctx):
        real_start(ctx)
        started.append(set(ctx.background))

    real_start = background.start
    monkeypatch.setattr(providers, "register_all", register)
    monkeypatch.setattr(background, "start", start)
    assert executor_threads() == [] and mp.active_children() == []
    res = write_report(load_design(None, SHORT), tmp_path / "r.pdf", quiet=True)
    assert started and "covariance" in started[0]
    assert any(k.startswith("comparison:") for k in started[0])   # never asked for here
    assert executor_threads() == []
    assert mp.active_children() == []
    data = json.loads(res.json.read_text())
    assert data["sections"]["reproducibility"]["numbers"]["timings_where"]["covariance"] \
        == "worker process"


@needs_fork
def test_a_busy_worker_is_stopped_when_the_report_aborts(tmp_path, monkeypatch):
    """A design error in the main process must not wait for the worker's long task."""
    from insdesign.core.errors import DesignError
    from insdesign.reporting import providers
    real = providers.register_all

    def register(ctx):
        real(ctx)
        for name in LEFT_OUT:
            ctx.register(name, lambda c, name=name: (_ for _ in ()).throw(
                Unavailable(f"{name} is left out in this test")))
        ctx.register("covariance", lambda c: time.sleep(120))      # in the worker

        def modal(c):
            deadline = time.monotonic() + 30
            while not c.background["covariance"].running():
                assert time.monotonic() < deadline, "the worker never started"
                time.sleep(0.02)
            raise DesignError("the route passes latitude 90 deg", "mission.segments")
        ctx.register("modal", modal)                               # in the main process

    monkeypatch.setattr(providers, "register_all", register)
    t0 = time.monotonic()
    with pytest.raises(DesignError, match="latitude 90 deg"):
        write_report(load_design(None, SHORT), tmp_path / "r.pdf", quiet=True)
    assert time.monotonic() - t0 < 60
    assert mp.active_children() == [] and executor_threads() == []
    assert list(tmp_path.iterdir()) == []


@needs_fork
def test_a_job_the_worker_has_not_started_is_taken_back_and_skipped_there(monkeypatch):
    """``claim()`` takes back the jobs still queued for the worker (the main process
    then computes them); the worker skips them. Terminating a worker with such jobs
    left leaves no exception in the pool's thread (see the module's warning filter)."""
    from insdesign.reporting import background, providers
    ctx = ReportContext(load_design(None, SHORT))
    providers.register_all(ctx)
    ctx.register("covariance", lambda c: time.sleep(1.0) or os.getpid())
    for name in ("simulation", "montecarlo"):
        ctx.register(name, lambda c: os.getpid())
    try:
        background.start(ctx)
        bg = dict(ctx.background)
        deadline = time.monotonic() + 30
        while not bg["covariance"].running():          # the worker is on it
            assert time.monotonic() < deadline
            time.sleep(0.02)
        rows = [k for k in bg if k.startswith("comparison:")]
        assert len(rows) == 6           # five laws and this design's own
        claimed = [k for k in rows if bg[k].claim()]
        assert len(claimed) >= 3                         # at most two queued in the pipe
        for k in rows:                                   # claimed: skipped, no covariance
            assert (bg[k].result() is None) == (k in claimed), k
        worker = ctx.get("covariance")
        assert worker != os.getpid() and ctx.where["covariance"] == "worker process"
        assert ctx.get("simulation") == worker
    finally:
        background.stop(ctx)
    assert mp.active_children() == [] and executor_threads() == []


@needs_fork
def test_a_busy_worker_with_jobs_taken_back_is_terminated_cleanly(monkeypatch):
    """Python 3.11's pool thread dies of an InvalidStateError when the worker is
    terminated with a future cancelled by the caller pending; jobs taken back are never
    cancelled that way (the pool itself fails or cancels them when it stops)."""
    from concurrent.futures.process import BrokenProcessPool

    from insdesign.reporting import background, providers
    ctx = ReportContext(load_design(None, SHORT))
    providers.register_all(ctx)
    ctx.register("covariance", lambda c: time.sleep(0.5) or os.getpid())
    ctx.register("simulation", lambda c: time.sleep(120))
    background.start(ctx)
    bg = dict(ctx.background)
    try:
        claimed = [k for k in bg if k.startswith("comparison:") and bg[k].claim()]
        assert claimed
        ctx.get("covariance")
        deadline = time.monotonic() + 30
        while not bg["simulation"].running():          # now busy for two minutes
            assert time.monotonic() < deadline
            time.sleep(0.02)
    finally:
        t0 = time.monotonic()
        background.stop(ctx)
    assert time.monotonic() - t0 < 20
    assert mp.active_children() == [] and executor_threads() == []
    for k in claimed:
        f = bg[k].future
        assert f.cancelled() or isinstance(f.exception(), BrokenProcessPool), k


#: a driver of ``insdesign report`` that presses Ctrl-C at a chosen moment (argv[1])
_CTRL_C_DRIVER = '''
import multiprocessing, os, signal, sys, time
from pathlib import Path
from insdesign.reporting import background, document, providers
from insdesign.reporting.context import Unavailable

MODE = sys.argv[1]
real_register, real_stop, real_save = (providers.register_all, background.stop,
                                       document.Document.save)


def register(ctx):
    real_register(ctx)
    for name in %(left_out)r:
        ctx.register(name, lambda c, name=name: (_ for _ in ()).throw(
            Unavailable(name + " is left out in this test")))
    if MODE == "during-analyses":
        def interrupt(c):
            deadline = time.monotonic() + 120
            while (not all(f.done() for f in c.background.values())
                   and time.monotonic() < deadline):
                time.sleep(0.05)          # until the worker is idle, waiting for work
            Path("worker.pid").write_text(
                " ".join(str(p.pid) for p in multiprocessing.active_children()))
            os.killpg(0, signal.SIGINT)   # Ctrl-C: the terminal signals the whole group
            time.sleep(60)
        ctx.register("modal", interrupt)


def save(self, path, metadata=None):
    Path(path).write_bytes(b"%%PDF-1.4 half a page")
    os.kill(os.getpid(), signal.SIGINT)   # Ctrl-C while the PDF is being written
    time.sleep(5)


def stop(ctx):
    os.kill(os.getpid(), signal.SIGINT)   # Ctrl-C just after the files are in place
    time.sleep(0.5)
    real_stop(ctx)


providers.register_all = register
if MODE == "while-writing":
    document.Document.save = save
if MODE == "after-writing":
    background.stop = stop
from insdesign.cli import main
sys.exit(main(["report", "--set", 'mission.duration="30 min"', "--set",
               "mission.segments=[]", "-o", "out/sub/r.pdf", "-q"]))
''' % {"left_out": LEFT_OUT}


def _ctrl_c(tmp_path, mode):
    (tmp_path / "driver.py").write_text(_CTRL_C_DRIVER)
    return subprocess.run([sys.executable, "driver.py", mode], capture_output=True,
                          text=True, cwd=tmp_path, timeout=300,
                          start_new_session=True)     # its own process group


@needs_fork
def test_ctrl_c_during_the_analyses_stops_quietly_and_writes_nothing(tmp_path):
    """Issue 14: Ctrl-C printed a KeyboardInterrupt traceback from the worker process."""
    p = _ctrl_c(tmp_path, "during-analyses")
    assert p.returncode == 130, (p.returncode, p.stderr[-3000:])
    assert "insdesign: error: interrupted" in p.stderr
    assert "Traceback" not in p.stderr and "KeyboardInterrupt" not in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()                 # nothing written, no folder
    pids = [int(x) for x in (tmp_path / "worker.pid").read_text().split()]
    assert pids, "the worker process was not running"
    for pid in pids:                                       # and no worker left behind
        for _ in range(100):
            if not alive(pid):
                break
            time.sleep(0.05)
        assert not alive(pid), pid


@needs_fork
def test_ctrl_c_while_writing_leaves_nothing(tmp_path):
    p = _ctrl_c(tmp_path, "while-writing")
    assert p.returncode == 130, (p.returncode, p.stderr[-3000:])
    assert "insdesign: error: interrupted" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()    # no partial file, no folder made for it


@needs_fork
def test_ctrl_c_just_after_the_files_are_written_says_they_were(tmp_path):
    """Issue 14: it printed 'error: interrupted' beside a complete PDF and JSON."""
    p = _ctrl_c(tmp_path, "after-writing")
    assert p.returncode == 0, (p.returncode, p.stderr[-3000:])
    assert "interrupted" not in p.stderr and "Traceback" not in p.stderr
    pdf, js = tmp_path / "out" / "sub" / "r.pdf", tmp_path / "out" / "sub" / "r.json"
    assert f"# wrote {Path('out/sub/r.pdf')}" in p.stdout
    data = json.loads(js.read_text())                       # complete, as it says
    assert len(pypdf.PdfReader(str(pdf)).pages) == data["report"]["pages"]


# ------------------------------------------------------------------ figures and file modes

def test_no_matplotlib_figure_is_left_open_by_a_failed_report(tmp_path, monkeypatch,
                                                              quick_analyses):
    """Issue 14: three failure-path tests left more than 20 pyplot figures open. The
    pages are plain Figures now, never in pyplot's registry, whatever fails."""
    import warnings

    import matplotlib.pyplot as plt

    from insdesign.reporting import document
    plt.close("all")

    def boom(self, path, metadata=None):
        raise RuntimeError("disk full")

    monkeypatch.setattr(document.Document, "save", boom)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)    # 'More than 20 figures...'
        for k in range(3):
            with pytest.raises(RuntimeError, match="disk full"):
                write_report(load_design(None, SHORT), tmp_path / f"r{k}.pdf", quiet=True)
    assert plt.get_fignums() == []
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o027, 0o640)])
def test_report_files_honour_the_umask(tmp_path, quick_analyses, umask, mode):
    import stat
    old = os.umask(umask)
    try:
        res = write_report(load_design(None, SHORT), tmp_path / "r.pdf", quiet=True)
    finally:
        os.umask(old)
    for f in (res.pdf, res.json):
        assert stat.S_IMODE(f.stat().st_mode) == mode, (f, oct(f.stat().st_mode))
