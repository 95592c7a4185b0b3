"""Many independent tasks on a local process pool or a Dask cluster.

``run_tasks(fn, tasks)`` calls ``fn(task)`` for every task and yields
``(index, result)`` as the tasks finish, in completion order; a task that
raised yields its exception object instead of a result, so one bad task does
not end the others. The same ``fn`` serves every engine:

* ``scheduler=None`` (default): a process pool of ``workers`` processes
  (default: the machine's cores), forked from a server process that has
  imported ``fn``'s module once (multiprocessing's forkserver), so a new pool
  starts in milliseconds. A worker process that dies (killed, out of memory,
  a crash in C) breaks the pool; the pool is started again and the tasks that
  were in flight are run again, up to ``MAX_ATTEMPTS`` times each.
* ``scheduler="local"``: a ``dask.distributed.LocalCluster`` of ``workers``
  single-threaded worker processes on this machine.
* ``scheduler="HOST:PORT"`` (or ``tcp://HOST:PORT``): a running Dask
  scheduler (``dask scheduler``) and its workers (``dask worker``). Dask runs
  the tasks of a worker that died again on another one.

``fn`` and the tasks must be picklable (``fn`` a module-level function of a
package the workers can import). At most a few tasks per worker are in flight,
so ``tasks`` may be a long lazy iterable. Closing the iterator (``break``,
Ctrl-C) cancels what has not started; tasks already running finish.
docs/sweeps.md says what Dask workers need.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import signal
import uuid
from collections.abc import Callable, Generator, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from haac.errors import HaacError, UsageError

MAX_ATTEMPTS = 3          # runs of a task whose worker process died, before its error is yielded
IN_FLIGHT_PER_WORKER = 4  # tasks queued per worker: enough to keep it busy, few to redo or cancel

Progress = Callable[[int, "int | None"], None]


def run_tasks(fn: Callable[[Any], Any], tasks: Iterable[Any], *, workers: int | None = None,
              scheduler: str | None = None,
              progress: Progress | None = None) -> Iterator[tuple[int, object | BaseException]]:
    """Run ``fn(task)`` for every task; yield ``(index, result or exception)`` as each finishes.

    Parameters
    ----------
    fn : callable
        A picklable function of one argument (module level, importable by the workers).
    tasks : iterable
        The arguments; ``index`` is a task's position in it. Read lazily.
    workers : int, optional
        Worker processes of the local pool or of the LocalCluster (default: the number of
        cores). Not allowed with a scheduler address (the cluster has its own workers).
    scheduler : str, optional
        None for the local process pool, ``"local"`` for a Dask LocalCluster, else the address
        of a running Dask scheduler.
    progress : callable, optional
        Called as ``progress(done, total)`` after every finished task; ``total`` is
        ``len(tasks)`` or None when tasks has no length.

    Yields
    ------
    (int, object or BaseException)
        The task's index and ``fn``'s return value, or the exception it raised (for the
        local pool, ``BrokenProcessPool`` after its worker died ``MAX_ATTEMPTS`` times; for
        Dask, ``KilledWorker``).

    Raises
    ------
    UsageError
        ``workers`` below 1, or given together with a scheduler address.
    HaacError
        The scheduler cannot be reached or Dask is not installed.
    """
    if workers is not None and workers < 1:
        raise UsageError(f"workers: {workers} is below 1")
    try:
        total = len(tasks)  # type: ignore[arg-type]
    except TypeError:
        total = None
    it: Generator[tuple[int, object | BaseException], None, None]
    if scheduler is None:
        it = _run_pool(fn, tasks, workers or os.cpu_count() or 1)
    else:
        if workers is not None and scheduler != "local":
            raise UsageError("workers: the workers of a Dask scheduler are started with `dask worker`")
        it = _run_dask(fn, tasks, workers, scheduler)
    done = 0
    try:
        for item in it:
            done += 1
            if progress is not None:
                progress(done, total)
            yield item
    finally:
        it.close()


def _ignore_sigint() -> None:
    # Ctrl-C is for the parent, which cancels the sweep; workers finish their task
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_pool(fn: Callable[[Any], Any], tasks: Iterable[Any],
              workers: int) -> Generator[tuple[int, object | BaseException], None, None]:
    source = enumerate(tasks)
    retry: list[tuple[int, Any]] = []      # (index, task) whose worker died, to run again
    attempts: dict[int, int] = {}
    limit = workers * IN_FLIGHT_PER_WORKER
    ctx = multiprocessing.get_context("forkserver")
    if fn.__module__ != "__main__":
        ctx.set_forkserver_preload([fn.__module__])  # heeded when the server starts (once per process)
    exhausted = False
    while True:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_ignore_sigint)
        running: dict[Any, tuple[int, Any]] = {}
        broken = False
        try:
            while True:
                while len(running) < limit and not broken:
                    if retry:
                        i, task = retry.pop()
                    else:
                        nxt = None if exhausted else next(source, None)
                        if nxt is None:
                            exhausted = True
                            break
                        i, task = nxt
                    try:
                        running[pool.submit(fn, task)] = (i, task)
                    except BrokenProcessPool:
                        retry.append((i, task))
                        broken = True
                if not running:
                    break
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in finished:
                    i, task = running.pop(fut)
                    exc = fut.exception()
                    if isinstance(exc, BrokenProcessPool):
                        broken = True
                        attempts[i] = attempts.get(i, 0) + 1
                        if attempts[i] < MAX_ATTEMPTS:
                            retry.append((i, task))
                            continue
                        yield i, exc
                    else:
                        yield i, (exc if exc is not None else fut.result())
                if broken and not running:
                    break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        if not broken:
            return
        # a worker died: the pool is unusable; start a new one for the rest


def _run_dask(fn: Callable[[Any], Any], tasks: Iterable[Any], workers: int | None,
              scheduler: str) -> Generator[tuple[int, object | BaseException], None, None]:
    from distributed import Client, LocalCluster, as_completed
    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster, set_as_default=False)
    else:
        try:
            client = Client(scheduler, timeout=10, set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise HaacError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
    prefix = f"haac-{uuid.uuid4().hex[:12]}"
    running: dict[Any, int] = {}
    try:
        source = enumerate(tasks)
        ac = as_completed(loop=client.loop)  # not the default client's loop: there may be another client

        def capacity() -> int:
            return max(1, sum(client.nthreads().values())) * IN_FLIGHT_PER_WORKER

        def refill(cap: int) -> None:
            for i, task in itertools.islice(source, max(0, cap - len(running))):
                fut = client.submit(fn, task, key=f"{prefix}-{i}", pure=False)
                running[fut] = i
                ac.add(fut)

        cap = capacity()
        refill(cap)
        done = 0
        for fut in ac:
            i = running.pop(fut)
            if fut.status == "error":
                yield i, fut.exception()
            elif fut.status == "cancelled":
                yield i, HaacError(f"task {i} was cancelled by the scheduler")
            else:
                yield i, fut.result()
            fut.release()
            done += 1
            if done % 64 == 0:  # workers may have joined or left
                cap = capacity()
            refill(cap)
    finally:
        if running:
            client.cancel(list(running))
        client.close()
        if cluster is not None:
            cluster.close()
