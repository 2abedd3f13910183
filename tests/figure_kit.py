"""What a readable figure is: no text box overlapping another, none running out of its axes or
the figure (matplotlib's own text extents, after a draw with the Agg backend)."""

from __future__ import annotations

from typing import Any


def _extent(t: Any, ax: Any, renderer: Any) -> Any:
    """A text's box on screen; a 3D text where its projection puts it (as it is drawn)."""
    if hasattr(t, "_z") and ax.name == "3d":
        from mpl_toolkits.mplot3d import proj3d

        x, y, _ = proj3d.proj_transform(t._x, t._y, t._z, ax.get_proj())
        keep = t._x, t._y
        t._x, t._y = x, y
        try:
            return t.get_window_extent(renderer)
        finally:
            t._x, t._y = keep
    return t.get_window_extent(renderer)


def _boxes(fig: Any) -> list[tuple[str, Any, Any]]:
    """Every visible, non-empty text of ``fig``: (its text, its window extent, its axes or None).

    Texts in an axes (labels, annotations, legend entries) belong to that axes; titles, axis
    labels and tick labels to the figure."""
    if not hasattr(fig.canvas, "get_renderer"):  # a figure made without a canvas: Agg's
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        inside = list(ax.texts)
        legend = ax.get_legend()
        if legend is not None and legend.get_visible():
            inside += list(legend.get_texts())
            if legend.get_title().get_text():
                inside.append(legend.get_title())
        outside = [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
        if ax.name != "3d":  # the tick labels drawn (within the view), not every one made
            for axis in (ax.xaxis, ax.yaxis):
                outside += [t.label1 for t in axis._update_ticks() if t.label1.get_visible()]
        for group, owner in ((inside, ax), (outside, None)):
            for t in group:
                if t.get_visible() and t.get_text().strip() and t.get_alpha() != 0:
                    out.append((t.get_text(), _extent(t, ax, renderer), owner))
    out += [(t.get_text(), t.get_window_extent(renderer), None) for t in fig.texts
            if t.get_visible() and t.get_text().strip()]
    return out


def unreadable(fig: Any, *, pad: float = 0.5, figure_bounds: bool = True) -> list[str]:
    """What is wrong with ``fig``'s text: overlapping pairs, texts out of their axes or the figure.

    An empty list: every text reads. ``figure_bounds=False`` for a figure only ever shown
    through the notebook's inline backend, which crops to what is drawn (``bbox_inches="tight"``)
    and so never cuts a text off; the widgets' pictures are the figure as it is.
    """
    problems = []
    boxes = _boxes(fig)
    whole = fig.bbox
    for text, box, ax in boxes:
        if ax is not None and not ax.name == "3d":
            frame = ax.bbox
            if (box.x0 < frame.x0 - pad or box.x1 > frame.x1 + pad or box.y0 < frame.y0 - pad
                    or box.y1 > frame.y1 + pad):
                problems.append(f"{text!r} runs out of its axes")
        if figure_bounds and (box.x0 < whole.x0 - pad or box.x1 > whole.x1 + pad
                              or box.y0 < whole.y0 - pad or box.y1 > whole.y1 + pad):
            problems.append(f"{text!r} runs out of the figure")
    for i, (t1, b1, _) in enumerate(boxes):
        for t2, b2, _ in boxes[i + 1:]:
            w = min(b1.x1, b2.x1) - max(b1.x0, b2.x0)
            h = min(b1.y1, b2.y1) - max(b1.y0, b2.y0)
            if w > pad and h > pad:
                problems.append(f"{t1!r} overlaps {t2!r}")
    return problems
