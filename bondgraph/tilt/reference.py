"""Reference numbers for the camera tilt mechanism example.

Source paper: I. S. Sarwar, A. M. Malik, S. M. Sarwar, "Modelling, stability
analysis and dynamic response of a multi-domain mechatronic system".

Everything here is written out by hand from the paper's printed formulas (or
hand-derived from the physics where stated); nothing is produced by the
engine, so the tests can hold the engine's derivations against it, and
``docs/tilt_paper_analysis.py`` can use the same matrices. Only numpy is needed.

Sign/causality conventions used for the hand derivations (same as the engine):
  * GY, bond a in, bond b out, modulus r:  e_a = r f_b,  e_b = r f_a
  * TF, bond a in, bond b out, modulus m:  e_a = m e_b,  f_b = m f_a
  * I: dp/dt = e, f = p/I;   R: e = R f
  * Fig. 10 bonds: Se -> 1el (bond 1); 1el -> I2 (2), R3 (3); 1el -> GY r1 (4);
    GY r1 -> 1mech (5); 1mech -> I8 (8), R9 (9); 1mech -> GY r2 (7);
    GY r2 -> 1el (6); 1mech -> TF m1 (10); TF m1 -> 0 (11); 0 -> R12 (12);
    0 -> TF m2 (13); TF m2 -> 1load (14); 1load -> I15 (15), R16 (16).

Check of (17)-(19) against (10)-(16) with these conventions (hand-derived):
  f2=f3=f4=f6=i,  f5=f7=f8=f9=f10=w,  f14=f15=f16.
  (13),(14): e4 = r1 w, e5 = r1 i, e7 = r2 i, e6 = r2 w.
  (10): dp2 = E - R3 i - r1 w + r2 w = E - R3 i + (r2 - r1) w           -> (17)
  TF m1: e10 = m1 e11, f11 = m1 w (paper's (15) is the same relation).
  0-junction: e11 = e12 = e13, f12 = f11 - f13;  TF m2: e13 = m2 e14,
  f14 = m2 f13 (paper's (16) is the same relation), so f13 = f15/m2 and
  e12 = R12 (m1 w - f15/m2),  e10 = m1 e12,  e14 = e12/m2.
  (11): dp8 = (r1 - r2) i - (R9 + m1^2 R12) w + (m1 R12/m2) f15          -> (18)
  (12): dp15 = (m1 R12/m2) w - (R12/m2^2 + R16) f15                      -> (19)
  Dividing by I2, I8, I15 gives exactly the printed (17)-(19).  So (17)-(19)
  DO follow from (10)-(16); note that with r2 = -r1 the electro-mechanical
  coupling is (r2 - r1) = -2*0.0436, i.e. the motor constant counts twice.
"""
import numpy as np

# ---------------------------------------------------------------------------
# Table I (section 2.1) -- conventional model parameters (SI units)
# ---------------------------------------------------------------------------
TABLE_I = {
    "Kt": 0.0436,      # torque constant, N m / A
    "Ke": 0.0436,      # back-emf constant, V s
    "L": 9.35e-3,      # armature inductance, H  (9.35 mH)
    "R": 17.0,         # armature resistance, ohm
    "Ja": 1.6e-6,      # rotor inertia, kg m^2
    "N1": 6.3,         # gear box ratio
    "N2": 5.7143,      # pulley ratio
    "fva": 1.4e-6,     # rotor friction, N m s
    "JL": 0.0056,      # effective load inertia of pulleys and camera, kg m^2
}

# Section 2.1 text (below Fig. 4 / above eq. (4))
J_E = 9.8204e-4        # "equivalent inertia J_e", kg m^2 (sec. 2.1)
F_V = 0.00505          # "viscous friction f_v", N m s / rad (sec. 2.1)
N_TOTAL = 36.0009      # "N has a value equal to 36.0009" (sec. 2.1)
# hand-derived: N1*N2 = 6.3*5.7143 = 36.00009 (the printed 36.0009 drops a 0)
N1N2 = TABLE_I["N1"] * TABLE_I["N2"]

CONVENTIONAL = dict(TABLE_I, Je=J_E, fv=F_V, N=N_TOTAL)

# ---------------------------------------------------------------------------
# Table II (section 3.2) -- bond-graph parameters (SI units)
# ---------------------------------------------------------------------------
TABLE_II = {
    "I2": 9.35e-3,     # armature inductance, H
    "r1": 0.0436,      # GY r1, torque constant, N m / A
    "r2": -0.0436,     # GY r2, back-emf constant, V s (printed negative)
    "R3": 17.0,        # armature resistance, ohm
    "I8": 1.6e-6,      # rotor inertia, kg m^2
    "R9": 1.4e-6,      # rotor friction, N m s
    "m1": 1.0,         # TF m1 (gear box and pulleys ratio 1)
    "m2": 0.02778,     # TF m2 (gear box and pulleys ratio 2), ~1/36
    "R12": 0.00200,    # viscous friction due to pulleys, N m s
    "I15": 0.0056,     # load inertia (pulley + camera), kg m^2
    "R16": 0.00305,    # load friction, N m s
}

