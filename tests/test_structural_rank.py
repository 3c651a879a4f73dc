"""The order of a derived model equals the dynamic order of its bond graph, found without SCAP.

A linear bond graph with numeric values is a linear DAE ``E z' = A z + B u``
in the effort and flow of every bond and the state of every storage
(convention_version 1, README.md "Conventions"): a 0-junction equal efforts
and a signed flow sum of zero, a 1-junction equal flows and a signed effort
sum of zero, a TF (bond a in, b out) ``e_a = m e_b, f_b = m f_a``, a GY
``e_a = r f_b, e_b = r f_a``, an R ``e = R f_in``, a C ``dq/dt = f_in,
e = q/C``, an I ``dp/dt = e, f_in = p/I``, an Se / Df a given effort and an
Sf / De a given flow. Every end of a bond gives one equation and each storage
one more, so the pencil ``s E - A`` is square.

The oracle (:func:`pencil_order`) knows nothing of causality: the graph has a
model for arbitrary inputs exactly when the pencil is regular
(``det(s E - A)`` is not identically zero), and then its dynamic order, the
number of independent storages, is the degree of that determinant. The degree
is computed exactly: every float is a dyadic rational, so the determinant of
the pencil is a polynomial with rational coefficients; it is evaluated at
``s = 0, 1, ..., n`` (n storages bound the degree) modulo a large prime and
the degree read off the forward differences. A numeric rank or eigenvalue
count would have to tell the infinite eigenvalues of a higher-index pencil
(a storage tied to a source: ``q = C u``) from large finite ones.

The dynamics are then compared entry-wise independently of the state
coordinates: the finite generalized eigenvalues of ``(A, E)`` (by QZ, the
``order`` smallest in modulus) with the eigenvalues of ``A`` of the symbolic
path (``derive_equations(bg).linearize()``) and of the sparse path
(``sparse_linearize(bg, dense=True)``), and ``det(s E - A)`` with
``det(s I - A_engine)`` at a few complex ``s`` (their ratio is one constant).

Values are redrawn uniformly from [0.5, 2] (moduli with either sign) so that
no loop of transformers has gain exactly one and no two branches cancel.

Outcomes accepted, each decided by the pencil, not by the engine:

* regular pencil: a model of exactly its order and spectrum, on both paths;
* singular pencil: a :class:`bondgraph.BondGraphError`, even when no output
  is asked for (a short-circuited source must not pass unseen).

The smallest graphs that once broke these rules are pinned at the end: storages
tied in a ring of junctions (an inertia a lossless gyrator ring holds at zero,
a capacitor a bare branch holds at zero voltage) and a shorted source.
"""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg
from hypothesis import currently_in_test_context, event, given
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from strategies import GraphSpec, build, fixed, graph_specs, junction_ring, network_specs
from test_properties import CAPACITOR_LOOP, GY_LOOP, TIED_STORAGES

from bondgraph import BondGraphError, LinearSystem, derive_equations, sparse_linearize

PRIME = 2**61 - 1  # a Mersenne prime: the pencil's rational determinant, reduced modulo it
KINDS = ("Se", "Sf", "R", "C", "I", "De", "Df")
S0 = 0.37 + 1.1j  # a generic point, off the real axis


def s_points(count: int) -> list[complex]:
    """``count`` generic points on a spiral around the origin, none on the real axis."""
    return [(0.6 + 0.2 * k) * complex(np.exp(1j * (0.7 + 2.1 * k))) for k in range(count)]


# -- the pencil ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Pencil:
    """``s E - A`` of a linear bond graph, exact.

    Unknowns: ``e_i = 2 i`` and ``f_i = 2 i + 1`` for bond i (0-based), then
    one state per C and I in element order. ``rows`` are the rows of ``A``
    (sparse); ``dynamic[k]`` is the row ``x_k' = A[row] z`` of the k-th
    storage, where ``E`` has its one entry, and every other row reads
    ``0 = A[row] z``. ``owner`` names the element of each row. Inputs do not
    enter the pencil.
    """

    rows: tuple[dict[int, Fraction], ...]
    dynamic: tuple[int, ...]
    owner: tuple[str, ...]
    bonds: int

    @property
    def size(self) -> int:
        return len(self.rows)

    @property
    def storages(self) -> int:
        return len(self.dynamic)

    def numeric(self) -> tuple[np.ndarray, np.ndarray]:
        """``E`` and ``A`` as floats."""
        A = np.zeros((self.size, self.size))
        E = np.zeros((self.size, self.size))
        for r, row in enumerate(self.rows):
            for c, x in row.items():
                A[r, c] += float(x)
        for k, r in enumerate(self.dynamic):
            E[r, 2 * self.bonds + k] = 1.0
        return E, A


