"""Executors: each runs a list of tasks and yields one :class:`RunOutcome` per task as runs finish.

The serial, process and Dask executors all call the same :func:`execute_task`; the serial path is
the parallel one with one worker.
"""

from __future__ import annotations

import multiprocessing
import signal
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


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: let only the parent react, and stop its workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def processes(tasks: list[RunTask], workers: int) -> Outcomes:
    # An explicit spawn context, made here: no fork of a threaded parent, no global start method.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_ignore_sigint)
    futures = {pool.submit(execute_task, task): task for task in tasks}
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
