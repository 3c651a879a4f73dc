name: belt_drive
description: >
  Belt drive of the camera tilt mechanism: the 0-junction Jb (the torque on
  the driving pulley, common to the belt) with the belt slip friction R, then
  the pulley ratio n (transformer: w_out = n w_a, T_b = n T_out) to the
  driven pulley. The slip speed w_in - w_a flows into R:
  T_b = R (w_in - w_out/n).
  Ports: in (rotational, power in, at Jb: the driving pulley),
  out (rotational, power out, at the transformer: the driven pulley).
  Parameters: R belt slip friction [N m s/rad], n pulley ratio
  w_out/w_in [-]. The defaults are R12 = 0.002 and m2 = 0.02778 (1/36) of
  models/tilt_mechanism.yaml.
convention_version: 1
parameters: {R: 0.002, n: 0.02778}
elements:
  - {name: Jb, type: "0", domain: rotational}
  - {name: R,  type: R, value: R, domain: rotational}
  - {name: n,  type: TF, value: n, domain: rotational}
bonds: [[Jb, R], [Jb, n]]
ports:
  - {name: in,  at: Jb, domain: rotational, power: in}
  - {name: out, at: n,  domain: rotational, power: out}
