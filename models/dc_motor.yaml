name: dc_motor
description: >
  Armature-controlled DC motor with a load torque (J = 0.01, b = 0.1,
  K = 0.01, R = 1, L = 0.5: speed/voltage = 0.01/(0.005 s^2 + 0.06 s + 0.1001)).
  The load torque's half-arrow points into the source (power goes to the
  load), so it enters the shaft junction with a minus sign.
convention_version: 1
elements:
  - {name: V,   type: Se, domain: electrical, input: u_V}
  - {name: Je,  type: "1", domain: electrical}
  - {name: Ra,  type: R, domain: electrical, value: 1.0}
  - {name: La,  type: I, domain: electrical, value: 0.5}
  - {name: GY1, type: GY, value: 0.01}
  - {name: Jm,  type: "1", domain: rotational}
  - {name: Jr,  type: I, domain: rotational, value: 0.01}
  - {name: bm,  type: R, domain: rotational, value: 0.1}
  - {name: TL,  type: Se, domain: rotational, input: u_TL}
bonds:
  - [V, Je]
  - [Je, Ra]
  - [Je, La]
  - [Je, GY1]
  - [GY1, Jm]
  - [Jm, Jr]
  - [Jm, bm]
  - [Jm, TL]
outputs: [Jr.f, La.f]
expected:                               # by hand: L di/dt = V - R i - K w, J dw/dt = K i - b w - T_L
  error: null
  order: 2
  states: [La.p, Jr.p]
  inputs: [u_V, u_TL]
  A: [[-2.0, -1.0], [0.02, -10.0]]      # [[-R/L, -K/J], [K/L, -b/J]]
  B: [[1.0, 0.0], [0.0, -1.0]]
  eigenvalues: [[-2.0025007817386, 0.0], [-9.9974992182614, 0.0]]
  transfer_functions:
    - {input: u_V, output: Jr.f, num: [2.0], den: [1.0, 12.0, 20.02]}
    - {input: u_V, output: La.f, num: [2.0, 20.0], den: [1.0, 12.0, 20.02]}
  causality: {conflict: false, dependent_storage: [], arbitrary_R: 0}
