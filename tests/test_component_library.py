"""The component library (models/components/*.yaml), checked against the physics.

Every component is used in a small harness model that drives it with sources
and terminates its ports with simple elements. The harness's numeric A, B,
C, D (from the symbolic path, derive_equations(...).linearize(), and from
sparse_linearize) are compared entry by entry with matrices written down by hand from the
component's equations (each derivation is in the test's docstring), rows and
columns found by state, input and output name.

Conventions (README, convention_version 1): a bond's half-arrow gives the
direction of positive power; C: dq/dt = f_in, e = q/C; I: dp/dt = e_in,
f = p/I; R: e = R f_in; TF with bond a in and bond b out, modulus m:
e_a = m e_b, f_b = m f_a; GY: e_a = r f_b, e_b = r f_a. States are I.p
(momentum) and C.q (displacement).
"""

from __future__ import annotations

import itertools
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

import bondgraph as bgt

ROOT = Path(__file__).resolve().parent.parent
COMPONENTS = ROOT / "models" / "components"

LIBRARY = {
    "dc_motor", "gear_pair", "gear_pair_compliant", "belt_drive", "belt_drive_compliant",
    "flexible_shaft", "rotational_load", "translational_load", "spring_damper", "mass",
    "rlc_stage", "transmission_line_segment", "hydraulic_tank", "pipe", "hydraulic_cylinder",
    "thermal_rc_node",
}
DOMAINS = {"electrical", "rotational", "translational", "hydraulic", "thermal"}


# -- helpers ---------------------------------------------------------------------------
def defaults(name: str) -> dict[str, float]:
    """The default parameters written in the component's file."""
    return yaml.safe_load((COMPONENTS / f"{name}.yaml").read_text())["parameters"]


def linear(text: str, path: str | None = None):
    """The harness model's linear system on both derivation paths: (symbolic, sparse).
    Every port of every component is joined: an open port would be an error here."""
    bg = bgt.loads(text, path=path)
    assert bg.open_ports() == ()
    with warnings.catch_warnings():
        warnings.simplefilter("error", bgt.errors.OpenPortWarning)
        return bgt.derive_equations(bg).linearize(), bgt.sparse_linearize(bg, dense=True)


def assert_matrices(lin, states, inputs, A, B, outputs=(), C=None, D=None, rtol=1e-9):
    """Compare lin.A, B, C, D entry-wise with the hand matrices, rows/columns by name
    (each system in turn when ``lin`` is the pair that :func:`linear` returns)."""
    if isinstance(lin, tuple):
        for system in lin:
            assert_matrices(system, states, inputs, A, B, outputs, C, D, rtol)
        return
    assert sorted(lin.states) == sorted(states), lin.states
    assert sorted(lin.inputs) == sorted(inputs), lin.inputs
    s = [lin.states.index(x) for x in states]
    u = [lin.inputs.index(x) for x in inputs]

    def same(found, expected, what):
        expected = np.asarray(expected, dtype=float)
        scale = max(float(np.max(np.abs(expected))) if expected.size else 0.0, 1e-300)
        np.testing.assert_allclose(found, expected, rtol=rtol, atol=1e-12 * scale, err_msg=what)

    same(lin.A[np.ix_(s, s)], A, "A")
    same(lin.B[np.ix_(s, u)], B, "B")
    if outputs:
        names = [str(y).replace(" ", "") for y in lin.outputs]
        y = [names.index(x.replace(" ", "")) for x in outputs]
        same(lin.C[np.ix_(y, s)], C, "C")
        same(lin.D[np.ix_(y, u)], D, "D")


# -- the files themselves --------------------------------------------------------------
def test_the_library_has_every_component():
    assert {p.stem for p in COMPONENTS.glob("*.yaml")} == LIBRARY


@pytest.mark.parametrize("name", sorted(LIBRARY))
def test_file_documents_ports_domains_and_defaults(name):
    """Each file: a docstring-like description naming its ports, a ports list with
    domains and directions, numeric defaults for every parameter, and every
    parameter used by an element; ports at a junction share its domain."""
    data = yaml.safe_load((COMPONENTS / f"{name}.yaml").read_text())
    assert data["name"] == name
    assert data["convention_version"] == 1
    description = data["description"]
    assert isinstance(description, str) and len(description.split()) >= 20
    ports = data["ports"]
    assert isinstance(ports, list) and ports
    elements = {e["name"]: e for e in data["elements"]}
    for port in ports:
        assert set(port) == {"name", "at", "domain", "power"}, port
        assert port["domain"] in DOMAINS
        assert port["power"] in ("in", "out")
        assert port["name"] in description, f"the description does not name port {port['name']}"
        at = elements[port["at"]]
        if at["type"] in ("0", "1"):
            assert at["domain"] == port["domain"]
        else:
            assert at["type"] in ("TF", "GY")
    parameters = data["parameters"]
    assert isinstance(parameters, dict) and parameters
    for key, value in parameters.items():
        assert isinstance(value, (int, float)) and not isinstance(value, bool), key
        assert math.isfinite(value) and value > 0, key
        assert key in description, f"the description does not document parameter {key}"
    used = " ".join(str(e.get("value", "")) for e in data["elements"])
    for key in parameters:
        assert key in used.replace("*", " ").replace("/", " ").replace("(", " ").replace(")", " ").split(), key
    for element in data["elements"]:
        if element["type"] not in ("TF", "GY"):
            assert element.get("domain") in DOMAINS, element


