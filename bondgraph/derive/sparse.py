"""The sparse algebra of the substitution: A, B, C, D of large linear models without sympy.

For a model whose laws are linear and whose parameters all have numbers, the
same ordered causal substitution as the symbolic derivation
(:mod:`bondgraph.derive.core`) runs on sparse linear forms (variable ->
coefficient), and the matrices come out as ``scipy.sparse`` arrays.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import replace
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..bulk import paused_collector
from ..checks import check_instance, check_names
from ..elements import KINDS, Element
from ..errors import AlgebraicLoopError, BondGraphError, ModelError, ParameterError
from ..expr import TIME
from ..linear import LinearSystem
from ..model import BondGraph
from ..variables import derivative_name, owner_of
from .arguments import check_model
from .causality import Causality, warn_open_ports
from .core import causality_of, check_coordinates, singular, substitute_choosing
from .located import located
from .structure import structure_system
from .symbols import SymbolTable, coenergy_name

if TYPE_CHECKING:
    import scipy.sparse as sp

__all__ = ["LinearForm", "Record", "Role", "SparseAlgebra", "sparse_linearize"]

_PLAIN_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


class Role(Enum):
    """What a variable of a linear form stands for."""

    CONSTANT = "constant term"
    STATE = "state"
    INPUT = "input"
    RATE = "unknown time derivative of a state"
    INPUT_RATE = "time derivative of an input"
    UNKNOWN = "loop unknown"


class Record(NamedTuple):
    """A variable of the linear forms: its role and what it names (a state, input or bond variable)."""

    role: Role
    name: object = None


class LinearForm(dict):
    """``sum(coefficient * variable)``: variable id -> coefficient.

    The ids number the :class:`Record` of one :class:`SparseAlgebra` (see
    :meth:`SparseAlgebra.variable`); id 0 is the constant term.
    """

    __slots__ = ()

    def __add__(self, other: object) -> LinearForm:
        out = LinearForm(self)
        for key, value in _form(other).items():
            old = out.get(key)
            if old is None:
                if value:
                    out[key] = value
                continue
            new = old + value
            if _cancelled(new, max(abs(old), abs(value))):
                del out[key]
            else:
                out[key] = new
        return out

    __radd__ = __add__

    def __sub__(self, other: object) -> LinearForm:
        return self + (-_form(other))

    def __rsub__(self, other: object) -> LinearForm:
        return _form(other) + (-self)

    def __neg__(self) -> LinearForm:
        return LinearForm({k: -v for k, v in self.items()})

    def __mul__(self, other: object) -> LinearForm:
        factor = _scalar(other)
        if not factor:
            return LinearForm()
        return LinearForm({k: v * factor for k, v in self.items()})

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> LinearForm:
        return self * (1.0 / _scalar(other))


def _scalar(value: object) -> float:
    if isinstance(value, (int, float, np.floating)):
        return float(value)
    raise _NotLinearError(f"expected a numeric factor, found {value!r}")


CONSTANT = 0

# A sum whose magnitude is this small relative to its terms is what is left of terms that cancel
# (x - x, or m * (1/m) - 1 in floats): zero, as the symbolic path finds it. Kept as a coefficient,
# it would make a variable look present that is not (a loop unknown that has cancelled out of a
# dependent storage's energy, a state that a singular loop does not tie, a rate that is not there).
_CANCEL = 1e-12


# Variables the substitution finds present only on coefficients this small relative to the largest
# of their form make a refusal doubtful (see SparseAlgebra._present).
_DOUBT = 1e-8


def _cancelled(value: float, scale: float) -> bool:
    return abs(value) <= _CANCEL * scale


def _total(terms: Sequence[LinearForm]) -> LinearForm:
    """The sum of ``terms``, without the coefficients that cancel (see :data:`_CANCEL`)."""
    sums: dict[int, float] = {}
    scales: dict[int, float] = {}
    for term in terms:
        for key, value in term.items():
            sums[key] = sums.get(key, 0.0) + value
            scales[key] = scales.get(key, 0.0) + abs(value)
    return LinearForm({k: v for k, v in sums.items() if not _cancelled(v, scales[k])})


def _form(value: object) -> LinearForm:
    if isinstance(value, LinearForm):
        return value
    return LinearForm({CONSTANT: _scalar(value)}) if _scalar(value) else LinearForm()


class _NotLinearError(Exception):
    """What keeps a model off the sparse path, and the element or loop it is about (``names``)."""

    def __init__(self, message: str, names: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.names = names


class SparseAlgebra:
    """Values as sparse linear forms with numeric coefficients."""

    def __init__(self, model: BondGraph, states: Sequence[str], *, record_states: bool = True) -> None:
        self.table = SymbolTable.of(model, list(states), symbolic=False)
        self.state_names = set(states)
        self._numbers: dict[str, float] = {}
        self.input_rates: dict[str, None] = {}
        self.records: list[Record] = [Record(Role.CONSTANT)]
        self._ids: dict[Record, int] = {Record(Role.CONSTANT): CONSTANT}
        self.doubts: list[str] = []  # variables found present on a coefficient that may be rounding
        for name in states if record_states else ():  # the states first: their ids follow their order
            self.variable(Role.STATE, name)
        for name in self.table.inputs:
            self.variable(Role.INPUT, name)

    def variable(self, role: Role, name: object) -> int:
        """The id of the variable ``(role, name)`` in linear forms."""
        record = Record(role, name)
        found = self._ids.get(record)
        if found is None:
            found = self._ids[record] = len(self.records)
            self.records.append(record)
        return found

    def _names(self, value: LinearForm, *roles: Role) -> list:
        records = self.records
        return [records[k].name for k in value if records[k].role in roles]

    def _present(self, value: LinearForm, roles: tuple[Role, ...], each: bool = False) -> list:
        """The names of ``roles`` in ``value``, noting a doubt where only tiny coefficients hold them.

        The substitution decides on them (a dependent storage's energy that
        still holds a rate or a loop unknown; with ``each``, every one of the
        storages a singular loop ties); the symbolic path decides on exact
        cancellation. A coefficient this far below the largest of its form may
        be what rounding left of terms that cancel: if the model is then
        refused, the refusal is not trusted (see :func:`sparse_linearize`).
        """
        found = [(self.records[k].name, abs(c)) for k, c in value.items() if self.records[k].role in roles]
        if found:
            top = max(abs(c) for c in value.values())
            groups = [[item] for item in found] if each else [found]
            for group in groups:
                largest = max(c for _, c in group)
                if largest <= _DOUBT * top:
                    names = ", ".join(sorted(str(n) for n, _ in group))
                    self.doubts.append(f"{names} with a coefficient of {largest:.3g} beside {top:.3g}")
        return [name for name, _ in found]

    def zero(self) -> LinearForm:
        return LinearForm()

    def total(self, terms: list[LinearForm]) -> LinearForm:
        return _total(terms)

    def parameter(self, element: Element) -> float:
        if element.name in self._numbers:
            return self._numbers[element.name]
        raw = element.parameter
        if isinstance(raw, str) and _PLAIN_NUMBER.fullmatch(raw.strip()) and math.isfinite(float(raw)):
            raw = float(raw)
        # the element's value names a numeric shared parameter (a component's: motor.La), not its own
        shared = self.table.bg.parameters.get(raw) if isinstance(raw, str) and raw not in element.params else None
        if isinstance(shared, (int, float)) and not isinstance(shared, bool):
            raw = shared
        if isinstance(raw, (int, float)):
            self._numbers[element.name] = _admitted(element, float(raw))
            return float(raw)
        value = self.table.value_of(element)
        if value is None:
            raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none",
                             element=element.name)
        if value.has(TIME) or any(
            s.name in self.state_names or s.name in self.table.inputs for s in value.free_symbols
        ):
            raise _NotLinearError(f"element {element.name!r} has a value that changes with time, states or inputs",
                                  (element.name,))
        known = {s: self.table.values.get(s) for s in value.free_symbols}
        missing = sorted(str(s) for s, v in known.items() if v is None)
        if missing:
            raise ParameterError(f"element {element.name!r}: no numeric value for {', '.join(missing)}", missing,
                                 element=element.name)
        import sympy

        substituted = sympy.sympify(value.xreplace(known))  # a bare parameter name becomes a float
        number = complex(substituted.evalf()) if substituted.is_number else math.nan
        if number.imag != 0.0 or not math.isfinite(number.real):
            raise ParameterError(
                f"element {element.name!r} ({element.kind}): its value {raw!r} is not a finite number "
                "with these parameters",
                [element.name],
            )
        self._numbers[element.name] = _admitted(element, number.real)
        return self._numbers[element.name]

    def source(self, element: Element) -> LinearForm:
        if element.input is not None:
            return LinearForm({self.variable(Role.INPUT, element.input): 1.0})
        return _form(self.parameter(element))

    def state(self, name: str) -> LinearForm:
        return LinearForm({self.variable(Role.STATE, name): 1.0})

    def apply(self, element: Element, law_field: str, argument: Any) -> LinearForm:
        raise _NotLinearError(f"element {element.name!r} has a nonlinear law", (element.name,))

    apply_inverse = apply

    def rate(self, state: str) -> LinearForm:
        return LinearForm({self.variable(Role.RATE, state): 1.0})

    def rates_in(self, value: LinearForm) -> set[str]:
        return set(self._names(value, Role.RATE))

    def time_derivative(self, value: LinearForm) -> LinearForm:
        """``d(value)/dt``; the input derivatives it needs are noted in the inputs' order.

        The symbolic path notes them in that order too (its ``input_derivatives``),
        so both name the columns of ``u'`` alike.
        """
        out = LinearForm()
        needed = []
        for key, coefficient in value.items():
            role, name = self.records[key]
            if role is Role.STATE:
                out[self.variable(Role.RATE, name)] = coefficient
            elif role is Role.INPUT:
                needed.append(key)
                out[self.variable(Role.INPUT_RATE, name)] = coefficient
        for key in sorted(needed):  # the inputs' ids follow their order (see __init__)
            self.input_rates.setdefault(str(self.records[key].name), None)
        return out

    def has_derivatives(self, value: LinearForm) -> bool:
        return bool(self._present(value, (Role.RATE, Role.INPUT_RATE)))

    def has_unknowns(self, value: LinearForm) -> bool:
        return bool(self._present(value, (Role.UNKNOWN,)))

    def inputs_in(self, value: LinearForm) -> tuple[str, ...]:
        return tuple(self._names(value, Role.INPUT))

    def input_terms(self, value: LinearForm) -> list[tuple[str, float]]:
        """The inputs in ``value`` with their coefficients."""
        records = self.records
        return [(str(records[k].name), c) for k, c in value.items() if records[k].role is Role.INPUT]

    def states_in(self, value: LinearForm) -> set[str]:
        return {str(n) for n in self._present(value, (Role.STATE,), each=True)}

    def unknown(self, variable: object) -> LinearForm:
        return LinearForm({self.variable(Role.UNKNOWN, variable): 1.0})

    def substitute(self, value: LinearForm, pairs: Sequence[tuple[LinearForm, LinearForm]]) -> LinearForm:
        out = LinearForm(value)
        for unknown, solution in pairs:
            coefficient = out.pop(_key(unknown), 0.0)
            if coefficient:
                out = out + solution * coefficient
        return out

    def solved(self, pairs: Sequence[tuple[LinearForm, LinearForm]]) -> None:
        """Nothing to do: linear forms invert no law, so no residual of this algebra holds a loop's unknowns."""

    def combine(self, text: str, expression: Any, values: Mapping[Any, LinearForm]) -> LinearForm:
        """A linear output expression over the bond variables, states, inputs and numeric parameters."""
        import sympy

        def walk(node: sympy.Basic) -> LinearForm:
            if node in values:
                return values[node]
            if node.is_Number:
                return _form(float(node))
            if node.is_Symbol:
                if node.name in self.state_names:
                    return self.state(node.name)
                if node.name in self.table.inputs:
                    return LinearForm({self.variable(Role.INPUT, node.name): 1.0})
                value = self.table.number(node.name)
                if value is not None:
                    return _form(value)
            if node.is_Add:
                return self.total([walk(arg) for arg in node.args])
            if node.is_Mul:
                forms = [walk(arg) for arg in node.args]
                varying = [f for f in forms if set(f) - {CONSTANT}]
                if len(varying) > 1:
                    return _nonlinear(text)
                product = varying[0] if varying else _form(1.0)
                for factor in (f for f in forms if not set(f) - {CONSTANT}):
                    product = product * factor.get(CONSTANT, 0.0)
                return product
            if node.is_Pow and node.exp.is_Number:  # a power of parameters is a number (tank.V/tank.A)
                base = walk(node.base)
                value = base.get(CONSTANT, 0.0)
                real = value > 0.0 or (node.exp.is_integer and (value != 0.0 or node.exp > 0))
                if not set(base) - {CONSTANT} and real:
                    return _form(value ** float(node.exp))
            return _nonlinear(text)

        return walk(expression)

    def settle(self, value: LinearForm) -> LinearForm:
        """Without coefficients that are zero to rounding, relative to the largest."""
        top = max((abs(c) for c in value.values()), default=0.0)
        return LinearForm({k: c for k, c in value.items() if abs(c) > 1e-12 * top})

    def solve_linear(
        self, residuals: list[LinearForm], unknowns: list[LinearForm], names: list[str], what: str
    ) -> tuple[list[LinearForm], np.ndarray]:
        keys = [_key(u) for u in unknowns]
        chosen = set(keys)
        matrix = np.array([[r.get(k, 0.0) for k in keys] for r in residuals])
        rests = [LinearForm({k: v for k, v in r.items() if k not in chosen}) for r in residuals]
        scale = max(1.0, float(np.abs(matrix).max(initial=0.0)))
        if np.linalg.matrix_rank(matrix, tol=1e-12 * scale * len(keys)) < len(keys):
            raise singular(what, names)
        inverse = _inverse(matrix)
        solution = [
            self.total([rests[j] * (-inverse[i, j]) for j in range(len(keys)) if inverse[i, j]])
            for i in range(len(keys))
        ]
        return solution, matrix

    def solve_nonlinear(
        self, residuals: list[LinearForm], unknowns: list[LinearForm], names: list[str]
    ) -> tuple[list[LinearForm], bool]:
        raise _NotLinearError(f"the algebraic loop in {', '.join(names)} is nonlinear", tuple(names))


