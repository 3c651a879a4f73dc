"""Re-derivation of every number in the tilt-mechanism paper
(Sarwar, Malik, Sarwar, "Modelling, stability analysis and dynamic response of
a multi-domain mechatronic system") from the paper's own equations.

Run:  python docs/tilt_paper_analysis.py
Needs numpy, scipy, python-control, and bondgraph for the paper's printed
numbers only (bondgraph.tilt.constants); the model matrices are written out
by hand below, from the paper's printed formulas, and no bond-graph engine
is used.

Closed loops (figs. 5, 7, 12, 14): reference theta_i and measured theta_o are
both scaled by K_theta, the error is amplified by the controller C(s) = K or
K (s + 12) and drives the motor voltage E.  Plant: E -> theta_o = (1/s) w_o.
The closed loop is T = K_theta C G / (1 + K_theta C G); K_theta only enters
through the product K_theta*K (the "loop gain g").

Sign/causality conventions of the hand derivations:
  * GY, bond a in, bond b out, modulus r:  e_a = r f_b,  e_b = r f_a
  * TF, bond a in, bond b out, modulus m:  e_a = m e_b,  f_b = m f_a
  * I: dp/dt = e, f = p/I;   R: e = R f
With them, eqs. (10)-(16) give exactly the printed (17)-(19): with
f2=f3=f4=f6=i, f5=f7=f8=f9=f10=w, f14=f15=f16,
  dp2  = E - R3 i + (r2 - r1) w                                          (17)
  dp8  = (r1 - r2) i - (R9 + m1^2 R12) w + (m1 R12/m2) f15                (18)
  dp15 = (m1 R12/m2) w - (R12/m2^2 + R16) f15                             (19)
so with r2 = -r1 the electro-mechanical coupling (r2 - r1) = -2*0.0436: the
motor constant counts twice.
"""
import itertools
import warnings

import control as ct
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from bondgraph.tilt import constants as paper

np.set_printoptions(precision=10, linewidth=120)
s = ct.tf("s")

# ---------------------------------------------------------------------------
# The paper's numbers (printed in the paper; bondgraph.tilt.constants says where)
# ---------------------------------------------------------------------------
TABLE_I = dict(paper.TABLE_I)
TABLE_II = dict(paper.TABLE_II)
J_E, F_V, N_TOTAL = paper.J_E, paper.F_V, paper.N_PRINTED
N1N2 = TABLE_I["N1"] * TABLE_I["N2"]          # 36.00009: the printed 36.0009 drops a 0
CONVENTIONAL = dict(TABLE_I, Je=J_E, fv=F_V, N=N_TOTAL)
PAPER_EIG_CONVENTIONAL = paper.EIGENVALUES_CONVENTIONAL
K_GAIN, K_PD_HIGH = paper.K_GAIN, paper.K_HIGH
K_MOTOR = TABLE_I["Kt"]                         # the physical DC motor: one gyrator
PAPER_METRICS = {
    name: {"Ts": ts, "Tp": tp, "OS": os_, "K": gain}
    for name, key, gain in (("conventional_gain", "conventional_gain", K_GAIN),
                            ("conventional_pd", "conventional_pd", K_GAIN),
                            ("bond_graph_gain", "bond_graph_gain", K_GAIN),
                            ("bond_graph_pd_K13", "bond_graph_pd", K_GAIN),
                            ("bond_graph_pd_K130", "bond_graph_pd_high", K_PD_HIGH))
    for ts, tp, os_ in [paper.PAPER_STEP[key]]
}


# The matrices of the paper's equations, written out by hand (bondgraph.tilt.reference).
from bondgraph.tilt.reference import (  # noqa: E402
    paper_A,
    paper_B,
    paper_B_as_printed,
    paper_C,
    paper_A_energy,
    paper_B_energy,
    paper_C_energy,
    single_gy_A,
    single_gy_B,
    single_gy_A_energy,
    single_gy_B_energy,
    rigid_belt_params,
    rigid_belt_A_energy,
    rigid_belt_B_energy,
    rigid_belt_A,
    rigid_belt_B,
    rigid_belt_charpoly,
    conventional_A,
    conventional_B,
    conventional_C,
    conventional_charpoly,
    paper_charpoly,
)

