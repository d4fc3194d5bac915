"""Draws a recorded round as an RGB image: what ``render_mode="rgb_array"`` returns.

Matplotlib's Agg canvas on a private :class:`~matplotlib.figure.Figure` (never pyplot),
so rendering keeps no global state, needs no display and is safe in worker processes
(SB3's ``make_vec_env`` asks every env for ``rgb_array``). Drawn: both 3-D tracks (east,
north, altitude) in the sides' colours, their shadows on the plane of the lowest altitude
flown, a dot every 10 s of game time, each aircraft's current position, hits as crosses on
the target, and the time and health in the title.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)

from envs.dynamics import H, X, Y
from envs.tacview import RoundRecord

SIDE_COLOURS = ("#d01010", "#1030d0")  # red, blue: saturated so that they read on any screen
SIDE_LABELS = ("red", "blue")
MARKER_PERIOD_S = 10.0
_DPI = 100
_MIN_VERTICAL_SHARE = 0.25  # keeps a flat fight readable: height of the box vs its width


def _marker_rows(times: np.ndarray) -> np.ndarray:
    """Rows of ``times`` nearest each multiple of ``MARKER_PERIOD_S``."""
    marks = np.arange(0.0, times[-1] + 1e-9, MARKER_PERIOD_S)
    rows = np.searchsorted(times, marks - 1e-9)
    return np.unique(np.clip(rows, 0, len(times) - 1))


def render_round(record: RoundRecord, width: int = 640, height: int = 480) -> np.ndarray:
    """``record`` drawn as an ``(height, width, 3)`` uint8 RGB image."""
    if width < 16 or height < 16:
        raise ValueError(f"width and height must be at least 16 pixels, got {width}x{height}")
    figure = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI)
    canvas = FigureCanvasAgg(figure)
    figure.subplots_adjust(left=0.0, right=0.94, bottom=0.02, top=0.94)
    axes = figure.add_subplot(projection="3d")
    states = record.states
    east, north, altitude = states[:, :, Y], states[:, :, X], states[:, :, H]
    floor = float(altitude.min())
    markers = _marker_rows(record.times)
    for side in (0, 1):
        colour = SIDE_COLOURS[side]
        axes.plot(east[:, side], north[:, side], altitude[:, side], color=colour, lw=2.0,
                  label=SIDE_LABELS[side])
        axes.plot(east[:, side], north[:, side], np.full(len(east), floor), color=colour,
                  lw=1.0, alpha=0.3)
        axes.scatter(east[markers, side], north[markers, side], altitude[markers, side],
                     color=colour, s=12, depthshade=False)
        axes.scatter(east[-1, side], north[-1, side], altitude[-1, side], color=colour,
                     s=70, edgecolors="black", depthshade=False)
    for event in record.events:
        if event.kind == "hit":
            row = min(int(np.searchsorted(record.times, event.t)), len(record.times) - 1)
            target = event.target
            axes.scatter(east[row, target], north[row, target], altitude[row, target],
                         color="black", marker="x", s=40, depthshade=False)
    spans = [float(np.ptp(values)) or 1.0 for values in (east, north, altitude)]
    horizontal = max(spans[0], spans[1])
    axes.set_box_aspect((spans[0], spans[1], max(spans[2], _MIN_VERTICAL_SHARE * horizontal)))
    axes.set_xlabel("east (m)")
    axes.set_ylabel("north (m)")
    axes.set_zlabel("altitude (m)")
    axes.legend(loc="upper left", fontsize="small")
    health = record.health[-1]
    axes.set_title(f"t = {record.times[-1]:.1f} s   health red {int(health[0])}, "
                   f"blue {int(health[1])}")
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[:, :, :3]
    if image.shape[:2] != (height, width):  # figure sizes round to whole pixels
        padded = np.full((height, width, 3), 255, dtype=np.uint8)
        h, w = min(height, image.shape[0]), min(width, image.shape[1])
        padded[:h, :w] = image[:h, :w]
        image = padded
    return np.ascontiguousarray(image, dtype=np.uint8)
