"""``mrexplore run``'s recorders: ``--animate``, ``--view`` and ``--mcap``, checked before the run,
attached to the loop as step observers, finished (or removed) after it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mrexplore.errors import InputError

DEFAULT_FPS = 10.0  # [frames per video second]
DEFAULT_SPEEDUP = 10.0  # [simulated s per video s]: a 100 s run plays in 10 s
DEFAULT_FRAME_SCALE = 2  # [px per map cell]: office (250 x 150 cells) gives 360 x 536 px frames


@dataclass(frozen=True)
class RecordOptions:
    """What the command line asked to record (None: not given)."""

    animate: Path | None = None
    view: bool = False
    mcap: Path | None = None
    fps: float | None = None
    speedup: float | None = None
    frame_scale: int | None = None
    replace: bool = False

    @property
    def any(self) -> bool:
        return self.animate is not None or self.view or self.mcap is not None


def check_options(options: RecordOptions) -> None:
    """Refuse, before the run, options that cannot be honoured.

    Raises:
        InputError: one line naming the option and the problem.
    """
    video = options.animate is not None or options.view
    for name, value in (("--fps", options.fps), ("--speedup", options.speedup),
                        ("--frame-scale", options.frame_scale)):
        if value is not None and not video:
            raise InputError(f"{name} sets the animation: give --animate FILE or --view with it")
        if value is not None and not value > 0:
            raise InputError(f"{name} must be > 0, got {value:g}")
    if not options.any:
        return  # nothing more to import or check for a plain run
    from mrexplore.io.animation import check_video, display_problem
    from mrexplore.io.outfile import check_output_file

    if options.animate is not None:
        check_video(options.animate)
        check_output_file(options.animate, "--animate", (".gif", ".mp4"), replace=options.replace)
    if options.view and (problem := display_problem()) is not None:
        raise InputError(problem)
    if options.mcap is not None:
        try:
            import mcap.writer  # noqa: F401
        except ImportError:
            raise InputError("--mcap needs the mcap package: pip install 'mrexplore[mcap]'") from None
        check_output_file(options.mcap, "--mcap", (".mcap",), replace=options.replace)


class Recording:
    """The recorders of one run, attached to its simulation."""

    def __init__(self, simulation, options: RecordOptions):
        from mrexplore.io.animation import Animator, LiveView, frame_size, open_video
        from mrexplore.io.mcaplog import McapLog
        from mrexplore.io.outfile import PendingFile

        self.simulation = simulation
        self.animator = None
        self.log = None
        fps = options.fps or DEFAULT_FPS
        scale = options.frame_scale or DEFAULT_FRAME_SCALE
        if options.animate is not None or options.view:
            sinks, files = [], []
            if options.animate is not None:
                file = PendingFile(options.animate)
                sinks.append(open_video(options.animate, file.temp, fps,
                                        frame_size(simulation.spec, scale)))
                files.append(file)
            if options.view:
                sinks.append(LiveView(fps, simulation.scenario.name()))
            self.animator = Animator(simulation, fps, options.speedup or DEFAULT_SPEEDUP, scale,
                                     sinks, files)
            simulation.observers.append(self.animator)
        if options.mcap is not None:
            self.log = McapLog(simulation, PendingFile(options.mcap))
            simulation.observers.append(self.log)

    def finish(self) -> None:
        """Close every recorder and put its file in place."""
        if self.log is not None:
            self.log.finish()
        if self.animator is not None:
            self.animator.finish(self.simulation)  # last: a window stays open until closed

    def abort(self) -> None:
        """Close every recorder and remove its unfinished file."""
        for recorder in (self.animator, self.log):
            if recorder is not None:
                recorder.abort()
