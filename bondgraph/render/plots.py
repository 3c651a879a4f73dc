"""Drawings and plots with matplotlib, the one module of bondgraph that uses it.

matplotlib is imported only inside the functions, when a drawing is asked
for.

* :func:`draw` and :func:`svg` render the geometry of
  :func:`~bondgraph.render.layout.drawing_geometry` (half-arrows, causal
  strokes, labels) as a figure or as SVG text;
* :func:`plot_time_series`, :func:`plot_step` and :func:`plot_bode` write
  the usual plots of a simulation, a step response and a frequency response
  to a ``.png`` or ``.svg`` file.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render.plots import svg
>>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
>>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
>>> svg(bg).count("<svg")
1
"""

from __future__ import annotations

import io
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..derive.causality import Causality
from ..errors import ModelError
from ..model import BondGraph
from .layout import CHAR_WIDTH, HIGHLIGHT, SMALL, DrawingGeometry, drawing_geometry

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "draw",
    "plot_bode",
    "plot_step",
    "plot_time_series",
    "release",
    "svg",
]

FONT = 0.17  # font size of the labels, data units (the text fits the estimate of layout.label_box)
_INCHES = 0.75  # inches per data unit of a figure made by draw()


# -- rendering ---------------------------------------------------------------
_FORMATS = {".png": "png", ".svg": "svg"}


def _format(path: str | os.PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in _FORMATS:
        raise ModelError(
            f"drawing to {os.fspath(path)!r}: expected a file name ending in "
            f"{' or '.join(_FORMATS)}, found {suffix or 'no suffix'!r}"
        )
    return _FORMATS[suffix]


def _headless() -> bool:
    if sys.platform.startswith(("win", "darwin")):
        return False
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _pyplot() -> Any:
    """matplotlib.pyplot, with the Agg backend when nothing chose one and there is no display."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND") and _headless():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_TITLE_ROOM = 0.45  # inches above the drawing for a title
_NOTE_ROOM = 0.35  # inches below the drawing for the note on a causal conflict


def _size(geometry: DrawingGeometry, title: str | None) -> tuple[float, float, float, float]:
    """Figure width and height in inches, and the room kept for the title (top) and note (bottom)."""
    x0, y0, x1, y1 = geometry.bounds
    pad = 2 * 0.3
    top = _TITLE_ROOM if title else 0.0
    bottom = _NOTE_ROOM if geometry.conflict else 0.0
    width = max(3.0, (x1 - x0 + pad) * _INCHES)
    height = max(1.5, (y1 - y0 + pad) * _INCHES) + top + bottom
    return width, height, top, bottom


def _render(geometry: DrawingGeometry, ax: Axes, *, show_numbers: bool, title: str | None) -> None:
    x0, y0, x1, y1 = geometry.bounds
    pad = 0.3
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()
    dpi = ax.figure.dpi
    inches = min(
        ax.bbox.width / dpi / (x1 - x0 + 2 * pad),
        ax.bbox.height / dpi / (y1 - y0 + 2 * pad),
    )
    points = 72.0 * inches  # points per data unit
    size = FONT * points
    width = max(0.5, 0.012 * points)
    for bond in geometry.bonds:
        colour = HIGHLIGHT if bond.highlight else "black"
        segments = [(bond.start, bond.end), bond.barb]
        if bond.stroke is not None:
            segments.append(bond.stroke)
        for (ax_, ay), (bx, by) in segments:
            ax.plot([ax_, bx], [ay, by], color=colour, linewidth=width, solid_capstyle="round")
        if show_numbers:
            ax.text(
                *bond.number_position, str(bond.number), fontsize=SMALL * size, color="0.35",
                ha="center", va="center",
            )
    for element in geometry.elements:
        colour = HIGHLIGHT if element.highlight else "black"
        ax.text(*element.position, element.label, fontsize=size, color=colour, ha="center", va="center")
        if element.sublabel:
            x, y = element.position
            ax.text(
                x + CHAR_WIDTH / 2 + 0.02, y - 0.1, element.sublabel, fontsize=SMALL * size,
                color="0.3", ha="left", va="center",
            )
    if title:
        ax.set_title(title, fontsize=max(8.0, 1.1 * size))
    if geometry.conflict:
        note = geometry.conflict.splitlines()[0]
        note = note if len(note) <= 110 else note[:107] + "..."
        ax.text(
            0.5, 0.0, f"no causal strokes: {note}", transform=ax.transAxes, ha="center", va="top",
            fontsize=max(6.0, 0.8 * size), color="firebrick",
        )


def _figure(geometry: DrawingGeometry, title: str | None, *, managed: bool) -> tuple[Figure, Axes]:
    width, height, top, bottom = _size(geometry, title)
    if managed:
        figure = _pyplot().figure(figsize=(width, height))
    else:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(width, height))
    ax = figure.add_axes((0.0, bottom / height, 1.0, (height - top - bottom) / height))
    return figure, ax


def draw(
    bg: BondGraph,
    causality: Causality | None = None,
    *,
    ax: Axes | None = None,
    path: str | os.PathLike[str] | None = None,
    show_numbers: bool = True,
    title: str | None = None,
) -> Figure:
    """Draw the causal bond graph of ``bg`` with matplotlib.

    Parameters
    ----------
    bg : BondGraph
        The model.
    causality : Causality, optional
        The causality to draw; by default the one
        :func:`bondgraph.assign_causality` gives. Without one (a causal
        conflict) the bonds are drawn with no strokes and a note says why.
    ax : matplotlib Axes, optional
        Draw into these axes; by default a new figure (from pyplot, so
        ``plt.show()`` shows it; close it with ``plt.close(fig)``) sized to
        the graph.
    path : str or path, optional
        Also save the figure there; the suffix (``.png`` or ``.svg``) gives
        the format.
    show_numbers : bool
        Write the bond numbers near the middle of the bonds.
    title : str, optional
        A title above the drawing.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ModelError
        For a ``path`` with another suffix, or a causality of another model.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render import draw
    >>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
    >>> fig = draw(bg, title="E on R")
    >>> len(fig.axes)
    1
    >>> plt.close(fig)
    """
    fmt = None if path is None else _format(path)
    geometry = drawing_geometry(bg, causality)
    if ax is None:
        figure, ax = _figure(geometry, title, managed=True)
    else:
        figure = ax.figure  # type: ignore[assignment]
    _render(geometry, ax, show_numbers=show_numbers, title=title)
    if path is not None:
        figure.savefig(os.fspath(path), format=fmt, **_save_options(fmt))
    return figure


def _save_options(fmt: str | None) -> dict[str, Any]:
    if fmt == "png":
        return {"dpi": 150, "metadata": {"Software": None}}
    return {"metadata": {"Date": None, "Creator": None}}


def svg(bg: BondGraph, causality: Causality | None = None, *, show_numbers: bool = True) -> str:
    """The causal bond-graph drawing of ``bg`` as SVG text.

    The figure is made without pyplot (no window opens, nothing is left
    open), and the text is the same for the same graph.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render import svg
    >>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
    >>> text = svg(bg)
    >>> text.startswith("<?xml") and "<svg" in text
    True
    """
    import matplotlib

    geometry = drawing_geometry(bg, causality)
    with matplotlib.rc_context({"svg.hashsalt": "bondgraph", "svg.fonttype": "path"}):
        figure, ax = _figure(geometry, None, managed=False)
        _render(geometry, ax, show_numbers=show_numbers, title=None)
        out = io.StringIO()
        figure.savefig(out, format="svg", **_save_options("svg"))
    return out.getvalue()


def _canvas_figure(width: float = 7.0, height: float = 4.0) -> Any:
    """A matplotlib Figure on an Agg canvas, outside pyplot's global state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height))
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Any, path: Path) -> Path:
    _format(path)
    figure.tight_layout()
    figure.savefig(path)
    return path


