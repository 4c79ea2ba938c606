"""Checks of a drawn matplotlib figure that need no look at its pixels: no legend over a plotted
point, no two texts over each other (``from figure_checks import ...``)."""

from __future__ import annotations

import numpy as np


def drawn(fig):
    """The figure laid out and drawn as saving it draws it; its renderer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def point_pixels(fig) -> np.ndarray:
    """Display coordinates of every plotted point: the vertices of every line and every marker of
    every scatter, in every axes (NaN left out)."""
    from matplotlib.collections import PathCollection

    points = [np.empty((0, 2))]
    for ax in fig.axes:
        for line in ax.get_lines():
            xy = np.asarray(line.get_xydata(), dtype=float)
            points.append(line.get_transform().transform(xy[np.isfinite(xy).all(axis=1)]))
        for collection in ax.collections:
            if isinstance(collection, PathCollection) and len(collection.get_offsets()):
                xy = np.asarray(collection.get_offsets(), dtype=float)
                points.append(collection.get_offset_transform().transform(xy[np.isfinite(xy).all(axis=1)]))
    return np.concatenate(points)


def legend_boxes(fig, renderer):
    """The display boxes of the figure's legends and of its axes' legends."""
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]
    return [legend.get_window_extent(renderer) for legend in legends]


def points_under_legends(fig) -> list[tuple[float, float]]:
    """Every plotted point that a legend covers (none, in a good figure)."""
    renderer = drawn(fig)
    points = point_pixels(fig)
    boxes = legend_boxes(fig, renderer)
    assert boxes, "the figure has a legend"
    return [tuple(p) for p in points for b in boxes if b.x0 <= p[0] <= b.x1 and b.y0 <= p[1] <= b.y1]


def overlapping_texts(boxes) -> list[tuple[int, int]]:
    """Pairs of display boxes that overlap."""
    return [(i, j) for i, a in enumerate(boxes) for j, b in enumerate(boxes[i + 1:], start=i + 1)
            if a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1]
