"""Point labels that do not overlap: each label takes the first place around its point, nearest
first, where it covers no other label, no marked point and stays inside the axes.

The places are tried on the laid-out figure (display coordinates of the renderer that will draw
it), and the labels are kept out of the layout (``set_in_layout(False)``), so drawing the figure
again, as saving it does, moves nothing: what was checked is what is drawn. A label that finds no
free place within :data:`RADII_PT` is left out and counted; the caller says so on the figure
(and may place the labels again around its note: :meth:`Placement.remove`, then ``avoid``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

#: Distances of a label from its point [typographic points], nearest first; from the second on,
#: a thin line joins the label to its point.
RADII_PT = (6.0, 12.0, 20.0, 30.0, 42.0)
#: Directions, as unit steps (dx, dy): below right first (the old place), then across the front
#: (a front of accuracy against size rises to the right), then the rest.
DIRECTIONS = ((1, -1), (-1, 1), (1, 0), (0, -1), (-1, 0), (0, 1), (-1, -1), (1, 1))
#: Half the side of the square a labelled point occupies [typographic points] (a marker of size 5).
POINT_PT = 3.0


@dataclass(frozen=True)
class Placement:
    """What :func:`place_labels` drew: the labels, every artist it added (labels and leader
    lines, for taking them away again) and how many labels found no free place."""

    labels: tuple[Any, ...]
    artists: tuple[Any, ...]
    left_out: int

    def remove(self) -> None:
        for artist in self.artists:
            artist.remove()


def _overlaps(a: Any, b: Any) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _alignment(dx: int, dy: int) -> tuple[str, str]:
    return ({1: "left", 0: "center", -1: "right"}[dx], {1: "bottom", 0: "center", -1: "top"}[dy])


def place_labels(ax: Any, points: Sequence[tuple[float, float]], texts: Sequence[str], *,
                 marks: Sequence[tuple[float, float]] = (), mark_pt: float = POINT_PT,
                 avoid: Sequence[Any] = (), **text_kw: Any) -> Placement:
    """Label ``points`` (data coordinates) of ``ax`` with ``texts``, avoiding each other, the
    points themselves, ``marks`` (further points to keep clear, each a square of half side
    ``mark_pt`` points) and the artists ``avoid`` (a note on the axes). A label with no free place
    is not drawn (:attr:`Placement.left_out` counts them)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.transforms import Bbox

    fig = ax.figure
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()  # the layout, as it will be drawn
    renderer = fig.canvas.get_renderer()
    px = fig.dpi / 72.0
    frame = ax.get_window_extent(renderer)
    taken = [artist.get_window_extent(renderer) for artist in avoid]
    for where, half in ((points, POINT_PT * px), (marks, mark_pt * px)):
        if len(where):
            taken += [Bbox.from_bounds(x - half, y - half, 2 * half, 2 * half) for x, y in ax.transData.transform(where)]
    labels, artists, left_out = [], [], 0
    for point, text in zip(points, texts, strict=True):
        label = ax.annotate(text, point, textcoords="offset points", xytext=(0, 0), annotation_clip=False,
                            **text_kw)
        label.set_in_layout(False)
        found = _first_free(label, renderer, frame, taken)
        if found is None:
            label.remove()
            left_out += 1
            continue
        box, far = found
        taken.append(box)
        labels.append(label)
        artists.append(label)
        if far:  # a thin line from the label's corner to its point
            leader = ax.annotate("", point, textcoords="offset points", xytext=label.get_position(),
                                 annotation_clip=False, arrowprops={
                                     "arrowstyle": "-", "lw": 0.5, "color": label.get_color(),
                                     "shrinkA": 0, "shrinkB": POINT_PT})
            leader.set_in_layout(False)
            artists.append(leader)
    return Placement(tuple(labels), tuple(artists), left_out)


def _first_free(label: Any, renderer: Any, frame: Any, taken: list[Any]) -> tuple[Any, bool] | None:
    """Move ``label`` to its first free place: its display box there and whether it is beyond the
    nearest distance; ``None`` if there is no free place."""
    for i, radius in enumerate(RADII_PT):
        for dx, dy in DIRECTIONS:
            scale = radius / (2 ** 0.5 if dx and dy else 1.0)
            ha, va = _alignment(dx, dy)
            label.set_position((dx * scale, dy * scale))
            label.set_horizontalalignment(ha)
            label.set_verticalalignment(va)
            box = label.get_window_extent(renderer)
            inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
            if inside and not any(_overlaps(box, other) for other in taken):
                return box, i > 0
    return None


__all__ = ["DIRECTIONS", "RADII_PT", "Placement", "place_labels"]