P = TABLE_II
PC = CONVENTIONAL


def rel(a, b):
    """relative error of computed a w.r.t. paper value b"""
    return (a - b) / b


def hdr(t):
    print("\n" + "=" * 78 + "\n" + t + "\n" + "=" * 78)


# ---------------------------------------------------------------------------
# exact step-response metrics (eigen-decomposition of the closed loop)
# ---------------------------------------------------------------------------
def _step_fn(T):
    S = ct.ss(T)
    A, B, C, D = S.A, S.B, S.C, S.D
    lam, V = np.linalg.eig(A)
    cw = (C[0] @ V) * np.linalg.solve(V, B[:, 0])
    yf = float(np.real(np.sum(cw * (-1 / lam)) + D[0, 0]))

    def y(t):
        t = np.atleast_1d(t)[:, None]
        return np.real((np.expm1(lam * t) / lam) @ cw) + D[0, 0]
    return y, yf, lam


def metrics(T, n=200001):
    """Ts (2 % and 5 % bands), peak time, % overshoot of the unit-step response."""
    y, yf, lam = _step_fn(T)
    if np.max(lam.real) >= 0:
        return dict(Ts2=np.inf, Ts5=np.inf, Tp=np.nan, OS=np.inf)
    t = np.linspace(0, 25 / min(abs(lam.real)), n)
    Y = y(t)
    ip = int(np.argmax(Y))
    if 0 < ip < n - 1:
        r = minimize_scalar(lambda tt: -y(tt)[0], bounds=(t[ip - 1], t[ip + 1]),
                            method="bounded", options={"xatol": 1e-12})
        tp, ymax = r.x, -r.fun
    else:
        tp, ymax = np.nan, Y[ip]          # monotonic: no peak
    out = dict(Tp=tp, OS=max(0.0, (ymax - yf) / yf * 100))
    for b, key in ((0.02, "Ts2"), (0.05, "Ts5")):
        idx = np.where(np.abs(Y - yf) > b * abs(yf))[0]
        if len(idx) == 0:
            out[key] = 0.0
            continue
        k = idx[-1]
        out[key] = brentq(lambda tt: abs(y(tt)[0] - yf) - b * abs(yf), t[k], t[k + 1], xtol=1e-13)
    return out


def step_info_ct(T, band):
    """python-control step_info cross-check."""
    lam = ct.poles(T)
    t = np.linspace(0, 25 / min(abs(lam.real)), 250001)
    i = ct.step_info(ct.ss(T), T=t, SettlingTimeThreshold=band)
    return i["SettlingTime"], i["PeakTime"], i["Overshoot"]


def loop(G, C, g=1.0):
    return ct.feedback(g * C * G, 1)


def fmt_m(m):
    tp = "  (none) " if not np.isfinite(m["Tp"]) else "%9.5f" % m["Tp"]
    return "%9.5f %9.5f %s %9.5f" % (m["Ts2"], m["Ts5"], tp, m["OS"])


# ---------------------------------------------------------------------------
# plants E -> theta_o
# ---------------------------------------------------------------------------
def tf_of(A, B, C):
    return ct.ss2tf(ct.ss(A, B, C, 0))


