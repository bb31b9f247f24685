"""Where the cases run: the machinery of processes, below the models and the studies.

* :mod:`granlib.runtime.workers` -- the one pool of worker processes behind the command
  line's long runs, the sweeps, the uncertainty studies and the notebooks' grids and studies
  (chains, laws, the free link): signal-safe (Ctrl-C and SIGTERM stop every
  worker at once, even inside a compiled loop), spawned or forked, results in order;
* :mod:`granlib.runtime.cluster` -- the same cases sent to a Dask cluster (``--scheduler``).

Nothing here knows a model: a caller hands in the function to run on each case (and, for a
cluster, the function that names its model version).  The only granlib module this layer
imports is :mod:`granlib.params`, for its error type.
"""
