name: tilt_mechanism_rigid
description: >
  The single-gyrator tilt mechanism with a rigid belt: the belt friction R12
  and its 0-junction removed and the gearbox m1 joined straight to the pulley
  m2. The load inertia I15 is then rigidly tied to the rotor I8 and takes
  derivative causality; the engine eliminates it, leaving two states and the
  reflected inertia I8 + (m1 m2)^2 I15 on the motor shaft.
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
  - [m1, m2]
  - [m2, Jl]
  - [Jl, I15]
  - [Jl, R16]
outputs: [I15.f]
