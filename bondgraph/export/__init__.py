"""Exporters: state equations as standalone C, standalone Python, an FMI 2.0 FMU, or Modelica.

``export_code(eqs, path)`` chooses the target from the file's suffix:

=============  ==========================================================  ==========
suffix         what is written                                             module
=============  ==========================================================  ==========
``.c``/``.h``  a C99 pair, libm only: rhs, outputs, Jacobian, loop solve   ``c``
``.py``        one module needing numpy only                               ``python``
``.fmu``       an FMI 2.0 FMU (Model Exchange or Co-Simulation), compiled  ``fmu``
``.mo``        a flat Modelica model                                       ``modelica``
=============  ==========================================================  ==========
"""

from .api import export_code

__all__ = ["export_code"]