@pytest.mark.parametrize("name", sorted(LIBRARY))
def test_file_loads_as_a_component(name):
    bg = bgt.load(COMPONENTS / f"{name}.yaml")
    data = yaml.safe_load((COMPONENTS / f"{name}.yaml").read_text())
    assert [(p.name, p.at, p.domain, p.power) for p in bg.ports] == [
        (p["name"], p["at"], p["domain"], p["power"]) for p in data["ports"]
    ]
    assert dict(bg.parameters) == data["parameters"]


# -- dc_motor --------------------------------------------------------------------------
DC_MOTOR = """
name: motor_harness
components:
  - {{name: motor, model: dc_motor{override}}}
elements:
  - {{name: E,  type: Se, input: E, domain: electrical}}
  - {{name: TL, type: Se, input: TL, domain: rotational}}
bonds: [[E, motor.v], [motor.shaft, TL]]
outputs: [motor.Jr.f, motor.La.f, motor.shaft.f, motor.shaft.e]
"""


def dc_motor_expected(La, Ra, K, Jr, br):
    """La di/dt = E - Ra i - K w and Jr dw/dt = K i - br w - TL, with i = p_L/La and
    w = p_J/Jr (the load torque TL takes the power the shaft port gives out):
    dp_L/dt = -Ra/La p_L - K/Jr p_J + E, dp_J/dt = K/La p_L - br/Jr p_J - TL.
    Outputs: w, i, the port's flow w and effort TL."""
    A = [[-Ra / La, -K / Jr], [K / La, -br / Jr]]
    B = [[1.0, 0.0], [0.0, -1.0]]
    C = [[0.0, 1 / Jr], [1 / La, 0.0], [0.0, 1 / Jr], [0.0, 0.0]]
    D = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]
    return A, B, C, D


def test_dc_motor_defaults_are_the_tilt_motor():
    bg = bgt.loads(DC_MOTOR.format(override=""))
    assert bg.parameters["motor.La"] == 9.35e-3  # the library's, not models/dc_motor.yaml
    A, B, C, D = dc_motor_expected(La=9.35e-3, Ra=17.0, K=0.0436, Jr=1.6e-6, br=1.4e-6)
    assert_matrices(bgt.derive_equations(bg).linearize(), ["motor.La.p", "motor.Jr.p"], ["E", "TL"], A, B,
                    ["motor.Jr.f", "motor.La.f", "motor.shaft.f", "motor.shaft.e"], C, D)
    assert A[0][0] == pytest.approx(-1818.1818181818)  # -17 / 9.35e-3
    assert A[0][1] == pytest.approx(-27250.0)  # -0.0436 / 1.6e-6


def test_dc_motor_parameter_override_changes_the_matrix_as_the_formula_says():
    both = linear(DC_MOTOR.format(override=", parameters: {K: 0.05, Ra: 8.5}"))
    A, B, C, D = dc_motor_expected(La=9.35e-3, Ra=8.5, K=0.05, Jr=1.6e-6, br=1.4e-6)
    assert_matrices(both, ["motor.La.p", "motor.Jr.p"], ["E", "TL"], A, B,
                    ["motor.Jr.f", "motor.La.f", "motor.shaft.f", "motor.shaft.e"], C, D)
    # the electrical rate -Ra/La halves with Ra; the coupling K/La follows K
    lin = both[0]
    assert lin.A[lin.states.index("motor.La.p"), lin.states.index("motor.La.p")] == pytest.approx(-8.5 / 9.35e-3)
    assert lin.A[lin.states.index("motor.Jr.p"), lin.states.index("motor.La.p")] == pytest.approx(0.05 / 9.35e-3)


# -- gear_pair -------------------------------------------------------------------------
GEAR = """
name: gear_harness
components:
  - {{name: gear, model: gear_pair{override}}}
elements:
  - {{name: T,  type: Se, input: T, domain: rotational}}
  - {{name: Jl, type: "1", domain: rotational}}
  - {{name: Il, type: I, value: 0.01, domain: rotational}}
  - {{name: bl, type: R, value: 0.02, domain: rotational}}
bonds: [[T, gear.in], [gear.out, Jl], [Jl, Il], [Jl, bl]]
outputs: [gear.out.f, gear.out.e, Il.f]
"""


@pytest.mark.parametrize("n", [None, 0.5, 4.0])
def test_gear_pair(n):
    """TF, bond a from T, bond b to the load: e_a = n e_b, so the output torque is T/n,
    and f_b = n f_a. Load: dp/dt = T/n - bl p/Il. Outputs: the out port's speed p/Il
    and torque T/n, the load speed p/Il."""
    override = "" if n is None else f", parameters: {{n: {n}}}"
    ratio = 1.0 if n is None else n
    Il, bl = 0.01, 0.02
    lin = linear(GEAR.format(override=override))
    assert_matrices(lin, ["Il.p"], ["T"], [[-bl / Il]], [[1 / ratio]],
                    ["gear.out.f", "gear.out.e", "Il.f"], [[1 / Il], [0.0], [1 / Il]], [[0.0], [1 / ratio], [0.0]])