def _inverse(matrix: np.ndarray) -> np.ndarray:
    """The inverse of a regular ``matrix``, with the entries that are zero to rounding set to zero.

    The rows and columns are first scaled by powers of two (exactly) to a
    largest entry near one, so that the rounding of the inverse is about
    ``eps * ||S|| * ||S^-1||^2`` for the scaled matrix S whatever the units of
    the unknowns. An entry below that is what LU left of an exact zero (a loop
    whose solution does not depend on some of its equations): kept, it would
    bring states, inputs or rates into the solution that the symbolic path,
    cancelling exactly, does not have.
    """
    size = matrix.shape[0]
    rows = np.exp2(-np.round(np.log2(np.abs(matrix).max(axis=1))))
    scaled = matrix * rows[:, None]
    columns = np.exp2(-np.round(np.log2(np.abs(scaled).max(axis=0))))
    scaled = scaled * columns[None, :]
    inverse = np.linalg.inv(scaled)
    norm = float(np.abs(inverse).sum(axis=1).max())
    noise = 16.0 * size * float(np.finfo(float).eps) * float(np.abs(scaled).sum(axis=1).max()) * norm * norm
    inverse[np.abs(inverse) <= noise] = 0.0
    return columns[:, None] * inverse * rows[None, :]


def _admitted(element: Element, value: float) -> float:
    """``value``, refused when the element's kind does not admit it as its parameter (as numerically)."""
    problem = element.spec.admissible.problem(element, value)
    if problem is not None:
        raise ParameterError(problem, [element.name])
    return value


