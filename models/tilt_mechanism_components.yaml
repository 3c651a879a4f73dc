name: tilt_mechanism_components
description: >
  The camera tilt mechanism of models/tilt_mechanism.yaml built from the
  component library: a DC motor (armature La, Ra, torque constant K, rotor
  Jr, br), a gearbox (ratio m1 = 1), the belt drive (slip friction R12,
  pulley ratio m2) and the camera load (inertia I15, friction R16). The
  values are those of Table II of the tilt-mechanism paper; the derived state
  equations are those of the flat model, state for state.
convention_version: 1
components:
  - {name: motor,   model: dc_motor, parameters: {La: 9.35e-3, Ra: 17.0, K: 0.0436, Jr: 1.6e-6, br: 1.4e-6}}
  - {name: gearbox, model: gear_pair, parameters: {n: 1.0}}
  - {name: belt,    model: belt_drive, parameters: {R: 0.002, n: 0.02778}}
  - {name: load,    model: rotational_load, parameters: {J: 0.0056, b: 0.00305}}
elements:
  - {name: E, type: Se, input: E, domain: electrical}
bonds:
  - [E, motor.v]                 # the armature voltage drives the motor
  - [motor.shaft, gearbox.in]
  - [gearbox.out, belt.in]
  - [belt.out, load.shaft]
outputs: [load.J.f]
