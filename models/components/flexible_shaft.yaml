name: flexible_shaft
description: >
  Torsionally flexible shaft between two rotating ends: torsional stiffness k
  and torsional damping c in parallel (Kelvin-Voigt). The 0-junction Jt
  carries the one shaft torque, common to both ends; its bond to the
  1-junction Jd carries the twist rate w_in - w_out, common to the spring Ck
  (compliance 1/k) and the damper c: T = k q + c (w_in - w_out), q the
  twist [rad].
  Ports: in (rotational, power in, at Jt), out (rotational, power out, at Jt).
  Parameters: k torsional stiffness [N m/rad], c torsional damping
  [N m s/rad].
convention_version: 1
parameters: {k: 1000.0, c: 0.1}
elements:
  - {name: Jt, type: "0", domain: rotational}
  - {name: Jd, type: "1", domain: rotational}
  - {name: Ck, type: C, value: 1/k, domain: rotational}
  - {name: c,  type: R, value: c, domain: rotational}
bonds: [[Jt, Jd], [Jd, Ck], [Jd, c]]
ports:
  - {name: in,  at: Jt, domain: rotational, power: in}
  - {name: out, at: Jt, domain: rotational, power: out}