# -- gear_pair_compliant ---------------------------------------------------------------
GEAR_COMPLIANT = """
name: compliant_gear_harness
components:
  - {{name: gear, model: gear_pair_compliant{override}}}
elements:
  - {{name: W,  type: Sf, input: W, domain: rotational}}
  - {{name: Jl, type: "1", domain: rotational}}
  - {{name: Il, type: I, value: 0.01, domain: rotational}}
  - {{name: bl, type: R, value: 0.02, domain: rotational}}
bonds: [[W, gear.in], [gear.out, Jl], [Jl, Il], [Jl, bl]]
outputs: [gear.Ck.e, gear.c.e, gear.out.f]
"""


@pytest.mark.parametrize("override", [{}, {"n": 2.0, "k": 400.0}])
def test_gear_pair_compliant(override):
    """Input speed W; the mesh turns at n W; the load speed is w = p/Il; the mesh
    deflection rate is dq/dt = n W - p/Il; the mesh torque T = k q + c (n W - p/Il)
    drives the load: dp/dt = k q + c n W - (c + bl) p/Il. Outputs: spring torque
    k q, damper torque c (n W - p/Il), output speed p/Il."""
    values = {**defaults("gear_pair_compliant"), **override}
    n, k, c = values["n"], values["k"], values["c"]
    Il, bl = 0.01, 0.02
    text = ", parameters: {" + ", ".join(f"{a}: {b}" for a, b in override.items()) + "}" if override else ""
    lin = linear(GEAR_COMPLIANT.format(override=text))
    A = [[0.0, -1 / Il], [k, -(c + bl) / Il]]
    B = [[n], [c * n]]
    C = [[k, 0.0], [0.0, -c / Il], [0.0, 1 / Il]]
    D = [[0.0], [c * n], [0.0]]
    assert_matrices(lin, ["gear.Ck.q", "Il.p"], ["W"], A, B, ["gear.Ck.e", "gear.c.e", "gear.out.f"], C, D)


# -- belt_drive ------------------------------------------------------------------------
BELT = """
name: belt_harness
components:
  - {name: belt, model: belt_drive}
elements:
  - {name: T,  type: Se, input: T, domain: rotational}
  - {name: J1, type: "1", domain: rotational}
  - {name: I1, type: I, value: 1.0e-4, domain: rotational}
  - {name: J2, type: "1", domain: rotational}
  - {name: I2, type: I, value: 0.005, domain: rotational}
  - {name: b2, type: R, value: 0.003, domain: rotational}
bonds: [[T, J1], [J1, I1], [J1, belt.in], [belt.out, J2], [J2, I2], [J2, b2]]
outputs: [belt.R.f, belt.out.f, belt.R.e]
"""


def test_belt_drive():
    """Driving pulley w1 = p1/I1, driven pulley w2 = p2/I2; the TF gives the belt side
    of the pulley the speed w2/n, so R sees the slip w1 - w2/n and the belt torque is
    T_b = R (w1 - w2/n); the driven pulley gets T_b/n (e_a = n e_b):
    dp1/dt = T - R p1/I1 + R p2/(n I2),
    dp2/dt = R p1/(n I1) - (R/n^2 + b2) p2/I2."""
    R, n = defaults("belt_drive")["R"], defaults("belt_drive")["n"]
    assert (R, n) == (0.002, 0.02778)
    I1, I2, b2 = 1.0e-4, 0.005, 0.003
    A = [[-R / I1, R / (n * I2)], [R / (n * I1), -(R / n**2 + b2) / I2]]
    B = [[1.0], [0.0]]
    C = [[1 / I1, -1 / (n * I2)], [0.0, 1 / I2], [R / I1, -R / (n * I2)]]
    D = [[0.0], [0.0], [0.0]]
    assert_matrices(linear(BELT), ["I1.p", "I2.p"], ["T"], A, B, ["belt.R.f", "belt.out.f", "belt.R.e"], C, D)


# -- belt_drive_compliant --------------------------------------------------------------
BELT_COMPLIANT = """
name: elastic_belt_harness
components:
  - {name: belt, model: belt_drive_compliant}
elements:
  - {name: W,  type: Sf, input: W, domain: rotational}
  - {name: Jl, type: "1", domain: rotational}
  - {name: Il, type: I, value: 0.005, domain: rotational}
  - {name: bl, type: R, value: 0.003, domain: rotational}
bonds: [[W, belt.in], [belt.out, Jl], [Jl, Il], [Jl, bl]]
outputs: [belt.Ck.e, belt.c.f, belt.out.f]
"""


def test_belt_drive_compliant():
    """Driving pulley speed W; driven pulley w = p/Il, whose belt side turns at w/n;
    stretch rate dq/dt = W - p/(n Il); belt torque T_b = k q + c (W - p/(n Il)); the
    driven pulley gets T_b/n: dp/dt = k/n q + c/n W - (c/(n^2 Il) + bl/Il) p."""
    k, c, n = (defaults("belt_drive_compliant")[x] for x in ("k", "c", "n"))
    Il, bl = 0.005, 0.003
    A = [[0.0, -1 / (n * Il)], [k / n, -(c / (n**2 * Il) + bl / Il)]]
    B = [[1.0], [c / n]]
    C = [[k, 0.0], [0.0, -1 / (n * Il)], [0.0, 1 / Il]]
    D = [[0.0], [1.0], [0.0]]
    assert_matrices(linear(BELT_COMPLIANT), ["belt.Ck.q", "Il.p"], ["W"], A, B,
                    ["belt.Ck.e", "belt.c.f", "belt.out.f"], C, D)


