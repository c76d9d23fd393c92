"""Speed of this checkout against a baseline checkout, timed in one run, with a proof of same results.

Run: ``python benchmarks/bench_speed.py --base DIR [--repeat 3] [--cases office,building20]``
where ``DIR`` is another checkout of mrexplore with its kernels built (for the issue's baseline:
``git worktree add /tmp/base 688f4b6 && (cd /tmp/base && python setup.py build_ext --inplace)``).

Each case runs in a fresh process per checkout (``PYTHONPATH=<checkout>/src``), the two checkouts
alternating so that load from other processes falls on both alike. Printed per case and checkout:
the in-run real-time factor (simulated s / the run's wall s, as ``metrics.json`` reports it),
min and median over the repeats; the ratio of the medians and of the best runs; and whether every
metric but the machine ones is the same in both (a digest of the metrics). The machine is shared:
read the medians and the best together.

``startup``: the whole process of ``mrexplore run`` for one simulated second, nearest against rrt
(rrt's start-up cost above nearest's is the difference).
Not collected by pytest (it lives outside ``tests/``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import machine

ROOT = Path(__file__).resolve().parents[1]

# one run inside a fresh interpreter: prints sim time, wall time, factor and a metrics digest
RUNNER = r"""
import hashlib, json, sys
from mrexplore.config import Scenario
from mrexplore.experiments.settings import apply_settings
from mrexplore.sim.loop import Simulation
world, strategy, start, settings = sys.argv[1], sys.argv[2], sys.argv[3], json.loads(sys.argv[4])
sc = apply_settings(Scenario(world=world, strategy=strategy, start=start, seed=1), settings)
m = Simulation(sc).run().metrics
keep = {k: v for k, v in m.items() if k not in ("wall_time_s", "real_time_factor", "scenario")}
digest = hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:12]
print(json.dumps({"sim": m["sim_time_s"], "wall": m["wall_time_s"], "rtf": m["real_time_factor"],
                  "digest": digest, "reason": m.get("stop_reason")}))
"""


def cases(tmp: Path) -> dict[str, tuple[str, str, str, dict]]:
    """name -> (world, strategy, start, settings)."""
    building = tmp / "building100.yaml"
    if not building.exists():
        subprocess.run([sys.executable, "-m", "mrexplore.cli", "generate", "building", "--size", "100x100",
                        "--seed", "1", "--out", str(building)], check=True, env=_env(ROOT))
    b = str(building)
    return {
        "office_cfe": ("office", "cfe", "near", {}),
        "office_nearest": ("office", "nearest", "near", {}),
        "office_rrt": ("office", "rrt", "near", {}),
        "building20_cfe": (b, "cfe", "far", {"robots": 20, "sim.max_time": 60.0}),
        "building20_nearest": (b, "nearest", "far", {"robots": 20, "sim.max_time": 60.0}),
    }


def _env(checkout: Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(checkout / "src")}


def run_case(checkout: Path, case: tuple[str, str, str, dict]) -> dict:
    world, strategy, start, settings = case
    out = subprocess.run([sys.executable, "-c", RUNNER, world, strategy, start, json.dumps(settings)],
                         check=True, capture_output=True, text=True, env=_env(checkout)).stdout
    return json.loads(out.strip().splitlines()[-1])


def startup(checkout: Path, strategy: str) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "mrexplore.cli", "run", "--world", "office", "--strategy",
                        strategy, "--set", "sim.max_time=1", "--quiet", "--out", str(Path(tmp) / "r")],
                       check=True, capture_output=True, env=_env(checkout))
        return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--base", type=Path, required=True, help="the baseline checkout (kernels built)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cases", default="office_cfe,office_nearest,office_rrt,building20_cfe,"
                        "building20_nearest,startup")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"base: {args.base}   new: {ROOT}")
    checkouts = {"base": args.base.resolve(), "new": ROOT}
    with tempfile.TemporaryDirectory() as tmp:
        table = cases(Path(tmp))
        for name in args.cases.split(","):
            if name == "startup":
                walls: dict = {(c, s): [] for c in checkouts for s in ("nearest", "rrt")}
                for _ in range(args.repeat):
                    for c, path in checkouts.items():
                        for s in ("nearest", "rrt"):
                            walls[c, s].append(startup(path, s))
                for c in checkouts:
                    near, rrt = min(walls[c, "nearest"]), min(walls[c, "rrt"])
                    print(f"startup {c:4s}: 1 simulated s whole process, best of {args.repeat}: nearest "
                          f"{near:.2f} s, rrt {rrt:.2f} s, rrt above nearest {rrt - near:+.2f} s")
                continue
            runs: dict[str, list[dict]] = {c: [] for c in checkouts}
            for _ in range(args.repeat):
                for c, path in checkouts.items():
                    runs[c].append(run_case(path, table[name]))
            line = []
            for c in checkouts:
                f = [r["rtf"] for r in runs[c]]
                line.append(f"{c} {runs[c][0]['sim']:.0f} s sim, factor min {min(f):6.1f} "
                            f"median {statistics.median(f):6.1f} max {max(f):6.1f}")
            med = statistics.median(r["rtf"] for r in runs["new"]) / statistics.median(
                r["rtf"] for r in runs["base"])
            best = max(r["rtf"] for r in runs["new"]) / max(r["rtf"] for r in runs["base"])
            digests = {r["digest"] for c in checkouts for r in runs[c]}
            print(f"{name:20s} {' | '.join(line)} | ratio median {med:.2f}x best {best:.2f}x | "
                  f"{'same metrics' if len(digests) == 1 else 'METRICS DIFFER'}", flush=True)


if __name__ == "__main__":
    main()
