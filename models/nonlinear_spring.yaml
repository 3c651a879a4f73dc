name: nonlinear_spring
description: >
  Mass on a hardening (cubic) spring with a linear damper, driven by a force
  F: m dv/dt = F - (k x + k3 x^3) - b v. One 1-junction carries the velocity
  of the mass; the spring K is a C with the nonlinear law e = k q + k3 q^3.
convention_version: 1
elements:
  - {name: F, type: Se, input: F}                # applied force
  - {name: J, type: "1"}                         # velocity of the mass
  - {name: M, type: I, value: 1.0}               # mass m, kg
  - {name: K, type: C, law: "k*q + k3*q**3", params: {k: 4.0, k3: 1.0}}   # spring force of the elongation q
  - {name: B, type: R, value: 0.2}               # damping b, N s/m
bonds:
  - [F, J]
  - [J, M]
  - [J, K]
  - [J, B]
outputs: [K.q, M.f, K.e]
expected:
  # By hand: dp/dt = F - (k q + k3 q^3) - b p/m, dq/dt = p/m. The tangent
  # stiffness at q = q0 is k + 3 k3 q0^2; at q0 = 0 (k = 4, k3 = 1, b = 0.2):
  at: {M.p: 0.0, K.q: 0.0}
  error: null
  order: 2
  states: [M.p, K.q]
  inputs: [F]
  A: [[-0.2, -4.0], [1.0, 0.0]]          # [[-b/m, -(k + 3 k3 q0^2)], [1/m, 0]]
  B: [[1.0], [0.0]]
  eigenvalues: [[-0.1, 1.997498436], [-0.1, -1.997498436]]   # s^2 + 0.2 s + 4
  transfer_functions:                    # (m s^2 + b s + k) q = F
    - {input: F, output: K.q, num: [1.0], den: [1.0, 0.2, 4.0]}
    - {input: F, output: M.f, num: [1.0, 0.0], den: [1.0, 0.2, 4.0]}
  causality: {conflict: false, dependent_storage: [], arbitrary_R: 0}
notes: >
  Under a constant force F = 5 the equilibrium is q = 1 (4 q + q^3 = 5),
  p = 0, where the tangent stiffness is 4 + 3 = 7.