def _nonlinear(text: str) -> LinearForm:
    raise _NotLinearError(f"output {text!r} is not a linear combination with numeric coefficients")


def _key(unknown: LinearForm) -> object:
    (key,) = unknown
    return key


@located
def sparse_linearize(
    bg: BondGraph,
    outputs: Sequence[str] | None = None,
    causality: Causality | None = None,
    *,
    coordinates: str = "energy",
    dense: bool = False,
) -> LinearSystem:
    """``A, B, C, D`` of a linear model with numeric values, without sympy.

    Every linear model that :func:`bondgraph.derive_equations` derives is
    derived here too, with the same states, inputs, outputs and matrices.
    When every storage is integral, there is no algebraic loop and the
    outputs are states or bond variables, the bond variables' equations are
    written into one sparse matrix and summed along the causal paths with
    ``scipy.sparse`` products (:mod:`bondgraph.derive.structure`): a chain of
    a million storages takes seconds. Other models go through the ordered
    causal substitution in sparse linear forms. The
    sparse algebra works in floating point: where its refusal of a model
    turns on a coefficient so small that it may be rounding (a rate or a loop
    unknown that should have cancelled), the model is derived symbolically
    instead, ``derive_equations(...).linearize()``, and ``notes`` of the
    result says so. A model the symbolic path refuses as well is refused with
    its error.

    Parameters
    ----------
    bg : BondGraph
    outputs, causality, coordinates
        As for :func:`bondgraph.derive_equations`.
    dense : bool
        Return numpy arrays instead of ``scipy.sparse`` arrays.

    Raises
    ------
    ModelError
        If the model has nonlinear laws or modulated elements (use
        :func:`bondgraph.derive_equations` and ``linearize`` for those).
    ParameterError
        If a parameter has no numeric value.
    CausalConflictError, AlgebraicLoopError
        As :func:`bondgraph.derive_equations`.

    Examples
    --------
    >>> from bondgraph import BondGraph, sparse_linearize
    >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "L1")]:
    ...     _ = bg.connect(a, b)
    >>> sparse_linearize(bg, dense=True).A
    array([[-4.]])
    """
    check_model("sparse_linearize", bg)
    if outputs is not None:
        outputs = list(check_names(outputs, "sparse_linearize: outputs", field="outputs"))
    if causality is not None:
        check_instance(causality, "sparse_linearize: causality", Causality, "a Causality from assign_causality",
                       field="causality")
    check_instance(dense, "sparse_linearize: dense", bool, "True or False", field="dense")
    check_coordinates(coordinates)
    for element in bg.elements:
        if element.spec.modulated and element.spec.is_two_port:
            raise ModelError(
                f"element {element.name!r} ({element.kind}) is modulated: the sparse numeric path is "
                "for linear models; use derive_equations(...).linearize(at=...)",
                element=element.name,
            )
    model = bg.validate().snapshot()
    wanted = list(outputs) if outputs is not None else list(model.outputs)
    if causality is None:
        warn_open_ports(model)
    try:
        return _sparse_system(model, wanted, causality, coordinates, dense)
    except _UndecidedError as undecided:
        return _symbolic_system(model, wanted, causality, coordinates, dense, undecided)


