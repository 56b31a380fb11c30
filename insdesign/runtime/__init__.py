"""The runtime: where independent pieces of work run.

:mod:`.executor` is the one executor interface (serial, a process pool, or a dask
cluster through :mod:`.cluster`) that the Monte Carlo runs, the sweeps, the optimiser's
starts and the report's analyses all use; a result never depends on which one ran it.
"""
