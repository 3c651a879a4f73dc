"""The plants of the reproduction and the closed position loops around them.

The plants are the bundled bond graphs: ``tilt_conventional`` (the lumped
model of eq. (4)), ``tilt_mechanism_paper`` (Fig. 10), ``tilt_mechanism``
(one gyrator) and ``tilt_mechanism_rigid`` (rigid belt). A :class:`Plants`
derives and linearizes each one the first time it is asked for; one is made
per reproduction, so reproductions share nothing.

The loops are those of the paper's figs. 5, 7, 12 and 14: the set point θ_i
and the measured load angle θ_o are both scaled by K_θ, the error goes
through the controller (``K`` or ``K (s + 12)``) to the armature voltage E,
and the plant is E -> load speed, integrated to θ_o::

    bondgraph.closed_loop(plant, controller, sensor=K_θ, reference=K_θ, integrate_output=True)

Examples
--------
>>> plants = Plants()
>>> plants.parameter("tilt_mechanism_paper", "m2")
0.02778
>>> loop = position_loop("conventional_gain", "conventional, K = 13.076", "tilt_conventional",
...                    plants.linear("tilt_conventional"), "gain", 13.076, 10.0, 0.02)
>>> loop.describe()
'Ts 1.369 s, Tp 1.952 s, 0.5956 %'
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

import bondgraph

from .constants import K_GAIN, K_HIGH, PD_ZERO
from .results import Loop

__all__ = ["CONTROLLERS", "PLANT_OF", "Plants", "controller_text", "position_loop", "position_loops"]

#: The plants by key: (bundled model, name in the rows).
PLANT_OF: Mapping[str, tuple[str, str]] = MappingProxyType({
    "conventional": ("tilt_conventional", "conventional"),
    "bond_graph": ("tilt_mechanism_paper", "bond graph"),
    "one_gyrator": ("tilt_mechanism", "one gyrator"),
    "rigid": ("tilt_mechanism_rigid", "rigid belt"),
})
#: The controllers by key: (kind, gain K).
CONTROLLERS: Mapping[str, tuple[str, float]] = MappingProxyType({
    "gain": ("gain", K_GAIN), "pd": ("pd", K_GAIN), "pd_high": ("pd", K_HIGH),
})


class Plants:
    """The bundled models of one reproduction, each derived and linearized once."""

    def __init__(self) -> None:
        self._equations: dict[str, bondgraph.StateEquations] = {}
        self._linear: dict[str, bondgraph.linear.LinearSystem] = {}

    def equations(self, name: str, coordinates: str = "energy") -> bondgraph.StateEquations:
        """The state equations of bundled model ``name``."""
        key = f"{name}/{coordinates}"
        if key not in self._equations:
            model = bondgraph.load_model(name)
            self._equations[key] = bondgraph.derive_equations(model, coordinates=coordinates)
        return self._equations[key]

    def linear(self, name: str, parameters: Mapping[str, float] | None = None) -> bondgraph.linear.LinearSystem:
        """Model ``name`` (energy coordinates) linearized, with ``parameters`` overriding its values."""
        key = f"{name}/{sorted((parameters or {}).items())}"
        if key not in self._linear:
            self._linear[key] = self.equations(name).linearize(parameters=parameters)
        return self._linear[key]

    def parameter(self, name: str, symbol: str) -> float:
        """The value of parameter ``symbol`` of model ``name``."""
        for s, value in self.equations(name).parameters.items():
            if s.name == symbol and value is not None:
                return float(value)
        raise bondgraph.BondGraphError(f"model {name!r}: expected a numeric parameter {symbol!r}")


def _controller(kind: str, K: float) -> Any:
    return bondgraph.gain_controller(K) if kind == "gain" else bondgraph.pd_controller(K, PD_ZERO)


def controller_text(kind: str, K: float) -> str:
    """``"K = 13.076"`` or ``"PD 13.076 (s + 12)"``."""
    return f"K = {K:g}" if kind == "gain" else f"PD {K:g} (s + 12)"


def position_loop(
    key: str,
    label: str,
    model: str,
    plant: bondgraph.linear.LinearSystem,
    kind: str,
    K: float,
    k_theta: float,
    settling: float,
) -> Loop:
    """The position loop around ``plant`` with controller ``kind`` (``"gain"`` or ``"pd"``), and its metrics.

    The step metrics are read off :func:`bondgraph.analysis.step_grid`; an unstable
    loop has none.
    """
    transfer = bondgraph.closed_loop(
        plant, _controller(kind, K), sensor=k_theta, reference=k_theta, integrate_output=True
    )
    polynomials = (*getattr(transfer, "num", ()), *getattr(transfer, "den", ()))
    if not all(np.all(np.isfinite(np.asarray(c, dtype=float))) for row in polynomials for c in row):
        raise bondgraph.BondGraphError(
            f"the position loop {label} with K_θ = {k_theta:g} has coefficients that are not finite "
            "(K_θ K times the plant's gain overflows); expected a smaller K_θ"
        )
    poles = np.asarray(bondgraph.pole_zero(transfer).poles, dtype=complex)
    if poles.size and float(np.max(poles.real)) >= 0.0:
        return Loop(key, label, model, k_theta, transfer, poles, None, np.zeros(0))
    grid = bondgraph.analysis.step_grid(transfer, settling=settling)
    metrics = bondgraph.step_metrics(transfer, timepts=grid, settling=settling)
    return Loop(key, label, model, k_theta, transfer, poles, metrics, grid)


def position_loops(
    plants: Plants, k_theta: float, alternative: float, settling: float, reversed_m2: float
) -> dict[str, Loop]:
    """Every loop the rows and figures need, by key.

    ``"<plant>_<controller>"`` with ``k_theta`` for every plant (the fast PD
    loop for the bond graph only), ``"...@alt"`` with ``alternative`` for the
    conventional model and the bond graph, and ``"reversed_m2_<controller>"``:
    one gyrator with TF m2 of modulus ``reversed_m2``, K_θ = 1.
    """
    wanted = [
        (plant, ctrl, k_theta, "")
        for plant in PLANT_OF
        for ctrl in CONTROLLERS
        if ctrl != "pd_high" or plant == "bond_graph"
    ]
    wanted += [(plant, ctrl, alternative, "@alt") for plant in ("conventional", "bond_graph")
               for ctrl in CONTROLLERS if ctrl != "pd_high" or plant == "bond_graph"]
    found: dict[str, Loop] = {}
    for plant, ctrl, kt, suffix in wanted:
        model, name = PLANT_OF[plant]
        kind, K = CONTROLLERS[ctrl]
        key = f"{plant}_{ctrl}{suffix}"
        label = f"{name}, {controller_text(kind, K)}"
        found[key] = position_loop(key, label, model, plants.linear(model), kind, K, kt, settling)
    # the variant that reproduces fig. 13: one gyrator, TF m2 reversed (modulus 1/m2), K_θ = 1
    variant = plants.linear("tilt_mechanism", {"m2": reversed_m2})
    for ctrl, (kind, K) in CONTROLLERS.items():
        key = f"reversed_m2_{ctrl}"
        label = f"one gyrator, TF m2 reversed, {controller_text(kind, K)}"
        found[key] = position_loop(key, label, "tilt_mechanism", variant, kind, K, 1.0, settling)
    return found
