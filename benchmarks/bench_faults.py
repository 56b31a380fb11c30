"""The fault table of issue 21: each fault on a real ``python -m insdesign`` process, with
its exit code, the time from the fault to the exit, the processes left behind and the
files left behind.

    python benchmarks/bench_faults.py

It reuses the helpers of ``tests/analyses/test_faults.py`` (a LocalCluster in a helper process,
peers on 127.0.0.1 with ports from the OS). It takes a few minutes on 2 cores.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import test_faults as T  # noqa: E402

from insdesign.core.interrupt import descendants  # noqa: E402


def _signal_case(args, sig, kids, extra, group=False, cluster=None):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        args = [a.format(tmp=tmp) for a in args]
        p = T._start(args, tmp)
        if cluster is not None:
            T._wait_for(lambda: p.poll() is not None or int(cluster.ask("tasks")) > 0,
                        180, "the runs on the cluster")
        else:
            T._wait_for(lambda: len(descendants(p.pid)) >= kids or p.poll() is not None,
                        180, "the workers")
        time.sleep(extra)
        if p.poll() is not None:
            raise RuntimeError(f"{args} ended before the signal: {p.communicate()[1]}")
        dt, err = T._interrupt(p, sig, group=group)
        left = T._orphans(p)
        files = [f for f in T._files(tmp) if f != "cluster.py"]
        return p.returncode, dt, len(left), files


def _run_case(args, env=None, cwd=None, prepare=None, during=None):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if prepare:
            prepare(tmp)
        before = set(T._files(tmp))
        args = [a.format(tmp=tmp) for a in args]
        p = subprocess.Popen([sys.executable, "-m", "insdesign", *args], cwd=tmp,
                             env=T._env(**(env or {})), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
        t_fault = time.monotonic()
        if during:
            t_fault = during(p)
        p.communicate(timeout=600)
        dt = time.monotonic() - t_fault
        left = T._orphans(p)
        files = sorted(set(T._files(tmp)) - before)
        return p.returncode, dt, len(left), files


def main() -> None:
    rows = []

    def add(fault, command, result):
        code, dt, orphans, files = result
        rows.append((fault, command, code, f"{dt:.2f}", orphans,
                     ", ".join(files) or "none"))
        print(rows[-1], flush=True)

    mc = ["montecarlo", "--runs", "40", "--workers", "2", "-q", "--timeseries",
          "{tmp}/out/mc.csv"]
    add("SIGTERM mid-run", "montecarlo --workers 2", _signal_case(mc, signal.SIGTERM, 2,
                                                                  0.5))
    add("Ctrl-C to the group", "montecarlo --workers 2",
        _signal_case(mc, signal.SIGINT, 2, 0.5, group=True))
    rep = ["report", "-q", "-o", "{tmp}/out/r.pdf"]
    add("SIGINT in the optimiser", "report", _signal_case(rep, signal.SIGINT, 1, 3.0))
    add("Ctrl-C to the group, Monte Carlo", "report (40 min)",
        _signal_case(rep + ["--set", "mission.profile=stationary", "--set",
                            "mission.duration=40 min"], signal.SIGINT, 3, 0.5,
                     group=True))
    add("SIGTERM, Monte Carlo", "report (40 min)",
        _signal_case(rep + ["--set", "mission.profile=stationary", "--set",
                            "mission.duration=40 min"], signal.SIGTERM, 3, 0.5))
    with tempfile.TemporaryDirectory() as ctmp:
        with T._Cluster(Path(ctmp), 2) as cl:
            add("SIGINT on a cluster", "montecarlo --scheduler",
                _signal_case(["montecarlo", "--runs", "40", "-q", "--scheduler",
                              cl.address], signal.SIGINT, 0, 0.5, cluster=cl))
    for address in ["notanaddress", "tcp://127.0.0.1", "http://127.0.0.1:8786", ""]:
        add(f"--scheduler {address!r}", "montecarlo",
            _run_case(["montecarlo", "-q", "--runs", "2", "--scheduler", address]))
    add("nothing listens", "montecarlo",
        _run_case(["montecarlo", "-q", "--runs", "2", "--scheduler",
                   f"tcp://127.0.0.1:{T._free_port()}"]))
    for kind, reply in [("silent peer", None),
                        ("HTTP peer", b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhi")]:
        peer = T._Peer(reply, life=60)
        try:
            add(kind, "montecarlo", _run_case(["montecarlo", "-q", "--runs", "2",
                                               "--scheduler", peer.address]))
        finally:
            peer.close()
    with tempfile.TemporaryDirectory() as ctmp:
        with T._Cluster(Path(ctmp), 0) as cl:
            add("no worker", "montecarlo", _run_case(["montecarlo", "-q", "--runs", "2",
                                                      "--scheduler", cl.address]))
    with tempfile.TemporaryDirectory() as ctmp:
        with T._Cluster(Path(ctmp), 2) as cl:
            def kill_worker(p):
                T._wait_for(lambda: p.poll() is not None or int(cl.ask("tasks")) > 0,
                            180, "runs")
                cl.ask("kill-worker")
                return time.monotonic()
            add("a worker killed", "montecarlo --scheduler",
                _run_case(["montecarlo", "-q", "--runs", "8", "--scheduler", cl.address],
                          during=kill_worker))
    with tempfile.TemporaryDirectory() as ctmp:
        cl = T._Cluster(Path(ctmp), 2)

        def kill_cluster(p):
            T._wait_for(lambda: p.poll() is not None or int(cl.ask("tasks")) > 0, 180,
                        "runs")
            cl.kill()
            return time.monotonic()
        add("the scheduler killed", "montecarlo --scheduler",
            _run_case(["montecarlo", "-q", "--runs", "40", "--scheduler", cl.address],
                      during=kill_cluster))
        cl.kill()
    add("--runs 1000000000", "montecarlo", _run_case(["montecarlo", "-q", "--runs",
                                                      "1000000000"]))
    add("--runs 100000 at 1000 Hz", "montecarlo",
        _run_case(["montecarlo", "-q", "--runs", "100000", "--set", "imu.rate=1000 Hz"]))
    add("-o under a file", "report",
        _run_case(["report", "-q", "-o", "{tmp}/afile/r.pdf"],
                  prepare=lambda t: (t / "afile").write_text("x")))
    add("--timeseries under a file", "simulate",
        _run_case(["simulate", "-q", "--timeseries", "{tmp}/afile/x.csv"],
                  prepare=lambda t: (t / "afile").write_text("x")))
    print()
    print("| fault | command | exit code | time to exit [s] | orphans | files left |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print("| " + " | ".join(str(x) for x in r) + " |")
    print("(time to exit: from the signal or the fault; for an error at start, the "
          "whole run)")


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    main()
