"""The camera tilt-mechanism paper reproduced from its bond graphs.

I. S. Sarwar, A. M. Malik and S. M. Sarwar, *Modelling, stability analysis
and dynamic response of a multi-domain mechatronic system*, model a camera
tilt mechanism (DC motor, gearbox, pulleys and belt, camera) twice: as a
lumped ("conventional") transfer function, their eq. (4), and as the bond
graph of their Fig. 10. :func:`reproduce` recomputes every number the paper
prints from the bundled bond graphs (``tilt_conventional``,
``tilt_mechanism_paper``, and, for comparison, the physical one-gyrator
``tilt_mechanism`` and its rigid-belt version ``tilt_mechanism_rigid``):
the equations are derived by the engine, linearized, and analysed with the
engine's public functions. No model matrix is typed in by hand. The only
hand-copied numbers are the paper's own (:mod:`bondgraph.tilt.constants`),
in the ``paper`` column.

The closed loops are those of the paper's figs. 5, 7, 12 and 14
(:mod:`bondgraph.tilt.plants`). The paper does not print K_θ, the scaling of
set point and sensor. The reproduction uses K_θ = 10 by default: the value
under which the conventional gain loop reproduces fig. 6 and K = 13.076 is a
ζ ≈ 0.85 point of the root locus.

Step metrics are those of ``control.step_info`` (through
:func:`bondgraph.step_metrics`), read off the grid of
:func:`bondgraph.analysis.step_grid`.

Examples
--------
>>> K_THETA, ZETA_LINE  # the two choices the paper leaves open (see :func:`reproduce`)
(10.0, 0.85)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import sympy

import bondgraph

from .comparison import Value, relative_error
from .constants import (
    B_PRINTED,
    EIGENVALUES_BOND_GRAPH,
    EIGENVALUES_CONVENTIONAL,
    F_V,
    J_E,
    K_GAIN,
    K_HIGH,
    N_PRINTED,
    PAPER_FIGURE,
    PAPER_STEP,
    PAPER_TABLE_IV,
    SLOWDOWN,
    STABILITY,
    TABLE_I,
)
from .plants import CONTROLLERS, PLANT_OF, Plants, controller_text, position_loop, position_loops
from .results import TOLERANCE, Loop, Reproduction, Row, complex_text, metric

__all__ = ["APPROXIMATE", "K_THETA", "ZETA_LINE", "reproduce"]

#: The reference/sensor scaling the reproduction uses unless told otherwise (not printed in the paper).
K_THETA = 10.0

#: Relative errors up to this are reported as "approximately reproduced".
APPROXIMATE = 0.05

#: The round damping ratio nearest to the radial line that gives the paper's K = 13.076 (not printed).
ZETA_LINE = 0.85


def _finite(value: float) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _row(quantity: str, paper: Value, engine: Value, note: str = "") -> Row:
    return Row(quantity, paper, engine, relative_error(paper, engine), note)


def _signed(paper: float, engine: Value) -> str:
    """The signed relative error in percent: ``"-3.34 %"``, ``"+182 %"``."""
    if not isinstance(engine, (int, float)):
        return ""
    percent = 100.0 * (engine - paper) / paper
    return f"{percent:+.2f} %" if abs(percent) < 10 else f"{percent:+.0f} %"


def _verdict(paper: float, engine: Value) -> str:
    """``"reproduced"``, ``"approximately reproduced (-3.4 %)"`` or ``"not reproduced (-93 %)"``."""
    error = relative_error(paper, engine)
    if error is None:
        return "not reproduced"
    if error <= TOLERANCE:
        return "reproduced"
    if error <= APPROXIMATE:
        return f"approximately reproduced ({_signed(paper, engine)})"
    return f"not reproduced ({_signed(paper, engine)})"


#: What the table says where a step metric of a stable loop does not exist.
_MISSING = ("not settled within the window", "none (no overshoot)", "none (no overshoot)")


def _metric(loop: Loop, which: int) -> Value:
    """Settling time (0), peak time (1) or overshoot (2) of ``loop`` as a table value.

    A word where there is no number: ``"unstable"``, ``"none (no overshoot)"``
    or ``"not settled within the window"`` (never NaN or infinity).
    """
    m = loop.metrics
    if m is None:
        return "unstable"
    if which == 1 and not loop.overshoots:
        return "none (no overshoot)"
    value = metric(m, ("settling_time", "peak_time", "overshoot")[which])
    return _MISSING[which] if value is None else value


def _seconds(value: float | None) -> str:
    """``"1.202 s"``, or ``"no settling time (unstable or not settled)"`` for None."""
    return "no settling time (unstable or not settled)" if value is None else f"{value:.4g} s"


_METRIC_NAMES = ("settling time (s", "peak time (s", "overshoot (%")


def _metric_rows(
    loop: Loop, prefix: str, paper: tuple[float, float, float] | None, where: str, notes: Sequence[str]
) -> list[Row]:
    rows = []
    for which, name in enumerate(_METRIC_NAMES):
        label = f"{prefix}: {name}{', ' + where if where else ''})"
        engine = _metric(loop, which)
        rows.append(_row(label, None if paper is None else paper[which], engine, notes[which]))
    return rows


def _eigen_rows(prefix: str, values: np.ndarray, paper: Sequence[Value], where: str, note: str) -> list[Row]:
    """Rows for a model's eigenvalues: a complex pair as one row (the upper one), real ones each."""
    rows: list[Row] = []
    real = [complex(v).real for v in values if abs(complex(v).imag) <= 1e-9 * abs(complex(v))]
    upper = [complex(v) for v in values if complex(v).imag > 1e-9 * abs(complex(v))]
    suffix = f" ({where})" if where else ""
    printed = list(paper)
    for z in upper:
        rows.append(_row(f"{prefix}: eigenvalue pair{suffix}", printed.pop(0) if printed else None, z, note))
    for k, x in enumerate(sorted(real), start=1):
        name = "real eigenvalue" if upper else f"eigenvalue {k}"
        rows.append(_row(f"{prefix}: {name}{suffix}", printed.pop(0) if printed else None, x, note))
    return rows


