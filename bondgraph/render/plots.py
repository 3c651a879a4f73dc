"""Drawings and plots with matplotlib, the one module of bondgraph that uses it.

matplotlib is imported only inside the functions, when a drawing is asked
for.

* :func:`draw` and :func:`svg` render the geometry of
  :func:`~bondgraph.render.layout.drawing_geometry` (half-arrows, causal
  strokes, labels, optionally the parameter values, and a legend for the
  orange marks of non-preferred causality) as a figure or as SVG text;
* :func:`plot_time_series`, :func:`plot_step` and :func:`plot_bode` write
  the usual plots of a simulation (one panel per physical quantity), a step
  response (with its settling time, peak and steady state marked) and a
  frequency response.

Every picture is written as ``.png``, ``.svg`` or ``.pdf``, chosen by the
file name. SVG keeps its text as ``<text>`` elements and PDF embeds its
fonts as TrueType, so the words stay searchable and editable; the same
picture gives the same file.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render.plots import svg
>>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
>>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
>>> text = svg(bg)
>>> text.count("<svg"), "R:R" in text
(1, True)
"""

from __future__ import annotations

import io
import math
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..checks import shorten
from ..derive.arguments import check_model
from ..derive.causality import Causality
from ..errors import ModelError
from ..io.files import refuse_overwriting, write_atomically
from ..model import BondGraph
from ..variables import QUANTITIES, quantity_of, underived, unit_of
from .layout import (
    CHAR_WIDTH,
    HIGHLIGHT,
    PORT_MARK,
    PORT_SIZE,
    SMALL,
    VALUE_SIZE,
    DrawingGeometry,
    ElementGeometry,
    drawing_geometry,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "FORMATS",
    "draw",
    "plot_bode",
    "plot_step",
    "plot_time_series",
    "release",
    "svg",
    "units_of",
]

FONT = 0.17  # font size of the labels, data units (the text fits the estimate of layout.label_box)
_INCHES = 0.75  # inches per data unit of a figure made by draw()


# -- files ---------------------------------------------------------------------
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
"""The file suffixes every drawing and plot can be written to, and their formats."""



def _format(path: str | os.PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        accepted = list(FORMATS)
        raise ModelError(
            f"drawing to {os.fspath(path)!r}: expected a file name ending in "
            f"{', '.join(accepted[:-1])} or {accepted[-1]}, found {suffix or 'no suffix'!r}"
        )
    return FORMATS[suffix]


def _save_options(fmt: str | None) -> dict[str, Any]:
    if fmt == "png":
        return {"dpi": 150, "metadata": {"Software": None}}
    if fmt == "pdf":
        return {"metadata": {"Creator": None, "Producer": None, "CreationDate": None}}
    return {"metadata": {"Date": None, "Creator": None}}


def _write(
    figure: Any, target: str | os.PathLike[str] | io.StringIO | io.BytesIO, fmt: str,
    inputs: Sequence[Path] = (), **options: Any,
) -> None:
    """Save ``figure`` in format ``fmt``, with text kept as text; a file never over one of ``inputs``."""
    import matplotlib

    # text stays <text> in SVG and TrueType text in PDF; the same picture gives the same SVG
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "bondgraph", "pdf.fonttype": 42}):
        if isinstance(target, (io.StringIO, io.BytesIO)):
            figure.savefig(target, format=fmt, **_save_options(fmt), **options)
        else:  # complete or not at all: a failed save leaves no truncated picture
            write_atomically(target, lambda path: figure.savefig(os.fspath(path), format=fmt,
                                                                 **_save_options(fmt), **options),
                             inputs=inputs)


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


# -- drawings ------------------------------------------------------------------
_TITLE_ROOM = 0.45  # inches above the drawing for a title
_NOTE_ROOM = 0.35  # inches below the drawing for the note on a causal conflict
_LEGEND_LINE = 0.24  # inches below the drawing for each line of the legend


def _size(geometry: DrawingGeometry, title: str | None, legend: bool) -> tuple[float, float, float, float]:
    """Figure width and height in inches, and the room kept for the title (top) and note or legend (bottom)."""
    x0, y0, x1, y1 = geometry.bounds
    pad = 2 * 0.3
    top = _TITLE_ROOM if title else 0.0
    bottom = _NOTE_ROOM if geometry.conflict else 0.0
    if legend and geometry.legend:
        bottom += 0.12 + _LEGEND_LINE * len(geometry.legend)
    width = max(3.0, (x1 - x0 + pad) * _INCHES)
    if legend and geometry.legend:
        longest = max(len(text) for _, text in geometry.legend)
        width = max(width, 1.0 + 0.065 * longest)
    height = max(1.5, (y1 - y0 + pad) * _INCHES) + top + bottom
    return width, height, top, bottom


