"""The step-response figures of the tilt-mechanism paper, redrawn from the bond graphs.

:func:`paper_figures` writes figs. 6, 8, 13, 15, 16 and 17 of Sarwar, Malik
and Sarwar's tilt-mechanism paper as PNG files: the load angle θ_o(t) after
a unit step of the set point θ_i, for the gain- and PD-compensated loops of
the conventional model and of the bond graph of their Fig. 10, as computed
by :func:`bondgraph.tilt.reproduce`. Each figure marks the settling time,
peak time and overshoot the paper prints (dashed, dotted and dash-dotted
lines, "paper: ..." in the legend) and gives the engine's values in the
legend, so the two can be compared at a glance. When the engine's response
is over long before the paper's times, a second panel shows it on its own
time scale.

matplotlib is imported only when a figure is drawn, and drawn without
pyplot (a :class:`matplotlib.figure.Figure` on an Agg canvas), so no window
opens and no global figure state is touched.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .constants import PAPER_STEP
from .plants import PLANT_OF
from .reproduction import reproduce
from .results import Loop, Reproduction

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["FIGURES", "PaperFigure", "paper_figures"]


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper: its file name, title and the loops it shows.

    Attributes
    ----------
    file : str
        ``"fig06_gain_conventional.png"``.
    title : str
    loops : tuple of str
        Keys of :attr:`bondgraph.tilt.Reproduction.loops`.
    """

    file: str
    title: str
    loops: tuple[str, ...]


#: The figures :func:`paper_figures` writes, in the paper's order.
FIGURES: tuple[PaperFigure, ...] = (
    PaperFigure("fig06_gain_conventional.png", "Fig. 6: conventional model, gain K = 13.076",
           ("conventional_gain",)),
    PaperFigure("fig08_pd_conventional.png", "Fig. 8: conventional model, PD 13.076 (s + 12)",
           ("conventional_pd",)),
    PaperFigure("fig13_gain_bond_graph.png", "Fig. 13: bond graph (Fig. 10), gain K = 13.076",
           ("bond_graph_gain",)),
    PaperFigure("fig15_pd_bond_graph.png", "Fig. 15: bond graph (Fig. 10), PD K (s + 12)",
           ("bond_graph_pd", "bond_graph_pd_high")),
    PaperFigure("fig16_gain_comparison.png", "Fig. 16: gain loops compared, K = 13.076",
           ("conventional_gain", "bond_graph_gain")),
    PaperFigure("fig17_pd_comparison.png", "Fig. 17: PD loops compared",
           ("conventional_pd", "bond_graph_pd", "bond_graph_pd_high")),
)

_COLOURS = {
    "conventional_gain": "tab:blue",
    "conventional_pd": "tab:blue",
    "bond_graph_gain": "tab:red",
    "bond_graph_pd": "tab:red",
    "bond_graph_pd_high": "tab:green",
}
_POINTS = 2001
_ZOOM_BELOW = 0.125  # a zoomed panel when the engine's response ends before this fraction of the axis


def _headless() -> bool:
    if sys.platform.startswith(("win", "darwin")):
        return False
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _agg() -> None:
    """Choose the Agg backend when nothing chose one and there is no display."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND") and _headless():
        matplotlib.use("Agg")


def _engine_end(loop: Loop) -> float:
    """The later of the engine's settling and peak times (0 for an unstable loop)."""
    m = loop.metrics
    if m is None:
        return 0.0
    settled = m.settling_time if m.settling_time is not None else m.window
    return max(settled, m.peak_time if loop.overshoots and m.peak_time is not None else 0.0)


def _span(loops: Sequence[Loop]) -> float:
    """The time axis: 1.3 times the latest of the paper's and the engine's times."""
    latest = [max(PAPER_STEP[loop.key][:2]) for loop in loops]
    latest += [_engine_end(loop) for loop in loops]
    return 1.3 * max(latest)


def _engine_label(loop: Loop) -> str:
    m = loop.metrics
    name = f"engine, {loop.label}"
    if m is None:
        return f"{name}: unstable with K_θ = {loop.k_theta:g} (not drawn)"
    settled = "not settled" if m.settling_time is None else f"Ts = {m.settling_time:.4g} s"
    if not loop.overshoots or m.peak_time is None or m.overshoot is None:
        return f"{name}: {settled}, no overshoot"
    return f"{name}: {settled}, Tp = {m.peak_time:.4g} s, OS = {m.overshoot:.4g} %"


def _curve(ax: Axes, loop: Loop, end: float, *, labelled: bool) -> None:
    if loop.metrics is None:
        if labelled:
            ax.plot([], [], color=_COLOURS[loop.key], label=_engine_label(loop))
        return
    import control

    time, values = control.step_response(loop.transfer, T=np.linspace(0.0, end, _POINTS))
    t, y = np.ravel(np.asarray(time, dtype=float)), np.ravel(np.asarray(values, dtype=float))
    colour = _COLOURS[loop.key]
    ax.plot(t, y, color=colour, linewidth=1.6, label=_engine_label(loop) if labelled else None)
    m = loop.metrics
    if m.settling_time is not None:
        ax.plot([m.settling_time], [np.interp(m.settling_time, t, y)], "o", color=colour, markersize=4)
    if loop.overshoots and m.peak_time is not None and m.peak is not None:
        ax.plot([m.peak_time], [m.peak], "^", color=colour, markersize=5)