def _band(settling: float) -> str:
    return f"{100 * settling:g} %"


def reproduce(*, k_theta: float = K_THETA, settling: float = 0.02) -> Reproduction:
    """Every number of the tilt-mechanism paper, recomputed from the bond graphs.

    Parameters
    ----------
    k_theta : float
        The scaling K_θ of the set point and of the measured angle (the paper
        does not print it). The default 10 is the value the analysis of the
        paper supports (see the row ``"K_θ ..."``).
    settling : float
        The settling band of the settling times (0.02: 2 %, as the paper).

    Returns
    -------
    Reproduction

    Raises
    ------
    BondGraphError
        If ``k_theta`` is not a positive number or ``settling`` is out of range.

    Notes
    -----
    The models are derived once per call and nothing is kept between calls:
    two calls give equal, independent results.

    Examples
    --------
    >>> rep = reproduce()
    >>> row = rep.find("conventional: eigenvalue 1 (sec. 2.2)")
    >>> row.paper, round(row.engine, 4), row.reproduced
    (-1818.0676, -1818.0676, True)
    >>> row = rep.find("bond graph: eigenvalue pair (sec. 3.2)")
    >>> row.paper, round(row.engine.real, 5), round(row.engine.imag, 4)
    ((-1731.09481+621.594j), -1731.09481, 621.594)
    >>> rep.find("bond graph: stability (sec. 3.2)").engine
    'stable focus'
    >>> rep.find("conventional, K = 13.076: overshoot (%, fig. 6)").reproduced
    False
    """
    if not _finite(k_theta) or k_theta <= 0:
        raise bondgraph.BondGraphError(f"k_theta: expected a positive number, found {k_theta!r}")
    if not _finite(settling) or not 0.0 < settling < 1.0:
        raise bondgraph.BondGraphError(f"settling band: expected a fraction between 0 and 1, found {settling!r}")
    k_theta, settling = float(k_theta), float(settling)
    alternative = 1.0 if k_theta != 1.0 else K_THETA
    plants = Plants()
    m2 = plants.parameter("tilt_mechanism", "m2")
    try:
        loops = position_loops(plants, k_theta, alternative, settling, 1.0 / m2)
        context = _Context(plants, loops, k_theta, alternative, settling)
        rows = [
            *_constant_rows(context),
            *_conventional_rows(context),
            *_bond_graph_rows(context),
            *_physical_rows(context),
            *_claim_rows(context),
        ]
    except (bondgraph.BondGraphError, ArithmeticError, ValueError, np.linalg.LinAlgError) as error:
        if k_theta == K_THETA:
            raise  # the paper's own loops: a failure here is not the scaling's
        raise _with_k_theta(error, k_theta) from None
    fig10 = plants.equations("tilt_mechanism_paper", "coenergy")
    return Reproduction(tuple(rows), k_theta, settling, MappingProxyType(loops), fig10)


