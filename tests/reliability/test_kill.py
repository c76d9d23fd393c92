"""Killing a batch or a run: no worker outlives its batch, no temporary folder is left behind,
and the same command resumes without redoing finished runs. Real subprocesses, found via /proc."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mrexplore.io.atomic import TEMP_MARK

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").is_file(),
                                reason="needs /proc (Linux): the test finds the worker processes there")

GONE_WITHIN_S = 5.0  # how soon the workers of a killed batch must be gone [s]


def batch_command(out: Path) -> list[str]:
    return [sys.executable, "-m", "mrexplore.cli", "batch", "--worlds", "warehouse",
            "--strategies", "nearest", "--runs", "4", "--workers", "2", "--set", "sim.max_time=20",
            "--out", str(out)]


def _stat(pid: int) -> list[str] | None:
    """The fields of /proc/PID/stat after the command name (state first), or None."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` now (children, their children, ...)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (fields := _stat(int(entry.name))) is not None:
            children.setdefault(int(fields[1]), []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def running(pid: int) -> bool:
    fields = _stat(pid)
    return fields is not None and fields[0] not in ("Z", "X")


def finished_runs(out: Path) -> dict[Path, int]:
    """metrics.json of every finished run -> its mtime [ns]."""
    return {p: p.stat().st_mtime_ns for p in (out / "runs").glob("n*/*/metrics.json")}


def start_and_wait_for_a_run(out: Path) -> tuple[subprocess.Popen, set[int]]:
    """Start the batch; return it once a run finished, with every process it started by then."""
    process = subprocess.Popen(batch_command(out), stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    workers: set[int] = set()
    deadline = time.monotonic() + 120
    while not finished_runs(out):
        if process.poll() is not None or time.monotonic() > deadline:
            process.kill()
            raise AssertionError(f"the batch ended before a run finished: {process.communicate()}")
        workers |= descendants(process.pid)
        time.sleep(0.02)
    workers |= descendants(process.pid)
    return process, workers


def wait_gone(pids: set[int], timeout: float) -> set[int]:
    deadline = time.monotonic() + timeout
    alive = {pid for pid in pids if running(pid)}
    while alive and time.monotonic() < deadline:
        time.sleep(0.05)
        alive = {pid for pid in alive if running(pid)}
    return alive


def leftovers(out: Path) -> list[Path]:
    return [p for p in out.rglob("*") if TEMP_MARK in p.name]


def test_sigkill_of_a_batch_leaves_no_worker_and_the_rerun_resumes(tmp_path):
    out = tmp_path / "b"
    process, workers = start_and_wait_for_a_run(out)
    assert process.poll() is None, "the batch ended before it could be killed"
    assert len(workers) >= 2, workers  # the two workers (and spawn's resource tracker)
    process.kill()
    process.communicate(timeout=10)
    time.sleep(0.3)  # a rename under way at the kill may still land
    finished = finished_runs(out)
    assert wait_gone(workers, GONE_WITHIN_S) == set(), "workers outlived their killed batch"
    assert finished_runs(out) == finished, "runs were written after the batch was killed"
    assert 1 <= len(finished) < 4, "the kill came too late to test a resume"

    again = subprocess.run(batch_command(out), capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"4 runs ({len(finished)} already done, {4 - len(finished)} run now, 0 failed)" in \
        again.stdout
    now = finished_runs(out)
    assert len(now) == 4
    assert {path: now[path] for path in finished} == finished  # not redone
    assert leftovers(out) == []


def test_sigterm_of_a_batch_stops_the_workers_and_writes_the_results(tmp_path):
    out = tmp_path / "b"
    process, workers = start_and_wait_for_a_run(out)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert "interrupted after" in stderr and "run the same command again" in stderr
    assert "Traceback" not in stderr
    assert wait_gone(workers, GONE_WITHIN_S) == set()
    assert (out / "results.csv").is_file()
    assert leftovers(out) == []


def test_sigterm_of_a_run_writes_nothing_and_exits_143(tmp_path):
    out = tmp_path / "r"
    cmd = [sys.executable, "-m", "mrexplore.cli", "run", "--world", "maze", "--start", "far",
           "--strategy", "nearest", "--quiet", "--out", str(out)]
    process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)  # imported and simulating: the whole run takes about 7 s
    assert process.poll() is None, "the run ended before it could be interrupted"
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert stderr.strip().splitlines() == [f"interrupted; {out} was not written"]
    assert list(tmp_path.iterdir()) == []