def _render(geometry: DrawingGeometry, ax: Axes, *, show_numbers: bool, title: str | None, legend: bool) -> None:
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
        xs, ys = zip(*bond.points)
        ax.plot(xs, ys, color=colour, linewidth=width, solid_capstyle="round", solid_joinstyle="miter")
        marks = [bond.barb] + ([bond.stroke] if bond.stroke is not None else [])
        for (ax_, ay), (bx, by) in marks:
            ax.plot([ax_, bx], [ay, by], color=colour, linewidth=width, solid_capstyle="round")
        if show_numbers:
            ax.text(
                *bond.number_position, str(bond.number), fontsize=SMALL * size, color="0.35",
                ha="center", va="center",
            )
    for element in geometry.elements:
        colour = HIGHLIGHT if element.highlight else "black"
        if element.is_component:
            _render_component(ax, element, size=size, width=width, colour=colour)
            continue
        label = ax.text(*element.position, element.label, fontsize=size, color=colour, ha="center", va="center")
        if element.sublabel:
            x, y = element.position
            ax.text(
                x + CHAR_WIDTH / 2 + 0.02, y - 0.1, element.sublabel, fontsize=SMALL * size,
                color="0.3", ha="left", va="center",
            )
        if element.value:
            ax.annotate(
                element.value, xy=(1.0, 0.5), xycoords=label, xytext=(0.35 * size, 0.0),
                textcoords="offset points", fontsize=VALUE_SIZE * size, color="0.25", ha="left", va="center",
            )
    if title:
        ax.set_title(title, fontsize=max(8.0, 1.1 * size))
    if geometry.conflict:
        note = geometry.conflict.splitlines()[0]
        note = shorten(note, 110)
        ax.text(
            0.5, 0.0, f"no causal strokes: {note}", transform=ax.transAxes, ha="center", va="top",
            fontsize=max(6.0, 0.8 * size), color="firebrick",
        )
    if legend and geometry.legend:
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=HIGHLIGHT, linewidth=max(1.0, 2 * width)) for _ in geometry.legend]
        ax.legend(
            handles, [f"orange: {text}" for _, text in geometry.legend], frameon=False,
            fontsize=max(7.0, min(10.0, 0.8 * size)), handlelength=1.6, borderaxespad=0.2,
            loc="upper center", bbox_to_anchor=(0.5, 0.0),
        )


def _render_component(ax: Axes, element: ElementGeometry, *, size: float, width: float, colour: str) -> None:
    """A component as one box: its frame, its title in the middle, its ports marked on the edge and named inside."""
    from matplotlib.patches import Rectangle

    x0, y0, x1, y1 = element.box
    ax.add_patch(Rectangle(
        (x0, y0), x1 - x0, y1 - y0, fill=True, facecolor="#f4f6fa", edgecolor=colour, linewidth=width * 1.2,
        zorder=0.5,
    ))
    ax.text(*element.position, element.label, fontsize=size, color=colour, ha="center", va="center")
    mark = PORT_MARK
    for port in element.ports:
        px, py = port.point
        ax.add_patch(Rectangle(
            (px - mark, py - mark), 2 * mark, 2 * mark, facecolor="white" if port.bond is None else colour,
            edgecolor=colour, linewidth=width, zorder=3,
        ))
        ax.text(
            *port.text_position, port.name, fontsize=PORT_SIZE * size, color="0.2", ha=port.align, va="center",
        )