class _UndecidedError(Exception):
    """The sparse algebra refused a model on a decision that rounding may have made."""

    def __init__(self, reason: str, error: BondGraphError | None = None) -> None:
        super().__init__(reason)
        self.error = error


def _sparse_system(
    model: BondGraph, wanted: list[str], causality: Causality | None, coordinates: str, dense: bool
) -> LinearSystem:
    fast = _from_structure(model, wanted, causality, coordinates)
    if fast is not None:
        if dense:
            fast = replace(fast, **{key: getattr(fast, key).toarray() for key in "ABCD"})
        return fast
    made: list[SparseAlgebra] = []

    def algebra_for(states: list[str]) -> SparseAlgebra:
        made.append(SparseAlgebra(model, states))
        return made[-1]

    try:
        causality, chosen, found = substitute_choosing(model, causality, wanted, algebra_for)
        assert isinstance(chosen, SparseAlgebra)
        algebra = chosen
        states = list(found.states)
        scale = _coenergy_scale(model, algebra, states) if coordinates == "coenergy" else np.ones(len(states))
    except _NotLinearError as error:
        raise ModelError(
            f"model {model.name!r}: the sparse numeric path is for linear models ({error}); "
            "use derive_equations(...).linearize(at=...)",
            names=error.names,
        ) from None
    except (AlgebraicLoopError, ModelError) as error:
        doubts = [doubt for algebra in made for doubt in algebra.doubts]
        if not doubts:
            raise
        raise _UndecidedError(
            f"{type(error).__name__} ({error.message.splitlines()[0]}) found on {doubts[0]}, "
            "which may be rounding",
            error,
        ) from error
    names = _coenergy_names(model, states) if coordinates == "coenergy" else states
    inputs = list(algebra.table.inputs)
    present = {key for form in (*found.rates, *found.outputs) for key in form}
    derivative_inputs = [n for n in algebra.input_rates if algebra.variable(Role.INPUT_RATE, n) in present]
    columns = {algebra.variable(Role.INPUT, n): j for j, n in enumerate(inputs)}
    columns.update({algebra.variable(Role.INPUT_RATE, n): len(inputs) + j for j, n in enumerate(derivative_inputs)})
    index = {algebra.variable(Role.STATE, n): i for i, n in enumerate(states)}
    left = sorted(
        {str(algebra.records[k].name) for k in present if k != CONSTANT and k not in index and k not in columns}
    )
    if left:  # the substitution left loop unknowns or rates in the equations: not for this algebra
        raise _UndecidedError(f"the sparse forms kept {', '.join(left)} unsolved")
    a, b = _matrices(found.rates, index, columns, scale, scale_rows=True)
    c, d = _matrices(found.outputs, index, columns, scale, scale_rows=False)
    if dense:
        a, b, c, d = (m.toarray() for m in (a, b, c, d))
    return LinearSystem(
        A=a, B=b, C=c, D=d,
        states=tuple(names),
        inputs=tuple(inputs) + tuple(derivative_name(n) for n in derivative_inputs),
        outputs=tuple(wanted),
        name=model.name,
    )