# -- flexible_shaft --------------------------------------------------------------------
SHAFT = """
name: two_inertias_on_a_flexible_shaft
components:
  - {{name: shaft, model: flexible_shaft{override}}}
elements:
  - {{name: T,  type: Se, input: T, domain: rotational}}
  - {{name: J1, type: "1", domain: rotational}}
  - {{name: I1, type: I, value: 0.02, domain: rotational}}
  - {{name: J2, type: "1", domain: rotational}}
  - {{name: I2, type: I, value: 0.05, domain: rotational}}
bonds: [[T, J1], [J1, I1], [J1, shaft.in], [shaft.out, J2], [J2, I2]]
outputs: [shaft.Ck.e, shaft.out.f]
"""


@pytest.mark.parametrize("override", [{}, {"k": 250.0}])
def test_flexible_shaft_between_two_inertias(override):
    """w1 = p1/I1, w2 = p2/I2, twist rate dq/dt = w1 - w2, shaft torque
    T_s = k q + c (w1 - w2): dp1/dt = T - T_s, dp2/dt = T_s."""
    values = {**defaults("flexible_shaft"), **override}
    k, c = values["k"], values["c"]
    I1, I2 = 0.02, 0.05
    text = ", parameters: {" + ", ".join(f"{a}: {b}" for a, b in override.items()) + "}" if override else ""
    A = [[-c / I1, -k, c / I2], [1 / I1, 0.0, -1 / I2], [c / I1, k, -c / I2]]
    B = [[1.0], [0.0], [0.0]]
    C = [[0.0, k, 0.0], [0.0, 0.0, 1 / I2]]
    D = [[0.0], [0.0]]
    assert_matrices(linear(SHAFT.format(override=text)), ["I1.p", "shaft.Ck.q", "I2.p"], ["T"], A, B,
                    ["shaft.Ck.e", "shaft.out.f"], C, D)


# -- rotational_load, translational_load, mass -----------------------------------------
ROT_LOAD = """
name: load_harness
components:
  - {{name: load, model: rotational_load{override}}}
elements:
  - {{name: T, type: Se, input: T, domain: rotational}}
bonds: [[T, load.shaft]]
outputs: [load.J.f, load.shaft.f, load.b.e]
"""


@pytest.mark.parametrize("override", [{}, {"J": 0.01}])
def test_rotational_load(override):
    """J dw/dt = T - b w: dp/dt = -b/J p + T; w = p/J; friction torque b p/J."""
    values = {**defaults("rotational_load"), **override}
    J, b = values["J"], values["b"]
    text = ", parameters: {" + ", ".join(f"{a}: {v}" for a, v in override.items()) + "}" if override else ""
    assert_matrices(linear(ROT_LOAD.format(override=text)), ["load.J.p"], ["T"], [[-b / J]], [[1.0]],
                    ["load.J.f", "load.shaft.f", "load.b.e"], [[1 / J], [1 / J], [b / J]], [[0.0], [0.0], [0.0]])


def test_translational_load():
    """m dv/dt = F - c v: dp/dt = -c/m p + F; v = p/m; damper force c p/m."""
    m, c = defaults("translational_load")["m"], defaults("translational_load")["c"]
    text = """
name: pushed_load
components: [{name: load, model: translational_load}]
elements: [{name: F, type: Se, input: F, domain: translational}]
bonds: [[F, load.rod]]
outputs: [load.m.f, load.c.e]
"""
    assert_matrices(linear(text), ["load.m.p"], ["F"], [[-c / m]], [[1.0]],
                    ["load.m.f", "load.c.e"], [[1 / m], [c / m]], [[0.0], [0.0]])


def test_mass_with_override():
    """m dv/dt = F: dp/dt = F; v = p/m (m = 2.5 given by the using model)."""
    text = """
name: pushed_mass
components: [{name: body, model: mass, parameters: {m: 2.5}}]
elements: [{name: F, type: Se, input: F, domain: translational}]
bonds: [[F, body.contact]]
outputs: [body.m.f, body.contact.e]
"""
    assert_matrices(linear(text), ["body.m.p"], ["F"], [[0.0]], [[1.0]],
                    ["body.m.f", "body.contact.e"], [[1 / 2.5], [0.0]], [[0.0], [1.0]])


# -- spring_damper ---------------------------------------------------------------------
def test_spring_damper_drives_a_mass():
    """Velocity V at end a, a mass m at end b: the compression rate is
    dq/dt = V - p/m, the force F = k q + c (V - p/m) pushes the mass:
    dp/dt = k q - c/m p + c V. Outputs: the spring force k q, the damper force,
    the mass velocity."""
    k, c = defaults("spring_damper")["k"], defaults("spring_damper")["c"]
    m = 4.0
    text = """
name: spring_damper_harness
components:
  - {name: sd, model: spring_damper}
  - {name: body, model: mass, parameters: {m: 4.0}}
elements: [{name: V, type: Sf, input: V, domain: translational}]
bonds: [[V, sd.a], [sd.b, body.contact]]
outputs: [sd.Ck.e, sd.c.e, body.m.f]
"""
    A = [[0.0, -1 / m], [k, -c / m]]
    B = [[1.0], [c]]
    C = [[k, 0.0], [0.0, -c / m], [0.0, 1 / m]]
    D = [[0.0], [c], [0.0]]
    assert_matrices(linear(text), ["sd.Ck.q", "body.m.p"], ["V"], A, B, ["sd.Ck.e", "sd.c.e", "body.m.f"], C, D)