def _figure(geometry: DrawingGeometry, title: str | None, legend: bool, *, managed: bool) -> tuple[Figure, Axes]:
    width, height, top, bottom = _size(geometry, title, legend)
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
    show_values: bool = False,
    legend: bool = True,
    flat: bool = False,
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
        Also save the figure there; the suffix (``.png``, ``.svg`` or
        ``.pdf``) gives the format. It may not be one of the files the
        model was read from (:attr:`~bondgraph.BondGraph.files`).
    show_numbers : bool
        Write the bond numbers near the middle of the bonds.
    title : str, optional
        A title above the drawing.
    show_values : bool
        Write each element's parameter to the right of its label
        (``R:R1 = 2.0``, a law as ``e(q) = ...``; see
        :func:`~bondgraph.render.layout.value_text`).
    legend : bool
        When some storage is in derivative causality (or a resistor or bond
        was given an arbitrary causality), explain the orange marks in a
        legend below the drawing (a figure made here keeps room for it; in
        a given ``ax`` it goes just below the axes).
    flat : bool
        For a model made of components: draw the flattened graph, every
        element with its hierarchical name (``motor.La``). By default such a
        model is drawn at its top level: its own elements, and each
        component as one box (``motor : dc_motor``) with its ports marked
        and named on the edge (a filled mark where a bond joins, an open one
        where none does); a box is orange when some element inside it is in
        non-preferred causality, and the legend names it. A model without
        components is drawn the same either way.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ModelError
        For a ``path`` with another suffix (nothing is drawn), or a
        causality of another model.
    ParameterError
        For a ``path`` that is one of the model's files, or not a regular
        file or a new one (nothing is drawn).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render import draw
    >>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
    >>> fig = draw(bg, title="E on R", show_values=True)
    >>> len(fig.axes), [t.get_text() for t in fig.axes[0].texts][-1]
    (1, '= 1.0')
    >>> plt.close(fig)
    """
    check_model("draw", bg)
    fmt = None if path is None else _format(path)
    if path is not None:
        refuse_overwriting([path], bg.files)  # before anything is drawn
    geometry = drawing_geometry(bg, causality, show_values=show_values, flat=flat)
    if ax is None:
        figure, ax = _figure(geometry, title, legend, managed=True)
    else:
        figure = ax.figure  # type: ignore[assignment]
    _render(geometry, ax, show_numbers=show_numbers, title=title, legend=legend)
    if path is not None and fmt is not None:
        _write(figure, path, fmt, inputs=bg.files)  # never over the model file or a component file
    return figure


def svg(
    bg: BondGraph,
    causality: Causality | None = None,
    *,
    show_numbers: bool = True,
    show_values: bool = False,
    legend: bool = True,
    flat: bool = False,
) -> str:
    """The causal bond-graph drawing of ``bg`` as SVG text.

    The figure is made without pyplot (no window opens, nothing is left
    open), and the text is the same for the same graph. Labels, bond
    numbers and values are ``<text>`` elements. The keywords are those of
    :func:`draw`.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render import svg
    >>> bg = BondGraph().add("E", "Se").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
    >>> text = svg(bg, show_values=True)
    >>> text.startswith("<?xml") and "<svg" in text and "= 1.0" in text
    True
    """
    geometry = drawing_geometry(bg, causality, show_values=show_values, flat=flat)
    figure, ax = _figure(geometry, None, legend, managed=False)
    _render(geometry, ax, show_numbers=show_numbers, title=None, legend=legend)
    out = io.StringIO()
    _write(figure, out, "svg")
    return out.getvalue()


def release(figure: Any) -> None:
    """Close a figure made by :func:`draw` (it lives in pyplot's figure list)."""
    _pyplot().close(figure)


# -- plots ---------------------------------------------------------------------
def _canvas_figure(width: float = 7.0, height: float = 4.0) -> Any:
    """A matplotlib Figure on an Agg canvas, outside pyplot's global state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), layout="constrained")  # room for every label, at drawing time
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Any, path: Path) -> Path:
    fmt = _format(path)
    _write(figure, path, fmt)
    return path


def _label(quantity: str) -> str:
    """A panel's label for a quantity: ``"momentum p"``."""
    return f"{QUANTITIES[quantity]} {quantity}"


def units_of(bg: BondGraph, names: Sequence[str]) -> dict[str, str]:
    """The unit of each name whose element (or bond) has a domain, for :func:`plot_time_series`.

    The unit of each is :func:`bondgraph.variables.unit_of`'s: ``X.e``,
    ``X.f``, ``X.p``, ``X.q`` take the domain of element ``X``, or of its
    bonds' other ends when ``X`` has none and they agree; ``eN``, ``fN``
    that of either end of bond ``N``.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> bg = BondGraph().add("V", "Se", input="u", domain="electrical").add("J", "1")
    >>> _ = bg.add("L1", "I", value=0.5, domain="electrical")
    >>> _ = bg.connect("V", "J"), bg.connect("J", "L1")
    >>> units_of(bg, ["L1.p", "J.f", "e1", "theta"])
    {'L1.p': 'V s', 'J.f': 'A', 'e1': 'V'}
    """
    units = {name: unit_of(bg, name) for name in names}
    return {name: unit for name, unit in units.items() if unit is not None}


def _unit(name: str, quantity: str | None, units: Mapping[str, str] | None) -> str | None:
    if not units:
        return None
    keys = [name]
    if quantity is not None:
        keys += [quantity, QUANTITIES[quantity], _label(quantity)]
    for key in keys:
        if units.get(key):
            return str(units[key])
    return None


def _groups(
    names: Sequence[str], units: Mapping[str, str] | None
) -> list[tuple[str, str | None, list[str]]]:
    """``(y label, unit, names)`` for each panel: one per quantity and unit, others one each."""
    groups: dict[tuple[str, str | None], list[str]] = {}
    for name in names:
        quantity = quantity_of(name)
        unit = _unit(name, quantity, units)
        key = (_label(quantity) if quantity else f"\0{name}", unit)
        groups.setdefault(key, []).append(name)
    return [(label.lstrip("\0"), unit, members) for (label, unit), members in groups.items()]


def _axis_label(label: str, unit: str | None) -> str:
    return f"{label} [{unit}]" if unit else label


def _response_title(result: Any) -> str:
    inputs = [u for u in getattr(result, "inputs", ()) if underived(u) is None]
    name = getattr(result, "name", "model")
    return f"{name}: response to {', '.join(inputs)}" if inputs else f"{name}: response"


def _time_series_figure(
    result: Any,
    names: Sequence[str] | None = None,
    *,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
) -> Any:
    chosen = list(dict.fromkeys(names if names is not None else [*result.states, *result.outputs]))
    unknown = [n for n in chosen if n not in result]
    if unknown:
        raise ModelError(
            f"plotting the simulation of {result.name!r}: {', '.join(map(repr, unknown))} "
            f"{'is' if len(unknown) == 1 else 'are'} not a state, input or output; expected one of "
            f"{', '.join(n for n in result.names if n != 't')}"
        )
    groups = _groups(chosen, units) or [("value", None, [])]
    figure = _canvas_figure(7.0, 1.2 + 2.1 * len(groups))
    axes = figure.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, unit, members) in zip(axes, groups):
        for name in members:
            ax.plot(result.t, result[name], label=name)
        ax.set_ylabel(_axis_label(label, unit))
        ax.grid(True, alpha=0.3)
        if members:
            ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time t [s]")
    axes[0].set_title(title if title is not None else _response_title(result))
    figure.align_ylabels(axes)
    return figure