def pencil(spec: GraphSpec) -> Pencil:
    """The laws of ``spec`` (convention_version 1) as a :class:`Pencil`, without the engine."""
    kinds = spec.kinds()
    values = {name: value for name, _, value in spec.elements}
    at: dict[str, list[int]] = {name: [] for name in kinds}
    for i, (tail, head) in enumerate(spec.bonds):
        at[tail].append(i)
        at[head].append(i)

    def inward(i: int, name: str) -> Fraction:  # +1 if bond i points at name
        return Fraction(1) if spec.bonds[i][1] == name else Fraction(-1)

    def value(name: str) -> Fraction:
        return Fraction(float(values[name]))  # type: ignore[arg-type]  # exact: a float is a dyadic rational

    n = len(spec.bonds)
    storages = [name for name, kind in kinds.items() if kind in ("C", "I")]
    state = {name: 2 * n + k for k, name in enumerate(storages)}
    rows: list[dict[int, Fraction]] = []
    owner: list[str] = []
    dynamic: dict[str, int] = {}
    one = Fraction(1)
    for name, kind in kinds.items():
        bonds = at[name]
        if kind in ("0", "1"):
            common, other = (0, 1) if kind == "0" else (1, 0)  # 0: efforts equal, 1: flows equal
            rows += [{2 * bonds[0] + common: one, 2 * b + common: -one} for b in bonds[1:]]
            rows.append({2 * b + other: inward(b, name) for b in bonds})
        elif kind in ("TF", "GY"):
            (a,) = [b for b in bonds if spec.bonds[b][1] == name]  # a points in
            (b,) = [b for b in bonds if spec.bonds[b][0] == name]  # b points out
            m = value(name)
            if kind == "TF":  # e_a = m e_b, f_b = m f_a
                rows += [{2 * a: one, 2 * b: -m}, {2 * b + 1: one, 2 * a + 1: -m}]
            else:  # e_a = r f_b, e_b = r f_a
                rows += [{2 * a: one, 2 * b + 1: -m}, {2 * b: one, 2 * a + 1: -m}]
        else:
            (i,) = bonds
            e, f, sign = 2 * i, 2 * i + 1, inward(i, name)
            if kind == "R":  # e = R f_in
                rows.append({e: one, f: -value(name) * sign})
            elif kind in ("Se", "Df"):  # the effort is given (zero in the homogeneous pencil)
                rows.append({e: one})
            elif kind in ("Sf", "De"):  # the flow is given
                rows.append({f: one})
            elif kind == "C":  # e = q/C, dq/dt = f_in
                rows.append({e: one, state[name]: -one / value(name)})
                owner.append(name)
                dynamic[name] = len(rows)
                rows.append({f: sign})
            elif kind == "I":  # f_in = p/I, dp/dt = e
                rows.append({f: sign, state[name]: -one / value(name)})
                owner.append(name)
                dynamic[name] = len(rows)
                rows.append({e: one})
            else:
                raise ValueError(f"pencil: a linear element with a numeric value expected, found {name!r} ({kind})")
        owner += [name] * (len(rows) - len(owner))
    assert len(rows) == 2 * n + len(storages), "every bond end gives one equation and every storage one more"
    return Pencil(tuple(rows), tuple(dynamic[name] for name in storages), tuple(owner), n)


def _modular(x: Fraction) -> int:
    return x.numerator % PRIME * pow(x.denominator % PRIME, -1, PRIME) % PRIME


