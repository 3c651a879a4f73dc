"""Analysis of linear(ized) bond-graph models: transfer functions, step metrics, stability, loops.

Every function takes the system first and returns a new value. A *system* is
a :class:`~bondgraph.StateEquations` (linearized at the zero operating
point), a :class:`~bondgraph.linear.LinearSystem`, or a python-control
``StateSpace`` or ``TransferFunction``; inputs and outputs are chosen by
name, and default to the only one (:mod:`~bondgraph.analysis.channels`).
The numeric work is done by python-control and the symbolic work by sympy;
these modules choose the channel, check the arguments and name the results.
They draw nothing: plots are built from the data returned here.

- :mod:`~bondgraph.analysis.lti`: transfer functions, step metrics, impulse
  and frequency responses, poles and zeros (python-control);
- :mod:`~bondgraph.analysis.symbolic`: exact transfer functions in ``s`` (sympy);
- :mod:`~bondgraph.analysis.eigenvalues`: the equilibrium classified from the
  eigenvalues (:func:`stability`);
- :mod:`~bondgraph.analysis.loops`: gain and PD controllers, closed loops, root-locus gains;
- :mod:`~bondgraph.analysis.timegrid`: a time grid that resolves a loop's step metrics.

Time responses are those of :func:`bondgraph.simulate` and
:func:`bondgraph.step_response`; time arguments are named as python-control
0.10 names them (``timepts``, ``timepts_num``).

scipy and python-control are imported inside the functions that use them.

Examples
--------
>>> import bondgraph as bgt
>>> from bondgraph import analysis
>>> bg = bgt.loads('''
... elements:
...   - {name: V, type: Se, input: u}
...   - {name: J, type: "1"}
...   - {name: R, type: R, value: 2.0}
...   - {name: L, type: I, value: 0.5}
...   - {name: C, type: C, value: 0.1}
... bonds: [[V, J], [J, R], [J, L], [J, C]]
... outputs: [C.e]
... ''')
>>> eqs = bgt.derive_equations(bg)
>>> analysis.symbolic_transfer_function(eqs, "u", "C.e")
1/(C*L*s**2 + C*R*s + 1)
>>> analysis.stability(eqs).classification
'stable focus'
>>> round(analysis.step_metrics(eqs, timepts=5.0, timepts_num=5001).overshoot, 1)
20.8
"""

from .channels import PoleZero, pole_zero
from .eigenvalues import Stability, stability
from .loops import closed_loop, gain_controller, gain_for_damping, pd_controller
from .lti import (
    DEFAULT_STEP_POINTS,
    FrequencyResponse,
    TimeResponse,
    frequency_response,
    impulse_response,
    step_metrics,
    transfer_function,
)
from .stepinfo import StepMetrics
from .symbolic import s, symbolic_transfer_function
from .timegrid import step_grid

__all__ = [
    "DEFAULT_STEP_POINTS",
    "FrequencyResponse",
    "PoleZero",
    "Stability",
    "StepMetrics",
    "TimeResponse",
    "closed_loop",
    "frequency_response",
    "gain_controller",
    "gain_for_damping",
    "impulse_response",
    "pd_controller",
    "pole_zero",
    "s",
    "stability",
    "step_grid",
    "step_metrics",
    "symbolic_transfer_function",
    "transfer_function",
]