# -- rlc_stage -------------------------------------------------------------------------
def test_rlc_stage_into_a_resistor():
    """L di/dt = u - R i - q/C, dq/dt = i - q/(C RL), i = pL/L:
    A = [[-R/L, -1/C], [1/L, -1/(C RL)]]; outputs v_C = q/C, i, i_out = q/(C RL)."""
    R, L, C_ = (defaults("rlc_stage")[x] for x in ("R", "L", "C"))
    RL = 50.0
    text = """
name: rlc_harness
components: [{name: st, model: rlc_stage}]
elements:
  - {name: u,  type: Se, input: u, domain: electrical}
  - {name: RL, type: R, value: 50.0, domain: electrical}
bonds: [[u, st.in], [st.out, RL]]
outputs: [st.C.e, st.L.f, st.out.f]
"""
    A = [[-R / L, -1 / C_], [1 / L, -1 / (C_ * RL)]]
    B = [[1.0], [0.0]]
    C = [[0.0, 1 / C_], [1 / L, 0.0], [0.0, 1 / (C_ * RL)]]
    D = [[0.0], [0.0], [0.0]]
    assert_matrices(linear(text), ["st.L.p", "st.C.q"], ["u"], A, B, ["st.C.e", "st.L.f", "st.out.f"], C, D)


def test_two_rlc_stages_in_cascade():
    """Stage 1 (defaults) feeds stage 2 (R 2, L 2e-3), which feeds RL:
    dp1 = u - R1 p1/L1 - q1/C1, dq1 = p1/L1 - p2/L2,
    dp2 = q1/C1 - R2 p2/L2 - q2/C2, dq2 = p2/L2 - q2/(C2 RL)."""
    R1, L1, C1 = (defaults("rlc_stage")[x] for x in ("R", "L", "C"))
    R2, L2, C2 = 2.0, 2.0e-3, C1
    RL = 50.0
    text = """
name: two_stages
components:
  - {name: s1, model: rlc_stage}
  - {name: s2, model: rlc_stage, parameters: {R: 2.0, L: 2.0e-3}}
elements:
  - {name: u,  type: Se, input: u, domain: electrical}
  - {name: RL, type: R, value: 50.0, domain: electrical}
bonds: [[u, s1.in], [s1.out, s2.in], [s2.out, RL]]
outputs: [s2.C.e]
"""
    A = [
        [-R1 / L1, -1 / C1, 0.0, 0.0],
        [1 / L1, 0.0, -1 / L2, 0.0],
        [0.0, 1 / C1, -R2 / L2, -1 / C2],
        [0.0, 0.0, 1 / L2, -1 / (C2 * RL)],
    ]
    B = [[1.0], [0.0], [0.0], [0.0]]
    assert_matrices(linear(text), ["s1.L.p", "s1.C.q", "s2.L.p", "s2.C.q"], ["u"], A, B,
                    ["s2.C.e"], [[0.0, 0.0, 0.0, 1 / C2]], [[0.0]])


# -- transmission_line_segment ---------------------------------------------------------
@pytest.mark.parametrize("segments", [1, 3])
def test_transmission_line_segments_into_a_resistor(segments):
    """Segment j (1..N): L dI_j/dt = v_(j-1) - R I_j - v_j, C dv_j/dt = I_j - G v_j - I_(j+1),
    v_0 = u and I_(N+1) = v_N / RL, with I_j = p_j/L and v_j = q_j/C."""
    R, L, C_, G = (defaults("transmission_line_segment")[x] for x in ("R", "L", "C", "G"))
    RL = 50.0
    names = [f"s{j}" for j in range(1, segments + 1)]
    components = "\n".join(f"  - {{name: {s}, model: transmission_line_segment}}" for s in names)
    chain = ", ".join(f"[{a}.out, {b}.in]" for a, b in itertools.pairwise(names))
    bonds = f"[u, {names[0]}.in], " + (chain + ", " if chain else "") + f"[{names[-1]}.out, RL]"
    text = f"""
name: line
components:
{components}
elements:
  - {{name: u,  type: Se, input: u, domain: electrical}}
  - {{name: RL, type: R, value: {RL}, domain: electrical}}
bonds: [{bonds}]
outputs: [{names[-1]}.C.e]
"""
    states = [x for s in names for x in (f"{s}.L.p", f"{s}.C.q")]
    N = len(states)
    A = np.zeros((N, N))
    for j in range(segments):
        p, q = 2 * j, 2 * j + 1
        A[p, p] = -R / L
        A[p, q] = -1 / C_
        if j > 0:
            A[p, q - 2] = 1 / C_  # v_(j-1)
        A[q, p] = 1 / L
        A[q, q] = -G / C_
        if j < segments - 1:
            A[q, p + 2] = -1 / L  # I_(j+1)
        else:
            A[q, q] += -1 / (C_ * RL)
    B = np.zeros((N, 1))
    B[0, 0] = 1.0
    C = np.zeros((1, N))
    C[0, N - 1] = 1 / C_
    assert_matrices(linear(text), states, ["u"], A, B, [f"{names[-1]}.C.e"], C, [[0.0]])