def _det_mod(matrix: list[list[int]]) -> int:
    """The determinant modulo PRIME, by Gaussian elimination (rows are consumed)."""
    det = 1
    size = len(matrix)
    for column in range(size):
        pivot = next((r for r in range(column, size) if matrix[r][column]), None)
        if pivot is None:
            return 0
        if pivot != column:
            matrix[column], matrix[pivot] = matrix[pivot], matrix[column]
            det = -det
        top = matrix[column]
        det = det * top[column] % PRIME
        inverse = pow(top[column], -1, PRIME)
        for r in range(column + 1, size):
            row = matrix[r]
            if row[column]:
                factor = row[column] * inverse % PRIME
                for c in range(column, size):
                    if top[c]:
                        row[c] = (row[c] - factor * top[c]) % PRIME
    return det % PRIME


def pencil_order(spec: GraphSpec) -> int | None:
    """``deg det(s E - A)``, or None when the pencil is singular (no model for arbitrary inputs).

    Exact over the rationals up to the (negligible) chance that PRIME divides
    the leading coefficient: ``det(s E - A)`` has degree at most the number n
    of storages (the rank of E), so its values at ``s = 0 .. n`` decide it, and
    the degree is the last k with a nonzero k-th forward difference at 0.

    Examples
    --------
    >>> rlc = GraphSpec(
    ...     (("V", "Se", None), ("J", "1", None), ("R1", "R", 2.0), ("L1", "I", 0.5), ("C1", "C", 0.1)),
    ...     (("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "C1")),
    ... )
    >>> pencil_order(rlc)
    2
    >>> across = GraphSpec((("V", "Se", None), ("J", "0", None), ("C1", "C", 1.0)), (("V", "J"), ("J", "C1")))
    >>> pencil_order(across)  # q = C u: no dynamics
    0
    >>> two = GraphSpec((("V", "Se", None), ("J", "1", None), ("W", "Se", None)), (("V", "J"), ("J", "W")))
    >>> pencil_order(two) is None  # the common flow is free
    True
    """
    p = pencil(spec)
    base = [[0] * p.size for _ in range(p.size)]
    for r, row in enumerate(p.rows):
        for c, x in row.items():
            base[r][c] = (base[r][c] - _modular(x)) % PRIME  # the rows of -A
    samples = []
    for s in range(p.storages + 1):
        matrix = [list(row) for row in base]
        for k, r in enumerate(p.dynamic):
            column = 2 * p.bonds + k
            matrix[r][column] = (matrix[r][column] + s) % PRIME
        samples.append(_det_mod(matrix))
    if not any(samples):
        return None
    degree = 0
    differences = samples
    for k in range(1, p.storages + 1):
        differences = [(b - a) % PRIME for a, b in itertools.pairwise(differences)]
        if differences[0]:
            degree = k
    return degree


def finite_eigenvalues(spec: GraphSpec, order: int) -> np.ndarray:
    """The ``order`` finite generalized eigenvalues of ``(A, E)`` (QZ): the smallest in modulus.

    The count comes from :func:`pencil_order`, so no threshold has to tell
    an infinite eigenvalue, perturbed by rounding, from a large finite one.
    """
    if order == 0:
        return np.zeros(0, dtype=complex)
    E, A = pencil(spec).numeric()
    alpha, beta = scipy.linalg.eig(A, E, right=False, homogeneous_eigvals=True)
    modulus = np.abs(alpha) / np.maximum(np.abs(beta), 1e-300)
    chosen = np.argsort(modulus)[:order]
    return (alpha[chosen] / beta[chosen]).astype(complex)


def states_determined(spec: GraphSpec) -> bool:
    """For a singular pencil: whether its free directions leave every storage state alone.

    The right kernel of ``s E - A`` at a generic ``s``, found by SVD. Where it
    has no component on a state, the states are fixed and the free variables
    are bond variables only (the common effort of a floating circuit, a flow
    circulating in a ring of bare bonds): the bond variables have no unique
    value, and the engine refuses the graph even when no output needs them.
    """
    p = pencil(spec)
    E, A = p.numeric()
    _, singular, vh = np.linalg.svd(S0 * E - A)
    kernel = vh[singular <= 1e-9 * singular[0]]
    return bool(np.all(np.abs(kernel[:, 2 * p.bonds :]) <= 1e-9))


