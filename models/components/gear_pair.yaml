name: gear_pair
description: >
  Rigid, lossless gear pair: one transformer n between the input and the
  output shaft. With the convention TF e_a = n e_b, f_b = n f_a (bond a in,
  bond b out): w_out = n w_in and T_in = n T_out, so n is the speed ratio
  w_out/w_in (n < 1 reduces the speed and multiplies the torque by 1/n).
  Ports: in (rotational, power in, at the transformer), out (rotational,
  power out, at the transformer). Parameters: n speed ratio w_out/w_in [-];
  the default 1.0 is the gearbox m1 of the camera tilt mechanism.
convention_version: 1
parameters: {n: 1.0}
elements:
  - {name: n, type: TF, value: n, domain: rotational}
bonds: []
ports:
  - {name: in,  at: n, domain: rotational, power: in}
  - {name: out, at: n, domain: rotational, power: out}