def _from_structure(
    model: BondGraph, wanted: list[str], causality: Causality | None, coordinates: str
) -> LinearSystem | None:
    """The system from the junction structure in one sparse solve, where that applies (else None)."""
    assigned = causality_of(model, causality)
    if assigned.dependent or assigned.choices:
        return None
    with paused_collector():
        states = _state_names(model, assigned.integral)
        try:
            algebra = SparseAlgebra(model, states, record_states=False)
            return structure_system(model, assigned, wanted, coordinates, algebra, states)
        except _NotLinearError:
            return None


def _state_names(model: BondGraph, integral: Sequence[str]) -> list[str]:
    """The state of each storage in ``integral`` (which lists storages in element order)."""
    chosen = set(integral)
    kinds = [e.kind for e in model.elements if e.name in chosen]
    return [KINDS[kind].state_name(name) for kind, name in zip(kinds, integral)]


def _symbolic_system(
    model: BondGraph,
    wanted: list[str],
    causality: Causality | None,
    coordinates: str,
    dense: bool,
    undecided: _UndecidedError,
) -> LinearSystem:
    """``derive_equations(...).linearize()`` of a model the sparse algebra could not decide.

    The symbolic path cancels exactly. Where it refuses the model too, its
    error is raised. Where it derives it, the sparse algebra gets one more
    try under the causality the symbolic path used: a refusal there that
    turns on no doubtful coefficient is the model's own (a loop singular at
    these very values, which the symbolic path, working with the parameters
    as symbols, does not see), and is raised.
    """
    import scipy.sparse as sp

    from .equations import derive_equations

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            eqs = derive_equations(model, outputs=wanted, causality=causality, coordinates=coordinates)
            symbolic = eqs.linearize()
        except BondGraphError as error:
            raise error from None
    try:
        again = _sparse_system(model, wanted, eqs.causality, coordinates, dense)
    except _UndecidedError:
        pass
    else:
        note = (
            f"sparse_linearize: {undecided}; the causality of the symbolic derivation "
            f"(dependent: {', '.join(eqs.causality.dependent) or 'none'}) was used instead"
        )
        return replace(again, notes=(*again.notes, note))
    a, b, c, d = (np.array(getattr(symbolic, key), dtype=float) for key in "ABCD")
    if not dense:
        a, b, c, d = (sp.csr_array(m) for m in (a, b, c, d))
    notes = [*symbolic.notes, *(f"derive_equations warned: {w.message}" for w in caught)]
    notes.append(f"sparse_linearize: {undecided}; derived symbolically instead")
    return LinearSystem(
        A=a, B=b, C=c, D=d,
        states=symbolic.states,
        inputs=symbolic.inputs,
        outputs=symbolic.outputs,
        notes=tuple(notes),
        name=model.name,
    )