G_conv_w = ct.ss2tf(ct.ss(conventional_A(), conventional_B(), conventional_C(), 0))
# eq. (4) directly, as a cross-check of eq. (7)
G_eq4 = (PC["Kt"] / PC["N"]) / ((PC["L"] * s + PC["R"]) * (PC["Je"] * s + PC["fv"]) + PC["Kt"] * PC["Ke"])
C3 = paper_C()
PLANTS = {
    "conventional (eq.4/7)": G_conv_w / s,
    "bond graph (17)-(20)": tf_of(paper_A(P), paper_B(P), C3) / s,
    "BG with B as printed": tf_of(paper_A(P), paper_B_as_printed(P), C3) / s,
    "single GY (K=0.0436)": tf_of(single_gy_A(P), single_gy_B(P), C3) / s,
    "rigid belt, 2 GY": (P["m1"] * P["m2"]) * tf_of(rigid_belt_A(P, "paper"), rigid_belt_B(P), [[0, 1]]) / s,
    "rigid belt, 1 GY": (P["m1"] * P["m2"]) * tf_of(rigid_belt_A(P, "single"), rigid_belt_B(P), [[0, 1]]) / s,
}
P_inv = dict(P, m2=1 / P["m2"])
PLANTS_M2INV = {
    "2 GY, TF m2 reversed (m2->1/m2)": tf_of(paper_A(P_inv), paper_B(P_inv), C3) / s,
    "1 GY, TF m2 reversed (m2->1/m2)": tf_of(single_gy_A(P_inv), single_gy_B(P_inv), C3) / s,
}
K = K_GAIN
CTRL = {"gain K=13.076": K, "PD 13.076(s+12)": K * (s + 12), "PD 130.76(s+12)": K_PD_HIGH * (s + 12)}
PM = PAPER_METRICS
PAPER_FOR = {
    ("conventional (eq.4/7)", "gain K=13.076"): PM["conventional_gain"],
    ("conventional (eq.4/7)", "PD 13.076(s+12)"): PM["conventional_pd"],
    ("bond graph (17)-(20)", "gain K=13.076"): PM["bond_graph_gain"],
    ("bond graph (17)-(20)", "PD 13.076(s+12)"): PM["bond_graph_pd_K13"],
    ("bond graph (17)-(20)", "PD 130.76(s+12)"): PM["bond_graph_pd_K130"],
}


