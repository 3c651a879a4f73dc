name: tilt_conventional
description: >
  The lumped (conventional) model of section 2 of the tilt-mechanism paper as
  a bond graph: armature L, R, one gyrator Kt, the equivalent inertia J_e and
  viscous friction f_v on the motor shaft (load referred to the motor), and the
  overall ratio N as a transformer to the load speed w_o, read by a flow
  detector. Values of Table I with J_e = 9.8204e-4, f_v = 0.00505, N = 36.0009.
  Its transfer function E -> w_o is equation (4):
  (1/N) Kt / ((L s + R)(J_e s + f_v) + Kt Ke).
convention_version: 1
parameters: {N: 36.0009}
elements:
  - {name: E,   type: Se, input: E}
  - {name: Ja,  type: "1"}                 # armature current
  - {name: L,   type: I, value: 9.35e-3}
  - {name: R,   type: R, value: 17.0}
  - {name: Kt,  type: GY, value: 0.0436}   # Kt = Ke
  - {name: Jw,  type: "1"}                 # motor speed w
  - {name: Je,  type: I, value: 9.8204e-4}
  - {name: fv,  type: R, value: 0.00505}
  - {name: G,   type: TF, value: "1/N"}    # w_o = w / N
  - {name: wo,  type: Df}                  # load speed sensor
bonds:
  - [E, Ja]
  - [Ja, L]
  - [Ja, R]
  - [Ja, Kt]
  - [Kt, Jw]
  - [Jw, Je]
  - [Jw, fv]
  - [Jw, G]
  - [G, wo]
outputs: [wo.f]
