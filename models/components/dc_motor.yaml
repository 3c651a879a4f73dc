name: dc_motor
description: >
  Armature-controlled DC motor. The armature current is the common flow of the
  1-junction Je, with the armature resistance Ra and inductance La on it; the
  gyrator K (torque constant = back-emf constant) joins it to the shaft
  1-junction Jm, which carries the rotor inertia Jr and the viscous friction br.
  Ports: v (electrical, power in: the supply voltage, armature current),
  shaft (rotational, power out: the torque the shaft delivers, its speed).
  Parameters: La armature inductance [H], Ra armature resistance [ohm],
  K torque constant [N m/A = V s/rad], Jr rotor inertia [kg m^2],
  br viscous friction [N m s/rad]. The defaults are the motor of the camera
  tilt mechanism (I2, R3, K, I8, R9 of models/tilt_mechanism.yaml).
  Equations: La di/dt = v - Ra i - K w, Jr dw/dt = K i - br w - T_shaft.
convention_version: 1
parameters: {La: 9.35e-3, Ra: 17.0, K: 0.0436, Jr: 1.6e-6, br: 1.4e-6}
elements:
  - {name: Je, type: "1", domain: electrical}
  - {name: La, type: I, value: La, domain: electrical}
  - {name: Ra, type: R, value: Ra, domain: electrical}
  - {name: K,  type: GY, value: K}
  - {name: Jm, type: "1", domain: rotational}
  - {name: Jr, type: I, value: Jr, domain: rotational}
  - {name: br, type: R, value: br, domain: rotational}
bonds: [[Je, La], [Je, Ra], [Je, K], [K, Jm], [Jm, Jr], [Jm, br]]
ports:
  - {name: v,     at: Je, domain: electrical, power: in}
  - {name: shaft, at: Jm, domain: rotational, power: out}