# Physical DC-motor constant (one gyrator) for the single-GY variant
K_MOTOR = 0.0436

# ---------------------------------------------------------------------------
# Every other number printed in the paper
# ---------------------------------------------------------------------------
# Sec. 2.2: eigenvalues of the conventional A (eq. 7)
PAPER_EIG_CONVENTIONAL = (-1818.0676, -5.2566)
# Sec. 3.2: eigenvalues of the bond-graph A (eq. 20)
PAPER_EIG_BOND_GRAPH = (complex(-1731.09481, 621.5940),
                        complex(-1731.09481, -621.5940),
                        -70.1949)
# Sec. 3.1, eq. (20): B printed as [1; I2; 0] (misprint of [1/I2; 0; 0])
PAPER_B_PRINTED = ("1", "I2", "0")

# Sec. 2.3 / Fig. 5-6: gain controller chosen from the root locus
K_GAIN = 13.076
# Eq. (8): PD controller G_c(s) = K (s + 12)
PD_ZERO = 12.0
K_PD_LOW = 13.076      # sec. 2.3 and 3.3, Table IV
K_PD_HIGH = 130.76     # sec. 3.3, Table IV (bond-graph model only)

# Step-response metrics: (settling time s, peak time s, % overshoot)
PAPER_METRICS = {
    # Sec. 2.3, Fig. 6; Table III
    "conventional_gain": {"Ts": 1.4161, "Tp": 1.9802, "OS": 0.5926, "K": 13.076},
    # Sec. 2.3, Fig. 8; Table IV prints Ts 0.405, %OS 14.86
    "conventional_pd": {"Ts": 0.4058, "Tp": 0.2614, "OS": 14.8603, "K": 13.076},
    # Sec. 3.3, Fig. 13; Table III
    "bond_graph_gain": {"Ts": 15.1557, "Tp": 11.1019, "OS": 5.1421, "K": 13.076},
    # Sec. 3.3, Fig. 15; Table IV prints Ts 3.599, %OS 55.53
    "bond_graph_pd_K13": {"Ts": 3.5997, "Tp": 0.5746, "OS": 55.5343, "K": 13.076},
    # Sec. 3.3, Fig. 15; Table IV prints Ts 0.399, %OS 14.20
    "bond_graph_pd_K130": {"Ts": 0.3994, "Tp": 0.2393, "OS": 14.2093, "K": 130.76},
}
# Table III and IV as printed (rounded copies of the above)
TABLE_III = {"conventional": {"Ts": 1.4161, "OS": 0.5926},
             "bond_graph": {"Ts": 15.1557, "OS": 5.1421}}
TABLE_IV = {"conventional_K13": {"Ts": 0.405, "OS": 14.86},
            "bond_graph_K13": {"Ts": 3.599, "OS": 55.53},
            "bond_graph_K130": {"Ts": 0.399, "OS": 14.20}}
# Sec. 3.3 / 4: "BGM response is about 10 times slower"
PAPER_SLOWDOWN_FACTOR = 10

# ---------------------------------------------------------------------------
# Reference values computed from the paper's own equations (see
# docs/tilt_paper_analysis.py; numpy.linalg.eigvals, 10 significant figures)
# ---------------------------------------------------------------------------
EIG_CONVENTIONAL = (-1818.067621815, -5.256553094)           # eq. (7)
EIG_PAPER_BG = (complex(-1731.094810, 621.5940159),         # eq. (20), Table II
                complex(-1731.094810, -621.5940159),
                -70.19493610)
EIG_SINGLE_GY = (complex(-1756.617511, 303.1601774),        # one GY, K = 0.0436
                 complex(-1756.617511, -303.1601774),
                 -19.14953286)


# ---------------------------------------------------------------------------
# Bond-graph model of the paper, co-energy variables x = [f2, f8, f15]
# ---------------------------------------------------------------------------
def paper_A(p=TABLE_II):
    """A of eqs. (17)-(19)/(20), x = [f2, f8, f15] (as printed)."""
    I2, I8, I15 = p["I2"], p["I8"], p["I15"]
    R3, R9, R12, R16 = p["R3"], p["R9"], p["R12"], p["R16"]
    r1, r2, m1, m2 = p["r1"], p["r2"], p["m1"], p["m2"]
    return np.array([
        # eq. (17)
        [-R3 / I2, (r2 - r1) / I2, 0.0],
        # eq. (18)
        [-(r2 - r1) / I8, -(R9 + m1**2 * R12) / I8, m1 * R12 / (I8 * m2)],
        # eq. (19)
        [0.0, m1 * R12 / (m2 * I15), -(R12 + m2**2 * R16) / (m2**2 * I15)],
    ])


