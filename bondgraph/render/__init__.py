"""Pictures and text of results: drawings, plots, Graphviz DOT and LaTeX.

* :mod:`~bondgraph.render.layout`: where each element, bond, half-arrow and
  causal stroke goes (:func:`~bondgraph.render.layout.layout`,
  :func:`drawing_geometry`), plain geometry with no plotting library; bonds
  between elements off each other's row and column are routed round a
  corner so that the marks at a junction stay apart, and
  :func:`value_text` gives the parameter written beside a label; a model
  made of components is drawn at its top level, each component one box
  with its ports on the edge (:class:`PortGeometry`), or flattened with
  ``flat=True``;
* :mod:`~bondgraph.render.hierarchy`: the levels of a model made of
  components (its top level, the tree of its components);
* :mod:`~bondgraph.render.plots`: that geometry, and time series, step and
  Bode plots, drawn with matplotlib (:func:`draw`, :func:`svg`,
  :func:`plot_time_series`, :func:`plot_step`, :func:`plot_bode`), written
  as ``.png``, ``.svg`` (text kept as text) or ``.pdf`` (:data:`FORMATS`);
  the only module that imports matplotlib, and only when one of them is
  called;
* :mod:`~bondgraph.render.dot`: the causal bond graph as Graphviz DOT text
  (:func:`to_dot`), at the top level or flattened with one cluster per
  component;
* :mod:`~bondgraph.render.latex`: state equations and matrices as LaTeX
  (:func:`equations_latex`, also ``StateEquations.latex()``).

This package reads results (models, causality, equations) and never runs a
simulation or an analysis itself.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render import drawing_geometry, to_dot
>>> bg = BondGraph("r").add("E", "Se").add("J", "1").add("R", "R", value=1.0)
>>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
>>> drawing_geometry(bg).bond(2).stroke_end
'R'
>>> to_dot(bg).splitlines()[0]
'digraph "r" {'
"""

from .dot import to_dot
from .latex import equations_latex
from .layout import (
    BondGeometry,
    DrawingGeometry,
    ElementGeometry,
    PortGeometry,
    drawing_geometry,
    label_box,
    value_text,
)
from .plots import FORMATS, draw, plot_bode, plot_step, plot_time_series, release, svg, units_of

__all__ = [
    "FORMATS",
    "BondGeometry",
    "DrawingGeometry",
    "ElementGeometry",
    "PortGeometry",
    "draw",
    "drawing_geometry",
    "equations_latex",
    "label_box",
    "plot_bode",
    "plot_step",
    "plot_time_series",
    "release",
    "svg",
    "units_of",
    "to_dot",
    "value_text",
]
