name: tilt_mechanism_paper
description: >
  Camera tilt mechanism, bond graph of Fig. 10 of Sarwar, Malik & Sarwar,
  "Modelling, stability analysis and dynamic response of a multi-domain
  mechatronic system", exactly as published: DC motor with two gyrators r1, r2
  in a loop between the electrical and the motor-shaft 1-junctions, gearbox
  TF m1, belt friction R12 on a 0-junction, pulley TF m2, load inertia I15 and
  friction R16. Values of Table II. Bonds are numbered as in the paper.
convention_version: 1
elements:
  - {name: E,   type: Se, input: E}        # armature voltage E(t)
  - {name: Je,  type: "1"}                 # armature current
  - {name: I2,  type: I, value: 9.35e-3}   # armature inductance, H
  - {name: R3,  type: R, value: 17.0}      # armature resistance, ohm
  - {name: r1,  type: GY, value: 0.0436}   # torque constant, N m/A
  - {name: Jm,  type: "1"}                 # motor shaft speed
  - {name: r2,  type: GY, value: -0.0436}  # back-emf constant as printed, V s
  - {name: I8,  type: I, value: 1.6e-6}    # rotor inertia, kg m^2
  - {name: R9,  type: R, value: 1.4e-6}    # rotor friction, N m s
  - {name: m1,  type: TF, value: 1.0}      # gearbox
  - {name: Jb,  type: "0"}                 # belt: common torque
  - {name: R12, type: R, value: 0.002}     # belt / pulley friction, N m s
  - {name: m2,  type: TF, value: 0.02778}  # pulley ratio (load speed / motor speed)
  - {name: Jl,  type: "1"}                 # load speed
  - {name: I15, type: I, value: 0.0056}    # load inertia, kg m^2
  - {name: R16, type: R, value: 0.00305}   # load friction, N m s
bonds:
  - [E, Je]     # 1
  - [Je, I2]    # 2
  - [Je, R3]    # 3
  - [Je, r1]    # 4
  - [r1, Jm]    # 5
  - [r2, Je]    # 6
  - [Jm, r2]    # 7
  - [Jm, I8]    # 8
  - [Jm, R9]    # 9
  - [Jm, m1]    # 10
  - [m1, Jb]    # 11
  - [Jb, R12]   # 12
  - [Jb, m2]    # 13
  - [m2, Jl]    # 14
  - [Jl, I15]   # 15
  - [Jl, R16]   # 16
outputs: [I15.f]
notes: >
  The engine derives equations (17)-(19) from this graph: in co-energy
  variables x = [f2, f8, f15] the input column is B = [1/I2, 0, 0]
  (= [106.95, 0, 0] per volt), and in energy variables [1, 0, 0]. The paper
  prints B = [1; I2; 0]: the stacked fraction 1/I2 of the first row read as two
  entries. The eigenvalues do not depend on B. With r2 = -r1 the two gyrators
  add up: the coupling is (r2 - r1) = -2 x 0.0436, the motor constant counted
  twice; tilt_mechanism.yaml is the same mechanism with one gyrator.
