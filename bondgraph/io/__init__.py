"""Model files: the hardened YAML reader, the schema, writing, expected values.

* :mod:`~bondgraph.io.yamlsafe` reads YAML as plain data, within limits, with
  line numbers;
* :mod:`~bondgraph.io.schema` turns that data into a
  :class:`~bondgraph.model.BondGraph` (:func:`load`, :func:`loads`);
* :mod:`~bondgraph.io.serialize` turns a bond graph back into model-file
  text (:func:`dumps`) or writes it to a file (:func:`dump`);
* :mod:`~bondgraph.io.expected` reads a file's ``expected`` block and
  compares it with the derived model (:func:`load_expected`,
  :func:`compare_expected`);
* :mod:`~bondgraph.io.bundled` finds the bundled models and components by
  name (the public functions are in :mod:`bondgraph.library`);
* :mod:`~bondgraph.io.files` writes output files, one or a set, completely
  or not at all, never over an input file and only as regular files;
* :mod:`~bondgraph.io.reading` reads a file a user names: a regular file only
  (never a pipe or a device), within a size limit (model and data files).

Examples
--------
>>> from bondgraph.io import dumps, loads
>>> from bondgraph.library import load_model
>>> bg = load_model("rlc_series")
>>> dumps(loads(dumps(bg))) == dumps(bg)
True
"""

from ..checks import MAX_NAME_CHARS
from . import files
from .expected import compare_expected, load_expected
from .schema import CONVENTION_VERSION, load, loads
from .serialize import dump, dumps
from .yamlsafe import MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES, MAX_TEXT_CHARS

__all__ = [
    "CONVENTION_VERSION",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NAME_CHARS",
    "MAX_NODES",
    "MAX_TEXT_CHARS",
    "compare_expected",
    "dump",
    "dumps",
    "files",
    "load",
    "load_expected",
    "loads",
]