def _with_k_theta(error: Exception, k_theta: float) -> bondgraph.BondGraphError:
    """``error`` as a BondGraphError that says the loops were computed with ``k_theta``."""
    if isinstance(error, bondgraph.BondGraphError):
        text = str(error)
        return bondgraph.BondGraphError(text if "K_θ" in text else f"with K_θ = {k_theta:g}: {text}")
    return bondgraph.BondGraphError(
        f"with K_θ = {k_theta:g}: the position loops cannot be computed in floating point "
        f"({type(error).__name__}: {error}); K_θ scales the set point and the sensor, and the "
        f"paper's analysis supports K_θ = {K_THETA:g}"
    )


@dataclass(frozen=True)
class _Context:
    plants: Plants
    loops: Mapping[str, Loop]
    k_theta: float
    alternative: float
    settling: float

    def other_band(self, key: str) -> float | None:
        """The settling time of loop ``key`` in the other band (5 % for 2 %, else 2 %); None if none."""
        band = 0.05 if self.settling != 0.05 else 0.02
        loop = self.loops[key]
        if loop.metrics is None:
            return None
        return metric(bondgraph.step_metrics(loop.transfer, timepts=loop.grid, settling=band), "settling_time")

    @property
    def other(self) -> str:
        return "5 %" if self.settling != 0.05 else "2 %"

    def _conventional_gain(self, k_theta: float) -> Loop:
        for key in ("conventional_gain", "conventional_gain@alt"):
            if self.loops[key].k_theta == k_theta:
                return self.loops[key]
        plant = self.plants.linear("tilt_conventional")
        return position_loop("conventional_gain", "conventional, K = 13.076", "tilt_conventional", plant,
                     "gain", K_GAIN, k_theta, self.settling)

    @property
    def ten(self) -> Loop:
        """The conventional gain loop with K_θ = 10."""
        return self._conventional_gain(10.0)

    @property
    def one(self) -> Loop:
        """The conventional gain loop with K_θ = 1."""
        return self._conventional_gain(1.0)


# -- section 2.1: constants -------------------------------------------------------------------------


def _rigid_shaft(plants: Plants) -> tuple[float, float]:
    """Inertia and friction the rigid-belt bond graph puts on the motor shaft: (J, R)."""
    eqs = plants.equations("tilt_mechanism_rigid")
    values = {s: v for s, v in eqs.parameters.items() if v is not None}
    index = eqs.states.index("I8.p")
    matrix = sympy.Matrix(eqs.mass_matrix if eqs.mass_matrix is not None else sympy.eye(1))
    # M of M dx/dt = phi: one row per state, or only the rows of the states it couples (here I8.p)
    entry = matrix[index, index] if matrix.shape[0] == len(eqs.states) else matrix[0, 0]
    mass = float(entry.xreplace(values))
    inertia = plants.parameter("tilt_mechanism_rigid", "I8") * mass
    A = plants.linear("tilt_mechanism_rigid").A
    friction = -float(A[index, index]) * inertia
    return inertia, friction


