"""A quarter-car suspension read from its model file: modes and a road bump.

Run: python examples/quarter_car.py
"""

import numpy as np

import bondgraph as bgt


def main() -> dict[str, float]:
    bg = bgt.load_model("quarter_car")
    eqs = bgt.derive_equations(bg, outputs=["ms.f", "Cs.e"])
    lin = eqs.linearize()
    report = bgt.stability(lin)
    print(eqs.report())
    for z, zeta in zip(report.eigenvalues, report.damping_ratios):
        print(f"mode {z:.3f}  ({abs(z.imag) / (2 * np.pi):.2f} Hz, damping {zeta:.3f})")
    # a 5 cm bump taken at 1 m/s road rise for 0.05 s
    result = bgt.simulate(eqs, 3.0, u={"u_vr": "heaviside(t) - heaviside(t - 0.05)"})
    peak = float(np.max(np.abs(result["ms.f"])))
    print(f"peak body velocity {peak:.4f} m/s, method {result.method}")
    return {"wheel_hop_hz": float(max(abs(report.eigenvalues.imag)) / (2 * np.pi)), "peak": peak}


if __name__ == "__main__":
    main()
