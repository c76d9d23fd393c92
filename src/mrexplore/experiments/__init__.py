"""Experiments: plans, one run, executors (local processes or Dask) and batches.

``settings`` applies ``--set`` keys and scenario files; ``plan`` is the factorial grid; ``runner``
runs one task; ``executors`` run many; ``batch`` ties them together; ``conformance`` checks a
strategy against the contract in the real simulator.
"""

from mrexplore.experiments.batch import BatchSummary, collect_records, run_batch
from mrexplore.experiments.plan import ExperimentPlan, GridPoint, RunSpec, load_plan, plan_from_dict
from mrexplore.experiments.runner import (
    RunOutcome,
    RunTask,
    error_metrics,
    execute_task,
    simulate_run,
)

__all__ = ["BatchSummary", "ExperimentPlan", "GridPoint", "RunOutcome", "RunSpec", "RunTask",
           "collect_records", "error_metrics", "execute_task", "load_plan", "plan_from_dict",
           "run_batch", "simulate_run"]
