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

from insdesign.core.interrupt import descendants

ROOT = Path(__file__).resolve().parents[2]


def _env(**extra) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg",
               OPENBLAS_NUM_THREADS="1")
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


# ---------------------------------------------------------------- cluster faults

CLUSTER = r'''
import os, signal, sys, time
if __name__ == "__main__":
    from distributed import Client, LocalCluster
    n = int(sys.argv[1])
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, host="127.0.0.1", scheduler_port=0)
    client = Client(cluster)
    print(cluster.scheduler_address, flush=True)
    end = time.monotonic() + 120            # bounded: it stops by itself
    for line in sys.stdin:
        cmd = line.strip()
        if cmd == "tasks":
            print(client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)),
                  flush=True)
        elif cmd == "kill-worker":
            pids = client.run(os.getpid)
            os.kill(sorted(pids.values())[0], signal.SIGKILL)
            print("killed", flush=True)
        if cmd == "quit" or time.monotonic() > end:
            break
    client.close()
    cluster.close()
'''


class _Cluster:
    """A dask LocalCluster of ``n`` workers in a helper process of its own session,
    on 127.0.0.1 with a port the OS chose; ``ask("tasks")`` asks it how many tasks it
    holds, ``kill()`` ends the whole cluster at once (scheduler and workers)."""

    def __init__(self, tmp_path: Path, n: int):
        script = tmp_path / "cluster.py"
        script.write_text(CLUSTER)
        # its workers import the functions of this module (tests/ on their path)
        env = _env(PYTHONPATH=os.pathsep.join([str(ROOT), str(Path(__file__).parent)]))
        self.p = subprocess.Popen([sys.executable, str(script), str(n)], cwd=tmp_path,
                                  env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True,
                                  start_new_session=True)
        self.address = self.p.stdout.readline().strip()
        assert self.address.startswith("tcp://127.0.0.1:"), self.address

    def ask(self, cmd: str) -> str:
        self.p.stdin.write(cmd + "\n")
        self.p.stdin.flush()
        return self.p.stdout.readline().strip()

    def kill(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.p.pid, signal.SIGKILL)
        self.p.wait(10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        with contextlib.suppress(OSError, ValueError):
            self.ask("quit")
        try:
            self.p.wait(10)
        except subprocess.TimeoutExpired:
            pass
        self.kill()


class _Peer:
    """A TCP peer on 127.0.0.1 (port from the OS) that accepts and then stays silent
    (``reply=None``) or sends ``reply``; it stops after ``life`` seconds."""

    def __init__(self, reply: bytes | None = None, life: float = 30.0):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.reply, self.end, self.conns = reply, time.monotonic() + life, []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while time.monotonic() < self.end:
            try:
                c, _ = self.sock.accept()
            except (socket.timeout, OSError):
                continue
            self.conns.append(c)
            if self.reply is not None:
                with contextlib.suppress(OSError):
                    c.sendall(self.reply)

    def close(self):
        self.end = 0
        self.thread.join(2)
        for c in self.conns:
            c.close()
        self.sock.close()


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.mark.parametrize("address, words", [
    ("notanaddress", "it has no port"),
    ("tcp://127.0.0.1", "it has no port"),
    ("http://127.0.0.1:8786", "scheme 'http://'"),
    ("", "address is empty"),
    ("tcp://127.0.0.1:70000", "outside 1-65535")])
def test_a_malformed_scheduler_address_is_refused_at_once(address, words):
    from insdesign.core.errors import ClusterError
    from insdesign.runtime.cluster import scheduler_address
    with pytest.raises(ClusterError, match="tcp://HOST:PORT") as exc:
        scheduler_address(address)
    assert words in str(exc.value)


@pytest.mark.parametrize("kind", ["unreachable", "silent", "garbage"])
def test_a_scheduler_that_is_not_there_is_a_clear_error_within_its_timeout(kind):
    """Nothing listening, a peer that accepts and never answers (it hung inside
    distributed.Client before), and one that answers HTTP (a 3 EiB allocation before)."""
    pytest.importorskip("distributed")
    from insdesign.core.errors import ClusterError
    from insdesign.runtime.executor import DaskExecutor
    peer = None
    if kind == "unreachable":
        address = f"tcp://127.0.0.1:{_free_port()}"
    else:
        peer = _Peer(None if kind == "silent" else
                     b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello" * 4)
        address = peer.address
    t0 = time.monotonic()
    try:
        with pytest.raises(ClusterError) as exc:
            DaskExecutor(address, timeout=2.0)
    finally:
        if peer is not None:
            peer.close()
    dt = time.monotonic() - t0
    assert dt < 2.0 + 2.0, dt                     # the timeout, and the import of dask
    want = {"unreachable": "nothing listens there", "silent": "did not answer within 2 s",
            "garbage": "does not speak the dask protocol"}[kind]
    assert want in str(exc.value) and address in str(exc.value)


def test_cli_scheduler_faults_exit_2_with_a_message(tmp_path):
    """The command line refuses them before any analysis, exit 2, no traceback; the
    empty address no longer runs silently on this machine."""
    peer = _Peer(None)
    try:
        for address, words in [("", "address is empty"),     # ran locally before
                               (peer.address, "did not answer within 5 s")]:
            t0 = time.monotonic()
            r = subprocess.run([sys.executable, "-m", "insdesign", "montecarlo", "-q",
                                "--runs", "2", "--scheduler", address], cwd=tmp_path,
                               env=_env(), capture_output=True, text=True, timeout=60)
            err = " ".join(r.stderr.split())
            assert r.returncode == 2, err
            assert words in err and "Traceback" not in err, err
            assert time.monotonic() - t0 < 20.0     # 5 s for the peer, and the imports
            assert r.stderr.startswith("insdesign: error: invalid command line: "
                                       "--scheduler:")
    finally:
        peer.close()


def _nap(i):
    time.sleep(0.3)
    return i * i


def test_a_scheduler_without_workers_is_an_error_after_its_timeout(tmp_path):
    pytest.importorskip("distributed")
    from insdesign.core.errors import ClusterError
    from insdesign.runtime.executor import DaskExecutor
    with _Cluster(tmp_path, 0) as cl:
        t0 = time.monotonic()
        with pytest.raises(ClusterError, match=r"has no workers \(waited 2 s\); start "
                                               r"some with 'dask worker tcp://"):
            DaskExecutor(cl.address, timeout=2.0)
        assert 2.0 <= time.monotonic() - t0 < 6.0


def test_a_lost_worker_is_resubmitted_and_a_lost_scheduler_is_an_error(tmp_path):
    """A worker killed mid-run: its items run again elsewhere, the result is the same.
    Then the whole cluster killed mid-run: a ClusterError within 10 s, not a
    FutureCancelledError traceback or a hang."""
    pytest.importorskip("distributed")
    from insdesign.core.errors import ClusterError
    from insdesign.runtime.executor import DaskExecutor
    with _Cluster(tmp_path, 2) as cl:
        ex = DaskExecutor(cl.address, timeout=5.0)
        try:
            killer = threading.Timer(1.0, cl.ask, ("kill-worker",))
            killer.start()
            assert ex.map(_nap, range(16)) == [i * i for i in range(16)]
            killer.join()
            threading.Timer(1.0, cl.kill).start()
            t0 = time.monotonic()
            with pytest.raises(ClusterError, match="was lost during the work after"):
                ex.map(_nap, range(200))
            assert time.monotonic() - t0 < 1.0 + 10.0
        finally:
            ex.close()


@pytest.mark.parametrize("sig, code", [
    (signal.SIGINT, 130),
    pytest.param(signal.SIGTERM, 143, marks=pytest.mark.slow)])   # about 20 s each
def test_signal_stops_a_monte_carlo_on_a_dask_cluster(tmp_path, sig, code):
    """The command exits 130 / 143 within 2 s while its runs are on a LocalCluster,
    leaves no process and no file, and its tasks are cancelled on the cluster."""
    pytest.importorskip("distributed")
    with _Cluster(tmp_path, 2) as cl:
        p = _start(["montecarlo", "--runs", "40", "-q", "--scheduler", cl.address,
                    "--timeseries", str(tmp_path / "out" / "mc.csv")], tmp_path)
        _wait_for(lambda: p.poll() is not None or int(cl.ask("tasks")) > 0, 120,
                  "the runs on the cluster")
        time.sleep(0.5)
        dt, err = _interrupt(p, sig)
        assert p.returncode == code, err
        assert dt < 2.0, dt
        assert _orphans(p) == []
        assert sorted(q.name for q in tmp_path.iterdir()) == ["cluster.py"]
        _wait_for(lambda: int(cl.ask("tasks")) == 0, 10, "the cancelled tasks to go")


# ---------------------------------------------------------------- the kernel cache

@pytest.mark.slow       # about 25-40 s; the default run keeps the one-kernel check below
def test_a_damaged_kernel_cache_is_rebuilt_with_a_warning(tmp_path):
    """A copy of the package's numba cache in NUMBA_CACHE_DIR with the index (*.nbi) of
    one kernel overwritten with garbage and the data (*.nbc) of another cut short:
    simulate still runs (it was an UnpicklingError / EOFError on every call), warns
    naming each file, and writes a new index. (Two small kernels: every kernel
    compiled afresh takes about 100 s here.)"""
    from numba.core.caching import _CacheLocator
    cache = tmp_path / "numba"
    for src in sorted((ROOT / "insdesign").rglob("__pycache__")):
        files = list(src.glob("*.nb[ic]"))
        if files:        # numba's layout for a user cache dir: <dir>_<sha1 of the dir>
            dst = cache / _CacheLocator.get_suitable_cache_subpath(
                str(src.parent / "x.py"))
            dst.mkdir(parents=True)
            for f in files:
                (dst / f.name).write_bytes(f.read_bytes())
    garbage = b"\x80\x04not a pickle at all"
    index = sorted(cache.rglob("strapdown.write_output-*.nbi"))
    data = sorted(cache.rglob("strapdown.initial_state-*.nbc"))
    for f in index:
        f.write_bytes(garbage)
    for f in data:
        f.write_bytes(f.read_bytes()[:20])
    r = subprocess.run([sys.executable, "-m", "insdesign", "simulate", "-q", "--json",
                        "--set", "mission.profile=stationary", "--set",
                        "mission.duration=10 min"], cwd=tmp_path,
                       env=_env(NUMBA_CACHE_DIR=str(cache)), capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    assert '"command": "simulate"' in r.stdout
    err = " ".join(r.stderr.split())
    if not index:
        pytest.skip("no numba cache in the checkout to damage (all compiled afresh)")
    assert "insdesign: warning: the compiled-kernel cache file" in err, err[-2000:]
    assert err.count("was damaged") >= 1 and "compiled again" in err
    assert index[0].name in err
    assert all(f.read_bytes() != garbage for f in index if f.exists())
    assert any(f.exists() for f in index)           # rebuilt


_ONE_KERNEL = """
import warnings
import numpy as np
from insdesign.kernels.objective import segment_sweep
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    lam = segment_sweep(np.tile(np.eye(9), (5, 1, 1)), np.array([5]))
print(lam.shape, [str(x.message) for x in w])
"""


def test_a_damaged_index_of_one_kernel_is_a_miss_with_a_warning(tmp_path):
    """The decisive part of the simulate check above on one small kernel: its index in
    NUMBA_CACHE_DIR is garbage; the call still works, warns naming it, and the index is
    written again."""
    from numba.core.caching import _CacheLocator
    cache = tmp_path / "numba"
    env = _env(NUMBA_CACHE_DIR=str(cache))
    src = ROOT / "insdesign" / "kernels" / "__pycache__"
    dst = cache / _CacheLocator.get_suitable_cache_subpath(
        str(ROOT / "insdesign" / "kernels" / "x.py"))
    dst.mkdir(parents=True)
    for f in src.glob("objective.segment_sweep-*.nb[ic]"):  # the checkout's compiled copy
        (dst / f.name).write_bytes(f.read_bytes())
    if not list(dst.glob("*.nbi")):                        # none: compile it once
        r = subprocess.run([sys.executable, "-c", _ONE_KERNEL], env=env,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
    from insdesign.kernels.objective import segment_sweep
    line = segment_sweep.compiled.py_func.__code__.co_firstlineno
    index = sorted(cache.rglob(f"objective.segment_sweep-{line}.*.nbi"))
    assert len(index) == 1
    index[0].write_bytes(b"\x80\x04garbage")
    r = subprocess.run([sys.executable, "-c", _ONE_KERNEL], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.startswith("(5, 9, 9)")
    assert "was damaged" in r.stdout and index[0].name in r.stdout, r.stdout
    assert index[0].read_bytes() != b"\x80\x04garbage"     # rebuilt


# ---------------------------------------------------------------- run counts, progress

def _cli(capsys, *argv):
    from insdesign import cli
    try:
        code = cli.main(list(argv))
    except SystemExit as exc:          # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, " ".join(err.split())


def test_a_run_count_beyond_the_design_cap_is_refused_by_the_command_line(capsys):
    code, out, err = _cli(capsys, "montecarlo", "--runs", "1000000000", "-q")
    assert (code, out) == (2, "")
    assert "at most 100000 runs (the limit of analysis.monte_carlo_runs)" in err


def test_work_beyond_a_day_or_half_the_memory_is_refused_with_the_estimate(capsys):
    """Refused before any analysis (it ran 97 s to 8 GB and ignored Ctrl-C before)."""
    t0 = time.monotonic()
    code, _, err = _cli(capsys, "montecarlo", "--runs", "100000", "-q",
                        "--set", "imu.rate=1000 Hz", "--workers", "2")
    assert code == 2 and time.monotonic() - t0 < 10.0
    # 100000 runs x 10.8 M steps x 1 us / 2 workers = 5.4e5 s = 6.25 days
    assert err.startswith("insdesign: error: invalid command line: --runs: 100000 runs "
                          "of 10.8 M IMU steps on 2 workers would need about 6.25 days "
                          "of work (at most 24.0 h is accepted)"), err
    code, _, err = _cli(capsys, "montecarlo", "-q", "--set", "mission.profile=stationary",
                        "--set", "mission.duration=30 d", "--set",
                        "analysis.monte_carlo_runs=100000")
    # 100000 runs x 259201 samples x 40 B = 1.04 TB
    assert code == 2 and "analysis.monte_carlo_runs:" in err and "1.04 TB of results" in err


def test_the_estimate_is_in_the_json_with_its_units(capsys, monkeypatch):
    from insdesign.cli import estimate
    est = estimate.montecarlo_estimate(
        __import__("insdesign.design", fromlist=["load_design"]).load_design(None), 40, 2)
    # an independent count: 3 h at 100 Hz, 10-s outputs
    assert (est.steps_per_run, est.samples_per_run) == (3 * 3600 * 100, 3 * 360 + 1)
    assert est.seconds == pytest.approx(40 * 1.08e6 * estimate.SECONDS_PER_STEP / 2
                                        * est.load)     # the machine's load factor >= 1
    assert est.load >= 1.0
    assert est.memory == 40 * 1081 * estimate.BYTES_PER_SAMPLE


def _sleep_for(i):
    time.sleep(0.0 if i == 0 else 1.5)
    return i


def test_the_local_pool_progress_moves_per_completed_item(monkeypatch):
    """It waited with FIRST_EXCEPTION before: the bar moved only at the end."""
    from insdesign.runtime import executor
    stamps = []

    class Recorder:
        def __init__(self, *a, **k):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            pass

        def update(self, n=1):
            stamps.append(time.monotonic())
    monkeypatch.setattr(executor, "Progress", Recorder)
    assert executor.LocalExecutor(2).map(_sleep_for, [0, 1, 2]) == [0, 1, 2]
    assert len(stamps) == 3
    assert stamps[-1] - stamps[0] > 1.0         # item 0 counted when done, not at the end


# ---------------------------------------------------------------- output paths

@pytest.mark.parametrize("argv, words", [
    (["simulate", "--timeseries", "{f}/x.csv"],
     "--timeseries: cannot write the time series to '{f}/x.csv': '{f}' is a file, not a "
     "folder"),
    (["covariance", "--timeseries", "{d}"], "--timeseries: '{d}' is a directory"),
    (["report", "-o", "{f}/sub/r.pdf"],
     "--output: cannot write the report to '{f}/sub/r.pdf': '{f}' is a file, not a "
     "folder")])
def test_an_output_path_that_cannot_be_written_is_refused_before_any_analysis(
        tmp_path, capsys, monkeypatch, argv, words):
    """It was "File exists" after the analysis before (a parent that is a file)."""
    from insdesign import cli
    f, d = tmp_path / "afile", tmp_path / "adir"
    f.write_text("x")
    d.mkdir()
    ran = []
    for name in ("simulate", "covariance", "report"):
        monkeypatch.setitem(cli.COMMANDS, name, (lambda *a: ran.append(a), name))
    argv = [a.format(f=f, d=d) for a in argv]
    code, out, err = _cli(capsys, *argv, "-q")
    assert (code, out, ran) == (2, "", [])
    assert words.format(f=f, d=d) in err, err
    assert _files(tmp_path) == ["adir", "afile"]


def test_a_missing_folder_is_created_and_said_beforehand(tmp_path, capsys):
    """The policy (README, --help): missing folders of -o / --timeseries are created when
    the file is written, and the command says so first (not with -q)."""
    out = tmp_path / "new" / "deeper" / "cov.csv"
    code, _, err = _cli(capsys, "covariance", "--timeseries", str(out), "--set",
                        "mission.profile=stationary", "--set", "mission.duration=10 min")
    assert code == 0
    assert (f"insdesign: note: the folder '{tmp_path / 'new'}' does not exist; it is "
            f"created when the time series is written") in err
    assert out.read_text().startswith("t")            # the header of the series
    out2 = tmp_path / "other" / "cov.csv"
    code, _, err = _cli(capsys, "covariance", "-q", "--timeseries", str(out2), "--set",
                        "mission.profile=stationary", "--set", "mission.duration=10 min")
    assert code == 0 and err == "" and out2.exists()


# ---------------------------------------------------------------- memory

@pytest.mark.parametrize("profile", ["flight", "ship"])
def test_the_blocked_manoeuvre_scan_gives_the_same_motion_bit_for_bit(monkeypatch,
                                                                     profile):
    """vehicle_motion scans the trajectory a day at a time (the 30-day feasibility check
    took 1.5 GB at once); blocks of 7 samples give the very same motion."""
    import numpy as np

    from insdesign.api import load_design
    from insdesign.models import turntable
    from insdesign.models.trajectory import build_trajectory
    path = None if profile == "flight" else ROOT / "insdesign" / "data" / "ship.toml"
    traj = build_trajectory(load_design(path))
    whole = turntable.vehicle_motion(traj)
    monkeypatch.setattr(turntable, "SCAN_BLOCK", 7 if profile == "flight" else 1009)
    blocked = turntable.vehicle_motion(traj)
    assert whole.t.size > 0
    for name in ("t", "omega_ib_b", "omega_dot_ib_b"):
        assert np.array_equal(getattr(whole, name), getattr(blocked, name)), name
    assert (whole.peak_rate, whole.peak_acceleration) == \
        (blocked.peak_rate, blocked.peak_acceleration)
