"""Campaigns in-process, on a process pool and on a Dask cluster."""

import pytest

from taskqp import TaskqpError
from taskqp.tools.campaign import run_campaign


def square_plus_one(x):
    return x * x + 1


def test_in_process_keeps_order_and_reports_progress():
    """workers=1 maps in order and reports every completion."""
    seen = []
    assert run_campaign(
        square_plus_one, range(5), workers=1, progress=lambda d, t, _: seen.append((d, t))
    ) == [1, 2, 5, 10, 17]
    assert seen[-1] == (5, 5) and len(seen) == 5


def test_process_pool_returns_results_in_item_order():
    """A two-process pool returns results in the items' order."""
    assert run_campaign(square_plus_one, range(8), workers=2) == [x * x + 1 for x in range(8)]


def test_dask_cluster_by_scheduler_address():
    """Given a scheduler address the scenes run on that Dask cluster."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        assert run_campaign(square_plus_one, range(6), scheduler=cluster.scheduler_address) == [
            x * x + 1 for x in range(6)
        ]


def test_bad_workers_and_unreachable_scheduler_raise():
    """workers < 1 and an unreachable scheduler are clear errors."""
    with pytest.raises(TaskqpError, match="workers must be >= 1"):
        run_campaign(square_plus_one, [1, 2], workers=0)
    pytest.importorskip("distributed")
    with pytest.raises(TaskqpError, match="cannot reach the Dask scheduler"):
        run_campaign(square_plus_one, [1], scheduler="tcp://127.0.0.1:1", connect_timeout=1.0)


def test_default_workers_use_the_pool(monkeypatch):
    """Without workers= the pool gets one process per core (at most one per item)."""
    import taskqp.tools.campaign as campaign

    calls = []
    monkeypatch.setattr(
        campaign,
        "_on_pool",
        lambda f, todo, workers, finished: calls.append(workers) or [finished(i, f(x), 0.0) for i, x in todo],
    )
    monkeypatch.setattr(campaign.os, "cpu_count", lambda: 2)
    assert run_campaign(square_plus_one, range(3)) == [1, 2, 5] and calls == [2]
