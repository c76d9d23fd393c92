"""Real-time factor of whole runs, and the time of each hot kernel against its slow twin.

Run: ``python benchmarks/bench_run.py [--repeat N] [--quick]``. Prints the machine, then

1. whole-process runs of the command line (``mrexplore run ... --json``), each timed from process
   start to exit: simulated seconds / wall seconds is the real-time factor (real time is the
   baseline: factor 1);
2. scaling of the in-process loop with robot count, beam count and map size;
3. each compiled kernel against its plain reference twin from ``tests/reference.py`` (or scipy),
   timed in the same run: the ratio is the speed-up.

Not collected by pytest (it lives outside ``tests/``). A speed claim in the docs quotes this output.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from machine_info import machine

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

WHOLE_RUNS = [  # (label, CLI arguments)
    ("office near nearest (issue target >= 50x)",
     ["--world", "office", "--start", "near", "--strategy", "nearest"]),
    ("blocks near nearest", ["--world", "blocks", "--start", "near", "--strategy", "nearest"]),
    ("maze near nearest", ["--world", "maze", "--start", "near", "--strategy", "nearest"]),
    ("warehouse near nearest", ["--world", "warehouse", "--start", "near", "--strategy", "nearest"]),
    ("office near cfe", ["--world", "office", "--start", "near", "--strategy", "cfe"]),
    ("office near rrt", ["--world", "office", "--start", "near", "--strategy", "rrt"]),
]

SCALING = [  # (label, scenario settings) - in-process, office unless a map is given
    ("1 robot", {"robots": 1}),
    ("3 robots (default)", {}),
    ("6 robots", {"robots": 6}),
    ("3 robots, 180 beams", {"lidar.beams": 180}),
    ("3 robots, 1440 beams", {"lidar.beams": 1440}),
]


def whole_process(args: list[str], repeat: int) -> tuple[float, list[float], dict]:
    walls = []
    metrics: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeat):
            cmd = [sys.executable, "-m", "mrexplore.cli", "run", *args, "--json", "--quiet",
                   "--out", str(Path(tmp) / f"r{k}")]
            t0 = time.perf_counter()
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            walls.append(time.perf_counter() - t0)
            metrics = json.loads(out)
    return metrics["sim_time_s"], walls, metrics


def big_world(tmp: Path, size_m: float = 100.0) -> Path:
    """A generated 100 m x 100 m building: a grid of 10 m rooms with doors."""
    from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap
    from mrexplore.world import write_map

    n = int(size_m / 0.1)
    data = np.full((n, n), FREE, dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    for k in range(100, n, 100):
        data[k:k + 2, :] = OCCUPIED
        data[:, k:k + 2] = OCCUPIED
    for k in range(100, n, 100):
        for j in range(0, n, 100):
            data[k:k + 2, j + 40:j + 60] = FREE  # doors
            data[j + 40:j + 60, k:k + 2] = FREE
    spec = GridSpec(rows=n, cols=n, resolution=0.1, origin_x=-size_m / 2, origin_y=-size_m / 2)
    _, yaml_path = write_map(tmp / "building100", OccupancyMap(data, spec))
    return yaml_path


def in_process(settings: dict, max_time: float, world: str = "office") -> tuple[float, float]:
    from mrexplore.config import Scenario
    from mrexplore.experiments.settings import apply_settings
    from mrexplore.sim.loop import Simulation

    scenario = apply_settings(Scenario(world=world, strategy="nearest"),
                              {"sim.max_time": max_time, **settings})
    sim = Simulation(scenario)
    t0 = time.perf_counter()
    result = sim.run()
    return result.metrics["sim_time_s"], time.perf_counter() - t0


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def kernels(repeat: int) -> list[tuple[str, float, float]]:
    import reference
    from scipy import ndimage
    from scipy.sparse import csgraph

    from mrexplore.config import MappingConfig
    from mrexplore.imaging import distance_to, label8
    from mrexplore.robot.mapping import integrate_scan
    from mrexplore.robot.planning import dijkstra
    from mrexplore.sim.raycast import RayCaster, beam_angles
    from mrexplore.world import load_world

    truth = load_world("office").truth
    spec, blocked = truth.spec, truth.data != 0
    caster = RayCaster(blocked, spec)
    angles = beam_angles(720, np.pi)
    few = angles[::24]  # the slow twin gets 30 beams; times are scaled to 720
    ranges = caster.cast(0.0, 0.0, angles, 60.0)
    cfg = MappingConfig()
    rows = []
    fast = best_of(lambda: caster.cast(0.0, 0.0, angles, 60.0), repeat * 20)
    slow = best_of(lambda: [reference.ray_hit_reference(blocked, spec, 0.0, 0.0, a, 60.0)
                            for a in few], 1) * 24
    rows.append(("ray cast, 720 beams, office", fast, slow))
    grid = np.full(spec.shape, np.nan, dtype=np.float32)
    fast = best_of(lambda: integrate_scan(grid.copy(), spec, 0.0, 0.0, angles, ranges, cfg),
                   repeat * 20)
    slow = best_of(lambda: reference.integrate_reference(
        np.full(spec.shape, np.nan, dtype=np.float32), spec, 0.0, 0.0, few, ranges[::24], cfg),
        1) * 24
    rows.append(("scan integration, 720 beams", fast, slow))
    cost = np.where(blocked, np.inf, 1.0)
    start = spec.cell_of(0.0, 0.0)
    fast = best_of(lambda: dijkstra(cost, start), repeat * 5)
    slow = best_of(lambda: reference.dijkstra_reference(cost, start), repeat)
    rows.append(("Dijkstra, whole office grid (twin: scipy csgraph)", fast, slow))
    fast = best_of(lambda: distance_to(blocked), repeat * 5)
    slow = best_of(lambda: ndimage.distance_transform_edt(~blocked), repeat * 5)
    rows.append(("distance transform (twin: scipy.ndimage)", fast, slow))
    fast = best_of(lambda: label8(~blocked), repeat * 5)
    slow = best_of(lambda: ndimage.label(~blocked, structure=np.ones((3, 3))), repeat * 5)
    rows.append(("8-connected labels (twin: scipy.ndimage)", fast, slow))
    del csgraph
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="only the first whole run")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print("\n1. whole process (python -m mrexplore.cli run ... --json), real time = 1x")
    print(f"{'run':45} {'sim s':>7} {'wall min/med/max s':>22} {'RTF (median)':>13}")
    for label, cli in WHOLE_RUNS[:1] if args.quick else WHOLE_RUNS:
        sim, walls, metrics = whole_process(cli, args.repeat)
        med = statistics.median(walls)
        print(f"{label:45} {sim:7.1f} {min(walls):6.2f}/{med:.2f}/{max(walls):.2f}"
              f"{'':>6} {sim / med:12.1f}x   ({metrics['stop_reason']})")
    if args.quick:
        return
    print("\n2. scaling of the simulation loop (in process, nearest, 120 s simulated)")
    for label, settings in SCALING:
        sim, wall = in_process(settings, 120.0)
        print(f"{label:45} {sim:7.1f} s sim in {wall:6.2f} s wall: {sim / wall:7.1f}x")
    with tempfile.TemporaryDirectory() as tmp:
        world = str(big_world(Path(tmp)))
        for robots in (3, 20):
            sim, wall = in_process({"robots": robots, "start": "far"}, 60.0, world)
            print(f"{'100 m x 100 m building, ' + str(robots) + ' robots':45} {sim:7.1f} s sim "
                  f"in {wall:6.2f} s wall: {sim / wall:7.1f}x")
    print("\n3. kernels (best of several calls), compiled vs slow twin")
    for label, fast, slow in kernels(args.repeat):
        print(f"{label:52} {fast * 1e3:9.3f} ms  twin {slow * 1e3:10.2f} ms  "
              f"ratio {slow / fast:8.1f}x")


if __name__ == "__main__":
    main()
