name: tilt_mechanism_position
description: >
  Camera tilt mechanism with the physical DC motor: one gyrator K (torque
  constant = back-emf constant = 0.0436) between armature and motor shaft,
  gearbox m1, belt friction R12, pulley ratio m2, load inertia I15 and
  friction R16. Values of Table II of the tilt-mechanism paper. The load
  angle theta_o is an auxiliary state, the integral of the load speed.
convention_version: 1
elements:
  - {name: E,   type: Se, input: E}
  - {name: Je,  type: "1"}
  - {name: I2,  type: I, value: 9.35e-3}
  - {name: R3,  type: R, value: 17.0}
  - {name: K,   type: GY, value: 0.0436}
  - {name: Jm,  type: "1"}
  - {name: I8,  type: I, value: 1.6e-6}
  - {name: R9,  type: R, value: 1.4e-6}
  - {name: m1,  type: TF, value: 1.0}
  - {name: Jb,  type: "0"}
  - {name: R12, type: R, value: 0.002}
  - {name: m2,  type: TF, value: 0.02778}
  - {name: Jl,  type: "1"}
  - {name: I15, type: I, value: 0.0056}
  - {name: R16, type: R, value: 0.00305}
bonds:
  - [E, Je]
  - [Je, I2]
  - [Je, R3]
  - [Je, K]
  - [K, Jm]
  - [Jm, I8]
  - [Jm, R9]
  - [Jm, m1]
  - [m1, Jb]
  - [Jb, R12]
  - [Jb, m2]
  - [m2, Jl]
  - [Jl, I15]
  - [Jl, R16]
aux_states:
  - {name: theta_o, rate: {bond: [Jl, I15], var: f}}   # load angle, rad
outputs: [theta_o, I15.f]