# -- hydraulic_tank, pipe ---------------------------------------------------------------
TANK = """
name: tank_harness
components:
  - {{name: tank, model: hydraulic_tank{override}}}
elements:
  - {{name: Q,  type: Sf, input: Q, domain: hydraulic}}
  - {{name: J0, type: "0", domain: hydraulic}}
  - {{name: Rd, type: R, value: 1.0e+4, domain: hydraulic}}
bonds: [[Q, J0], [J0, tank.fluid], [J0, Rd]]
outputs: [tank.Ct.e, Rd.f]
"""


@pytest.mark.parametrize("override", [{}, {"A": 2.0}])
def test_hydraulic_tank_with_a_drain(override):
    """Volume V = Ct.q, pressure P = V/Ct = rho g V/A, drain flow P/Rd:
    dV/dt = Q - rho g/(A Rd) V. A twice as large halves the decay rate."""
    values = {**defaults("hydraulic_tank"), **override}
    A_, rho, g = values["A"], values["rho"], values["g"]
    Rd = 1.0e4
    text = ", parameters: {" + ", ".join(f"{a}: {v}" for a, v in override.items()) + "}" if override else ""
    assert_matrices(linear(TANK.format(override=text)), ["tank.Ct.q"], ["Q"], [[-rho * g / (A_ * Rd)]], [[1.0]],
                    ["tank.Ct.e", "Rd.f"], [[rho * g / A_], [rho * g / (A_ * Rd)]], [[0.0], [0.0]])


def test_pipe_between_two_pressures():
    """(rho l/a) dQ/dt = P1 - P2 - Rf Q: dp/dt = -Rf a/(rho l) p + P1 - P2; Q = p a/(rho l)."""
    rho, length, a, Rf = (defaults("pipe")[x] for x in ("rho", "l", "a", "Rf"))
    inertance = rho * length / a
    text = """
name: pipe_harness
components: [{name: pipe, model: pipe}]
elements:
  - {name: P1, type: Se, input: P1, domain: hydraulic}
  - {name: P2, type: Se, input: P2, domain: hydraulic}
bonds: [[P1, pipe.in], [pipe.out, P2]]
outputs: [pipe.If.f, pipe.Rf.e]
"""
    assert_matrices(linear(text), ["pipe.If.p"], ["P1", "P2"], [[-Rf / inertance]], [[1.0, -1.0]],
                    ["pipe.If.f", "pipe.Rf.e"], [[1 / inertance], [Rf / inertance]], [[0.0, 0.0], [0.0, 0.0]])


def test_pipe_fills_a_tank():
    """Pressure P1 drives the pipe into the tank: dp/dt = P1 - Rf p/If - V/Ct,
    dV/dt = p/If, with If = rho l/a and Ct = A/(rho g)."""
    rho, length, a, Rf = (defaults("pipe")[x] for x in ("rho", "l", "a", "Rf"))
    t = defaults("hydraulic_tank")
    inertance = rho * length / a
    Ct = t["A"] / (t["rho"] * t["g"])
    text = """
name: pipe_into_tank
components:
  - {name: pipe, model: pipe}
  - {name: tank, model: hydraulic_tank}
elements: [{name: P1, type: Se, input: P1, domain: hydraulic}]
bonds: [[P1, pipe.in], [pipe.out, tank.fluid]]
outputs: [tank.Ct.e]
"""
    A = [[-Rf / inertance, -1 / Ct], [1 / inertance, 0.0]]
    assert_matrices(linear(text), ["pipe.If.p", "tank.Ct.q"], ["P1"], A, [[1.0], [0.0]],
                    ["tank.Ct.e"], [[0.0, 1 / Ct]], [[0.0]])


# -- hydraulic_cylinder ----------------------------------------------------------------
def test_hydraulic_cylinder_under_pressure():
    """Pressure P on the fluid port: the piston (TF 1/A: P = F/A, v = Q/A) pushes a load
    m = 10, c = 50 with F = A P: dp/dt = A P - c p/m. The flow into the cylinder is the
    leakage plus the swept volume: Q = P/Rl + A p/m (Rl = 1e9 given)."""
    A_ = defaults("hydraulic_cylinder")["A"]
    Rl, m, c = 1.0e9, 10.0, 50.0
    text = """
name: cylinder_harness
components:
  - {name: cyl, model: hydraulic_cylinder, parameters: {Rl: 1.0e+9}}
  - {name: load, model: translational_load, parameters: {m: 10.0, c: 50.0}}
elements: [{name: P, type: Se, input: P, domain: hydraulic}]
bonds: [[P, cyl.fluid], [cyl.rod, load.rod]]
outputs: [cyl.fluid.f, cyl.Rl.f, cyl.rod.e, load.m.f]
"""
    C = [[A_ / m], [0.0], [0.0], [1 / m]]
    D = [[1 / Rl], [1 / Rl], [A_], [0.0]]
    assert_matrices(linear(text), ["load.m.p"], ["P"], [[-c / m]], [[A_]],
                    ["cyl.fluid.f", "cyl.Rl.f", "cyl.rod.e", "load.m.f"], C, D)


