name: gear_pair_compliant
description: >
  Gear pair with a compliant mesh: the transformer n (w_mesh = n w_in,
  T_in = n T_mesh) followed by the mesh stiffness k and mesh damping c in
  parallel (Kelvin-Voigt). The 0-junction Jt carries the one mesh torque,
  common to the gear side and the output side; its bond to the 1-junction Jd
  carries the mesh deflection rate w_mesh - w_out, common to the spring
  Ck (compliance 1/k) and the damper c, whose torques add:
  T_mesh = k q + c (w_mesh - w_out), q the mesh deflection [rad].
  Ports: in (rotational, power in, at the transformer), out (rotational,
  power out, at Jt). Parameters: n speed ratio w_out/w_in [-], k mesh
  stiffness [N m/rad], c mesh damping [N m s/rad].
convention_version: 1
parameters: {n: 1.0, k: 100.0, c: 0.01}
elements:
  - {name: n,  type: TF, value: n, domain: rotational}
  - {name: Jt, type: "0", domain: rotational}
  - {name: Jd, type: "1", domain: rotational}
  - {name: Ck, type: C, value: 1/k, domain: rotational}
  - {name: c,  type: R, value: c, domain: rotational}
bonds: [[n, Jt], [Jt, Jd], [Jd, Ck], [Jd, c]]
ports:
  - {name: in,  at: n,  domain: rotational, power: in}
  - {name: out, at: Jt, domain: rotational, power: out}
