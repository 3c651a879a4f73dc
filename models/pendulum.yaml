name: pendulum
description: >
  Planar pendulum: a point mass m on a massless rod of length l, the angle
  theta measured from the hanging position. The 1-junction Jw carries the
  angular velocity w; the inertia Jp = m l^2 stores the angular momentum. The
  modulated transformer T turns w into the vertical velocity of the bob,
  v = l sin(theta) w (the height is h = -l cos(theta)), and gravity G is an
  effort source of value m g whose half-arrow points into it: raising the
  bob gives power to the gravity field. The angle is an auxiliary state,
  d(theta)/dt = w.
convention_version: 1
parameters: {m: 1.0, l: 1.0, g: 9.81}
elements:
  - {name: Jw, type: "1"}                        # angular velocity w
  - {name: Jp, type: I, value: "m*l**2"}         # moment of inertia about the pivot
  - {name: T,  type: MTF, modulus: "l*sin(theta)"}   # v = l sin(theta) w, torque = l sin(theta) m g
  - {name: Jv, type: "1"}                        # vertical velocity of the bob
  - {name: G,  type: Se, value: "m*g"}           # weight, a sink of power
bonds:
  - [Jw, Jp]    # 1
  - [Jw, T]     # 2
  - [T, Jv]     # 3
  - [Jv, G]     # 4
aux_states:
  - {name: theta, rate: {bond: [Jw, Jp], var: f}}
outputs: [theta, Jp.f]
expected:
  # By hand: Jw sums the efforts of its two outgoing bonds to 0, so
  # dp/dt = e1 = -e2; the MTF gives e2 = l sin(theta) e3, and Jv gives
  # e3 = e4 = m g. Hence dp/dt = -m g l sin(theta), d(theta)/dt = p/(m l^2).
  # Small-angle linearization at theta = 0, p = 0 (with m = l = 1, g = 9.81):
  at: {Jp.p: 0.0, theta: 0.0}
  error: null
  order: 2
  states: [Jp.p, theta]
  inputs: []
  A: [[0.0, -9.81], [1.0, 0.0]]          # [[0, -m g l], [1/(m l^2), 0]]
  B: [[], []]                            # no inputs
  eigenvalues: [[0.0, 3.132091953], [0.0, -3.132091953]]   # +/- j sqrt(g/l)
  causality: {conflict: false, dependent_storage: [], arbitrary_R: 0}
notes: >
  Linearized at the inverted position theta = pi the entry A[0][1] becomes
  +m g l = +9.81 and the eigenvalues +/- 3.1321 are real. The small-angle
  period is 2 pi sqrt(l/g) = 2.00607 s; at an amplitude theta0 it is
  4 sqrt(l/g) K(sin^2(theta0/2)), 2.3678 s for theta0 = 90 degrees.