def _constant_rows(c: _Context) -> list[Row]:
    n_paper, je_paper, fv_paper = N_PRINTED, J_E, F_V
    n = TABLE_I["N1"] * TABLE_I["N2"]
    inertia, friction = _rigid_shaft(c.plants)
    r12 = c.plants.parameter("tilt_mechanism_paper", "R12")
    r16 = c.plants.parameter("tilt_mechanism_paper", "R16")
    m2 = c.plants.parameter("tilt_mechanism_paper", "m2")
    jl_n2 = TABLE_I["JL"] / TABLE_I["N2"]
    return [
        _row(
            "gear ratio N = N1 N2 (sec. 2.1)", n_paper, n,
            f"{_verdict(n_paper, n)}: Table I gives N1 N2 = 6.3 x 5.7143 = {n:.5f}; the printed "
            "36.0009 drops a 0 (no effect on any result). The bond graph's m2 = "
            f"{m2:g} is 1/{1 / m2:.3f}, 1/36 rounded",
        ),
        _row(
            "equivalent inertia J_e on the motor shaft (kg m^2, sec. 2.1)", je_paper, inertia,
            f"not reproduced: the load referred to the motor through the whole ratio is "
            f"I8 + (m1 m2)^2 I15 = {inertia:.4e} (the mass matrix of the rigid-belt bond graph); "
            f"the paper's value is {je_paper / inertia:.0f} times that. It is close to J_L/N2 = "
            f"{jl_n2:.5e} ({100 * (jl_n2 - je_paper) / je_paper:+.2f} %): J_L divided by the pulley "
            "ratio once instead of by N^2; no reflection formula from Table I gives 9.8204e-4",
        ),
        _row(
            "viscous friction f_v on the motor shaft (N m s, sec. 2.1)", fv_paper, friction,
            f"not reproduced: the friction referred to the motor is R9 + (m1 m2)^2 R16 = "
            f"{friction:.4e} (rigid-belt bond graph). The paper's f_v = R12 + R16 = {r12 + r16:.5g} "
            f"exactly: the belt and load frictions added without reflection (the 1/N^2 factor), "
            f"{fv_paper / friction:.0f} times too large",
        ),
    ]


# -- section 2: the conventional model ---------------------------------------------------------------


def _root_locus_rows(c: _Context) -> list[Row]:
    plant = c.plants.linear("tilt_conventional")
    import control

    open_loop = c.k_theta * bondgraph.transfer_function(plant) * control.tf([1.0], [1.0, 0.0])
    k_line = bondgraph.gain_for_damping(open_loop, ZETA_LINE)
    main = bondgraph.stability(c.loops["conventional_gain"].transfer)
    other = bondgraph.stability(c.loops["conventional_gain@alt"].transfer)
    zeta = float(min(main.damping_ratios))
    zeta_other = float(min(other.damping_ratios))
    pair = "a complex pair" if zeta < 1.0 - 1e-9 else "no complex pair (all poles real)"
    note_k = (
        f"{_verdict(K_GAIN, k_line)}: with K_θ = {c.k_theta:g} the radial line ζ = {ZETA_LINE:g} meets "
        f"the root locus of K_θ G(s)/s at K = {k_line:.5g}; K = 13.076 itself gives dominant ζ = "
        f"{zeta:.6g}. With K_θ = {c.alternative:g} the closed loop at K = 13.076 has "
        + ("no complex pair: no radial line ζ < 1 meets the locus there"
           if zeta_other >= 1.0 - 1e-9 else f"dominant ζ = {zeta_other:.6g}")
    )
    return [
        _row("root-locus gain K (sec. 2.3)", K_GAIN, k_line, note_k),
        _row(
            "damping ratio of the dominant poles at K = 13.076 (sec. 2.3)", None, zeta,
            f"not printed; with K_θ = {c.k_theta:g} the closed loop has {pair}; a second-order "
            f"response with the paper's {PAPER_STEP['conventional_gain'][2]} % overshoot has ζ = "
            f"{_zeta_of_overshoot(PAPER_STEP['conventional_gain'][2]):.5f}",
        ),
    ]


