"""The trajectory picture of one run: the merged map over the ground truth with each robot's path
(thesis Fig. 12), drawn with Pillow (no matplotlib start-up for a single run)."""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

from mrexplore.grid import FREE, OCCUPIED, OccupancyMap

ROBOT_COLOURS = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
                 (140, 86, 75), (227, 119, 194), (23, 190, 207)]


def trajectory_image(truth: OccupancyMap, merged: np.ndarray | None, trace_rows: list[list[float]],
                     n_robots: int, scale: int = 4) -> Image.Image:
    """The merged map over the ground truth with each robot's path (thesis Fig. 12)."""
    data = truth.data
    rgb = np.full(data.shape + (3,), 205, dtype=np.uint8)
    rgb[data == FREE] = (235, 235, 235)
    rgb[data == OCCUPIED] = (120, 120, 120)
    if merged is not None:
        rgb[merged == FREE] = (255, 255, 255)
        rgb[merged == OCCUPIED] = (0, 0, 0)
    image = Image.fromarray(rgb[::-1]).resize((data.shape[1] * scale, data.shape[0] * scale),
                                              Image.Resampling.NEAREST)
    draw = ImageDraw.Draw(image)
    spec = truth.spec

    def pixel(x: float, y: float) -> tuple[float, float]:
        return ((x - spec.origin_x) / spec.resolution * scale,
                (spec.rows - (y - spec.origin_y) / spec.resolution) * scale)

    for i in range(n_robots):
        colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        pts = [pixel(row[4 + 4 * i], row[5 + 4 * i]) for row in trace_rows]
        if len(pts) > 1:
            draw.line(pts, fill=colour, width=max(1, scale // 2))
        if pts:
            for (px, py), size in ((pts[0], scale), (pts[-1], scale * 1.5)):
                draw.ellipse([px - size, py - size, px + size, py + size], outline=colour,
                             width=2)
    return image
