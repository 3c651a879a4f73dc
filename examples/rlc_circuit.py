"""A series RLC circuit built in Python: causality, equations, LaTeX, step response.

Run: python examples/rlc_circuit.py
"""

import bondgraph as bgt


def build() -> bgt.BondGraph:
    bg = bgt.BondGraph("rlc", description="series RLC circuit")
    bg.add("V", "Se", input="u_V").add("J", "1")
    bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5).add("C1", "C", value=0.1)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bg.set_outputs(["C1.e", "L1.f"])


def main() -> dict[str, float]:
    bg = build()
    causality = bgt.assign_causality(bg)
    print(causality.summary())
    eqs = bgt.derive_equations(bg)
    print(eqs.latex())
    lin = eqs.linearize()
    print("eigenvalues:", lin.eigenvalues())
    metrics = bgt.step_metrics(lin, input="u_V", output="C1.e")
    print(f"capacitor voltage step: overshoot {metrics.overshoot:.2f} %, settling {metrics.settling_time:.3f} s")
    result = bgt.simulate(eqs, 5.0, u={"u_V": 1.0})
    print(f"v_C(5 s) = {result['C1.e'][-1]:.6f} V")
    return {"overshoot": metrics.overshoot, "final": float(result["C1.e"][-1])}


if __name__ == "__main__":
    main()