def _zeta_of_overshoot(percent: float) -> float:
    x = math.log(percent / 100.0)
    return -x / math.sqrt(math.pi**2 + x * x)


def _conventional_rows(c: _Context) -> list[Row]:
    eqs_lin = c.plants.linear("tilt_conventional")
    st = bondgraph.stability(eqs_lin)
    rows = _eigen_rows(
        "conventional", st.eigenvalues, EIGENVALUES_CONVENTIONAL, "sec. 2.2",
        "reproduced from the bond graph of eq. (4) with J_e, f_v and N as printed",
    )
    rows.append(_row("conventional: stability (sec. 2.2)", STABILITY["conventional"], st.classification,
                     "two negative real eigenvalues"))
    rows += _root_locus_rows(c)

    gain, gain_alt = c.loops["conventional_gain"], c.loops["conventional_gain@alt"]
    paper = PAPER_STEP["conventional_gain"]
    context = (
        f"with K_θ = {c.k_theta:g} and the {_band(c.settling)} band; with K_θ = {c.alternative:g}: "
        f"{gain_alt.describe()}"
    )
    ts = _metric(gain, 0)
    late_peak = ""
    overshoot = metric(gain.metrics, "overshoot")
    if overshoot is not None and 0.0 < overshoot < 100.0 * c.settling:
        late_peak = (
            ". A peak time after the settling time is right: the overshoot is smaller than the band, "
            "so the response settles before its maximum"
        )
    rows += _metric_rows(gain, "conventional, K = 13.076", paper, "fig. 6", [
        f"{_verdict(paper[0], ts)} {context}. The {c.other} band gives "
        f"{_seconds(c.other_band('conventional_gain'))}{late_peak}",
        f"{_verdict(paper[1], _metric(gain, 1))} {context}",
        f"{_verdict(paper[2], _metric(gain, 2))} {context}",
    ])

    pd, pd_alt = c.loops["conventional_pd"], c.loops["conventional_pd@alt"]
    paper = PAPER_STEP["conventional_pd"]
    other = c.other_band("conventional_pd")
    context = f"with K_θ = {c.k_theta:g}; with K_θ = {c.alternative:g}: {pd_alt.describe()}"
    os_note = (
        f"{_verdict(paper[2], _metric(pd, 2))} {context}. No loop gain K_θ K gives 14.86 % at these "
        "speeds: a sweep of the loop gain finds at most 10.10 % (at K_θ = 10.8); a derivative filter "
        "of the usual form raises it only to about 12 %"
    )
    rows += _metric_rows(pd, "conventional, PD 13.076 (s + 12)", paper, "fig. 8", [
        f"{_verdict(paper[0], _metric(pd, 0))} {context}; the {c.other} band gives {_seconds(other)}"
        + (f" ({_signed(paper[0], other)})" if other is not None else ""),
        f"{_verdict(paper[1], _metric(pd, 1))} {context}",
        os_note,
    ])
    ts4, os4 = PAPER_TABLE_IV["conventional_pd"]
    rows += [
        _row("conventional, PD 13.076 (s + 12): settling time (s, Table IV)", ts4, _metric(pd, 0),
             "Table IV rounds fig. 8's 0.4058; see the fig. 8 row"),
        _row("conventional, PD 13.076 (s + 12): overshoot (%, Table IV)", os4, _metric(pd, 2),
             "Table IV rounds fig. 8's 14.8603; see the fig. 8 row"),
    ]
    return rows


# -- section 3: the bond graph of Fig. 10 -------------------------------------------------------------


def _matrix_text(column: sympy.Matrix) -> str:
    return "[" + "; ".join(sympy.sstr(entry) for entry in column) + "]"