def plot_time_series(
    result: Any,
    path: Path,
    names: Sequence[str] | None = None,
    *,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
) -> Path:
    """Plot states and outputs of a :class:`~bondgraph.simulation.SimulationResult` against time.

    One panel per physical quantity, on a shared time axis: momenta
    ``X.p``, displacements ``X.q``, efforts ``X.e`` / ``eN`` and flows
    ``X.f`` / ``fN`` (see :func:`bondgraph.variables.quantity_of`); every
    other name (an auxiliary state such as an angle, an input) gets a panel
    of its own.
    Each panel has its own legend and names its quantity and unit.

    Parameters
    ----------
    result : SimulationResult
    path : path
        The file; ``.png``, ``.svg`` or ``.pdf``.
    names : sequence of str, optional
        The variables to plot (states, outputs or inputs of ``result``);
        by default every state and output.
    title : str, optional
        By default ``"{model}: response to {inputs}"`` (``"{model}:
        response"`` when the simulation has no inputs).
    units : mapping of str to str, optional
        Units for the y labels, by variable name (``{"C1.e": "V"}``) or by
        quantity (``{"e": "V"}``, or ``"effort"``, ``"effort e"``). A
        variable's own unit wins. Variables of one quantity with different
        units are drawn in separate panels.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ModelError
        For another suffix, or a name that ``result`` does not hold.
    """
    path = Path(path)
    _format(path)
    return _save(_time_series_figure(result, names, title=title, units=units), path)


_METRIC_KEYS = ("settling_time", "peak_time", "peak", "overshoot", "steady_state", "settling_band")


def _metrics(metrics: Any) -> dict[str, float | None]:
    """The step metrics as numbers, None for those missing or not finite."""
    found: dict[str, float | None] = {}
    for key in _METRIC_KEYS:
        value = metrics.get(key) if isinstance(metrics, Mapping) else getattr(metrics, key, None)
        try:
            number = None if value is None else float(value)
        except (TypeError, ValueError):
            raise ModelError(f"step metric {key!r}: expected a number or None, found {value!r}") from None
        found[key] = number if number is not None and math.isfinite(number) else None
    return found


