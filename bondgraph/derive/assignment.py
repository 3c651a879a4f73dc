"""The causality a user sees: the one the equations use.

SCAP (:mod:`bondgraph.derive.causality`) assigns causality greedily, and the
derivation chooses again where its assignment does not serve:

* a resistor whose law works one way only takes that causality;
* storages that a loop of junctions ties without resistance (capacitors in
  parallel through junctions, beside a shunt capacitor) can all be integral
  in SCAP's assignment, and the loop then turns out singular: one of them is
  made dependent (:func:`bondgraph.derive.core.substitute_choosing`);
* of the choices of dependent storages, one whose equations stay regular is
  kept (an inertia behind a modulated transformer).

:func:`assign_causality` returns the causality so chosen, and the drawings
draw it: the strokes a user sees are those of :func:`bondgraph.derive_equations`
and :func:`bondgraph.sparse_linearize`. The choices are the derivation's own
(:func:`bondgraph.derive.equations.causality_used`), so they are made in one
place. A model where none of them can arise (no algebraic loop, no resistor
law, and no dependent storage beside a law, a modulated element or an
expression) gets SCAP's assignment as it is, in time linear in its bonds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..checks import refusal
from ..errors import BondGraphError, CausalConflictError, ModelError
from ..model import BondGraph
from .arguments import check_model, check_storages
from .causality import EFFORT, FLOW, Causality, scap, warn_open_ports
from .equations import causality_used
from .located import located

__all__ = ["assign_causality", "causality_or_reason"]


@located
def assign_causality(
    bg: BondGraph,
    *,
    prefer: Sequence[str] = (),
    fixed: Mapping[str, str] | None = None,
) -> Causality:
    """Assign causality to every bond of ``bg``: SCAP's, as the derivation chooses it.

    Parameters
    ----------
    bg : BondGraph
        The model; it is validated first.
    prefer : sequence of str, optional
        Storages to offer integral causality first, before the others in
        element order. Use it to choose which storage becomes dependent.
    fixed : mapping of str to str, optional
        Elements whose causality is fixed: name -> ``"e"`` (it sets the
        effort on its bond; for a resistor the resistance form
        ``e = law(f)``) or ``"f"`` (the conductance form).

    Returns
    -------
    Causality
        The causality :func:`bondgraph.derive_equations` uses with the same
        ``prefer`` (and the model's own outputs): where it made a storage dependent that SCAP had left
        integral, ``coupled`` names it; where it kept one integral against
        the element order, ``kept_integral``. Where the equations cannot be
        derived, SCAP's assignment.

    Raises
    ------
    ModelError
        If the graph is not valid.
    CausalConflictError
        If fixed causalities (given, or those of laws that work one way only)
        contradict each other; the message names the junction, the elements
        and the causal path.

    Examples
    --------
    Two inertias on one shaft: the second is dependent.

    >>> from bondgraph import BondGraph, assign_causality
    >>> bg = BondGraph().add("T", "Se").add("w", "1")
    >>> _ = bg.add("J1", "I", value=1.0).add("J2", "I", value=3.0)
    >>> for a, b in [("T", "w"), ("w", "J1"), ("w", "J2")]:
    ...     _ = bg.connect(a, b)
    >>> c = assign_causality(bg)
    >>> c.integral, c.dependent, c.outcome
    (('J1',), ('J2',), 'dependent')

    Two capacitors in parallel branches between two nodes: SCAP keeps both
    integral and makes the shunt C4 dependent; the loop of junctions is then
    singular, and the derivation makes C2 dependent instead.

    >>> bg = BondGraph().add("Z1", "0").add("Z2", "0").add("O1", "1").add("O2", "1")
    >>> for name in ("C1", "C2", "C4"):
    ...     _ = bg.add(name, "C", value=1.0)
    >>> _ = bg.add("R", "R", value=0.5)
    >>> for a, b in [("Z1", "O1"), ("O1", "Z2"), ("O1", "C1"), ("Z1", "O2"), ("O2", "Z2"),
    ...              ("O2", "C2"), ("Z1", "C4"), ("Z2", "R")]:
    ...     _ = bg.connect(a, b)
    >>> c = assign_causality(bg)
    >>> c.integral, c.dependent, c.coupled
    (('C1', 'C4'), ('C2',), ('C2',))
    """
    check_model("assign_causality", bg)
    prefer = check_storages("assign_causality", bg, prefer)
    if fixed is not None and (
        not isinstance(fixed, Mapping)
        or not all(isinstance(k, str) and v in (EFFORT, FLOW) for k, v in fixed.items())
    ):
        raise refusal("assign_causality: fixed", "a mapping of element names to 'e' or 'f'", fixed, error=ModelError,
                      argument="fixed", wrong=not isinstance(fixed, Mapping))
    model = bg.validate().snapshot()
    warn_open_ports(model)
    first = scap(model, prefer, fixed)
    if not _may_choose_again(model, first):
        return first
    try:
        return causality_used(model, prefer, fixed)
    except CausalConflictError:
        raise
    except BondGraphError:
        return first  # the equations cannot be derived: nothing chose otherwise


def _may_choose_again(model: BondGraph, first: Causality) -> bool:
    """False when the derivation is sure to use SCAP's assignment ``first`` as it is.

    It chooses again only in an algebraic loop, for a resistor law that works
    one way, or among dependent storages whose elimination divides by an
    expression of the states (which needs a law, a modulated element or a
    parameter written as an expression).
    """
    if first.choices:
        return True
    elements = model.elements
    with_laws = [e for e in elements if e.law is not None or e.conductance_law is not None]
    if any(e.spec.is_resistor for e in with_laws):
        return True
    if not first.dependent:
        return False
    return bool(with_laws) or any(e.spec.modulated or isinstance(e.parameter, str) for e in elements)


def causality_or_reason(
    bg: BondGraph, causality: Causality | None = None
) -> tuple[Causality | None, str | None]:
    """``causality`` checked against ``bg`` (or assigned), or None and why not, for drawings."""
    if causality is not None:
        _check_causality(bg, causality)
        return causality, None
    try:
        return assign_causality(bg), None
    except CausalConflictError as error:
        return None, str(error)
    except ModelError as error:
        return None, f"causality not assigned: {error}"


def _check_causality(bg: BondGraph, causality: Causality) -> None:
    problems = []
    for bond in bg.bonds:
        end = causality.stroke.get(bond.number)
        if end not in (bond.tail, bond.head):
            problems.append(
                f"bond {bond.number} ({bond.tail} -> {bond.head}): expected the stroke at "
                f"{bond.tail!r} or {bond.head!r}, found {end!r}"
            )
    if problems:
        raise ModelError.collected(
            [f"the causality given does not belong to model {bg.name!r}: {p}" for p in problems]
        )