def _bond_graph_rows(c: _Context) -> list[Row]:
    co = c.plants.equations("tilt_mechanism_paper", "coenergy")
    B = sympy.Matrix(co.rhs).jacobian(sympy.Matrix(co.input_symbols))
    lin_co = co.linearize()
    i2 = c.plants.parameter("tilt_mechanism_paper", "I2")
    printed = np.array([[1.0], [i2], [0.0]])
    stationary = float((-lin_co.C @ np.linalg.solve(lin_co.A, lin_co.B))[0, 0])
    stationary_printed = float((-lin_co.C @ np.linalg.solve(lin_co.A, printed))[0, 0])
    coupling = abs(float(lin_co.A[0, 1]) * i2)
    rows = [
        _row(
            "bond graph: motor constant in eq. (17), |r2 - r1| (N m/A)", TABLE_I["Kt"], coupling,
            f"not reproduced: the two gyrators r1 = 0.0436 and r2 = -0.0436 of Fig. 10 enter only as "
            f"(r2 - r1), so the coupling is {coupling:.4g}: the motor constant counted twice. The "
            "rows 'one gyrator' below use the physical motor (one gyrator K = 0.0436)",
        ),
        _row(
            "bond graph: B of eq. (20)", B_PRINTED, _matrix_text(B),
            f"misprint: the engine derives [1/I2; 0; 0] (= [{1 / i2:.5g}; 0; 0] per volt, co-energy "
            "variables); the stacked fraction 1/I2 was read as two rows. Eigenvalues do not depend on "
            f"B; the printed column would cut the stationary gain E -> load speed from {stationary:.4g} "
            f"to {stationary_printed:.4g} rad/s/V ({stationary / stationary_printed:.0f}-fold)",
        ),
    ]
    st = bondgraph.stability(c.plants.linear("tilt_mechanism_paper"))
    single = bondgraph.stability(c.plants.linear("tilt_mechanism")).eigenvalues
    pair = next(complex(v) for v in single if v.imag > 0)
    real = next(complex(v).real for v in single if abs(v.imag) == 0)
    rows += _eigen_rows(
        "bond graph", st.eigenvalues, EIGENVALUES_BOND_GRAPH, "sec. 3.2",
        "reproduced from the Fig. 10 bond graph with Table II; they are the eigenvalues of a motor "
        "with the doubled constant (r2 - r1) = -0.0872. One gyrator K = 0.0436 gives "
        f"{complex_text(pair)} and {real:.7g}",
    )
    rows.append(_row("bond graph: stability (sec. 3.2)", STABILITY["bond_graph"], st.classification,
                     "negative real parts and a complex pair"))

    slowest = float(max(v.real for v in st.eigenvalues))
    variant = c.loops["reversed_m2_gain"]
    gain, gain_alt = c.loops["bond_graph_gain"], c.loops["bond_graph_gain@alt"]
    paper = PAPER_STEP["bond_graph_gain"]
    cause = (
        f"with K_θ = {c.k_theta:g} ({gain.describe()}) or K_θ = {c.alternative:g} ({gain_alt.describe()}). "
        f"Eqs. (17)-(20) are a fast plant (slowest pole {slowest:.4g}); no K_θ gives Ts near 15 s. "
        f"A loop that does reproduce it: one gyrator with TF m2 reversed (modulus 1/m2), K_θ = 1: "
        f"{variant.describe()}: the load then is not reduced by the pulley ratio"
    )
    rows += _metric_rows(gain, "bond graph, K = 13.076", paper, "fig. 13", [
        f"{_verdict(paper[k], _metric(gain, k))} {cause}" for k in range(3)
    ])

    pd, pd_alt = c.loops["bond_graph_pd"], c.loops["bond_graph_pd@alt"]
    high, high_alt = c.loops["bond_graph_pd_high"], c.loops["bond_graph_pd_high@alt"]
    v_pd, v_high = c.loops["reversed_m2_pd"], c.loops["reversed_m2_pd_high"]
    paper = PAPER_STEP["bond_graph_pd"]
    cause = (
        f"with K_θ = {c.k_theta:g} ({pd.describe()}) or K_θ = {c.alternative:g} ({pd_alt.describe()}); "
        "no variant tried (one gyrator, rigid belt, printed B, TF m2 reversed, K_θ from 0.1 to 57) "
        f"reproduces it. The m2-reversed loop gives {v_pd.describe()} with K = 13.076 and "
        f"{v_high.describe()} with K = 130.76"
    )
    rows += _metric_rows(pd, "bond graph, PD 13.076 (s + 12)", paper, "fig. 15", [
        f"{_verdict(paper[k], _metric(pd, k))} {cause}" for k in range(3)
    ])
    paper = PAPER_STEP["bond_graph_pd_high"]
    cause = (
        f"with K_θ = {c.k_theta:g} ({high.describe()}) or K_θ = {c.alternative:g} ({high_alt.describe()}); "
        "the paper's values match its conventional PD loop, which eqs. (17)-(20) do not"
    )
    rows += _metric_rows(high, "bond graph, PD 130.76 (s + 12)", paper, "fig. 15", [
        f"{_verdict(paper[k], _metric(high, k))} {cause}" for k in range(3)
    ])
    rows.append(_row(
        "PD gain K of the faster bond-graph loop (sec. 3.3)", K_HIGH, 10.0 * K_GAIN,
        "an input, not a result: 10 x 13.076, the same factor 10 that K_θ = 10 puts into the "
        "conventional loops",
    ))
    for key, label in (("bond_graph_pd", "PD 13.076 (s + 12)"), ("bond_graph_pd_high", "PD 130.76 (s + 12)")):
        ts4, os4 = PAPER_TABLE_IV[key]
        loop = c.loops[key]
        rows += [
            _row(f"bond graph, {label}: settling time (s, Table IV)", ts4, _metric(loop, 0),
                 f"Table IV rounds fig. 15's {PAPER_STEP[key][0]}; see the fig. 15 row"),
            _row(f"bond graph, {label}: overshoot (%, Table IV)", os4, _metric(loop, 2),
                 f"Table IV rounds fig. 15's {PAPER_STEP[key][2]}; see the fig. 15 row"),
        ]
    return rows


