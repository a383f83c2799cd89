"""The execution layer: where the chunks of a heavy computation run, in this process or on
Dask workers, and how their results come back.

Every heavy sweep of ftpin (sample statistics, configuration maps, workspaces, optimiser
starts, rankings) describes its work as chunks and reductions: a module-level function
``func(shared, task)`` over small task descriptions, and what to do with each result. This
layer runs them (:meth:`Execution.map`, or :meth:`Execution.run` for several
:class:`Job` s in rounds) and hands each job its results in task order, so a result never
depends on where (or in which order) the chunks ran: the same seed gives the same numbers,
bit for bit, in-process, on one worker and on two.

* :func:`resolve_execution` picks the place: in-process (the default, no Dask imported), a
  :class:`distributed.LocalCluster` of ``workers`` processes on 127.0.0.1, an existing
  scheduler at ``scheduler`` (``tcp://HOST:PORT``), or the caller's ``client``
  (:mod:`ftpin.execution.cluster`).
* ``shared`` (e.g. the :class:`ftpin.Arm`) is shipped once per worker
  (``Client.scatter(..., broadcast=True)``) and each task refers to it; results should be
  small reductions.
* Progress goes to one :class:`ftpin.progress.ProgressMeter`; Ctrl-C, lost workers,
  cancellation and the limits on tasks are handled in one place
  (:mod:`ftpin.execution.jobs`).
* Random streams come from the caller's seed, never from the worker
  (:mod:`ftpin.execution.repeatability`).
"""

from ftpin.execution.cluster import CONNECT_TIMEOUT, Execution, max_workers, resolve_execution
from ftpin.execution.errors import ExecutionError
from ftpin.execution.jobs import MAX_RECOVERIES, WORKER_WAIT, Job
from ftpin.execution.repeatability import best_starts, draw_seed, spawn_seeds

__all__ = [
    "CONNECT_TIMEOUT",
    "MAX_RECOVERIES",
    "WORKER_WAIT",
    "Execution",
    "ExecutionError",
    "Job",
    "best_starts",
    "draw_seed",
    "max_workers",
    "resolve_execution",
    "spawn_seeds",
]
