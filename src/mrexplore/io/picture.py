"""The trajectory picture of one run: the merged map over the ground truth with each robot's path
(thesis Fig. 12), drawn with Pillow (no matplotlib start-up for a single run).

Layout, top to bottom: a title band (world, start, team, strategy, seed, outcome), the map (one
cell is ``scale`` x ``scale`` pixels, north up), and a legend band: one entry per robot colour,
the start and end markers, the map's shades, and a scale bar. Text uses Pillow's built-in font
(``ImageFont.load_default``), so no font file is needed.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from mrexplore.grid import FREE, OCCUPIED, OccupancyMap

__all__ = ["ROBOT_COLOURS", "Picture", "draw_trajectories", "run_title", "trajectory_image"]

RGB = tuple[int, int, int]
ROBOT_COLOURS: list[RGB] = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189),
                            (255, 127, 14), (140, 86, 75), (227, 119, 194), (23, 190, 207)]
# map shades: what the merged map knows over what the truth is
MAPPED_FREE, MAPPED_WALL = (255, 255, 255), (0, 0, 0)
UNMAPPED_FREE, UNMAPPED_WALL, OUTSIDE = (235, 235, 235), (120, 120, 120), (205, 205, 205)
INK, PAPER = (0, 0, 0), (255, 255, 255)
PAD = 8  # [px] around text and between legend entries
MIN_WIDTH = 420  # [px] a small map still gets a readable title and legend
SCALE_BARS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)  # [m] candidate scale-bar lengths
START_LABEL = "start (hollow circle)"
END_LABEL = "end (filled triangle along the final heading)"

Font = ImageFont.ImageFont | ImageFont.FreeTypeFont
Swatch = Callable[[ImageDraw.ImageDraw, int, int], None]  # draws at its (left, top) corner


class Picture(NamedTuple):
    """A drawn trajectory picture.

    Attributes:
        image: the RGB image.
        legend: the labels of the legend entries drawn, in order.
        map_box: where the map lies in ``image``: (left, top, right, bottom) [px].
        scale: pixels per cell.
    """

    image: Image.Image
    legend: tuple[str, ...]
    map_box: tuple[int, int, int, int]
    scale: int


@functools.cache
def _font(size: int) -> Font:
    """Pillow's built-in font; scalable from Pillow 10.1, a fixed bitmap font before."""
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow 10.0: no size argument
        return ImageFont.load_default()


def _text_size(font: Font, text: str) -> tuple[int, int]:
    left, top, right, bottom = font.getbbox(text)
    return int(math.ceil(right - left)), int(math.ceil(bottom - min(top, 0)))


def _wrap(text: str, font: Font, width: int) -> list[str]:
    """``text`` broken at spaces into lines no wider than ``width`` [px] (a long word stays)."""
    lines: list[str] = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            candidate = f"{line} {word}".strip()
            if line and _text_size(font, candidate)[0] > width:
                lines.append(line)
                line = word
            else:
                line = candidate
        lines.append(line)
    return lines


def run_title(metrics: dict[str, Any]) -> str:
    """Two title lines from a run's ``metrics.json``: who ran where, and how it ended."""
    who = (f"{metrics.get('world')}, start {metrics.get('start')}, {metrics.get('robots')} "
           f"robots, strategy {metrics.get('strategy')}, seed {metrics.get('seed')}")
    outcome = f"outcome: {metrics.get('stop_reason')}"
    completeness, end = metrics.get("completeness"), metrics.get("sim_time_s")
    if isinstance(completeness, int | float):
        outcome += f", completeness {completeness:.3f}"
    if isinstance(end, int | float):
        outcome += f" at {end:.1f} s simulated"
    if metrics.get("error"):
        outcome += f" ({metrics['error']})"
    return f"{who}\n{outcome}"


def _map_rgb(truth: OccupancyMap, merged: np.ndarray | None) -> np.ndarray:
    data = truth.data
    rgb = np.full(data.shape + (3,), OUTSIDE, dtype=np.uint8)
    rgb[data == FREE] = UNMAPPED_FREE
    rgb[data == OCCUPIED] = UNMAPPED_WALL
    if merged is not None:
        rgb[merged == FREE] = MAPPED_FREE
        rgb[merged == OCCUPIED] = MAPPED_WALL
    return rgb[::-1]  # image row 0 is the top (max y)