def plot_time_series(result: Any, path: Path, names: Sequence[str] | None = None) -> Path:
    """Plot the states and outputs of a :class:`~bondgraph.SimulationResult` against time."""
    figure = _canvas_figure()
    ax = figure.add_subplot()
    for name in names or list(dict.fromkeys([*result.states, *result.outputs])):
        ax.plot(result.t, result[name], label=name)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("value (SI units of each variable)")
    ax.set_title("simulation")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return _save(figure, Path(path))


def plot_step(t: Any, y: Any, path: Path, *, title: str = "step response", ylabel: str = "output") -> Path:
    """Plot a step response ``y(t)``."""
    figure = _canvas_figure()
    ax = figure.add_subplot()
    ax.plot(t, y)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return _save(figure, Path(path))


def plot_bode(response: Any, path: Path, *, title: str = "frequency response") -> Path:
    """Bode plot of an :class:`~bondgraph.analysis.FrequencyResponse`."""
    figure = _canvas_figure(7.0, 5.5)
    magnitude, phase = figure.subplots(2, 1, sharex=True)
    magnitude.semilogx(response.omega, response.magnitude_db)
    magnitude.set_ylabel("magnitude (dB)")
    magnitude.set_title(title)
    phase.semilogx(response.omega, response.phase_deg)
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("angular frequency ω (rad/s)")
    for ax in (magnitude, phase):
        ax.grid(True, which="both", alpha=0.3)
    return _save(figure, Path(path))


def release(figure: Any) -> None:
    """Close a figure made by :func:`draw` (it lives in pyplot's figure list)."""
    _pyplot().close(figure)