# -- the graphs -----------------------------------------------------------------------------------
def revalued(spec: GraphSpec, seed: int) -> GraphSpec:
    """``spec`` with generic values: R, C, I uniform in [0.5, 2], TF / GY moduli of either sign."""
    rng = random.Random(seed)
    rows = []
    for name, kind, value in spec.elements:
        if kind in ("R", "C", "I"):
            value = rng.uniform(0.5, 2.0)
        elif kind in ("TF", "GY"):
            value = rng.choice((-1.0, 1.0)) * rng.uniform(0.5, 2.0)
        rows.append((name, kind, value))
    return GraphSpec(tuple(rows), spec.bonds)


def tied_ring(spec: GraphSpec) -> bool:
    """Storages tied in a ring of junctions, decided without the engine.

    The junctions close a ring and the storages are not all independent: the
    pencil is regular but of lower order than the number of C and I (two
    capacitors in a loop beside an inertia fed by a flow source, an inertia
    whose flow a lossless gyrator ring holds at zero). The engine once refused
    this class; the graphs pinned below keep it derived.
    """
    order = pencil_order(spec)
    return junction_ring(spec) and order is not None and order < pencil(spec).storages


# -- the comparison -------------------------------------------------------------------------------
def note(what: str) -> None:
    if currently_in_test_context():
        event(what)


def bond_outputs(spec: GraphSpec) -> list[str]:
    return [f"{kind}{i + 1}" for i in range(len(spec.bonds)) for kind in "ef"]


def check_dynamics(spec: GraphSpec, order: int, system: LinearSystem, path: str) -> None:
    """``system`` has ``order`` states and the finite spectrum of the pencil."""
    assert len(system.states) == order, f"{path}: {len(system.states)} states, the pencil {order}: {spec}"
    if not order:
        return
    found_A = np.asarray(system.A, dtype=float)
    expected = finite_eigenvalues(spec, order)
    found = np.linalg.eigvals(found_A)
    cost = np.abs(expected[:, None] - found[None, :])
    rows, columns = linear_sum_assignment(cost)
    assert np.all(cost[rows, columns] <= 1e-6 * (1.0 + np.abs(expected[rows]))), (path, spec, expected, found)
    # det(s E - A) = c det(s I - A_engine): the same characteristic polynomial up to a constant
    E, A = pencil(spec).numeric()
    ratios = [np.linalg.det(s * E - A) / np.linalg.det(s * np.eye(order) - found_A) for s in s_points(order + 2)]
    assert abs(ratios[0]) > 1e-12, (path, spec, ratios)
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-7, err_msg=f"{path}: det(sE - A) / det(sI - A): {spec}")


def derive(spec: GraphSpec, path: str, outputs: list[str] | None = None) -> LinearSystem:
    bg = build(spec)
    if path == "symbolic":
        return derive_equations(bg, outputs=outputs).linearize()
    return sparse_linearize(bg, outputs=outputs, dense=True)


def check(spec: GraphSpec) -> None:
    """Both paths: a model of the pencil's order and spectrum where it is regular, a refusal where not."""
    order = pencil_order(spec)
    note("regular pencil" if order is not None else "singular pencil")
    for path in ("symbolic", "sparse"):
        try:
            system = derive(spec, path)
        except BondGraphError as error:
            if order is not None:
                raise AssertionError(
                    f"{path}: refused, but the pencil is regular of order {order}: {spec}: {error}"
                ) from error
            note(f"{path}: singular pencil, refused ({type(error).__name__})")
            continue
        assert order is not None, f"{path}: a model of {len(system.states)} states for a singular pencil: {spec}"
        note(f"{path}: derived")
        check_dynamics(spec, order, system, path)


@fixed(200)
@given(graph_specs(kinds=KINDS, max_junctions=4, max_loops=2, max_ports=2), st.integers(0, 2**32))
def test_junction_graphs_have_the_order_of_their_pencil(spec: GraphSpec, seed: int) -> None:
    check(revalued(spec, seed))


@fixed(60)
@given(
    network_specs(
        kinds=("C", "I", "R", "Se", "Sf"), max_nodes=2, max_branches=3, max_shunts=1, max_transformers=1,
        max_resistors=3,
    ),
    st.integers(0, 2**32),
)
def test_networks_have_the_order_of_their_pencil(spec: GraphSpec, seed: int) -> None:
    check(revalued(spec, seed))