def _triangle(x: float, y: float, yaw: float, size: float) -> list[tuple[float, float]]:
    """A triangle [px] with its tip ``size`` ahead of (x, y) along ``yaw`` (image y points down)."""
    ahead, side = (math.cos(yaw), -math.sin(yaw)), (math.sin(yaw), math.cos(yaw))
    tip = (x + ahead[0] * size, y + ahead[1] * size)
    back = (x - ahead[0] * size * 0.6, y - ahead[1] * size * 0.6)
    half = size * 0.7
    return [tip, (back[0] + side[0] * half, back[1] + side[1] * half),
            (back[0] - side[0] * half, back[1] - side[1] * half)]


def _draw_paths(draw: ImageDraw.ImageDraw, trace_rows: Sequence[Sequence[float]], n_robots: int,
                pixel: Callable[[float, float], tuple[float, float]], scale: int) -> None:
    """Every path first, then every start circle, then every end triangle, so no marker hides
    under another robot's path."""
    radius, size = max(5.0, 2.0 * scale), max(7.0, 2.5 * scale)
    paths = [[pixel(row[4 + 4 * i], row[5 + 4 * i]) for row in trace_rows] for i in range(n_robots)]
    for i, points in enumerate(paths):
        if len(points) > 1:
            draw.line(points, fill=ROBOT_COLOURS[i % len(ROBOT_COLOURS)], width=max(1, scale // 2))
    for i, points in enumerate(paths):
        if points:
            x, y = points[0]
            draw.ellipse([x - radius, y - radius, x + radius, y + radius],
                         outline=ROBOT_COLOURS[i % len(ROBOT_COLOURS)], width=max(2, scale // 2))
    for i, points in enumerate(paths):
        if points:
            x, y = points[-1]
            yaw = trace_rows[-1][6 + 4 * i]
            draw.polygon(_triangle(x, y, yaw, size), fill=ROBOT_COLOURS[i % len(ROBOT_COLOURS)],
                         outline=INK)


def _scale_bar_m(resolution: float, scale: int, map_width_px: int) -> float:
    """The longest candidate length [m] that fits in a quarter of the map's width."""
    fitting = [m for m in SCALE_BARS if m / resolution * scale <= map_width_px / 4]
    return fitting[-1] if fitting else SCALE_BARS[0]


def _line_swatch(colour: RGB) -> Swatch:
    def draw(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
        d.line([(x, y + 7), (x + 22, y + 7)], fill=colour, width=3)
    return draw


def _box_swatch(shade: RGB) -> Swatch:
    def draw(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
        d.rectangle([x, y + 1, x + 13, y + 14], fill=shade, outline=INK)
    return draw


def _start_swatch(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
    d.ellipse([x + 1, y + 1, x + 14, y + 14], outline=INK, width=2)


def _end_swatch(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
    d.polygon(_triangle(x + 7, y + 7, 0.0, 8.0), fill=INK)


def _bar_swatch(bar_px: int) -> Swatch:
    def draw(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
        d.rectangle([x, y + 6, x + bar_px, y + 9], fill=INK)
        d.line([(x, y + 2), (x, y + 13)], fill=INK, width=2)
        d.line([(x + bar_px, y + 2), (x + bar_px, y + 13)], fill=INK, width=2)
    return draw


def _legend_items(n_robots: int, merged_given: bool, outside: bool, bar_px: int, bar_m: float
                  ) -> list[tuple[str, int, Swatch]]:
    """(label, swatch width [px], swatch drawer) of every legend entry, in order."""
    items: list[tuple[str, int, Swatch]] = [
        (f"robot {i + 1}", 22, _line_swatch(ROBOT_COLOURS[i % len(ROBOT_COLOURS)]))
        for i in range(n_robots)]
    items += [(START_LABEL, 16, _start_swatch), (END_LABEL, 16, _end_swatch)]
    shades = ([("mapped free", MAPPED_FREE), ("mapped wall", MAPPED_WALL),
               ("not mapped: free", UNMAPPED_FREE), ("not mapped: wall", UNMAPPED_WALL)]
              if merged_given else [("free", UNMAPPED_FREE), ("wall", UNMAPPED_WALL)])
    shades += [("unknown in the truth", OUTSIDE)] if outside else []
    items += [(label, 14, _box_swatch(shade)) for label, shade in shades]
    items.append((f"{bar_m:g} m", bar_px + 3, _bar_swatch(bar_px)))
    return items


def _flow(items: Sequence[tuple[str, int, Swatch]], font: Font, width: int
          ) -> tuple[list[tuple[int, int]], int]:
    """Left-to-right positions (x, y) [px] of legend entries wrapped to ``width``, and the
    height they take."""
    positions, x, y, line = [], PAD, 0, 18
    for label, swatch, _ in items:
        entry = swatch + 4 + _text_size(font, label)[0]
        if x > PAD and x + entry > width - PAD:
            x, y = PAD, y + line
        positions.append((x, y))
        x += entry + 2 * PAD
    return positions, y + line


def draw_trajectories(truth: OccupancyMap, merged: np.ndarray | None,
                      trace_rows: Sequence[Sequence[float]], n_robots: int, scale: int = 4,
                      title: str = "") -> Picture:
    """The merged map over the ground truth with each robot's path, a title and a legend.

    Args:
        truth: the world's ground truth.
        merged: int8 merged map at the end, shape of ``truth.data``; ``None`` for truth only.
        trace_rows: the evaluator's rows (:meth:`mrexplore.evaluation.metrics.Trace.rows`):
            time, completeness, area, ratio, then x [m], y [m], yaw [rad], distance per robot.
        n_robots: robots in the trace.
        scale: pixels per cell.
        title: text above the map, ``\\n`` between lines (:func:`run_title`).
    """
    title_font, legend_font = _font(14), _font(12)
    rgb = _map_rgb(truth, merged)
    map_w, map_h = rgb.shape[1] * scale, rgb.shape[0] * scale
    width = max(map_w, MIN_WIDTH)
    lines = _wrap(title, title_font, width - 2 * PAD) if title else []
    line_h = _text_size(title_font, "Hg")[1] + 4
    title_h = PAD + len(lines) * line_h + PAD if lines else 0
    spec = truth.spec
    bar_m = _scale_bar_m(spec.resolution, scale, map_w)
    outside = bool(np.any((truth.data != FREE) & (truth.data != OCCUPIED)))
    items = _legend_items(n_robots, merged is not None, outside,
                          round(bar_m / spec.resolution * scale), bar_m)
    positions, legend_h = _flow(items, legend_font, width)
    image = Image.new("RGB", (width, title_h + map_h + PAD + legend_h + PAD), PAPER)
    left, top = (width - map_w) // 2, title_h
    image.paste(Image.fromarray(rgb).resize((map_w, map_h), Image.Resampling.NEAREST),
                (left, top))
    draw = ImageDraw.Draw(image)
    for k, line in enumerate(lines):
        draw.text((PAD, PAD + k * line_h), line, fill=INK, font=title_font)

    def pixel(x: float, y: float) -> tuple[float, float]:
        return (left + (x - spec.origin_x) / spec.resolution * scale,
                top + (spec.rows - (y - spec.origin_y) / spec.resolution) * scale)

    _draw_paths(draw, trace_rows, n_robots, pixel, scale)
    legend_top = top + map_h + PAD
    for (label, swatch, drawer), (x, y) in zip(items, positions, strict=True):
        drawer(draw, x, legend_top + y)
        draw.text((x + swatch + 4, legend_top + y + 1), label, fill=INK, font=legend_font)
    return Picture(image, tuple(label for label, _, _ in items),
                   (left, top, left + map_w, top + map_h), scale)


def trajectory_image(truth: OccupancyMap, merged: np.ndarray | None, trace_rows: list[list[float]],
                     n_robots: int, scale: int = 4, metrics: dict[str, Any] | None = None
                     ) -> Image.Image:
    """The picture of :func:`draw_trajectories`, titled from the run's ``metrics`` if given."""
    title = run_title(metrics) if metrics is not None else ""
    return draw_trajectories(truth, merged, trace_rows, n_robots, scale, title).image
