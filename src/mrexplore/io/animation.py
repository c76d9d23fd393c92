"""An animation of a run: frames drawn while it runs and streamed to a GIF, an MP4 or a window.

A frame shows the merged map (mapped free white, mapped wall black) over the faint ground truth,
the merged map's frontier cells (amber), and per robot its path so far (thick line), its current
plan (thin line), its goal (a cross) and its disc with a heading tick, under a band with the
simulated clock, the evaluator's last completeness and a key. One map cell is ``scale`` x
``scale`` pixels, north up.

Timing: a frame stands for ``speedup / fps`` simulated seconds (``speedup``: simulated seconds
per video second). Frame ``k`` shows the state at the first step at or after ``k * speedup /
fps``; when one step passes several such times (a period shorter than the step) its frame is
written once for each, so the video's length is the simulated time over ``speedup``. One last
frame shows the final state when the run did not end on a frame time: a run that ends at ``T``
simulated seconds gives ``floor(T * fps / speedup) + 1`` frames, plus one unless ``T`` is a
frame time.

Memory stays bounded: each frame goes to the writer as it is drawn and is not kept. The GIF is
written by :class:`GifStream` with Pillow's GIF encoder, frame by frame (imageio's GIF writers
keep every frame until closing, or refuse Pillow >= 10.1); the MP4 by :class:`Mp4Stream` through
``imageio-ffmpeg`` (the ``viz`` extra), which pipes frames to ffmpeg.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from mrexplore.errors import InputError
from mrexplore.grid import FREE, OCCUPIED, GridSpec
from mrexplore.io.outfile import PendingFile
from mrexplore.io.picture import INK, MAPPED_FREE, MAPPED_WALL, PAPER, ROBOT_COLOURS
from mrexplore.robot.frontiers import frontier_mask
from mrexplore.robot.merge import paste

if TYPE_CHECKING:
    from mrexplore.sim.loop import Simulation

__all__ = ["Animator", "FrameSink", "GifStream", "LiveView", "Mp4Stream", "check_video",
           "display_problem", "frame_size", "open_video"]

# the truth, faint: what is not mapped yet
FAINT_FREE, FAINT_WALL, FAINT_OUTSIDE = (246, 246, 246), (200, 200, 200), (228, 228, 228)
FRONTIER = (255, 196, 0)
HEADER_PX = 36  # [px] the band above the map: clock, completeness and key, two lines of text
MIN_WIDTH = 360  # [px] the band's text fits
EPS = 1e-9  # [s] step times are k * dt, frame times k * period
VIDEO_SUFFIXES = (".gif", ".mp4")


def frame_size(spec: GridSpec, scale: int) -> tuple[int, int]:
    """(width, height) [px] of a frame of a map of ``spec``: the map, the band above it, each
    rounded up to even (H.264's 4:2:0 colour planes need even sizes).

    >>> frame_size(GridSpec(rows=5, cols=9, resolution=0.1, origin_x=0.0, origin_y=0.0), 2)
    (360, 46)
    """
    width = max(spec.cols * scale, MIN_WIDTH)
    height = HEADER_PX + spec.rows * scale
    return width + width % 2, height + height % 2


class FrameSink(Protocol):
    """Where frames go: a file writer or a window."""

    def write(self, frame: Image.Image) -> None: ...

    def close(self) -> None: ...


# -- the picture ------------------------------------------------------------------------------

class FrameRenderer:
    """Draws frames of one simulation (``scale`` pixels per cell of the truth's grid)."""

    def __init__(self, sim: Simulation, scale: int):
        truth = sim.world.truth
        self.spec = truth.spec
        self.scale = scale
        self.size = frame_size(self.spec, scale)
        base = np.full(truth.data.shape + (3,), FAINT_OUTSIDE, dtype=np.uint8)
        base[truth.data == FREE] = FAINT_FREE
        base[truth.data == OCCUPIED] = FAINT_WALL
        self.base = base
        self.left = (self.size[0] - self.spec.cols * scale) // 2
        self.paths: list[list[tuple[float, float]]] = [[] for _ in sim.robots]
        self.font = ImageFont.load_default(size=12)
        self.title = sim.scenario.name()

    def note(self, sim: Simulation) -> None:
        """Add each robot's position to its path once it moved half a cell (every step)."""
        least = self.spec.resolution / 2
        for path, robot in zip(self.paths, sim.robots, strict=True):
            x, y = robot.pose.x, robot.pose.y
            if not path or math.hypot(x - path[-1][0], y - path[-1][1]) >= least:
                path.append((x, y))

    def pixel(self, x: float, y: float) -> tuple[float, float]:
        """Image position [px] of the world point (x, y) [m]."""
        s = self.spec
        return (self.left + (x - s.origin_x) / s.resolution * self.scale,
                HEADER_PX + (s.rows - (y - s.origin_y) / s.resolution) * self.scale)

    def _map(self, sim: Simulation) -> Image.Image:
        merged = np.asarray(sim.merged)
        if sim.merged_spec != self.spec:
            merged = paste(merged, sim.merged_spec, self.spec)  # drawn on the truth's cells
        rgb = self.base.copy()
        rgb[merged == FREE] = MAPPED_FREE
        rgb[merged == OCCUPIED] = MAPPED_WALL
        rgb[frontier_mask(merged)] = FRONTIER
        rows, cols = self.spec.shape
        return Image.fromarray(rgb[::-1]).resize((cols * self.scale, rows * self.scale),
                                                 Image.Resampling.NEAREST)

    def render(self, sim: Simulation, t: float) -> Image.Image:
        """The frame of the simulation's current state at step time ``t`` [s]."""
        image = Image.new("RGB", self.size, PAPER)
        image.paste(self._map(sim), (self.left, HEADER_PX))
        draw = ImageDraw.Draw(image)
        radius = max(3.0, sim.scenario.robot.radius / self.spec.resolution * self.scale)
        for i, robot in enumerate(sim.robots):
            colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            if robot.nav.path is not None and len(robot.nav.path) > 1:
                draw.line([self.pixel(x, y) for x, y in robot.nav.path], fill=colour, width=1)
            if len(self.paths[i]) > 1:
                draw.line([self.pixel(x, y) for x, y in self.paths[i]], fill=colour,
                          width=max(2, self.scale))
            if robot.nav.goal is not None:
                gx, gy = self.pixel(*robot.nav.goal)
                arm = radius
                draw.line([(gx - arm, gy - arm), (gx + arm, gy + arm)], fill=colour, width=2)
                draw.line([(gx - arm, gy + arm), (gx + arm, gy - arm)], fill=colour, width=2)
        for i, robot in enumerate(sim.robots):  # discs over every line
            x, y = self.pixel(robot.pose.x, robot.pose.y)
            draw.ellipse([x - radius, y - radius, x + radius, y + radius],
                         fill=ROBOT_COLOURS[i % len(ROBOT_COLOURS)], outline=INK)
            yaw = robot.pose.yaw
            draw.line([(x, y), (x + 1.6 * radius * math.cos(yaw), y - 1.6 * radius * math.sin(yaw))],
                      fill=INK, width=2)
        self._band(draw, sim, t)
        return image

    def _band(self, draw: ImageDraw.ImageDraw, sim: Simulation, t: float) -> None:
        completeness = sim.trace.completeness[-1] if sim.trace.completeness else 0.0
        draw.text((6, 3), f"t {t:.1f} s simulated   completeness {completeness:.3f}   {self.title}",
                  fill=INK, font=self.font)
        x = 6
        draw.rectangle([x, 22, x + 9, 31], fill=FRONTIER, outline=INK)
        x += 13
        for label in ("frontier", "path (thick), plan (thin), goal (x), robot + heading"):
            draw.text((x, 20), label, fill=INK, font=self.font)
            x += int(draw.textlength(label, font=self.font)) + 12


# -- where frames go --------------------------------------------------------------------------

def _palette() -> Image.Image:
    """A fixed 256-colour palette: every colour a frame is drawn in, then a 6x6x6 cube and greys
    for the text's anti-aliased edges. Every frame is mapped to it, so the GIF needs one table."""
    named = [PAPER, INK, MAPPED_FREE, MAPPED_WALL, FAINT_FREE, FAINT_WALL, FAINT_OUTSIDE, FRONTIER,
             *ROBOT_COLOURS]
    cube = [(r, g, b) for r in range(0, 256, 51) for g in range(0, 256, 51) for b in range(0, 256, 51)]
    colours = list(dict.fromkeys(named + cube))
    grey = 8
    while len(colours) < 256:
        colours = list(dict.fromkeys(colours + [(grey, grey, grey)]))
        grey += 8
    image = Image.new("P", (1, 1))
    image.putpalette([v for colour in colours[:256] for v in colour])
    return image


class GifStream:
    """An animated GIF written frame by frame (Pillow's GIF encoder; one palette, looping).

    GIF frame delays are whole hundredths of a second: ``fps`` 10 plays exactly, ``fps`` 30 as
    1 / 0.03 s.
    """

    def __init__(self, path: Path, fps: float):
        from PIL import GifImagePlugin

        self._gif = GifImagePlugin
        self.file = open(path, "wb")  # noqa: SIM115 -- open for the whole run, closed in close()
        self.delay_ms = max(10, round(100.0 / fps) * 10)
        self.palette = _palette()
        self.frames = 0

    def write(self, frame: Image.Image) -> None:
        indexed = frame.quantize(palette=self.palette, dither=Image.Dither.NONE)
        if self.frames == 0:
            header, _ = self._gif.getheader(indexed, info={"loop": 0, "duration": self.delay_ms,
                                                          "optimize": False})
            self.file.write(b"".join(header))
        self.file.write(b"".join(self._gif.getdata(indexed, duration=self.delay_ms)))
        self.frames += 1

    def close(self) -> None:
        self.file.write(b";")  # the GIF trailer
        self.file.close()


class Mp4Stream:
    """An H.264 MP4 written frame by frame through imageio-ffmpeg's pipe to ffmpeg."""

    def __init__(self, path: Path, fps: float, size: tuple[int, int]):
        import imageio_ffmpeg

        # the container is named, not guessed from the temporary file's name
        self.writer = imageio_ffmpeg.write_frames(str(path), size, fps=fps, codec="libx264",
                                                  macro_block_size=2, ffmpeg_log_level="error",
                                                  output_params=["-f", "mp4"])
        self.writer.send(None)  # start ffmpeg

    def write(self, frame: Image.Image) -> None:
        self.writer.send(frame.tobytes())

    def close(self) -> None:
        self.writer.close()


class LiveView:
    """A matplotlib window showing the frames, no faster than ``fps`` frames per wall second."""

    def __init__(self, fps: float, title: str):
        import matplotlib.pyplot as plt

        self.plt = plt
        self.fps = fps
        self.title = title
        self.figure: Any = None
        self.picture: Any = None
        self.shown_at = -math.inf

    def write(self, frame: Image.Image) -> None:
        plt = self.plt
        if self.figure is None:
            self.figure = figure = plt.figure(self.title)
            axes = figure.add_axes((0, 0, 1, 1))
            axes.set_axis_off()
            self.picture = axes.imshow(np.asarray(frame))
            plt.show(block=False)
        else:
            self.picture.set_data(np.asarray(frame))
        wait = self.shown_at + 1.0 / self.fps - time.perf_counter()
        plt.pause(max(wait, 0.001))  # draws and handles the window's events
        self.shown_at = time.perf_counter()

    def close(self) -> None:
        if self.figure is not None and self.plt.fignum_exists(self.figure.number):
            self.plt.show()  # the last frame stays until the window is closed


def display_problem(env: Mapping[str, str] | None = None) -> str | None:
    """Why ``--view`` cannot open a window here, or None: no display (on Linux and the BSDs,
    neither DISPLAY nor WAYLAND_DISPLAY set), or a matplotlib backend that draws no window."""
    env = os.environ if env is None else env
    if sys.platform not in ("darwin", "win32") and not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        return ("--view needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set "
                "(record the run with --animate FILE.gif instead)")
    import matplotlib
    from matplotlib.backends import BackendFilter, backend_registry

    backend = matplotlib.get_backend()
    windowed = {name.lower() for name in backend_registry.list_builtin(BackendFilter.INTERACTIVE)}
    if backend.lower() not in windowed:
        return (f"--view needs a matplotlib backend that opens windows, and the backend is "
                f"'{backend}' (install tkinter or PyQt, or set MPLBACKEND)")
    return None


def check_video(path: Path) -> None:
    """Refuse, before the run, a name that is not ``.gif`` or ``.mp4``, or an MP4 without
    imageio-ffmpeg.

    Raises:
        InputError: one line naming the problem (and the extra to install).
    """
    suffix = path.suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise InputError(f"--animate {path}: the name must end in {' or '.join(VIDEO_SUFFIXES)}")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise InputError("--animate: an MP4 needs imageio-ffmpeg: pip install 'mrexplore[viz]' "
                             "(or write a .gif)") from None


def open_video(path: Path, into: Path, fps: float, size: tuple[int, int]) -> FrameSink:
    """The writer of the video ``path`` (its suffix says GIF or MP4), writing into ``into``
    (the temporary file that becomes ``path``).

    Raises:
        InputError: what :func:`check_video` refuses.
    """
    check_video(path)
    if path.suffix.lower() == ".gif":
        return GifStream(into, fps)
    return Mp4Stream(into, fps, size)


# -- the step observer ------------------------------------------------------------------------

class Animator:
    """Draws the frames of a run and hands them to ``sinks``; a step observer of the loop
    (:attr:`mrexplore.sim.loop.Simulation.observers`). It only reads the simulation.

    Args:
        sim: the simulation (for the map's geometry and the team).
        fps: video frames per second.
        speedup: simulated seconds per video second.
        scale: pixels per map cell.
        sinks: where frames go.
        files: the files the sinks write, committed on :meth:`finish`, removed on :meth:`abort`.
    """

    def __init__(self, sim: Simulation, fps: float, speedup: float, scale: int,
                 sinks: Sequence[FrameSink], files: Sequence[PendingFile] = ()):
        self.period = speedup / fps  # [s] simulated time per frame
        self.renderer = FrameRenderer(sim, scale)
        self.sinks = list(sinks)
        self.files = list(files)
        self.frames = 0  # frames written so far
        self.last_t = -math.inf  # [s] the time of the last step seen
        self.drawn_t = -math.inf  # [s] the time of the last frame drawn

    def __call__(self, sim: Simulation, t: float) -> None:
        self.renderer.note(sim)
        self.last_t = t
        due = math.floor((t + EPS) / self.period) + 1 - self.frames
        if due > 0:
            self._emit(self.renderer.render(sim, t), due)
            self.drawn_t = t

    def _emit(self, frame: Image.Image, copies: int) -> None:
        for _ in range(copies):
            for sink in self.sinks:
                sink.write(frame)
        self.frames += copies

    def finish(self, sim: Simulation) -> None:
        """Draw the final state if its step had no frame, close the sinks, commit the files."""
        if self.last_t > self.drawn_t:
            self._emit(self.renderer.render(sim, self.last_t), 1)
        for sink in self.sinks:
            sink.close()
        for file in self.files:
            file.commit()

    def abort(self) -> None:
        """Close the sinks quietly and remove the unfinished files."""
        for sink in self.sinks:
            with contextlib.suppress(Exception):  # a half-written file is removed anyway
                sink.close()
        for file in self.files:
            file.discard()