def paper_B(p=TABLE_II):
    """Input column of eq. (17): [1/I2, 0, 0] (the paper prints [1; I2; 0])."""
    return np.array([[1.0 / p["I2"]], [0.0], [0.0]])


def paper_B_as_printed(p=TABLE_II):
    """The misprinted column [1; I2; 0] of eq. (20), for comparison only."""
    return np.array([[1.0], [p["I2"]], [0.0]])


def paper_C():
    """Eq. (21): y = f15 (load angular velocity)."""
    return np.array([[0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------
# Same model in energy variables x = [p2, p8, p15] = diag(I2, I8, I15) x_co
# hand-derived: A_e = D A D^-1, B_e = D B, C_e = C D^-1
# ---------------------------------------------------------------------------
def paper_A_energy(p=TABLE_II):
    I2, I8, I15 = p["I2"], p["I8"], p["I15"]
    R3, R9, R12, R16 = p["R3"], p["R9"], p["R12"], p["R16"]
    r1, r2, m1, m2 = p["r1"], p["r2"], p["m1"], p["m2"]
    return np.array([
        # dp2 = E - R3 p2/I2 + (r2 - r1) p8/I8
        [-R3 / I2, (r2 - r1) / I8, 0.0],
        # dp8 = -(r2 - r1) p2/I2 - (R9 + m1^2 R12) p8/I8 + (m1 R12/m2) p15/I15
        [-(r2 - r1) / I2, -(R9 + m1**2 * R12) / I8, m1 * R12 / (m2 * I15)],
        # dp15 = (m1 R12/m2) p8/I8 - (R12/m2^2 + R16) p15/I15
        [0.0, m1 * R12 / (m2 * I8), -(R12 + m2**2 * R16) / (m2**2 * I15)],
    ])


def paper_B_energy(p=TABLE_II):
    """dp2/dt contains +E with unit gain."""
    return np.array([[1.0], [0.0], [0.0]])


def paper_C_energy(p=TABLE_II):
    """y = f15 = p15/I15."""
    return np.array([[0.0, 0.0, 1.0 / p["I15"]]])


# ---------------------------------------------------------------------------
# Single-gyrator variant: the physical DC motor, one GY (bond 4 in from the
# electrical 1-junction, bond 5 out to the mechanical 1-junction) of modulus K
# instead of the r1/r2 loop.  hand-derived: e4 = K w, e5 = K i, so
#   dp2 = E - R3 i - K w,   dp8 = K i - R9 w - e10   (rest as in (18),(19)).
# Equivalent to paper_A with (r2 - r1) replaced by -K.
# ---------------------------------------------------------------------------
def single_gy_A(p=TABLE_II, K=K_MOTOR):
    """Co-energy variables x = [f2, f8, f15]."""
    I2, I8, I15 = p["I2"], p["I8"], p["I15"]
    R3, R9, R12, R16 = p["R3"], p["R9"], p["R12"], p["R16"]
    m1, m2 = p["m1"], p["m2"]
    return np.array([
        [-R3 / I2, -K / I2, 0.0],
        [K / I8, -(R9 + m1**2 * R12) / I8, m1 * R12 / (I8 * m2)],
        [0.0, m1 * R12 / (m2 * I15), -(R12 + m2**2 * R16) / (m2**2 * I15)],
    ])


def single_gy_B(p=TABLE_II):
    return np.array([[1.0 / p["I2"]], [0.0], [0.0]])


def single_gy_A_energy(p=TABLE_II, K=K_MOTOR):
    """Energy variables x = [p2, p8, p15]."""
    I2, I8, I15 = p["I2"], p["I8"], p["I15"]
    R3, R9, R12, R16 = p["R3"], p["R9"], p["R12"], p["R16"]
    m1, m2 = p["m1"], p["m2"]
    return np.array([
        [-R3 / I2, -K / I8, 0.0],
        [K / I2, -(R9 + m1**2 * R12) / I8, m1 * R12 / (m2 * I15)],
        [0.0, m1 * R12 / (m2 * I8), -(R12 + m2**2 * R16) / (m2**2 * I15)],
    ])


def single_gy_B_energy(p=TABLE_II):
    return np.array([[1.0], [0.0], [0.0]])


# ---------------------------------------------------------------------------
# Rigid-belt variant: R12 removed, TF m1 -> TF m2 joined directly, so
# f15 = m1 m2 f8 and I15 is in derivative causality.  hand-derived:
#   J = I8 + (m1 m2)^2 I15,   Rm = R9 + (m1 m2)^2 R16,
#   e10 = m1 m2 e14,  e14 = dp15/dt + R16 f15,  p15 = I15 m1 m2 p8/I8
#   => J dw/dt = c i - Rm w,  L di/dt = E - R3 i - c w
# with c = electro-mechanical coupling: c = r1 - r2 (paper's two-GY loop,
# = 0.0872) or c = K (one physical GY, = 0.0436).
# State x = [I2.p, I8.p] = [p2, p8] with p8 = I8 w (momentum of I8 only):
#   dp2 = E - (R3/I2) p2 - (c/I8) p8
#   dp8 = (I8/J) [ (c/I2) p2 - (Rm/I8) p8 ]
# Characteristic polynomial (independent of the state choice):
#   s^2 + (R3/I2 + Rm/J) s + (R3 Rm + c^2)/(I2 J)
# ---------------------------------------------------------------------------
def _rigid_c(p, motor):
    if motor == "single":
        return K_MOTOR
    if motor == "paper":
        return p["r1"] - p["r2"]
    return float(motor)          # explicit coupling value


def rigid_belt_params(p=TABLE_II):
    """(J, Rm): reflected inertia and friction on the motor shaft."""
    n = p["m1"] * p["m2"]
    return p["I8"] + n**2 * p["I15"], p["R9"] + n**2 * p["R16"]


def rigid_belt_A_energy(p=TABLE_II, motor="single"):
    """motor='single' (one GY, K=0.0436), 'paper' (r1 - r2 = 0.0872) or a number."""
    c = _rigid_c(p, motor)
    J, Rm = rigid_belt_params(p)
    I2, I8, R3 = p["I2"], p["I8"], p["R3"]
    return np.array([
        [-R3 / I2, -c / I8],
        [(I8 / J) * c / I2, -Rm / J],
    ])


def rigid_belt_B_energy(p=TABLE_II):
    return np.array([[1.0], [0.0]])


def rigid_belt_A(p=TABLE_II, motor="single"):
    """Co-energy form, x = [f2, f8] (current, motor speed)."""
    c = _rigid_c(p, motor)
    J, Rm = rigid_belt_params(p)
    I2, R3 = p["I2"], p["R3"]
    return np.array([[-R3 / I2, -c / I2], [c / J, -Rm / J]])


def rigid_belt_B(p=TABLE_II):
    return np.array([[1.0 / p["I2"]], [0.0]])


def rigid_belt_charpoly(p=TABLE_II, motor="single"):
    """Monic coefficients [1, a1, a0] of det(sI - A)."""
    c = _rigid_c(p, motor)
    J, Rm = rigid_belt_params(p)
    I2, R3 = p["I2"], p["R3"]
    return np.array([1.0, R3 / I2 + Rm / J, (R3 * Rm + c**2) / (I2 * J)])


# ---------------------------------------------------------------------------
# Conventional model, eq. (7): x = [w_o, dw_o/dt], u = V, y = w_o
# ---------------------------------------------------------------------------
def conventional_A(p=CONVENTIONAL):
    L, R, Je, fv, Kt, Ke = p["L"], p["R"], p["Je"], p["fv"], p["Kt"], p["Ke"]
    return np.array([[0.0, 1.0],
                     [-(R * fv + Kt * Ke) / (L * Je), -(R * Je + L * fv) / (L * Je)]])


def conventional_B(p=CONVENTIONAL):
    return np.array([[0.0], [p["Kt"] / (p["N"] * p["L"] * p["Je"])]])


def conventional_C(p=CONVENTIONAL):
    return np.array([[1.0, 0.0]])


def conventional_charpoly(p=CONVENTIONAL):
    """Sec. 2.2: lambda^2 + (R Je + L fv)/(L Je) lambda + (R fv + Kt Ke)/(L Je)."""
    L, R, Je, fv, Kt, Ke = p["L"], p["R"], p["Je"], p["fv"], p["Kt"], p["Ke"]
    return np.array([1.0, (R * Je + L * fv) / (L * Je), (R * fv + Kt * Ke) / (L * Je)])


def paper_charpoly(p=TABLE_II):
    """Sec. 3.2 cubic, as printed (monic coefficients [1, a2, a1, a0])."""
    I2, I8, I15 = p["I2"], p["I8"], p["I15"]
    R3, R9, R12, R16 = p["R3"], p["R9"], p["R12"], p["R16"]
    r1, r2, m1, m2 = p["r1"], p["r2"], p["m1"], p["m2"]
    a = R3 / I2
    b = (R9 + m1**2 * R12) / I8
    c = (R12 + m2**2 * R16) / (m2**2 * I15)
    x = (m1 * R12 / (I8 * m2)) * (m1 * R12 / (m2 * I15))
    g = (r2 - r1) ** 2 / (I2 * I8)
    return np.array([1.0, a + b + c, b * c + a * b + a * c - x + g,
                     a * b * c + g * c - a * x])
