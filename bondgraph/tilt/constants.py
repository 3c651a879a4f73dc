"""The numbers the tilt-mechanism paper prints, each with where it is printed.

I. S. Sarwar, A. M. Malik and S. M. Sarwar, *Modelling, stability analysis
and dynamic response of a multi-domain mechatronic system*. These are
copied by hand from the paper: they are the ``paper`` column of the
reproduction, never an input to the engine's results (the bundled models
carry the parameter values, and every ``engine`` value is computed from
them). SI units throughout.

Examples
--------
>>> TABLE_I["N1"] * TABLE_I["N2"], N_PRINTED
(36.00009, 36.0009)
>>> PAPER_STEP["conventional_gain"]  # fig. 6: settling time, peak time, percent overshoot
(1.4161, 1.9802, 0.5926)
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

__all__ = [
    "B_PRINTED",
    "EIGENVALUES_BOND_GRAPH",
    "EIGENVALUES_CONVENTIONAL",
    "F_V",
    "J_E",
    "K_GAIN",
    "K_HIGH",
    "N_PRINTED",
    "PAPER_FIGURE",
    "PAPER_STEP",
    "PAPER_TABLE_IV",
    "PD_ZERO",
    "SLOWDOWN",
    "STABILITY",
    "TABLE_I",
    "TABLE_II",
]

#: Table I, the conventional model: Kt (N m/A), Ke (V s), L (H), R (ohm), Ja (kg m^2),
#: N1 (gear box), N2 (pulleys), fva (N m s), JL (kg m^2).
TABLE_I: Mapping[str, float] = MappingProxyType({
    "Kt": 0.0436, "Ke": 0.0436, "L": 9.35e-3, "R": 17.0, "Ja": 1.6e-6,
    "N1": 6.3, "N2": 5.7143, "fva": 1.4e-6, "JL": 0.0056,
})

#: Table II, the bond graph of Fig. 10 (the values the bundled ``tilt_mechanism_paper`` carries).
TABLE_II: Mapping[str, float] = MappingProxyType({
    "I2": 9.35e-3, "r1": 0.0436, "r2": -0.0436, "R3": 17.0, "I8": 1.6e-6, "R9": 1.4e-6,
    "m1": 1.0, "m2": 0.02778, "R12": 0.002, "I15": 0.0056, "R16": 0.00305,
})

#: Sec. 2.1: "N has a value equal to 36.0009" (Table I gives N1 N2 = 36.00009).
N_PRINTED = 36.0009
#: Sec. 2.1: the equivalent inertia J_e on the motor shaft, kg m^2.
J_E = 9.8204e-4
#: Sec. 2.1: the viscous friction f_v on the motor shaft, N m s.
F_V = 0.00505

#: Sec. 2.2: the eigenvalues of the conventional model, eq. (7).
EIGENVALUES_CONVENTIONAL = (-1818.0676, -5.2566)
#: Sec. 3.2: the eigenvalues of the bond graph, eq. (20): the upper one of the pair, then the real one.
EIGENVALUES_BOND_GRAPH = (complex(-1731.09481, 621.5940), -70.1949)
#: Secs. 2.2 and 3.2: the phase portraits, "a stable node" and "a stable focus".
STABILITY: Mapping[str, str] = MappingProxyType({"conventional": "stable node", "bond_graph": "stable focus"})
#: Eq. (20): the input matrix B as printed.
B_PRINTED = "[1; I2; 0]"

#: Sec. 2.3: the gain read off the root locus, used in every loop.
K_GAIN = 13.076
#: Sec. 3.3: the gain of the faster bond-graph PD loop.
K_HIGH = 130.76
#: Eq. (8): the PD controller G_c(s) = K (s + 12).
PD_ZERO = 12.0

#: (settling time s, peak time s, percent overshoot) of figs. 6, 8, 13 and 15 (also Table III).
PAPER_STEP: Mapping[str, tuple[float, float, float]] = MappingProxyType({
    "conventional_gain": (1.4161, 1.9802, 0.5926),
    "conventional_pd": (0.4058, 0.2614, 14.8603),
    "bond_graph_gain": (15.1557, 11.1019, 5.1421),
    "bond_graph_pd": (3.5997, 0.5746, 55.5343),
    "bond_graph_pd_high": (0.3994, 0.2393, 14.2093),
})
#: Table IV, rounded copies of the PD loops: (settling time s, percent overshoot).
PAPER_TABLE_IV: Mapping[str, tuple[float, float]] = MappingProxyType({
    "conventional_pd": (0.405, 14.86),
    "bond_graph_pd": (3.599, 55.53),
    "bond_graph_pd_high": (0.399, 14.20),
})
#: The figure each loop of :data:`PAPER_STEP` is printed in.
PAPER_FIGURE: Mapping[str, str] = MappingProxyType({
    "conventional_gain": "fig. 6",
    "conventional_pd": "fig. 8",
    "bond_graph_gain": "fig. 13",
    "bond_graph_pd": "fig. 15",
    "bond_graph_pd_high": "fig. 15",
})
#: Secs. 3.3 and 4: the bond-graph response is "about 10 times slower", the effect of distributed mass.
SLOWDOWN = 10.0