# -- physically consistent models and the claims ------------------------------------------------------


def _physical_rows(c: _Context) -> list[Row]:
    rows: list[Row] = []
    for plant, note in (
        ("one_gyrator", "the physical DC motor: one gyrator K = 0.0436 (tilt_mechanism), Table II"),
        ("rigid", "one gyrator, belt friction R12 removed and the load tied rigidly to the motor "
                  "(tilt_mechanism_rigid): the lumped model with the load correctly reflected"),
    ):
        model, name = PLANT_OF[plant]
        st = bondgraph.stability(c.plants.linear(model))
        rows += _eigen_rows(name, st.eigenvalues, (), "", f"no paper value; {note}")
        for ctrl in ("gain", "pd"):
            kind, K = CONTROLLERS[ctrl]
            loop = c.loops[f"{plant}_{ctrl}"]
            text = f"no paper value; same loop as the paper's, K_θ = {c.k_theta:g}"
            rows += _metric_rows(loop, f"{name}, {controller_text(kind, K)}", None, "", [text] * 3)
    for ctrl, (kind, K) in CONTROLLERS.items():
        loop = c.loops[f"reversed_m2_{ctrl}"]
        key = f"bond_graph_{ctrl}"
        paper = PAPER_STEP[key]
        notes = [
            f"{_verdict(paper[k], _metric(loop, k))} against {PAPER_FIGURE[key]}: one gyrator, TF m2 with "
            "modulus 1/m2, K_θ = 1 and no fitting; evidence on what was simulated for fig. 13"
            + ("" if ctrl == "gain" else ", but it does not reproduce the PD loops")
            for k in range(3)
        ]
        prefix = f"one gyrator, TF m2 reversed, K_θ = 1, {controller_text(kind, K)}"
        rows += _metric_rows(loop, prefix, paper, PAPER_FIGURE[key], notes)
    return rows


