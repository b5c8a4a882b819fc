"""A small RGB picture of one episode's current state, drawn with NumPy (the PettingZoo view's
``render_mode="rgb_array"``, e.g. for the videos BenchMARL records).

North up, x to the right, to scale: the task area, the route y = 0 up to the goal line, the
obstacles, and every vehicle as a disc with a heading tick (the leader in blue, the followers in
red as in the figures, a darker shade down a column: ``follower_colours``). The static part is
drawn once per environment (``background``); a frame only adds the vehicles (``frame``);
``Painter`` holds both for an environment.
"""

from __future__ import annotations

import numpy as np

from auvpaper.config import Config
from auvpaper.env.equations import area_x_min

PIXELS_PER_M = 3.0  # 150 m x 60 m area -> a 480 x 210 frame with the margin
MARGIN_M = 5.0
VEHICLE_RADIUS_M = 1.5  # drawn size (not the hull's): a few pixels across at 3 px/m
HEADING_TICK_M = 4.0
WATER = (226, 238, 247)
AREA_EDGE = (224, 138, 0)
ROUTE = (192, 57, 43)
OBSTACLE = (85, 85, 85)
LEADER = (31, 78, 156)
FOLLOWER = (209, 73, 91)  # follower 1 (the follower, with one)
LAST_FOLLOWER = (110, 20, 40)  # the last of a column of n > 1


class Canvas:
    """Pixel grid of the task area plus a margin: metres <-> pixel indices."""

    def __init__(self, config: Config, pixels_per_m: float = PIXELS_PER_M) -> None:
        (x0, x1), (y0, y1) = (area_x_min(config), config.world.area.x[1]), config.world.area.y
        self.x0, self.y1 = x0 - MARGIN_M, y1 + MARGIN_M
        self.ppm = float(pixels_per_m)
        self.width = int(round((x1 - x0 + 2 * MARGIN_M) * self.ppm))
        self.height = int(round((y1 - y0 + 2 * MARGIN_M) * self.ppm))
        cols = np.arange(self.width)
        rows = np.arange(self.height)
        self.x = self.x0 + (cols + 0.5) / self.ppm  # (W,) pixel centres in m
        self.y = self.y1 - (rows + 0.5) / self.ppm  # (H,) top row is north

    def pixel(self, x: float, y: float) -> tuple[int, int]:
        """(row, column) of the pixel holding the point (x, y) m, clipped to the canvas."""
        col = int(np.clip((x - self.x0) * self.ppm, 0, self.width - 1))
        row = int(np.clip((self.y1 - y) * self.ppm, 0, self.height - 1))
        return row, col

    def disc(self, image: np.ndarray, x: float, y: float, radius: float, colour) -> None:
        """Fill the pixels whose centres lie within ``radius`` m of (x, y) (only a local box)."""
        r0, c0 = self.pixel(x - radius, y + radius)
        r1, c1 = self.pixel(x + radius, y - radius)
        xs, ys = self.x[c0 : c1 + 1], self.y[r0 : r1 + 1]
        inside = (xs[None, :] - x) ** 2 + (ys[:, None] - y) ** 2 <= radius**2
        image[r0 : r1 + 1, c0 : c1 + 1][inside] = colour

    def segment(self, image: np.ndarray, a, b, colour) -> None:
        """A one-pixel line from point a to point b (m), sampled every half pixel (at one pixel
        the rounding of the samples skips pixels: a dotted line)."""
        n = int(np.ceil(2.0 * np.hypot(b[0] - a[0], b[1] - a[1]) * self.ppm)) + 1
        for t in np.linspace(0.0, 1.0, n):
            image[self.pixel(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))] = colour


def background(canvas: Canvas, config: Config, obstacles: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 picture of what does not move: area, route, goal line, obstacles."""
    w = config.world
    (x0, x1), (y0, y1) = (area_x_min(config), w.area.x[1]), w.area.y
    image = np.empty((canvas.height, canvas.width, 3), dtype=np.uint8)
    image[:] = WATER
    for a, b in (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)),
                 ((x0, y1), (x0, y0))):
        canvas.segment(image, a, b, AREA_EDGE)
    canvas.segment(image, (x0, 0.0), (w.x_goal, 0.0), ROUTE)
    canvas.segment(image, (w.x_goal, y0), (w.x_goal, y1), ROUTE)
    for x, y, r in obstacles:
        canvas.disc(image, x, y, r, OBSTACLE)
    return image


def follower_colours(followers: int) -> list[tuple[int, int, int]]:
    """RGB of followers 1 ... n: shades from ``FOLLOWER`` (follower 1) to ``LAST_FOLLOWER``."""
    t = np.linspace(0.0, 1.0, followers) if followers > 1 else np.zeros(1)
    start, end = np.array(FOLLOWER, float), np.array(LAST_FOLLOWER, float)
    return [tuple(int(round(c)) for c in start + f * (end - start)) for f in t]


def frame(canvas: Canvas, static: np.ndarray, position: np.ndarray,
          heading: np.ndarray) -> np.ndarray:
    """A fresh (H, W, 3) uint8 frame: ``static`` plus the vehicles at ``position`` (A, 2) m with
    ``heading`` (A,) rad; agent 0 is the leader."""
    image = static.copy()
    colours = [LEADER, *follower_colours(len(position) - 1)]
    for (x, y), psi, colour in zip(position, heading, colours, strict=True):
        canvas.disc(image, x, y, VEHICLE_RADIUS_M, colour)
        tip = (x + HEADING_TICK_M * np.cos(psi), y + HEADING_TICK_M * np.sin(psi))
        canvas.segment(image, (x, y), tip, colour)
    return image


class Painter:
    """Frames of one task's episodes: the canvas and the static picture made once."""

    def __init__(self, config: Config, obstacles: np.ndarray) -> None:
        self.canvas = Canvas(config)
        self.static = background(self.canvas, config, obstacles)

    def frame(self, position: np.ndarray, heading: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 frame with the vehicles at ``position`` (A, 2) m, ``heading`` (A,)."""
        return frame(self.canvas, self.static, position, heading)