def test_hydraulic_cylinder_fed_by_a_flow():
    """Flow Q into the fluid port, a mass m = 10 on the rod: the leakage takes
    Q - A v, so P = Rl (Q - A p/m) and dp/dt = A P = A Rl Q - A^2 Rl p/m."""
    A_ = defaults("hydraulic_cylinder")["A"]
    Rl, m = 1.0e9, 10.0
    text = """
name: cylinder_flow_harness
components:
  - {name: cyl, model: hydraulic_cylinder, parameters: {Rl: 1.0e+9}}
  - {name: body, model: mass, parameters: {m: 10.0}}
elements: [{name: Q, type: Sf, input: Q, domain: hydraulic}]
bonds: [[Q, cyl.fluid], [cyl.rod, body.contact]]
outputs: [cyl.fluid.e]
"""
    assert_matrices(linear(text), ["body.m.p"], ["Q"], [[-A_**2 * Rl / m]], [[A_ * Rl]],
                    ["cyl.fluid.e"], [[-Rl * A_ / m]], [[Rl]])


# -- thermal_rc_node -------------------------------------------------------------------
def test_thermal_node_to_ambient():
    """Heat Qh into the node, ambient temperature Ta beyond R: T = q/C,
    dq/dt = Qh - (q/C - Ta)/R."""
    C_, R = defaults("thermal_rc_node")["C"], defaults("thermal_rc_node")["R"]
    text = """
name: thermal_harness
components: [{name: node, model: thermal_rc_node}]
elements:
  - {name: Qh, type: Sf, input: Qh, domain: thermal}
  - {name: Ta, type: Se, input: Ta, domain: thermal}
bonds: [[Qh, node.in], [node.out, Ta]]
outputs: [node.C.e, node.R.f]
"""
    assert_matrices(linear(text), ["node.C.q"], ["Qh", "Ta"], [[-1 / (R * C_)]], [[1.0, 1 / R]],
                    ["node.C.e", "node.R.f"], [[1 / C_], [1 / (R * C_)]], [[0.0, 0.0], [0.0, -1 / R]])


def test_two_thermal_nodes_in_cascade():
    """dq1/dt = Qh - (T1 - T2)/R1, dq2/dt = (T1 - T2)/R1 - (T2 - Ta)/R2,
    T1 = q1/C1, T2 = q2/C2 (node 2: C 50, R 2)."""
    C1, R1 = defaults("thermal_rc_node")["C"], defaults("thermal_rc_node")["R"]
    C2, R2 = 50.0, 2.0
    text = """
name: wall
components:
  - {name: n1, model: thermal_rc_node}
  - {name: n2, model: thermal_rc_node, parameters: {C: 50.0, R: 2.0}}
elements:
  - {name: Qh, type: Sf, input: Qh, domain: thermal}
  - {name: Ta, type: Se, input: Ta, domain: thermal}
bonds: [[Qh, n1.in], [n1.out, n2.in], [n2.out, Ta]]
outputs: [n2.C.e]
"""
    A = [[-1 / (R1 * C1), 1 / (R1 * C2)], [1 / (R1 * C1), -1 / (R1 * C2) - 1 / (R2 * C2)]]
    B = [[1.0, 0.0], [0.0, 1 / R2]]
    assert_matrices(linear(text), ["n1.C.q", "n2.C.q"], ["Qh", "Ta"], A, B, ["n2.C.e"], [[0.0, 1 / C2]], [[0.0, 0.0]])


# -- the tilt mechanism from the library -----------------------------------------------
TILT_FROM_PARTS = """
name: tilt_from_parts
components:
  - {name: motor, model: dc_motor}
  - {name: gear,  model: gear_pair}
  - {name: belt,  model: belt_drive}
  - {name: load,  model: rotational_load}
elements:
  - {name: E, type: Se, input: E, domain: electrical}
bonds: [[E, motor.v], [motor.shaft, gear.in], [gear.out, belt.in], [belt.out, load.shaft]]
outputs: [load.J.f]
"""
TILT_NAMES = {  # the parts' flat names -> the names of models/tilt_mechanism.yaml
    "E": "E", "motor.Je": "Je", "motor.La": "I2", "motor.Ra": "R3", "motor.K": "K", "motor.Jm": "Jm",
    "motor.Jr": "I8", "motor.br": "R9", "gear.n": "m1", "belt.Jb": "Jb", "belt.R": "R12", "belt.n": "m2",
    "load.Jw": "Jl", "load.J": "I15", "load.b": "R16",
}


def test_tilt_parts_reproduce_the_bonds_of_tilt_mechanism():
    parts = bgt.loads(TILT_FROM_PARTS)
    tilt = bgt.load(ROOT / "models" / "tilt_mechanism.yaml")
    assert {TILT_NAMES[e.name]: e.kind for e in parts.elements} == {e.name: e.kind for e in tilt.elements}
    assert {(TILT_NAMES[b.tail], TILT_NAMES[b.head]) for b in parts.bonds} == {(b.tail, b.head) for b in tilt.bonds}