def _step_figure(
    t: Any, y: Any, *, title: str = "step response", ylabel: str = "output", metrics: Any = None
) -> Any:
    import numpy as np

    figure = _canvas_figure()
    ax = figure.add_subplot()
    ax.plot(t, y, color="tab:blue", label="response")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if metrics is not None:
        m = _metrics(metrics)
        steady, band = m["steady_state"], m["settling_band"]
        if steady is not None:
            if band is not None and band > 0 and steady != 0:
                half = band * abs(steady)
                ax.axhspan(steady - half, steady + half, color="tab:green", alpha=0.08,
                           label=f"±{100 * band:g} % band")
            ax.axhline(steady, color="0.35", linestyle="--", linewidth=1.0, label=f"steady state {steady:.4g}")
        if m["settling_time"] is not None:
            ax.axvline(m["settling_time"], color="tab:green", linestyle=":", linewidth=1.4,
                       label=f"settling time {m['settling_time']:.4g} s")
        if m["peak_time"] is not None:
            tp = m["peak_time"]
            peak = m["peak"]
            if peak is None:
                peak = float(np.interp(tp, np.asarray(t, dtype=float), np.asarray(y, dtype=float)))
            text = f"peak {peak:.4g} at {tp:.4g} s"
            if m["overshoot"] is not None:
                text += f", overshoot {m['overshoot']:.3g} %"
            ax.plot([tp], [peak], linestyle="none", marker="o", color="tab:red", markersize=6, label=text)
        if len(ax.get_legend_handles_labels()[0]) > 1:
            ax.legend(loc="best", fontsize="small")
    return figure


def plot_step(
    t: Any,
    y: Any,
    path: Path,
    *,
    title: str = "step response",
    ylabel: str = "output",
    metrics: Any = None,
) -> Path:
    """Plot a step response ``y(t)``, with its metrics marked.

    Parameters
    ----------
    t, y : array-like
        Times (s) and the response.
    path : path
        The file; ``.png``, ``.svg`` or ``.pdf``.
    title, ylabel : str
        Name the channel here (``"rlc: step u_V -> C1.e"``, ``"C1.e [V]"``).
    metrics : mapping or StepMetrics, optional
        Any of ``settling_time``, ``peak_time``, ``peak``, ``overshoot``
        (percent), ``steady_state`` and ``settling_band`` (0.02 for 2 %),
        as keys of a mapping or attributes
        (:class:`~bondgraph.analysis.StepMetrics`). The settling time is
        marked by a vertical line, the peak by a dot whose legend gives the
        overshoot, the steady state by a dashed line (with the settling band
        shaded when given). A value that is None or not finite ("does not
        exist") is not marked; a peak with no value is read off ``y``.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    _format(path)
    return _save(_step_figure(t, y, title=title, ylabel=ylabel, metrics=metrics), path)


def _bode_title(title: str | None, input: str | None, output: str | None) -> str:
    if title is not None:
        return title
    if input is not None or output is not None:
        return f"Bode plot: {input or 'input'} -> {output or 'output'}"
    return "Bode plot"


def _bode_figure(
    response: Any, *, title: str | None = None, input: str | None = None, output: str | None = None
) -> Any:
    figure = _canvas_figure(7.0, 5.5)
    magnitude, phase = figure.subplots(2, 1, sharex=True)
    magnitude.semilogx(response.omega, response.magnitude_db)
    magnitude.set_ylabel("magnitude [dB]")
    magnitude.set_title(_bode_title(title, input, output))
    phase.semilogx(response.omega, response.phase_deg)
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [rad/s]")
    for ax in (magnitude, phase):
        ax.grid(True, which="both", alpha=0.3)
    figure.align_ylabels([magnitude, phase])
    return figure


def plot_bode(
    response: Any,
    path: Path,
    *,
    title: str | None = None,
    input: str | None = None,
    output: str | None = None,
) -> Path:
    """Bode plot of a :class:`~bondgraph.analysis.FrequencyResponse`.

    Parameters
    ----------
    response : FrequencyResponse
    path : path
        The file; ``.png``, ``.svg`` or ``.pdf``.
    title : str, optional
        By default ``"Bode plot: {input} -> {output}"`` (``"Bode plot"``
        when neither is given).
    input, output : str, optional
        The channel's names, for the title.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    _format(path)
    return _save(_bode_figure(response, title=title, input=input, output=output), path)
