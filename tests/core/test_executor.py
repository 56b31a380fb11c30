"""The executor interface: ordering, seeding, errors, and identity serial / pool / dask."""

import os

import numpy as np
import pytest

from insdesign.core.errors import ArgumentError, InsDesignError
from insdesign.runtime import processes
from insdesign.runtime.executor import (
    DaskExecutor,
    LocalExecutor,
    SerialExecutor,
    get_executor,
    run_seed,
)


def _draw(args):
    """A seeded draw that depends on nothing but its item (module level: picklable)."""
    seed, index = args
    rng = np.random.default_rng(run_seed(seed, index))
    return rng.standard_normal(5)


def _fail_on_three(i):
    if i == 3:
        raise ZeroDivisionError("item 3")
    return i


def _pid(_):
    return os.getpid()


def test_run_seed_is_a_pure_function_of_seed_and_index():
    a = [run_seed(7, i) for i in range(100)]
    assert a == [run_seed(7, i) for i in range(100)]
    assert len(set(a)) == 100                      # distinct streams per run
    assert run_seed(7, 0) != run_seed(8, 0)        # and per design seed
    assert all(0 <= s < 2 ** 63 for s in a)


@pytest.mark.parametrize("bad", [(-1, 0), (0, -1), (1.5, 0), (True, 0)])
def test_run_seed_rejects_bad_arguments(bad):
    with pytest.raises(ArgumentError, match="whole numbers"):
        run_seed(*bad)


def test_get_executor_kinds_and_bad_workers():
    assert isinstance(get_executor(1), SerialExecutor)
    ex = get_executor(3)
    assert isinstance(ex, LocalExecutor) and ex.workers == 3
    assert ex.describe() == {"kind": "processes", "workers": 3}
    for bad in (0, -2, 1.5, "2", True):
        with pytest.raises(ArgumentError, match="workers must be a whole number"):
            get_executor(bad)
    assert issubclass(ArgumentError, InsDesignError)


def test_serial_and_local_pool_give_identical_results_in_order():
    items = [(20261213, i) for i in range(12)]
    serial = SerialExecutor().map(_draw, items)
    with LocalExecutor(2) as ex:
        pooled = ex.map(_draw, items)
    assert len(pooled) == 12
    for a, b in zip(serial, pooled):
        np.testing.assert_array_equal(a, b)          # bit for bit
    # and the runs differ from each other
    assert not np.array_equal(serial[0], serial[1])


def test_local_pool_really_uses_other_processes():
    with LocalExecutor(2) as ex:
        pids = ex.map(_pid, range(4))
    assert os.getpid() not in pids


@pytest.mark.parametrize("ex", [SerialExecutor(), LocalExecutor(2)], ids=["serial", "pool"])
def test_an_item_error_propagates_with_its_type(ex):
    with pytest.raises(ZeroDivisionError, match="item 3"):
        ex.map(_fail_on_three, range(6))


def test_empty_work():
    assert LocalExecutor(2).map(_draw, []) == []
    assert SerialExecutor().map(_draw, []) == []


def test_dask_local_cluster_gives_the_same_results():
    distributed = pytest.importorskip("distributed")
    items = [(20261213, i) for i in range(8)]
    serial = SerialExecutor().map(_draw, items)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ex = get_executor(scheduler=client)
        assert isinstance(ex, DaskExecutor) and ex.workers == 2
        got = ex.map(_draw, items)
        ex.close()                       # a client it did not open stays open
        assert client.status == "running"
    for a, b in zip(serial, got):
        np.testing.assert_array_equal(a, b)


def test_dask_bad_address_is_a_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ArgumentError, match="scheduler"):
        get_executor(scheduler=42)


def test_an_error_stops_running_items_at_once():
    """The first error ends the pool without waiting for the long items still running."""
    import time
    t0 = time.perf_counter()
    with pytest.raises(ZeroDivisionError):
        LocalExecutor(2).map(_fail_fast_or_sleep, [0, 1, 2, 3])
    assert time.perf_counter() - t0 < 20.0       # the 60 s sleeps were ended, not awaited
    assert _manager_threads() == []


def _fail_fast_or_sleep(i):
    import time
    if i == 0:
        time.sleep(0.5)
        raise ZeroDivisionError("first")
    time.sleep(60)
    return i