def test_tilt_parts_give_the_tilt_matrices():
    """i = p2/I2, w = p8/I8, wl = p15/I15; belt torque T_b = R12 (m1 w - wl/m2):
    dp2 = E - R3 i - K w, dp8 = K i - R9 w - m1 T_b, dp15 = T_b/m2 - R16 wl.
    The same numbers come from models/tilt_mechanism.yaml."""
    I2, R3, K, I8, R9 = 9.35e-3, 17.0, 0.0436, 1.6e-6, 1.4e-6  # Table II of the tilt-mechanism paper
    m1, R12, m2, I15, R16 = 1.0, 0.002, 0.02778, 0.0056, 0.00305
    A = [
        [-R3 / I2, -K / I8, 0.0],
        [K / I2, -(R9 + m1**2 * R12) / I8, m1 * R12 / (m2 * I15)],
        [0.0, m1 * R12 / (m2 * I8), -(R12 / m2**2 + R16) / I15],
    ]
    B = [[1.0], [0.0], [0.0]]
    C = [[0.0, 0.0, 1 / I15]]
    states = ["motor.La.p", "motor.Jr.p", "load.J.p"]
    parts = linear(TILT_FROM_PARTS)
    assert_matrices(parts, states, ["E"], A, B, ["load.J.f"], C, [[0.0]])
    tilt = bgt.derive_equations(bgt.load(ROOT / "models" / "tilt_mechanism.yaml")).linearize()
    assert_matrices(tilt, ["I2.p", "I8.p", "I15.p"], ["E"], A, B, ["I15.f"], C, [[0.0]])


# -- references, port variables and parameters in outputs -------------------------------
def test_a_component_given_by_a_path_relative_to_the_model(tmp_path):
    """The rotational load copied beside the model, with J = 0.01: dp/dt = T - b p/J."""
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "rotational_load.yaml").write_text((COMPONENTS / "rotational_load.yaml").read_text())
    text = ROT_LOAD.format(override=", parameters: {J: 0.01}").replace("model: rotational_load",
                                                                       "model: parts/rotational_load.yaml")
    b = defaults("rotational_load")["b"]
    lin = linear(text, path=str(tmp_path / "harness.yaml"))
    assert_matrices(lin, ["load.J.p"], ["T"], [[-b / 0.01]], [[1.0]], ["load.J.f"], [[1 / 0.01]], [[0.0]])


def gear_and_load_from_python(n):
    from bondgraph import library

    bg = bgt.BondGraph("gear_and_load").add("T", "Se", input="T", domain="rotational")
    bg.add_component("gear", library.component("gear_pair"), parameters={"n": n})
    bg.add_component("load", library.component("rotational_load"))
    bg.connect("T", "gear.in")
    bg.connect("gear.out", "load.shaft")
    return bg


def test_port_variables_and_component_parameters_in_outputs_from_python():
    """Through the gear (n = 0.5) the input shaft turns at w/n, w = p/J the load speed;
    load.J.p/load.J is w again and load.b*load.J.f the friction torque b w."""
    J, b = defaults("rotational_load")["J"], defaults("rotational_load")["b"]
    n = 0.5
    outputs = ["gear.in.f", "gear.out.f", "load.J.p/load.J", "load.b*load.J.f"]
    lin = bgt.derive_equations(gear_and_load_from_python(n), outputs=outputs).linearize()
    assert_matrices(lin, ["load.J.p"], ["T"], [[-b / J]], [[1 / n]], outputs,
                    [[1 / (n * J)], [1 / J], [1 / J], [b / J]], [[0.0]] * 4)


def test_output_on_an_in_port_in_a_model_file():
    """The gear harness (n = 0.5) read from a file: the input shaft turns at
    gear.in.f = w/n = p/(n Il), and an expression may read it too."""
    text = GEAR.format(override=", parameters: {n: 0.5}").replace("outputs: [gear.out.f, gear.out.e, Il.f]",
                                                                  'outputs: [gear.in.f, "2*gear.in.f"]')
    Il, bl = 0.01, 0.02
    assert_matrices(linear(text), ["Il.p"], ["T"], [[-bl / Il]], [[1 / 0.5]], ["gear.in.f", "2*gear.in.f"],
                    [[1 / (0.5 * Il)], [2 / (0.5 * Il)]], [[0.0], [0.0]])


def test_tank_level_output_in_a_model_file():
    """The level h = V/A of the tank (A = 2 given): C = 1/A."""
    text = TANK.format(override=", parameters: {A: 2.0}").replace("outputs: [tank.Ct.e, Rd.f]",
                                                                  'outputs: ["tank.Ct.q/tank.A"]')
    lin = linear(text)
    rho, g = defaults("hydraulic_tank")["rho"], defaults("hydraulic_tank")["g"]
    assert_matrices(lin, ["tank.Ct.q"], ["Q"], [[-rho * g / (2.0 * 1.0e4)]], [[1.0]],
                    ["tank.Ct.q/tank.A"], [[1 / 2.0]], [[0.0]])


def test_tank_level_output_from_python():
    """h = V/A with the library tank's A = 1 (and rho g V/A the pressure)."""
    from bondgraph import library

    t = defaults("hydraulic_tank")
    bg = bgt.BondGraph("filling").add("Q", "Sf", input="Q", domain="hydraulic")
    bg.add_component("tank", library.component("hydraulic_tank"), parameters={"A": 2.0})
    bg.connect("Q", "tank.fluid")
    outputs = ["tank.Ct.q/tank.A", "tank.fluid.e"]
    lin = bgt.derive_equations(bg, outputs=outputs).linearize()
    assert_matrices(lin, ["tank.Ct.q"], ["Q"], [[0.0]], [[1.0]], outputs,
                    [[1 / 2.0], [t["rho"] * t["g"] / 2.0]], [[0.0], [0.0]])