def _ratio(a: Loop, b: Loop) -> Value:
    if a.metrics is None or b.metrics is None:
        return "unstable"
    ta, tb = metric(a.metrics, "settling_time"), metric(b.metrics, "settling_time")
    if ta is None or tb is None or tb == 0.0:
        return "not settled within the window"
    return ta / tb


def _claim_rows(c: _Context) -> list[Row]:
    inertia, friction = _rigid_shaft(c.plants)
    loops = c.loops
    heavy = (
        f"the conventional model carries J_e and f_v unreflected, {J_E / inertia:.0f} and "
        f"{F_V / friction:.0f} times the inertia and friction the bond graph puts on the motor shaft"
    )

    def judged(ratio: Value) -> str:
        if not isinstance(ratio, float):
            return "not reproduced"
        how = f"{ratio:.3g} times as long" if ratio >= 1 else f"{1 / ratio:.3g} times faster"
        return f"{_verdict(SLOWDOWN, ratio)}: {how}"

    gain_ratio = _ratio(loops["bond_graph_gain"], loops["conventional_gain"])
    pd_ratio = _ratio(loops["bond_graph_pd"], loops["conventional_pd"])
    one_ratio = _ratio(loops["one_gyrator_gain"], loops["conventional_gain"])
    belt_gain = _ratio(loops["one_gyrator_gain"], loops["rigid_gain"])
    belt_pd = _ratio(loops["one_gyrator_pd"], loops["rigid_pd"])
    same = f"same controller, K_θ = {c.k_theta:g}"
    return [
        _row(
            "settling-time ratio bond graph / conventional, gain loops (sec. 3.3)", SLOWDOWN, gain_ratio,
            f"{judged(gain_ratio)} ({same}); the paper's own numbers give 15.1557/1.4161 = 10.70. "
            f"From its equations the bond graph is not slower, because {heavy}",
        ),
        _row(
            "settling-time ratio bond graph / conventional, PD loops (sec. 3.3)", SLOWDOWN, pd_ratio,
            f"{judged(pd_ratio)} ({same}); the paper's own numbers give 3.5997/0.4058 = 8.87; {heavy}",
        ),
        _row(
            "settling-time ratio one gyrator / conventional, gain loops (sec. 4)", SLOWDOWN, one_ratio,
            f"{judged(one_ratio)}: the claim judged with the physical motor, "
            f"{loops['one_gyrator_gain'].describe()} against {loops['conventional_gain'].describe()} "
            f"({same})",
        ),
        _row(
            "distributed mass: settling-time ratio belt / rigid belt, gain loops (sec. 4)", SLOWDOWN, belt_gain,
            f"{judged(belt_gain)}: on a physically consistent model (one gyrator) the belt and the "
            f"load's own inertia barely change the response: {loops['one_gyrator_gain'].describe()} with "
            f"the belt, {loops['rigid_gain'].describe()} rigid ({same})",
        ),
        _row(
            "distributed mass: settling-time ratio belt / rigid belt, PD loops (sec. 4)", SLOWDOWN, belt_pd,
            f"{judged(belt_pd)}: with the belt {loops['one_gyrator_pd'].describe()}, rigid "
            f"{loops['rigid_pd'].describe()} (one gyrator, {same}); both settle in milliseconds",
        ),
        _row(
            "K_θ, scaling of set point and sensor (not printed)", None, c.k_theta,
            f"the report uses K_θ = {c.k_theta:g}. K_θ = 10 is the value the analysis supports: it "
            f"reproduces fig. 6 (conventional gain loop with K_θ = 10: {c.ten.describe()}), makes "
            "K = 13.076 a ζ = 0.85 point of the root locus and explains K = 130.76 = 10 x 13.076; with "
            f"K_θ = 1 the conventional gain loop does not overshoot ({c.one.describe()})",
        ),
    ]