def test_ctrl_c_in_the_parent_leaves_no_worker_traceback(tmp_path):
    """SIGINT to the whole process group: the parent stops the pool and exits with
    KeyboardInterrupt; the workers ignore it, so no worker prints a traceback."""
    import signal
    import subprocess
    import sys
    import time
    script = tmp_path / "run.py"
    script.write_text(
        "import time\n"
        "from insdesign.runtime.executor import LocalExecutor\n"
        "def nap(i):\n    open(f'napping-{i}', 'w').close()\n    time.sleep(30)\n"
        "    return i\n"
        "if __name__ == '__main__':\n"
        "    import sys\n"
        "    print('started', flush=True)\n"
        "    try:\n"
        "        LocalExecutor(2).map(nap, range(4))\n"
        "    except KeyboardInterrupt:\n"
        "        print('interrupted', flush=True)\n"
        "        sys.exit(130)\n")
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         cwd=script.parent)
    assert p.stdout.readline().strip() == "started"
    t_wait = time.perf_counter()                     # until both workers are asleep in nap()
    while len(list(script.parent.glob("napping-*"))) < 2:
        assert time.perf_counter() - t_wait < 60, "the workers never started"
        time.sleep(0.05)
    t0 = time.perf_counter()
    os.killpg(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=25)
    assert p.returncode == 130 and out.splitlines() == ["interrupted"]
    assert time.perf_counter() - t0 < 15.0
    assert "Traceback" not in err, err


# ---------------------------------------------------------------- submit: jobs, claims, state

def _nap_then(x):
    import time
    time.sleep(x[0])
    return x[1]


def _apply_inherited(x):
    from insdesign.runtime.processes import inherited
    return inherited()(x)


def test_serial_submit_runs_at_once_and_is_never_taken_back():
    job = SerialExecutor().submit(abs, -4)
    assert job.done() and job.result() == 4 and job.claim() is False
    failed = SerialExecutor().submit(_fail_on_three, 3)
    with pytest.raises(ZeroDivisionError):
        failed.result()


@pytest.mark.skipif(not processes.can_fork(), reason="no fork here")
def test_jobs_not_started_are_taken_back_and_skipped_by_the_workers():
    """One worker busy for 1 s: the jobs queued behind it (at most two in the pool's
    pipe) are taken back; the worker skips them (result None), the others run."""
    import multiprocessing as mp
    ex = LocalExecutor(1)
    try:
        busy = ex.submit(_nap_then, (1.0, "busy"))
        later = [ex.submit(_nap_then, (0.0, i)) for i in range(6)]
        claimed = [i for i, job in enumerate(later) if job.claim()]
        assert len(claimed) >= 4 and all(later[i].claimed for i in claimed)
        assert busy.claim() is False and busy.result() == "busy"
        for i, job in enumerate(later):
            assert job.result() == (None if i in claimed else i), i
    finally:
        ex.close()
    assert mp.active_children() == []


@pytest.mark.skipif(not processes.can_fork(), reason="no fork here")
def test_workers_inherit_state_that_cannot_be_pickled():
    """``inherit``: the forked workers see the object (a lambda, which pickle refuses)."""
    with LocalExecutor(2, inherit=lambda x: x + 1) as ex:
        assert ex.submit(_apply_inherited, 41).result() == 42
        assert ex.map(_apply_inherited, [1, 2, 3]) == [2, 3, 4]
    assert processes.inherited() is None           # only in the workers


@pytest.mark.skipif(not processes.can_fork(), reason="no fork here")
def test_close_stops_a_busy_pool_at_once():
    """A job still running when the executor is closed is not waited for."""
    import multiprocessing as mp
    import time
    ex = LocalExecutor(1)
    job = ex.submit(_nap_then, (60.0, "never"))
    ex.submit(_nap_then, (0.0, "queued"))
    deadline = time.monotonic() + 30
    while not job.running():
        assert time.monotonic() < deadline
        time.sleep(0.02)
    t0 = time.monotonic()
    ex.close()
    assert time.monotonic() - t0 < 10 and mp.active_children() == []
    assert _manager_threads() == []      # joined, not left to the interpreter's exit


def _manager_threads() -> list:
    import threading
    from concurrent.futures.process import _ExecutorManagerThread
    return [t for t in threading.enumerate()
            if isinstance(t, _ExecutorManagerThread) and t.is_alive()]


# ---------------------------------------------------------------- the analyses on it

from insdesign.analyses.montecarlo import monte_carlo  # noqa: E402
from insdesign.design import load_design  # noqa: E402
from insdesign.runtime.executor import executor_for, split  # noqa: E402

SHORT = ["mission.profile=stationary", "mission.duration=20 min"]


class _Batches(SerialExecutor):
    """A serial executor that claims ``n`` workers: the work is cut into ``n`` batches."""

    def __init__(self, n):
        self.workers = n


def test_split_covers_the_runs_in_order():
    assert split(10, 3) == [range(0, 3), range(3, 7), range(7, 10)]
    assert split(2, 5) == [range(0, 1), range(1, 2)]
    assert sum(len(r) for r in split(200, 7)) == 200


