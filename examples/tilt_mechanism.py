"""The camera tilt mechanism: the paper's bond graph and the single-gyrator motor.

Run: python examples/tilt_mechanism.py
"""

import bondgraph as bgt


def main() -> dict[str, object]:
    found: dict[str, object] = {}
    for name in ("tilt_mechanism_paper", "tilt_mechanism", "tilt_mechanism_rigid"):
        eqs = bgt.derive_equations(bgt.load_model(name), coordinates="coenergy")
        lin = eqs.linearize()
        print(f"{name}: states {', '.join(eqs.states)}")
        print(eqs.latex(matrices=False))
        print("  eigenvalues:", ", ".join(f"{z:.4f}" for z in lin.eigenvalues()))
        print("  equilibrium:", bgt.stability(lin).classification)
        found[name] = lin.eigenvalues()
    plant = bgt.derive_equations(bgt.load_model("tilt_mechanism"))
    loop = bgt.closed_loop(plant, bgt.pd_controller(13.076, 12.0), integrate_output=True)
    metrics = bgt.step_metrics(loop)
    print(f"PD position loop: settling {metrics.settling_time:.4f} s, overshoot {metrics.overshoot:.3f} %")
    found["pd_settling"] = metrics.settling_time
    return found


if __name__ == "__main__":
    main()
