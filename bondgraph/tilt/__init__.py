"""The camera tilt-mechanism paper, reproduced with the engine's public API.

I. S. Sarwar, A. M. Malik and S. M. Sarwar, *Modelling, stability analysis
and dynamic response of a multi-domain mechatronic system*: every number the
paper prints, recomputed from the bundled bond graphs, next to the printed
value, with the evidence where the two differ; and the paper's step-response
figures, redrawn.

- :mod:`~bondgraph.tilt.constants`: the paper's numbers, with where each is printed;
- :mod:`~bondgraph.tilt.plants`: the bundled plants and the closed position loops;
- :mod:`~bondgraph.tilt.reproduction`: :func:`reproduce`, the table of rows;
- :mod:`~bondgraph.tilt.results`: :class:`Reproduction`, :class:`Row`, :class:`~bondgraph.tilt.results.Loop`;
- :mod:`~bondgraph.tilt.figures`: :func:`paper_figures` (matplotlib, imported when a figure is drawn);
- :mod:`~bondgraph.tilt.comparison`: :func:`relative_error` and :func:`comparison_table`, the
  paper's values next to the engine's.

This is an application of the engine: it uses only ``import bondgraph``
names, and nothing in the engine imports it. ``bondgraph reproduce`` runs it.

Examples
--------
>>> from bondgraph.tilt import Row
>>> Row("bond graph: stability (sec. 3.2)", "stable focus", "stable focus", None).reproduced
True
"""

from .comparison import comparison_table, relative_error
from .figures import paper_figures
from .reproduction import reproduce
from .results import Reproduction, Row

__all__ = ["Reproduction", "Row", "comparison_table", "paper_figures", "relative_error", "reproduce"]
