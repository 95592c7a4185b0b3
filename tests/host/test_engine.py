"""haac.engine: the same results from the process pool and from Dask, errors
as values, and tasks of a killed worker run again."""

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from haac import engine
from haac.errors import HaacError, UsageError


def square(x):
    if x == 5:
        raise ValueError("five")
    return x * x, os.getpid()


def blocking(task):
    """Task `block` sleeps on its first attempt until its worker is killed;
    its second attempt (the marker exists) returns at once."""
    i, block, marker = task
    if i == block and not os.path.exists(marker):
        Path(marker + ".tmp").write_text(str(os.getpid()))
        os.replace(marker + ".tmp", marker)
        time.sleep(120)
    return i * 10, os.getpid()


def collect(it):
    out = {}
    for i, r in it:
        assert i not in out, f"task {i} reported twice"
        out[i] = r
    return out


def values(res):
    return {i: (r if isinstance(r, BaseException) else r[0]) for i, r in res.items()}


def check_squares(res, n):
    assert sorted(res) == list(range(n))
    for i, r in res.items():
        if i == 5:
            assert isinstance(r, ValueError) and str(r) == "five"
        else:
            assert r[0] == i * i


def test_pool_runs_every_task_and_returns_errors_as_values():
    seen = []
    res = collect(engine.run_tasks(square, list(range(12)), workers=2, progress=lambda d, t: seen.append((d, t))))
    check_squares(res, 12)
    assert seen == [(d, 12) for d in range(1, 13)]


def test_pool_reads_a_lazy_iterable():
    res = collect(engine.run_tasks(square, (i for i in range(7)), workers=1))
    check_squares(res, 7)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as c:
        with distributed.Client(c) as client:
            yield c, client


def test_local_cluster_gives_the_pool_results():
    res = collect(engine.run_tasks(square, list(range(12)), workers=2, scheduler="local"))
    check_squares(res, 12)
    assert values(res).keys() == values(collect(engine.run_tasks(square, list(range(12)), workers=2))).keys()


def test_scheduler_address(cluster):
    c, _ = cluster
    res = collect(engine.run_tasks(square, list(range(9)), scheduler=c.scheduler_address))
    check_squares(res, 9)


def _kill_when_marked(marker, pids):
    deadline = time.monotonic() + 60
    while not os.path.exists(marker) and time.monotonic() < deadline:
        time.sleep(0.02)
    pid = int(Path(marker).read_text())
    pids.append(pid)
    os.kill(pid, signal.SIGKILL)  # a worker process this test started


@pytest.mark.parametrize("where", ["pool", "dask"])
def test_tasks_of_a_killed_worker_run_again(where, tmp_path, cluster):
    marker = str(tmp_path / "started")
    n, block = 16, 3
    tasks = [(i, block, marker) for i in range(n)]
    killed = []
    th = threading.Thread(target=_kill_when_marked, args=(marker, killed), daemon=True)
    th.start()
    kw = {"workers": 2} if where == "pool" else {"scheduler": cluster[0].scheduler_address}
    res = collect(engine.run_tasks(blocking, tasks, **kw))
    th.join(5)
    assert killed, "the blocking task never started"
    assert sorted(res) == list(range(n))
    assert all(r[0] == i * 10 for i, r in res.items())
    assert res[block][1] != killed[0]  # done again by another worker process


def test_bad_arguments_are_one_line_errors():
    with pytest.raises(UsageError, match="workers"):
        list(engine.run_tasks(square, [1], workers=0))
    with pytest.raises(UsageError, match="dask worker"):
        list(engine.run_tasks(square, [1], workers=2, scheduler="tcp://127.0.0.1:1"))
    with pytest.raises(HaacError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:1"):
        list(engine.run_tasks(square, [1], scheduler="tcp://127.0.0.1:1"))