def _coenergy_scale(model: BondGraph, algebra: SparseAlgebra, states: list[str]) -> np.ndarray:
    aux = {a.name for a in model.aux_states}
    scale = np.ones(len(states))
    for i, name in enumerate(states):
        if name not in aux:
            scale[i] = algebra.parameter(model.element(owner_of(name)))
    return scale


def _coenergy_names(model: BondGraph, states: list[str]) -> list[str]:
    aux = {a.name for a in model.aux_states}
    return [name if name in aux else coenergy_name(model.element(owner_of(name))) for name in states]


def _matrices(
    forms: Sequence[LinearForm],
    index: Mapping[int, int],
    columns: Mapping[int, int],
    scale: np.ndarray,
    scale_rows: bool,
) -> tuple[sp.csr_array, sp.csr_array]:
    import scipy.sparse as sp

    rows_x, cols_x, vals_x, rows_u, cols_u, vals_u = [], [], [], [], [], []
    for i, form in enumerate(forms):
        row_scale = 1.0 / scale[i] if scale_rows else 1.0
        for key, value in form.items():
            if value == 0.0:
                continue
            j = index.get(key)
            if j is not None:
                rows_x.append(i)
                cols_x.append(j)
                vals_x.append(value * scale[j] * row_scale)
            elif key in columns:
                rows_u.append(i)
                cols_u.append(columns[key])
                vals_u.append(value * row_scale)
    k = len(forms)
    x = sp.csr_array((vals_x, (rows_x, cols_x)), shape=(k, len(index)))
    u = sp.csr_array((vals_u, (rows_u, cols_u)), shape=(k, len(columns)))
    return x, u
