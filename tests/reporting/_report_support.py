"""What the report tests share: the short design, PDF text, the quick set of analyses, and
the checks of the worker process."""

from __future__ import annotations

import multiprocessing as mp
import os
import subprocess
import sys
import threading
from concurrent.futures.process import _ExecutorManagerThread
from pathlib import Path

import pypdf
import pytest

from insdesign.reporting.context import Unavailable

#: a report never leaves pyplot figures open (issue 14), and the worker pool's thread never
#: dies of an exception: either warning fails the test (``pytestmark`` of each module)
STRICT_WARNINGS = [
    pytest.mark.filterwarnings("error:More than 20 figures:RuntimeWarning"),
    pytest.mark.filterwarnings("error::pytest.PytestUnhandledThreadExceptionWarning")]

SHORT = ['mission.duration="30 min"', "mission.segments=[]",
         "analysis.monte_carlo_runs=20"]

#: every section title that must appear in the PDF
TITLES = ("Summary", "The design", "Assumptions", "The rotation law",
          "Modulation of constant sensor errors", "The error model",
          "The initial alignment", "The mission", "Error budget", "Monte Carlo statistics",
          "Comparison of rotation laws", "Optimisation of the rotation law",
          "Reproducibility")


def run_cli(*args, cwd):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "insdesign", "report", *args],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


def pdf_text(path) -> list[str]:
    return [p.extract_text() for p in pypdf.PdfReader(str(path)).pages]


def fork_available():
    return (os.cpu_count() or 1) >= 2 and "fork" in mp.get_all_start_methods()


needs_fork = pytest.mark.skipif(not fork_available(), reason="no worker process here")


@pytest.fixture
def quick_analyses(monkeypatch):
    """Leave out the slow analyses (optimiser, simulation, covariance...) in one test.

    They are shown as 'not available' then, which these tests do not look at; the
    module fixture runs the full set.
    """
    from insdesign.reporting import background, providers
    real = providers.register_all

    def register(ctx):
        real(ctx)
        for name in ("rotation_problem", "optimum", "pareto", "simulation", "montecarlo",
                     "covariance", "comparison", "modal"):
            def skip(c, name=name):
                raise Unavailable(f"{name} is left out in this test")
            ctx.register(name, skip)

    monkeypatch.setattr(providers, "register_all", register)
    monkeypatch.setattr(background, "start", lambda ctx: None)


#: analyses left out in the tests of the worker process (as Unavailable)
LEFT_OUT = ("rotation_problem", "optimum", "pareto", "simulation", "montecarlo",
            "comparison")


def alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (a zombie does not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def executor_threads() -> list:
    """The live manager threads of process pools."""
    return [t for t in threading.enumerate()
            if isinstance(t, _ExecutorManagerThread) and t.is_alive()]