def _paper_marks(ax: Axes, loop: Loop) -> None:
    ts, tp, overshoot = PAPER_STEP[loop.key]
    colour = _COLOURS[loop.key]
    ax.axvline(ts, color=colour, linestyle="--", linewidth=1.0, alpha=0.8, label=f"paper: Ts = {ts:g} s")
    ax.axvline(tp, color=colour, linestyle=":", linewidth=1.2, alpha=0.8, label=f"paper: Tp = {tp:g} s")
    ax.axhline(1.0 + overshoot / 100.0, color=colour, linestyle="-.", linewidth=0.8, alpha=0.6,
               label=f"paper: OS = {overshoot:g} %")


def _fast(loops: Sequence[Loop], span: float) -> list[Loop]:
    """The loops whose response is over before ``_ZOOM_BELOW`` of the time axis."""
    return [loop for loop in loops if 0.0 < _engine_end(loop) < _ZOOM_BELOW * span]


def _zoom(ax: Axes, loops: Sequence[Loop], fast: Sequence[Loop]) -> None:
    """The fast responses again, on their own time scale, with the paper's marks that fall on it."""
    end = 1.3 * max(_engine_end(loop) for loop in fast)
    for loop in fast:
        _curve(ax, loop, end, labelled=False)
    for loop in loops:
        _paper_marks(ax, loop)
    ax.axhline(1.0, color="0.6", linewidth=0.6)
    ax.set_xlim(0.0, end)
    ax.set_ylim(bottom=0.0)
    ax.set_title("the engine's responses on their own time scale", fontsize=9)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("θ_o (rad)")
    ax.grid(True, alpha=0.3)


def _draw(figure: PaperFigure, reproduction: Reproduction, path: Path, inputs: Sequence[Path]) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    loops = [reproduction.loops[key] for key in figure.loops]
    span = _span(loops)
    fast = _fast(loops, span)
    entries = 4 * len(loops)
    legend = 0.55 + 0.19 * entries  # inches below the axes for the legend
    panels = 4.0 + (2.6 if fast else 0.0)
    height = 0.75 + panels + legend
    fig = Figure(figsize=(8.0, height), dpi=110)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2 if fast else 1, 1, height_ratios=(4.0, 2.0) if fast else None,
                            hspace=0.45, left=0.1, right=0.97, top=1.0 - 0.75 / height,
                            bottom=legend / height)
    ax = fig.add_subplot(grid[0])
    for loop in loops:
        _curve(ax, loop, span, labelled=True)
        _paper_marks(ax, loop)
    ax.axhline(1.0, color="0.6", linewidth=0.6)
    ax.set_xlim(0.0, span)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("θ_o (rad)")
    ax.set_title(
        f"{figure.title}\nstep θ_i = 1 rad, K_θ = {loops[0].k_theta:g}, "
        f"{100 * reproduction.settling:g} % settling band"
    )
    ax.grid(True, alpha=0.3)
    if fast:
        _zoom(fig.add_subplot(grid[1]), loops, fast)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.01), fontsize=8, ncol=1,
               frameon=False)
    import bondgraph

    bondgraph.io.files.write_atomically(path, lambda temporary: fig.savefig(temporary, format="png"),
                                        inputs=inputs)
    return path


def paper_figures(directory: str | os.PathLike[str], reproduction: Reproduction | None = None) -> list[Path]:
    """Write the paper's figs. 6, 8, 13, 15, 16 and 17 as PNG files into ``directory``.

    Parameters
    ----------
    directory : path
        Created if missing. The files are named as in :data:`FIGURES`
        (``fig06_gain_conventional.png``, ..., ``fig17_pd_comparison.png``);
        existing ones are replaced. All six are checked before any is drawn
        (see :mod:`bondgraph.io.files`): none may be a bundled model file
        (through a symbolic link), a directory, a device or a FIFO.
    reproduction : Reproduction, optional
        The result of :func:`bondgraph.tilt.reproduce` to draw (its K_θ and
        settling band); default: ``reproduce()``.

    Returns
    -------
    list of pathlib.Path
        The six files, in the paper's order.

    Examples
    --------
    Drawing the six figures takes several seconds, so the test suite runs
    this example in ``tests/test_tilt_figures.py`` rather than here:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:  # doctest: +SKIP
    ...     paths = paper_figures(folder)
    ...     [p.name for p in paths][::5], all(p.read_bytes()[1:4] == b"PNG" for p in paths)
    (['fig06_gain_conventional.png', 'fig17_pd_comparison.png'], True)
    """
    import bondgraph

    _agg()
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / figure.file for figure in FIGURES]
    inputs = [bondgraph.library.model_path(model) for model, _ in PLANT_OF.values()]
    bondgraph.io.files.refuse_overwriting(paths, inputs)
    result = reproduction if reproduction is not None else reproduce()
    return [_draw(figure, result, path, inputs) for figure, path in zip(FIGURES, paths)]