def main():
    warnings.filterwarnings("ignore")
    # ------------------------------------------------------------------
    hdr("1. Derived constants (Table I/II vs the numbers in the text)")
    N = N1N2
    print("N1*N2                     = %.8f   paper N = %.4f   rel %.3e" % (N, N_TOTAL, rel(N_TOTAL, N)))
    print("1/N1N2                    = %.8f   paper m2 = %.5f  rel %.3e" % (1 / N, P["m2"], rel(P["m2"], 1 / N)))
    print("1/m2                      = %.6f" % (1 / P["m2"]))
    print("R12 + R16                 = %.6f   paper f_v = %.5f" % (P["R12"] + P["R16"], F_V))
    print("fva + R12 + R16           = %.7f" % (TABLE_I["fva"] + P["R12"] + P["R16"]))
    print("fva + R16/N^2 (reflected) = %.6e   (f_v/that = %.1f)" % (TABLE_I["fva"] + P["R16"] / N**2,
                                                                 F_V / (TABLE_I["fva"] + P["R16"] / N**2)))
    Ja, JL, N1, N2 = (TABLE_I[k] for k in ("Ja", "JL", "N1", "N2"))
    print("J_e candidates (paper 9.8204e-4):")
    cands = {"Ja + JL/N^2 (correct reflection)": Ja + JL / N**2, "JL/N2^2": JL / N2**2, "Ja*N1^2": Ja * N1**2,
             "Ja*N^2": Ja * N**2, "JL/N1": JL / N1, "JL/N2": JL / N2, "Ja + JL/N2": Ja + JL / N2,
             "JL/N": JL / N, "Ja*N1^2 + JL/N2^2": Ja * N1**2 + JL / N2**2}
    for k, v in cands.items():
        print("   %-34s = %.6e   rel %+.4e" % (k, v, rel(v, J_E)))
    best = []
    ex = [-2, -1, 0, 1, 2]
    for a, b, c, d in itertools.product(ex, ex, ex, ex):
        for wa in (0, 1):
            v = wa * Ja * N1**a * N2**b + JL * N1**c * N2**d
            best.append((abs(rel(v, J_E)), v, "%d*Ja*N1^%d*N2^%d + JL*N1^%d*N2^%d" % (wa, a, b, c, d)))
    best.sort()
    print("   best of %d power-law combinations:" % len(best))
    for r_, v, name in best[:3]:
        print("   %-34s = %.6e   |rel| %.3e" % (name, v, r_))
    print("   remainder J_e - JL/N2 = %.4e = %.4f * Ja" % (J_E - JL / N2, (J_E - JL / N2) / Ja))
    Jr, Rr = rigid_belt_params(P)
    print("reflected inertia I8 + m2^2 I15 = %.6e (J_e is %.1f x this)" % (Jr, J_E / Jr))
    print("reflected friction R9 + m2^2 R16 = %.6e (f_v is %.1f x this)" % (Rr, F_V / Rr))

    # ------------------------------------------------------------------
    hdr("2. Eigenvalues (10 significant figures)")
    ev = lambda A: np.sort_complex(np.linalg.eigvals(A))
    ec = ev(conventional_A())
    print("conventional eq.(7):", ["%.10g" % e.real for e in ec])
    for e, pv in zip(sorted(ec.real), sorted(PAPER_EIG_CONVENTIONAL)):
        print("   %.10g vs paper %.4f  rel %.2e" % (e, pv, rel(e, pv)))
    eb = ev(paper_A(P))
    print("bond graph (20), Table II:", ["%.10g%+.10gj" % (e.real, e.imag) for e in eb])
    print("   real %.10g vs -1731.09481 rel %.2e; imag %.10g vs 621.5940 rel %.2e; %.10g vs -70.1949 rel %.2e" % (
        eb[0].real, rel(eb[0].real, -1731.09481), abs(eb[0].imag), rel(abs(eb[0].imag), 621.5940),
        eb[2].real, rel(eb[2].real, -70.1949)))
    print("   energy-variable A gives:", ["%.10g%+.10gj" % (e.real, e.imag) for e in ev(paper_A_energy(P))])
    print("   printed cubic (sec 3.2) coefficients:", paper_charpoly(P), " np.poly(A):", np.poly(paper_A(P)))
    es = ev(single_gy_A(P))
    print("single GY K=0.0436:", ["%.10g%+.10gj" % (e.real, e.imag) for e in es])
    print("paper A with (r2-r1) = -0.0436 gives the same:", ["%.10g%+.10gj" % (e.real, e.imag) for e in ev(paper_A(dict(P, r1=0.0218, r2=-0.0218)))])
    for m in ("paper", "single"):
        print("rigid belt (%s): eig %s   charpoly %s" % (m, ["%.10g" % e.real for e in ev(rigid_belt_A_energy(P, m))],
                                                       rigid_belt_charpoly(P, m)))
    print("m2 -> 1/m2, 2 GY:", ["%.6g%+.6gj" % (e.real, e.imag) for e in ev(paper_A(P_inv))])
    print("m2 -> 1/m2, 1 GY:", ["%.6g%+.6gj" % (e.real, e.imag) for e in ev(single_gy_A(P_inv))])

    # ------------------------------------------------------------------
    hdr("3. B matrix: [1/I2;0;0] vs printed [1;I2;0]")
    print("eigenvalues do not involve B.  DC gains E -> f15 (rad/s per V):")
    for name, B in (("[1/I2,0,0]", paper_B(P)), ("[1,I2,0] as printed", paper_B_as_printed(P))):
        A = paper_A(P)
        print("   %-22s %.6e" % (name, float(-(C3 @ np.linalg.solve(A, B))[0, 0])))
    print("   conventional eq.(4) DC gain w_o/V   %.6e" % float(ct.dcgain(G_eq4)))
    print("   eq.(4) vs eq.(7) max coeff. mismatch: %.2e" % np.max(np.abs(
        np.polyval(G_eq4.num[0][0], 1.0) / np.polyval(G_eq4.den[0][0], 1.0)
        - np.polyval(G_conv_w.num[0][0], 1.0) / np.polyval(G_conv_w.den[0][0], 1.0))))
    print("   single GY DC gain E -> f15           %.6e" % float(-(C3 @ np.linalg.solve(single_gy_A(P), single_gy_B(P)))[0, 0]))
    print("   rigid belt 1 GY DC gain E -> f15     %.6e" % (P["m1"] * P["m2"] * float(-(np.array([[0, 1]]) @ np.linalg.solve(
        rigid_belt_A(P, "single"), rigid_belt_B(P)))[0, 0])))

    # ------------------------------------------------------------------
    hdr("4. Closed loops, K_theta in a sensible set  (Ts2 Ts5 Tp %OS)")
    kset = [0.1, 0.5, 1, 2, 5, 10, 36.0009, 180 / np.pi]
    for pn, G in list(PLANTS.items()) + list(PLANTS_M2INV.items()):
        for cn, C in CTRL.items():
            pap = PAPER_FOR.get((pn, cn))
            print("%s | %s%s" % (pn, cn, "" if pap is None else "   paper Ts=%g Tp=%g OS=%g" % (pap["Ts"], pap["Tp"], pap["OS"])))
            for kt in kset:
                print("   Ktheta=%-8.4g %s" % (kt, fmt_m(metrics(loop(G, C, kt), n=60001))))

    # ------------------------------------------------------------------
    hdr("5. Search for the loop gain g = Ktheta*K reproducing the paper")

    def search(G, C0, pap, use="Ts2"):
        f = lambda lg: metrics(loop(G, C0, 10**lg), n=30001)["OS"] - pap["OS"]
        grid = np.linspace(-3, 6, 181)
        v = [f(x) for x in grid]
        sols = []
        for i in range(len(grid) - 1):
            if np.isfinite(v[i]) and np.isfinite(v[i + 1]) and v[i] * v[i + 1] < 0:
                sols.append(10 ** brentq(f, grid[i], grid[i + 1], xtol=1e-11))
        # least squares on log relative errors of (Ts, Tp, OS)
        def cost(lg):
            m = metrics(loop(G, C0, 10**lg), n=30001)
            if not np.isfinite(m["Tp"]) or not np.isfinite(m[use]) or m["OS"] <= 0:
                return 1e3
            return (np.log(m[use] / pap["Ts"])**2 + np.log(m["Tp"] / pap["Tp"])**2 + np.log(m["OS"] / pap["OS"])**2)
        cs = [cost(x) for x in grid]
        j = int(np.argmin(cs))
        r = minimize_scalar(cost, bounds=(grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]), method="bounded")
        return sols, 10**r.x, r.fun

    cases = [("conventional (eq.4/7)", 1, "gain", PM["conventional_gain"]),
             ("conventional (eq.4/7)", s + 12, "PD", PM["conventional_pd"]),
             ("bond graph (17)-(20)", 1, "gain", PM["bond_graph_gain"]),
             ("bond graph (17)-(20)", s + 12, "PD K=13.076", PM["bond_graph_pd_K13"]),
             ("bond graph (17)-(20)", s + 12, "PD K=130.76", PM["bond_graph_pd_K130"])]
    allp = dict(PLANTS, **PLANTS_M2INV)
    for pn, C0, cn, pap in cases:
        plist = [pn] if pn.startswith("conv") else ["bond graph (17)-(20)", "single GY (K=0.0436)", "rigid belt, 2 GY",
                                                   "rigid belt, 1 GY"] + list(PLANTS_M2INV)
        print("\n%s  paper: Ts=%g Tp=%g OS=%g  (paper K=%g)" % (cn, pap["Ts"], pap["Tp"], pap["OS"], pap["K"]))
        for q in plist:
            for use in ("Ts2", "Ts5"):
                sols, gls, c = search(allp[q], C0, pap, use)
                if use == "Ts2":
                    for g in sols:
                        m = metrics(loop(allp[q], C0, g))
                        print("  %-34s OS-match g=%-10.5g Ktheta=%-9.5g -> Ts2 %.5f (%+.2f%%) Ts5 %.5f (%+.2f%%) Tp %.5f (%+.2f%%)" % (
                            q, g, g / pap["K"], m["Ts2"], 100 * rel(m["Ts2"], pap["Ts"]), m["Ts5"], 100 * rel(m["Ts5"], pap["Ts"]),
                            m["Tp"], 100 * rel(m["Tp"], pap["Tp"])))
                    if not sols:
                        print("  %-34s no loop gain gives OS = %g" % (q, pap["OS"]))
                m = metrics(loop(allp[q], C0, gls))
                print("  %-34s LSQ(%s)  g=%-10.5g Ktheta=%-9.5g -> %s  rms log err %.3f" % (
                    q, use, gls, gls / pap["K"], fmt_m(m), np.sqrt(c / 3)))

    # extra checks for the conventional PD loop
    Gc = PLANTS["conventional (eq.4/7)"]
    r = minimize_scalar(lambda lg: -metrics(loop(Gc, s + 12, 10**lg), n=30001)["OS"], bounds=(1.5, 3.5), method="bounded")
    print("\nconventional PD: largest overshoot for loop gains 10^1.5..10^3.5: OS=%.5f at g=%.5g (Ktheta=%.5g)" % (
        -r.fun, 10**r.x, 10**r.x / K))
    for beta in (0.1, 0.05):
        Cf = K * (s + 12) / (1 + beta / 12 * s)
        print("conventional, filtered PD K(s+12)/(1+%g s/12), Ktheta=10: %s" % (beta, fmt_m(metrics(loop(Gc, Cf, 10)))))

    # ------------------------------------------------------------------
    hdr("6. Main comparison table (exact metrics + control.step_info)")
    rows = [("conventional (eq.4/7)", "gain K=13.076", 10, "conventional_gain"),
            ("conventional (eq.4/7)", "PD 13.076(s+12)", 10, "conventional_pd"),
            ("conventional (eq.4/7)", "gain K=13.076", 1, "conventional_gain"),
            ("conventional (eq.4/7)", "PD 13.076(s+12)", 1, "conventional_pd"),
            ("bond graph (17)-(20)", "gain K=13.076", 1, "bond_graph_gain"),
            ("bond graph (17)-(20)", "PD 13.076(s+12)", 1, "bond_graph_pd_K13"),
            ("bond graph (17)-(20)", "PD 130.76(s+12)", 1, "bond_graph_pd_K130"),
            ("bond graph (17)-(20)", "gain K=13.076", 10, "bond_graph_gain"),
            ("bond graph (17)-(20)", "PD 13.076(s+12)", 10, "bond_graph_pd_K13"),
            ("1 GY, TF m2 reversed (m2->1/m2)", "gain K=13.076", 1, "bond_graph_gain"),
            ("1 GY, TF m2 reversed (m2->1/m2)", "PD 13.076(s+12)", 1, "bond_graph_pd_K13"),
            ("1 GY, TF m2 reversed (m2->1/m2)", "PD 130.76(s+12)", 1, "bond_graph_pd_K130")]
    print("%-32s %-16s %4s | %9s %9s %9s %9s | paper Ts Tp OS | step_info 2%% (Ts,Tp,OS) | 5%% Ts" % (
        "plant", "controller", "Kth", "Ts2", "Ts5", "Tp", "OS"))
    for pn, cn, kt, key in rows:
        T = loop(allp[pn], CTRL[cn], kt)
        m = metrics(T)
        pap = PM[key]
        if np.isfinite(m["OS"]):
            a = step_info_ct(T, 0.02)
            b = step_info_ct(T, 0.05)
            si = "(%.4f, %.4f, %.4f) | %.4f" % (a[0], a[1], a[2], b[0])
        else:
            si = "unstable"
        print("%-32s %-16s %4g | %s | %g %g %g | %s" % (pn, cn, kt, fmt_m(m), pap["Ts"], pap["Tp"], pap["OS"], si))
        if np.isfinite(m["OS"]) and m["OS"] > 0:
            print("%58s rel. err: Ts2 %+.3f%%  Ts5 %+.3f%%  Tp %+.3f%%  OS %+.3f%%" % (
                "", 100 * rel(m["Ts2"], pap["Ts"]), 100 * rel(m["Ts5"], pap["Ts"]), 100 * rel(m["Tp"], pap["Tp"]),
                100 * rel(m["OS"], pap["OS"])))

    # ------------------------------------------------------------------
    hdr("7. Root locus of the conventional gain loop")
    Gc = PLANTS["conventional (eq.4/7)"]
    num = Gc.num[0][0]
    den = Gc.den[0][0]
    for kt in (1, 10):
        cl = np.roots(np.polyadd(den, kt * K * num))
        dom = cl[np.argmin(abs(cl))]
        zeta = -dom.real / abs(dom)
        print("Ktheta=%g: closed-loop poles at K=13.076: %s  dominant zeta=%.6f wn=%.6f" % (
            kt, np.array2string(np.sort_complex(cl), precision=6), zeta, abs(dom)))
    # breakaway: dK/ds = 0 on the real axis between 0 and -5.26
    kfun = lambda x: -np.polyval(den, x) / np.polyval(num, x)
    r = minimize_scalar(lambda x: -kfun(x), bounds=(-5.2, -0.01), method="bounded")
    print("breakaway point s=%.6f at loop gain g=%.6f (K=%.6f for Ktheta=1, %.6f for Ktheta=10)" % (
        r.x, kfun(r.x), kfun(r.x), kfun(r.x) / 10))

    def gain_for_zeta(z):
        th = np.arccos(z)
        ws = np.linspace(0.01, 50, 20000)
        vals = np.array([np.angle(-np.polyval(den, w * np.exp(1j * (np.pi - th))) / np.polyval(num, w * np.exp(1j * (np.pi - th)))) for w in ws])
        i = np.where(np.diff(np.sign(vals)) != 0)[0]
        i = [j for j in i if abs(vals[j]) < 1]
        if not i:
            return None
        w0 = brentq(lambda w: np.angle(-np.polyval(den, w * np.exp(1j * (np.pi - th))) /
                                        np.polyval(num, w * np.exp(1j * (np.pi - th)))), ws[i[0]], ws[i[0] + 1])
        sp = w0 * np.exp(1j * (np.pi - th))
        return abs(np.polyval(den, sp) / np.polyval(num, sp)), sp
    for z in (0.7, 0.707, 0.8, 0.85, 0.8503, 0.9):
        g, sp = gain_for_zeta(z)
        m = metrics(loop(Gc, g, 1))
        print("zeta=%-6g radial line meets locus at s=%.5f%+.5fj, loop gain g=%.5f (K=g/10=%.5f): Ts2 %.4f Tp %.4f OS %.4f" % (
            z, sp.real, sp.imag, g, g / 10, m["Ts2"], m["Tp"], m["OS"]))
    # zeta giving K = 13.076 with Ktheta = 10
    zz = brentq(lambda z: gain_for_zeta(z)[0] - 10 * K, 0.75, 0.95)
    print("zeta for which the radial line gives g = 130.76 exactly: %.6f" % zz)
    print("2nd-order %%OS for that zeta: %.5f" % (100 * np.exp(-np.pi * zz / np.sqrt(1 - zz**2))))

    # ------------------------------------------------------------------
    hdr("8. 'BGM is about 10 times slower' -- ratios of settling times Ts2")
    for kt in (1, 10):
        for cn in ("gain K=13.076", "PD 13.076(s+12)"):
            mc = metrics(loop(PLANTS["conventional (eq.4/7)"], CTRL[cn], kt))
            line = "Ktheta=%-3g %-16s conv Ts2=%.5f |" % (kt, cn, mc["Ts2"])
            for q in ("bond graph (17)-(20)", "single GY (K=0.0436)", "rigid belt, 2 GY", "rigid belt, 1 GY"):
                mb = metrics(loop(PLANTS[q], CTRL[cn], kt))
                line += " %s %.5f (x%.3g)" % (q.split(" (")[0], mb["Ts2"], mb["Ts2"] / mc["Ts2"])
            print(line)
    print("paper ratios: gain %.3f, PD(K=13.076) %.3f, PD(BG 130.76 vs conv 13.076) %.3f" % (
        PM["bond_graph_gain"]["Ts"] / PM["conventional_gain"]["Ts"],
        PM["bond_graph_pd_K13"]["Ts"] / PM["conventional_pd"]["Ts"],
        PM["bond_graph_pd_K130"]["Ts"] / PM["conventional_pd"]["Ts"]))


if __name__ == "__main__":
    main()
