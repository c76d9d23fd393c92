"""A small batch through a real Dask scheduler and two workers, each its own process."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import time
import zlib
from pathlib import Path

import pytest

pytest.importorskip("distributed", reason="dask.distributed is not installed: "
                    "pip install 'mrexplore[dask]' to run these tests")

from mrexplore import strategies  # noqa: E402
from mrexplore.experiments import ExperimentPlan, run_batch  # noqa: E402
from mrexplore.io.atomic import atomic_dir, atomic_write_json  # noqa: E402
from mrexplore.io.records import read_results_csv  # noqa: E402
from mrexplore.params import param  # noqa: E402


@dataclasses.dataclass(frozen=True)
class NoParams:
    level: int = param(1, "unused")


def fake_runner(scenario, run_dir: Path) -> dict:
    """Deterministic metrics and the worker's pid (to see that the runs left this process)."""
    value = (zlib.crc32(f"{scenario.world}/{scenario.strategy}".encode()) % 1000) + scenario.seed
    metrics = {"world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
               "robots": scenario.robots, "seed": scenario.seed, "stop_reason": "explored",
               "complete": True, "error": None, "exploration_time_s": float(value),
               "distance_m": [1.0] * scenario.robots, "map_overlap": {"merged": 0.5}}
    if scenario.strategy == "beta" and scenario.seed == 2:
        raise RuntimeError("boom")
    with atomic_dir(run_dir, replace=True) as temp:
        atomic_write_json(temp / "metrics.json", metrics)
        (temp / "pid").write_text(str(os.getpid()))
    return metrics


def machine_free(out: Path) -> list[dict]:
    """results.csv without wall-clock time (a property of the machine, not of the run)."""
    return [{k: v for k, v in row.items() if k != "wall_time_s"}
            for row in read_results_csv(out / "results.csv")]


def _wait_for(path: Path, process: subprocess.Popen, timeout: float, log: Path) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if process.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"dask scheduler did not start:\n{log.read_text()}")
        time.sleep(0.1)


def _stop(processes: list[subprocess.Popen]) -> None:
    for process in processes:
        if process.poll() is None:
            process.terminate()
    for process in processes:
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture
def cluster(tmp_path):
    """``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1; yields the address."""
    from distributed import Client

    scheduler_file = tmp_path / "scheduler.json"
    python = [sys.executable, "-m"]
    # The scheduler unpickles the task graph and the workers run it: both import this module
    # (fake_runner is pickled by reference), so they get the folder pytest imported it from.
    root = Path(__file__).parents[len(__name__.split(".")) - 1]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(root), *filter(None, [os.environ.get("PYTHONPATH")])])}
    log = open(tmp_path / "dask.log", "w")  # noqa: SIM115 - closed in finally
    quiet = {"stdout": subprocess.DEVNULL, "stderr": log, "env": env}
    processes = [subprocess.Popen(
        [*python, "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
         "--no-dashboard", "--scheduler-file", str(scheduler_file)], **quiet)]
    try:
        _wait_for(scheduler_file, processes[0], 60, tmp_path / "dask.log")
        for i in range(2):
            processes.append(subprocess.Popen(
                [*python, "distributed.cli.dask_worker", "--scheduler-file", str(scheduler_file),
                 "--nthreads", "1", "--no-dashboard", "--no-nanny", "--name", f"w{i}",
                 "--local-directory", str(tmp_path / f"w{i}")], **quiet))
        with Client(scheduler_file=str(scheduler_file), timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            address = client.scheduler.address
        yield address
    finally:
        _stop(processes[::-1])
        log.close()


@pytest.fixture
def test_strategies(monkeypatch):
    for name in ("alpha", "beta"):
        spec = strategies.StrategySpec(name, "test", NoParams, lambda params: None)
        monkeypatch.setitem(strategies.REGISTRY, name, spec)


def test_batch_on_a_dask_cluster_equals_the_serial_batch(cluster, tmp_path, test_strategies):
    plan = ExperimentPlan(worlds=("office", "maze"), starts=("near",),
                          strategies=("alpha", "beta"), robots=(2,), runs=3, seed=1)
    seen = []
    summary = run_batch(plan, tmp_path / "dask", scheduler=cluster, runner=fake_runner,
                        progress=lambda *a: seen.append(a))
    run_batch(plan, tmp_path / "serial", runner=fake_runner)
    assert (summary.total, summary.ran, summary.failed) == (12, 12, 2)
    assert seen[-1] == (12, 2, 12)
    assert machine_free(tmp_path / "dask") == machine_free(tmp_path / "serial")
    pids = {p.read_text() for p in (tmp_path / "dask/runs").rglob("pid")}
    assert str(os.getpid()) not in pids and pids
    error = tmp_path / "dask/runs/n2/office_near_beta_2/metrics.json"
    assert "RuntimeError: boom" in error.read_text()


@pytest.mark.slow
def test_real_runs_on_a_dask_cluster(cluster, tmp_path):
    """The default runner (simulation + outputs) on the workers: two short real runs."""
    plan = ExperimentPlan(worlds=("warehouse",), starts=("near",), strategies=("nearest",),
                          robots=(2,), runs=2, seed=1, settings={"sim.max_time": 8})
    summary = run_batch(plan, tmp_path, scheduler=cluster)
    assert (summary.ran, summary.failed) == (2, 0)
    rows = read_results_csv(tmp_path / "results.csv")
    assert [r["seed"] for r in rows] == [1, 2]
    assert all(r["sim_time_s"] > 0 and r["r2_dist_m"] is not None for r in rows)
    assert (tmp_path / "runs/n2/warehouse_near_nearest_1/trace.csv").is_file()


PLUGIN = '''
import dataclasses

from mrexplore.params import param
from mrexplore.strategies import StrategySpec, make_strategy, register


@dataclasses.dataclass(frozen=True)
class P:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)


class Shipped:
    def __init__(self, params):
        self.rate_hz = params.rate_hz
        self.inner = make_strategy("nearest")

    def reset(self, team, rng):
        self.inner.reset(team, rng)

    def decide(self, obs):
        return self.inner.decide(obs)


register(StrategySpec("shipped", "nearest, from a plugin file the workers cannot read", P, Shipped))
'''


def test_plugin_strategies_reach_workers_that_cannot_read_the_file(cluster, tmp_path, monkeypatch):
    """The plugin's text goes with every task: the file is gone before the workers run."""
    monkeypatch.setattr(strategies, "REGISTRY", dict(strategies.REGISTRY))
    plugin = tmp_path / "plugin_src" / "shipped.py"
    plugin.parent.mkdir()
    plugin.write_text(PLUGIN)
    plan = ExperimentPlan(worlds=("warehouse",), starts=("near",), strategies=("shipped",),
                          robots=(2,), runs=2, seed=1, settings={"sim.max_time": 4},
                          plugins=(str(plugin),))
    plugin.unlink()  # like a worker on another machine: no such file there
    plugin.parent.rmdir()
    summary = run_batch(plan, tmp_path / "out", scheduler=cluster)
    errors = [p.read_text() for p in (tmp_path / "out/runs").rglob("error.txt")]
    assert (summary.ran, summary.failed) == (2, 0), errors
    rows = read_results_csv(tmp_path / "out/results.csv")
    assert [(r["strategy"], r["stop_reason"]) for r in rows] == [("shipped", "time_limit")] * 2
