"""The dask scheduler an analysis is sent to: its address checked, and its answer awaited
for a stated time at most.

:func:`scheduler_address` accepts ``tcp://HOST:PORT``, ``tls://HOST:PORT`` or
``HOST:PORT`` (dask's default scheme is ``tcp``) and refuses anything else with the
form it expects: an empty string, no port, another scheme (``http://``). :func:`probe`
asks the scheduler who it is (dask's ``identity`` message) in a thread of its own and
gives up after ``timeout`` seconds, so that a peer that accepts and never answers, or
answers something that is not dask, is a clear :class:`ClusterError` in that time
instead of a hang or a multi-exabyte allocation inside ``distributed.Client``.
:func:`insdesign.runtime.executor.DaskExecutor` probes before it connects, and waits at most
the same time for a first worker.

Faults and what they give (``timeout`` = 5 s from the command line, exit 2 there unless
said otherwise; measured times in ``benchmarks/bench_faults.py``):

* a malformed address: :class:`ClusterError` naming the form expected, at once;
* nothing listens: "cannot reach ... nothing listens there", at once;
* a peer that accepts and never answers: "did not answer within 5 s", after 5 s;
* a peer that is not dask (e.g. HTTP): "does not speak the dask protocol", at once;
* a dask worker's address: "a dask worker, not a scheduler", at once;
* a scheduler without a worker: "has no workers (waited 5 s)", after 5 s;
* the scheduler lost during the work: "the dask scheduler ... was lost during ...",
  exit 1, within seconds (2.3 s measured);
* a worker lost during the work: not an error; dask runs its items again on the other
  workers, and the result is the same.
"""

from __future__ import annotations

import re
import socket
import threading
from typing import Any

from insdesign.core.errors import ClusterError

__all__ = ["ClusterError", "scheduler_address", "probe", "SCHEMES"]

#: The transports of a dask scheduler that insdesign accepts.
SCHEMES = ("tcp", "tls")

_FORM = "give it as tcp://HOST:PORT (a dask scheduler prints its address when it starts)"


def scheduler_address(address: Any) -> str:
    """The scheduler's address in dask's form ``scheme://host:port``.

    Raises
    ------
    ClusterError
        For anything but ``[tcp://|tls://]HOST:PORT`` with a port in 1-65535.
    """
    if not isinstance(address, str):
        raise ClusterError(f"the dask scheduler address must be text, got {address!r}; "
                           f"{_FORM}")
    text = address.strip()
    if not text:
        raise ClusterError(f"the dask scheduler address is empty; {_FORM}, or leave "
                           f"--scheduler out to run on this machine")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme.lower() not in SCHEMES:
        raise ClusterError(f"{address!r} is not a dask scheduler address: scheme "
                           f"'{scheme}://' (dask uses {' or '.join(s + '://' for s in SCHEMES)})"
                           f"; {_FORM}")
    m = re.fullmatch(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d+)", rest)
    if m is None:
        why = "it has no port" if ":" not in rest.strip("[]") or rest.endswith(":") \
            else "its host or port is malformed"
        raise ClusterError(f"{address!r} is not a dask scheduler address: {why}; {_FORM}")
    port = int(m.group(2))
    if not 1 <= port <= 65535:
        raise ClusterError(f"{address!r}: port {port} is outside 1-65535; {_FORM}")
    return f"{scheme.lower()}://{m.group(1)}:{port}"


def probe(address: str, timeout: float = 5.0) -> dict:
    """Ask the scheduler at ``address`` who it is; its ``identity`` (a dict with
    ``workers``), within ``timeout`` seconds.

    Raises
    ------
    ClusterError
        Nothing listens there, the peer did not answer within ``timeout`` s, it is not
        a dask scheduler.
    """
    address = scheduler_address(address)
    host, _, port = address.split("://", 1)[1].rpartition(":")
    try:      # first whether anything accepts connections there at all
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except ConnectionRefusedError:
        raise ClusterError(f"cannot reach the dask scheduler at {address!r}: nothing "
                           f"listens there (connection refused)") from None
    except OSError as exc:   # unknown host, no route, or no answer to the connection
        why = f"no answer within {timeout:g} s" if isinstance(exc, TimeoutError) \
            else (exc.strerror or type(exc).__name__)
        raise ClusterError(f"cannot reach the dask scheduler at {address!r}: "
                           f"{why}") from None
    box: dict = {}

    def ask():
        import asyncio
        import time

        from distributed.comm import connect

        async def identity():
            t0 = time.monotonic()
            comm = await connect(address, timeout=timeout)
            try:
                await comm.write({"op": "identity", "reply": True})
                left = max(0.1, timeout - (time.monotonic() - t0))
                return await asyncio.wait_for(comm.read(), left)
            finally:
                comm.abort()
        try:
            box["answer"] = asyncio.run(asyncio.wait_for(identity(), timeout + 1.0))
        except BaseException as exc:  # noqa: BLE001 - reported below, in the caller
            box["error"] = exc

    t = threading.Thread(target=ask, daemon=True, name="insdesign-scheduler-probe")
    t.start()
    t.join(timeout + 2.0)
    exc = box.get("error")
    if t.is_alive() or isinstance(exc, TimeoutError):
        raise ClusterError(f"the dask scheduler at {address!r} did not answer within "
                           f"{timeout:g} s: something accepts connections there but does "
                           f"not reply (is it a dask scheduler, and is it busy?)")
    if exc is not None:
        raise ClusterError(f"the peer at {address!r} does not speak the dask protocol "
                           f"({type(exc).__name__}: {str(exc)[:120]}); is it a dask "
                           f"scheduler?") from None
    answer = box.get("answer")
    if not isinstance(answer, dict) or "type" not in answer:
        raise ClusterError(f"the peer at {address!r} does not speak the dask protocol "
                           f"(it answered {str(answer)[:80]!r}); is it a dask scheduler?")
    if answer.get("type") != "Scheduler":
        raise ClusterError(f"{address!r} is a dask {str(answer.get('type')).lower()}, not "
                           f"a scheduler; give the scheduler's address")
    return answer
