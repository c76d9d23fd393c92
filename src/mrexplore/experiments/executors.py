"""Executors: each runs a list of tasks and yields one :class:`RunOutcome` per task as runs finish.

The serial, process and Dask executors all call the same :func:`execute_task`; the serial path is
the parallel one with one worker.

Local workers never outlive their batch. A SIGKILL of the parent cannot be caught, so each worker
watches its parent: on Linux the kernel sends it SIGTERM when the parent dies
(``prctl(PR_SET_PDEATHSIG)``); elsewhere a daemon thread polls ``os.getppid()``. A worker that
gets SIGTERM (so too from :func:`_stop_workers`) ends its run (its temporary folder is removed
by :func:`mrexplore.io.atomic.atomic_dir`) and exits at once, without finishing or writing it.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Generator
from concurrent.futures import ProcessPoolExecutor, as_completed

from mrexplore.errors import InputError
from mrexplore.experiments.runner import RunOutcome, RunTask, execute_task, lost

__all__ = ["DASK_HINT", "dask_cluster", "processes", "serial"]

Outcomes = Generator[RunOutcome, None, None]
DASK_HINT = "pip install 'mrexplore[dask]'"


def serial(tasks: list[RunTask]) -> Outcomes:
    for task in tasks:
        yield execute_task(task)


_PR_SET_PDEATHSIG = 1
_PARENT_POLL_S = 0.5  # how often a worker without PR_SET_PDEATHSIG checks for its parent [s]


class _Stopped(BaseException):
    """SIGTERM in a worker during a run: unwinds the run (temporary folders go), then exit."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


_in_task = False  # per worker process: a run is under way (see _on_terminate)


def _on_terminate(signum: int, frame: object) -> None:
    if _in_task:
        raise _Stopped(signum)
    os._exit(128 + signum)  # idle: nothing to clean up


def _exit_with_parent(parent: int) -> None:
    """Have the kernel send SIGTERM when the parent dies; else poll for it in a thread."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) == 0:
                if os.getppid() != parent:  # it died before prctl took effect
                    os._exit(128 + signal.SIGTERM)
                return
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(_PARENT_POLL_S)
        os._exit(128 + signal.SIGTERM)

    threading.Thread(target=watch, name="mrexplore-parent-watch", daemon=True).start()


def _init_worker(parent: int) -> None:
    # Ctrl-C reaches the whole process group: let only the parent react, and stop its workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_terminate)
    _exit_with_parent(parent)


def _work(task: RunTask) -> RunOutcome:
    """:func:`execute_task` in a pool worker; SIGTERM ends the worker, the run is not written."""
    global _in_task
    _in_task = True
    try:
        return execute_task(task)
    except _Stopped as stop:
        os._exit(128 + stop.signum)
    finally:
        _in_task = False


def processes(tasks: list[RunTask], workers: int) -> Outcomes:
    # An explicit spawn context, made here: no fork of a threaded parent, no global start method.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_init_worker, initargs=(os.getpid(),))
    futures = {pool.submit(_work, task): task for task in tasks}
    try:
        for future in as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # BrokenProcessPool: a worker died
                outcome = lost(futures[future], exc)
            yield outcome
    except BaseException:
        _stop_workers(pool)
        raise
    pool.shutdown(wait=True)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End the workers of an interrupted pool now instead of after their current run."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    # Before 3.14 there is no public way; shutdown() drops _processes, so take them first.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


def dask_cluster(tasks: list[RunTask], address: str) -> Outcomes:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_as_completed
    except ImportError:
        raise InputError(f"--scheduler needs dask.distributed: {DASK_HINT}") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    futures = []
    try:
        futures = client.map(execute_task, tasks, pure=False)
        by_key = {future.key: task for future, task in zip(futures, tasks, strict=True)}
        for future in dask_as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # KilledWorker and the like
                outcome = lost(by_key[future.key], exc)
            yield outcome
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        client.close()
