"""Campaigns under faults, with real worker processes: a scene that raises, exits or segfaults
costs only that scene; results stream to a JSONL journal; a campaign resumes from it; Ctrl-C
stops it keeping what finished."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from campaign_scenes import faulty, square
from helpers import default_sigint

from taskqp import TaskqpError
from taskqp.tools.campaign import run_campaign

ROOT = Path(__file__).resolve().parents[3]


def test_raising_exiting_and_segfaulting_scenes_cost_only_themselves(tmp_path):
    """Of ten scenes, the one that raises, the one that os._exit()s and the one that segfaults fail;
    the seven others return, and every failure is recorded with its kind."""
    journal = tmp_path / "scenes.jsonl"
    results = run_campaign(faulty, range(10), workers=2, journal=journal)
    assert list(results) == [x * x for x in range(10) if x not in (3, 5, 7)]
    kinds = {f.index: f.kind for f in results.failures}
    assert kinds == {3: "exception", 5: "exit", 7: "signal"}
    failure = {f.index: f for f in results.failures}
    assert "scene three is broken" in failure[3].traceback and failure[5].exit_code == 7
    assert "SIGSEGV" in failure[7].error
    lines = [json.loads(line) for line in journal.read_text().splitlines()]
    assert lines[0]["journal"] == 2 and len(lines) == 11
    assert sum(r.get("status") == "failed" for r in lines) == 3
    assert results.failure_summary()["count"] == 3


def test_in_process_exceptions_are_recorded():
    """workers=1 records a raising scene with its traceback and keeps the others."""
    results = run_campaign(faulty, [1, 3, 4], workers=1)
    assert list(results) == [1, 16] and results.failures[0].kind == "exception"
    assert "RuntimeError" in results.failures[0].traceback


def test_a_campaign_resumes_from_its_journal(tmp_path):
    """Scenes recorded in the journal are not run again; a truncated last line is dropped."""
    journal = tmp_path / "scenes.jsonl"
    run_campaign(square, range(4), workers=1, journal=journal, label="resume")
    lines = journal.read_text().splitlines()
    journal.write_text("\n".join(lines[:3]) + "\n" + lines[3][:7])  # scenes 0, 1 kept; 2 cut short
    seen = []
    results = run_campaign(
        square, range(4), workers=1, journal=journal, label="resume", progress=lambda d, t, _: seen.append(d)
    )
    assert list(results) == [0, 1, 4, 9] and results.resumed == 2 and seen == [3, 4]
    assert len(journal.read_text().splitlines()) == 5


def test_a_journal_of_another_campaign_is_refused(tmp_path):
    """Resuming from a journal written by another campaign raises instead of mixing campaigns."""
    journal = tmp_path / "scenes.jsonl"
    run_campaign(square, range(3), workers=1, journal=journal, label="one")
    with pytest.raises(TaskqpError, match="journal of another campaign"):
        run_campaign(square, range(3), workers=1, journal=journal, label="two")


def test_a_grown_campaign_reuses_only_matching_scenes(tmp_path):
    """Five scenes after three reuse the three; a changed item at an index is run again."""
    journal = tmp_path / "scenes.jsonl"
    run_campaign(square, range(3), workers=1, journal=journal)
    grown = run_campaign(square, range(5), workers=1, journal=journal)
    assert list(grown) == [0, 1, 4, 9, 16] and grown.resumed == 3
    changed = run_campaign(square, [0, 1, 7, 3, 4], workers=1, journal=journal)
    assert list(changed) == [0, 1, 49, 9, 16] and changed.resumed == 4


def test_sigint_stops_a_running_campaign_and_keeps_what_finished(tmp_path):
    """SIGINT to a campaign whose remaining scenes sleep 30 s: it stops at once (within a few
    seconds, no 30 s wait), exits with the interruption, and the journal has the finished scenes."""
    journal = tmp_path / "scenes.jsonl"
    script = textwrap.dedent(
        f"""
        import sys
        sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / "tests")!r}]
        from campaign_scenes import slow
        from taskqp.tools.campaign import CampaignInterrupted, run_campaign
        try:
            run_campaign(slow, range(8), workers=2, journal={str(journal)!r},
                         progress=lambda d, t, _: print("done", d, flush=True))
        except CampaignInterrupted as err:
            print("interrupted", err.done, flush=True)
            sys.exit(130)
        """
    )
    process = subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=default_sigint,
    )
    try:
        for line in process.stdout:
            if line.startswith("done 4"):
                break
        os.kill(process.pid, signal.SIGINT)
        out, _ = process.communicate(timeout=15)  # the sleeping scenes would take 30 s
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 130 and "interrupted 4" in out
    records = [json.loads(line) for line in journal.read_text().splitlines()[1:]]
    assert sorted(r["index"] for r in records) == [0, 1, 2, 3]
    for _ in range(30):  # the multiprocessing resource tracker exits just after its parent
        leftover = subprocess.run(["pgrep", "-s", str(process.pid)], capture_output=True, text=True).stdout
        if not leftover.strip():
            break
        time.sleep(0.1)
    assert not leftover.strip(), f"processes left running: {leftover}"


def test_dask_records_a_raising_scene_and_keeps_the_others(tmp_path):
    """On a Dask cluster a scene that raises is a recorded failure; the others return."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        results = run_campaign(
            faulty, [1, 2, 3, 4], scheduler=cluster.scheduler_address, journal=tmp_path / "scenes.jsonl"
        )
    assert list(results) == [1, 4, 16] and [f.index for f in results.failures] == [2]
    assert "scene three is broken" in results.failures[0].traceback