# -- the oracle on hand-derived graphs ----------------------------------------------------------------
def spec_of(elements: list[tuple[str, str, float | None]], bonds: list[tuple[str, str]]) -> GraphSpec:
    return GraphSpec(tuple(elements), tuple(bonds))


# Z1 and Z2 share one effort e (the bare bond Z2 -> Z1); the gyrator between them gives e = r f_b and
# e = r f_a, so f_a = f_b = e/r, and Z1 passes f_a on through the bare bond: Z2 receives f_b, returns
# f_a, and nothing is left for I1. Its flow p/I is 0, so p = 0 and e = dp/dt = 0: one storage, no state.
GY_RING = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("GY1", "GY", 1.5), ("I1", "I", 0.8)],
    [("Z1", "GY1"), ("GY1", "Z2"), ("Z2", "Z1"), ("I1", "Z2")],
)

# nodes Z1, Z2; branches O1 (I1), O3 (C2), O4 (R1) and O2, a bare 1-junction with both bonds out
# (e_Z1 + e_Z2 = 0). C2 points into O3 and so do both node bonds: e_C2 = -(e_Z1 + e_Z2) = 0, so q2 = 0
# and C2 is dependent. I1 and R1 close a loop through the nodes: dp/dt = -(R1/I1) p.
HELD_CAPACITOR = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("I1", "I", 1.25), ("O2", "1", None),
     ("O3", "1", None), ("C2", "C", 1.5), ("O4", "1", None), ("R1", "R", 0.75)],
    [("O1", "Z2"), ("I1", "O1"), ("O2", "Z1"), ("O2", "Z2"), ("Z1", "O3"), ("Z2", "O3"), ("C2", "O3"),
     ("O4", "Z1"), ("Z2", "O4"), ("R1", "O4"), ("Z1", "O1")],
)

# Se1 on O1, whose other two bonds Z1 -> O1 -> Z2 are short-circuited by the bare bond Z2 -> Z1:
# O1 gives u + e_Z1 - e_Z2 = u = 0, a constraint on the input, and leaves the common effort free.
SHORTED_SOURCE = spec_of(
    [("Z1", "0", None), ("O1", "1", None), ("Z2", "0", None), ("Se1", "Se", None)],
    [("Z1", "O1"), ("O1", "Z2"), ("Z2", "Z1"), ("Se1", "O1")],
)


def test_the_pencil_counts_independent_storages() -> None:
    assert pencil_order(CAPACITOR_LOOP) == 2  # C1 and C2 share a voltage: C4 and one of them
    assert pencil_order(TIED_STORAGES) == 1  # C2, C3 tied, and I1 fed by the flow source
    assert pencil_order(GY_LOOP) == 0  # C1 in derivative causality
    assert pencil_order(GY_RING) == 0 and tied_ring(GY_RING)
    assert pencil_order(HELD_CAPACITOR) == 1 and tied_ring(HELD_CAPACITOR)
    assert pencil_order(SHORTED_SOURCE) is None and states_determined(SHORTED_SOURCE)
    np.testing.assert_allclose(finite_eigenvalues(HELD_CAPACITOR, 1), [-0.75 / 1.25], rtol=1e-12)


def test_the_symbolic_path_derives_the_held_capacitor() -> None:
    eqs = derive_equations(build(HELD_CAPACITOR))
    assert eqs.states == ("I1.p",) and [d.name for d in eqs.dependent] == ["C2"]
    np.testing.assert_allclose(eqs.linearize().A, [[-0.75 / 1.25]], rtol=1e-12)


def test_the_sparse_path_derives_the_held_capacitor() -> None:
    system = sparse_linearize(build(HELD_CAPACITOR), dense=True)
    np.testing.assert_allclose(system.A, [[-0.75 / 1.25]], rtol=1e-12)


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_an_inertia_held_by_a_gyrator_ring_has_no_state(path: str) -> None:
    assert len(derive(GY_RING, path).states) == 0


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_a_shorted_source_is_refused_when_its_bond_variables_are_asked_for(path: str) -> None:
    with pytest.raises(BondGraphError):
        derive(SHORTED_SOURCE, path, bond_outputs(SHORTED_SOURCE))


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_a_shorted_source_is_refused(path: str) -> None:
    with pytest.raises(BondGraphError):
        derive(SHORTED_SOURCE, path)
