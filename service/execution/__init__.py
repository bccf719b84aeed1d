"""Where plans run.

``planning`` (validate and run one plan), the API's job manager
(``jobs``), the code that runs in a worker (``worker``), the executors (local processes,
Dask), batches, sweeps, progress and the warm-up.
"""
