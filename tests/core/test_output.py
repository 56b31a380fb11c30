"""Output plumbing: strict JSON, atomic files, progress with named stages."""

import io
import json
import math
import re
import time

import numpy as np
import pytest

from insdesign.core.files import Progress, atomic_path, dumps, write_text_atomic


def test_strict_json():
    text = dumps({"a": np.float64(1.5), "b": np.arange(3), "c": math.inf, "d": np.nan,
                  "e": np.bool_(True), "f": (np.int64(2),)})
    assert json.loads(text) == {"a": 1.5, "b": [0, 1, 2], "c": "inf", "d": "nan",
                                "e": True, "f": [2]}


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out" / "r.pdf"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert not target.exists()
    assert list(target.parent.iterdir()) == []
    write_text_atomic(target, "whole")
    assert target.read_text() == "whole"
    # a failed rewrite keeps the old file whole
    with pytest.raises(ValueError):
        with atomic_path(target) as tmp:
            tmp.write_text("new but broken")
            raise ValueError
    assert target.read_text() == "whole"


def test_progress_quiet_prints_nothing(capsys):
    with Progress(10, "work", quiet=True) as p:
        for _ in range(10):
            p.update()
    assert capsys.readouterr().err == ""


class _Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self):
        return True


def test_progress_shows_named_stages_with_an_eta_on_a_terminal():
    term = _Terminal()
    with Progress(4, "report", file=term) as bar:
        bar.stage("mission")
        bar.update(1)
        bar.stage("optimization")
        bar.update(3)
    text = term.getvalue()
    assert "report: mission:" in text and "report: optimization:" in text
    assert re.search(r"\[\d\d:\d\d<\d\d:\d\d\]", text)        # elapsed < remaining
    assert " 25%|" in text and "100%|" in text
    assert bar.done == 4 and bar.enabled and bar._bar is None     # closed


def test_progress_keeps_its_clock_moving_during_a_long_step():
    """A step that reports nothing (a section waiting for its analysis) still redraws
    the bar, so the elapsed time moves."""
    term = _Terminal()
    with Progress(2, "report", file=term, refresh=0.05) as bar:
        bar.stage("mission")
        before = term.getvalue().count("\r")
        time.sleep(0.5)
        after = term.getvalue().count("\r")
    assert after - before >= 3


@pytest.mark.parametrize("stream", [io.StringIO(), _Terminal()], ids=["pipe", "quiet"])
def test_progress_is_silent_on_a_pipe_and_with_quiet(stream):
    quiet = isinstance(stream, _Terminal)
    with Progress(3, "simulate", quiet=quiet, file=stream) as bar:
        bar.stage("mechanisation")
        bar.update(3)
        bar.write("a message")
    assert stream.getvalue() == "" and bar.done == 3


def test_a_bar_without_a_clock_starts_no_thread():
    """So that a process pool started under it can still fork (the executor forks only
    when no other thread runs)."""
    import threading
    before = threading.active_count()
    with Progress(3, "work", file=_Terminal()) as bar:
        bar.update(1)
        assert threading.active_count() == before
    with Progress(3, "work", file=_Terminal(), refresh=0.05):
        assert threading.active_count() == before + 1
    assert threading.active_count() == before


def test_a_pool_under_a_visible_bar_still_forks(monkeypatch):
    """The executor's bar on a terminal must not make the pool spawn (the executor forks
    only when no other thread runs): the start method is the one it would be without a
    bar (fork, unless another test left a thread running)."""
    import sys

    from insdesign.runtime import executor, processes
    without_bar = processes._context().get_start_method()
    chosen = []
    real = processes._context
    monkeypatch.setattr(processes, "_context",
                        lambda: chosen.append(real().get_start_method()) or real())
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    out = executor.LocalExecutor(2).map(abs, [-1, 2, -3], label="items", quiet=False)
    assert out == [1, 2, 3] and "items: 100%|" in term.getvalue()
    assert chosen == [without_bar]
