"""What recording costs: CPU time of the default run, and of its recorders (animation, MCAP log).

    python benchmarks/bench_recording.py

Runs the default scenario (office, near, ``cfe``, 3 robots) once with the GIF animation and the
MCAP log attached as step observers, each timed apart, and prints the process CPU time [s] of
the whole run and of each recorder (CPU time, so that other work on the machine counts less than
in wall time). The files go to a temporary folder.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from machine_info import machine

from mrexplore.config import Scenario
from mrexplore.io.animation import Animator, frame_size, open_video
from mrexplore.io.mcaplog import McapLog
from mrexplore.io.outfile import PendingFile
from mrexplore.sim.loop import Simulation


class Timed:
    """A step observer that adds up the CPU time of another one."""

    def __init__(self, observer):
        self.observer = observer
        self.cpu = 0.0

    def __call__(self, sim, t):
        start = time.process_time()
        self.observer(sim, t)
        self.cpu += time.process_time() - start


def main() -> None:
    print(machine())
    folder = Path(tempfile.mkdtemp())
    sim = Simulation(Scenario(strategy="cfe"))
    gif = PendingFile(folder / "run.gif")
    animator = Animator(sim, 10.0, 10.0, 2, [open_video(gif.path, gif.temp, 10.0, frame_size(sim.spec, 2))],
                        [gif])
    log = McapLog(sim, PendingFile(folder / "run.mcap"))
    timed = [Timed(animator), Timed(log)]
    sim.observers += timed
    start = time.process_time()
    result = sim.run()
    finish = time.process_time()
    animator.finish(sim)
    timed[0].cpu += time.process_time() - finish
    finish = time.process_time()
    log.finish()
    timed[1].cpu += time.process_time() - finish
    total = time.process_time() - start
    recorders = timed[0].cpu + timed[1].cpu
    print(f"run: {result.metrics['sim_time_s']:.1f} s simulated, {result.metrics['stop_reason']}; "
          f"CPU {total:.2f} s in all, {total - recorders:.2f} s simulating")
    for name, t, path in (("animation (GIF, 10 fps, speedup 10, scale 2)", timed[0], gif.path),
                          ("MCAP log", timed[1], folder / "run.mcap")):
        print(f"{name}: CPU {t.cpu:.2f} s ({t.cpu / (total - recorders):.0%} of the simulation), "
              f"{path.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
