"""The 24 reference runs (4 worlds x near/far x cfe/rrt/nearest, seed 1) and a comparison of two
sets of them: every metric but wall time and the real-time factor must be identical.

Run it in each checkout to compare (each with its own installed package)::

    python benchmarks/same_metrics.py --out /tmp/before      # in the old checkout
    python benchmarks/same_metrics.py --out /tmp/after       # in the new one
    python benchmarks/same_metrics.py --compare /tmp/before /tmp/after

``--rename old=new`` maps a metric key of the older set to its newer name (the seed thesis'
variants were once called ``seed_*``, now ``thesis_*``). Scenario parameters and metric keys that
only the newer set has are listed, not counted as differences. ``--set KEY=VALUE`` passes a setting
to every run (``--set timing.vary=false`` compares against a set made before the variation
model). Exit code 1 when any metric differs.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

WORLDS = ("blocks", "maze", "office", "warehouse")
STARTS = ("near", "far")
STRATEGIES = ("cfe", "rrt", "nearest")
MACHINE = ("wall_time_s", "real_time_factor")


def run_all(out: Path, workers: int, settings: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)

    def one(case: tuple[str, str, str]) -> None:
        world, start, strategy = case
        name = f"{world}_{start}_{strategy}"
        cmd = [sys.executable, "-m", "mrexplore.cli", "run", "--world", world, "--start", start,
               "--strategy", strategy, "--seed", "1", "--json", "--quiet",
               "--out", str(out / "runs" / name)] + [a for kv in settings for a in ("--set", kv)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        (out / f"{name}.json").write_text(done.stdout)
        if done.returncode != 0:
            print(f"{name}: exit {done.returncode}: {done.stderr.strip()}", file=sys.stderr)

    cases = [(w, s, k) for w in WORLDS for s in STARTS for k in STRATEGIES]
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(one, cases))


def compare(a: Path, b: Path, rename: dict[str, str]) -> int:
    differ, new_keys = 0, set()
    files = sorted(a.glob("*.json"))
    for path in files:
        old = json.loads(path.read_text())
        new = json.loads((b / path.name).read_text())
        old = {rename.get(k, k): v for k, v in old.items()}
        keys = [k for k in sorted(old) if k not in (*MACHINE, "scenario")]
        new_keys |= {k for k in new if k not in old}
        diffs = [k for k in keys if old.get(k) != new.get(k)]
        for section, values in old["scenario"].items():
            other = new["scenario"].get(section)
            if isinstance(values, dict):
                diffs += [f"scenario.{section}.{k}" for k in values if other.get(k) != values[k]]
                new_keys |= {f"{section}.{k}" for k in other if k not in values}
            elif other != values:
                diffs.append(f"scenario.{section}")
        if diffs:
            differ += 1
            print(f"{path.stem}: differs in {', '.join(diffs[:6])}")
    print(f"{len(files) - differ} of {len(files)} runs identical in every metric"
          + (f"; parameters new in {b}: {', '.join(sorted(new_keys))}" if new_keys else ""))
    return 1 if differ else 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, help="run the 24 runs and write their JSON here")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"))
    parser.add_argument("--rename", action="append", default=[], help="old=new metric key")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scenario setting for every run (e.g. timing.vary=false)")
    args = parser.parse_args()
    if args.out:
        run_all(args.out, args.workers, args.set)
    if args.compare:
        rename = dict(item.split("=", 1) for item in args.rename)
        sys.exit(compare(*args.compare, rename))


if __name__ == "__main__":
    main()
