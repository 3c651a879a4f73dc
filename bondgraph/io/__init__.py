"""Model files: the hardened YAML reader, the schema, writing, expected values, bundled models.

* :mod:`~bondgraph.io.yamlsafe` reads YAML as plain data, within limits, with
  line numbers;
* :mod:`~bondgraph.io.schema` turns that data into a
  :class:`~bondgraph.model.BondGraph` (:func:`load`, :func:`loads`);
* :mod:`~bondgraph.io.dump` writes a bond graph back as model-file text
  (:func:`dump`);
* :mod:`~bondgraph.io.expected` reads a file's ``expected`` block and
  compares it with the derived model (:func:`load_expected`,
  :func:`compare_expected`);
* :mod:`~bondgraph.io.bundled` finds the bundled models and components
  (:func:`model_names`, :func:`model_path`), :mod:`~bondgraph.io.library`
  loads a bundled model (:func:`load_model`);
* :mod:`~bondgraph.io.files` writes output files, one or a set, completely
  or not at all, never over an input file and only as regular files;
* :mod:`~bondgraph.io.reading` reads a file a user names: a regular file only
  (never a pipe or a device), within a size limit (model and data files).

Examples
--------
>>> from bondgraph.io import dump, load_model, loads
>>> bg = load_model("rlc_series")
>>> dump(loads(dump(bg))) == dump(bg)
True
"""

from ..checks import MAX_NAME_CHARS
from . import files
from .bundled import model_names, model_path
from .dump import dump
from .expected import compare_expected, load_expected
from .library import load_model
from .schema import CONVENTION_VERSION, load, loads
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
    "files",
    "load",
    "load_expected",
    "load_model",
    "loads",
    "model_names",
    "model_path",
]
