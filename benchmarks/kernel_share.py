"""How much of a run's loop is spent inside the compiled kernels, and the speed-up a loop with no
Python at all between them would have (the floor of the faithful model at its rates).

Run: ``python benchmarks/kernel_share.py [--cases office_cfe,maze_cfe,maze_rrt,building20_cfe,
building20_nearest]``

Every function of the five compiled modules (``_kernels``, ``_rollout``, ``_rrt``,
``_rrt_filter``, ``_baselines``) is wrapped in a timer before the simulator is imported (the
package calls them as module attributes), each case runs once in its own interpreter, and the
wrapper's own cost (calls times the time of a wrapped empty call, measured in the same process)
is taken off. Printed per case: simulated time, the loop's in-run wall time and real-time factor,
the kernels' time and share, the factor the kernels alone allow (simulated time / kernel time) and
its ratio to the measured factor, and the five costliest kernels.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_speed import ROOT, _env
from bench_speed import cases as speed_cases
from machine_info import machine

RUNNER = r"""
import collections, json, sys, time
import mrexplore._baselines, mrexplore._kernels, mrexplore._rollout, mrexplore._rrt, mrexplore._rrt_filter
spent = collections.defaultdict(float)
calls = collections.Counter()

def timed(f, name):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return f(*args, **kwargs)
        finally:
            spent[name] += time.perf_counter() - t0
            calls[name] += 1
    return wrapper

for mod in (mrexplore._kernels, mrexplore._rollout, mrexplore._rrt, mrexplore._rrt_filter,
            mrexplore._baselines):
    for name in dir(mod):
        f = getattr(mod, name)
        if not name.startswith("_") and callable(f) and not isinstance(f, type):
            setattr(mod, name, timed(f, name))

empty = timed(lambda: None, "empty")
for _ in range(100000):
    empty()
per_call = spent.pop("empty") / calls.pop("empty")

from mrexplore.config import Scenario
from mrexplore.experiments.settings import apply_settings
from mrexplore.sim.loop import Simulation
world, strategy, start, settings = sys.argv[1], sys.argv[2], sys.argv[3], json.loads(sys.argv[4])
sc = apply_settings(Scenario(world=world, strategy=strategy, start=start, seed=1), settings)
m = Simulation(sc).run().metrics
net = {k: max(v - calls[k] * per_call, 0.0) for k, v in spent.items()}
print(json.dumps({"sim": m["sim_time_s"], "wall": m["wall_time_s"], "kernels": sum(net.values()),
                  "calls": sum(calls.values()), "per_call_us": per_call * 1e6,
                  "top": sorted(net.items(), key=lambda kv: -kv[1])[:5]}))
"""


def cases(tmp: Path) -> dict[str, tuple[str, str, str, dict]]:
    """name -> (world, strategy, start, settings): ``bench_speed.py``'s cases and maze near."""
    return {**speed_cases(tmp), "maze_cfe": ("maze", "cfe", "near", {}),
            "maze_rrt": ("maze", "rrt", "near", {})}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", default="office_cfe,maze_cfe,maze_rrt,building20_cfe,"
                        "building20_nearest")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as tmp:
        table = cases(Path(tmp))
        for name in args.cases.split(","):
            world, strategy, start, settings = table[name]
            out = subprocess.run([sys.executable, "-c", RUNNER, world, strategy, start,
                                  json.dumps(settings)], check=True, capture_output=True,
                                 text=True, env=_env(ROOT)).stdout
            r = json.loads(out.strip().splitlines()[-1])
            factor, floor = r["sim"] / r["wall"], r["sim"] / r["kernels"]
            top = ", ".join(f"{k} {v:.2f}" for k, v in r["top"])
            print(f"{name:20s} {r['sim']:6.1f} s sim, loop {r['wall']:6.2f} s (factor {factor:5.1f}), "
                  f"kernels {r['kernels']:6.2f} s = {100 * r['kernels'] / r['wall']:4.1f} % "
                  f"({r['calls']} calls, wrapper {r['per_call_us']:.2f} us each taken off); "
                  f"kernels alone: factor {floor:5.1f} = {floor / factor:.2f}x the loop's")
            print(f"{'':20s} top: {top}")


if __name__ == "__main__":
    main()