def test_monte_carlo_does_not_depend_on_the_batches():
    """Each run draws from run_seed(seed, i) and runs its own arithmetic: 1, 3 or 7
    batches give the same errors bit for bit, and a run's draws are its own (the first
    runs of a 12-run study are those of a 5-run study)."""
    d = load_design(None, SHORT)
    ref = monte_carlo(d, runs=12, executor=SerialExecutor())
    for n in (3, 7):
        np.testing.assert_array_equal(monte_carlo(d, runs=12, executor=_Batches(n)).errors,
                                      ref.errors)
    np.testing.assert_array_equal(monte_carlo(d, runs=5, executor=_Batches(2)).errors,
                                  ref.errors[:5])
    assert ref.settings["executor"] == {"kind": "serial", "workers": 1}
    assert not np.allclose(ref.errors[0, -1], ref.errors[1, -1])


def test_monte_carlo_does_not_depend_on_the_chunk_of_draws():
    d = load_design(None, SHORT)
    a = monte_carlo(d, runs=4, executor=SerialExecutor(), chunk=256)
    b = monte_carlo(d, runs=4, executor=SerialExecutor(), chunk=37)
    np.testing.assert_array_equal(a.errors, b.errors)


def test_monte_carlo_identical_serial_local_pool_and_local_cluster():
    """The same Monte Carlo result, bit for bit, on 1 worker (serial), 2 local worker
    processes and a dask LocalCluster of 2 workers (issue 12)."""
    distributed = pytest.importorskip("distributed")
    d = load_design(None, SHORT)
    serial = monte_carlo(d, runs=16, executor=SerialExecutor())
    with LocalExecutor(2) as ex:
        pooled = monte_carlo(d, runs=16, executor=ex)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = monte_carlo(d, runs=16, executor=get_executor(scheduler=client))
    for r in (pooled, on_dask):
        np.testing.assert_array_equal(r.errors, serial.errors)
        np.testing.assert_array_equal(r.sigma, serial.sigma)
    assert on_dask.settings["executor"]["kind"] == "dask"
    assert pooled.settings["executor"] == {"kind": "processes", "workers": 2}


def test_amplitude_sweep_identical_serial_and_pool():
    from insdesign.analyses.sweeps import amplitude_sweep, period_sweep
    d = load_design(None, SHORT + ['imu.rate="20 Hz"'])
    amps = np.radians([0.0, 90.0, 137.79])
    a = amplitude_sweep(d, amps, executor=SerialExecutor())
    with LocalExecutor(2) as ex:
        b = amplitude_sweep(d, amps, executor=ex)
    np.testing.assert_array_equal(a.final_position_error_n, b.final_position_error_n)
    np.testing.assert_array_equal(a.reference.position_error_n,
                                  b.reference.position_error_n)
    p = period_sweep(d, [60.0, 120.0], executor=SerialExecutor())
    # the period sweep at the design's amplitude and period is the design's run (a
    # sweep's runs share one draw of the errors and start without initial errors)
    from insdesign.analyses.simulation import simulate
    run = simulate(d, initial=np.zeros(9))
    np.testing.assert_array_equal(p.final_position_error_n[1], run.position_error_n[-1])
    with pytest.raises(ArgumentError, match="periods"):
        period_sweep(d, [0.0])


def test_pareto_points_identical_serial_and_pool_and_monotone():
    from insdesign.optimization import pareto_curve
    d = load_design()
    vals = np.array([0.4, 0.05])
    a = pareto_curve(d, "max_torque", values=vals, executor=SerialExecutor())
    with LocalExecutor(2) as ex:
        b = pareto_curve(d, "max_torque", values=vals, executor=ex)
    np.testing.assert_array_equal(a.objective, b.objective)
    assert list(a.status) == list(b.status)
    order = np.argsort(vals)
    ok = a.objective[order]
    assert np.all(np.diff(ok[np.isfinite(ok)]) <= 1e-9 * np.nanmax(ok))
    with pytest.raises(ArgumentError, match="objective=None"):
        from insdesign.analyses.objective import NavigationObjective
        pareto_curve(d, "max_torque", values=vals, executor=SerialExecutor(),
                     objective=NavigationObjective(d))


def test_executor_for_reads_the_design_and_leaves_the_digest():
    d = load_design()
    assert executor_for(load_design(None, ["analysis.workers=1"])).kind == "serial"
    three = load_design(None, ["analysis.workers=3"])
    assert executor_for(three).describe() == {"kind": "processes", "workers": 3}
    assert three.digest() == d.digest()
    assert executor_for(three, workers=1).kind == "serial"     # an argument wins
    two = d.with_execution(workers=2)
    assert two.analysis.workers == 2 and two.digest() == d.digest()
    assert two.overrides == d.overrides
    from insdesign.core.errors import DesignError
    with pytest.raises(DesignError) as exc:
        d.with_execution(workers=0)
    assert exc.value.key == "--workers"


def test_cli_workers_and_scheduler_flags():
    from insdesign.cli import main
    assert main(["report", "--workers", "0", "-q"]) == 2
    # an address nobody listens on is refused before any analysis
    assert main(["report", "--scheduler", "tcp://127.0.0.1:9", "-q"]) == 2
