name: belt_drive_compliant
description: >
  Belt drive with an elastic belt: the 0-junction Jb (the belt torque on the
  driving pulley) joins the 1-junction Jd of the belt stretch rate
  w_in - w_a, on which the belt compliance Ck (1/k) and the belt damping c
  sit in parallel (T_belt = k q + c (w_in - w_a), q the stretch [rad]), and
  then the pulley ratio n (transformer: w_out = n w_a, T_belt = n T_out).
  Ports: in (rotational, power in, at Jb: the driving pulley),
  out (rotational, power out, at the transformer: the driven pulley).
  Parameters: k belt stiffness seen at the driving pulley [N m/rad],
  c belt damping [N m s/rad], n pulley ratio w_out/w_in [-] (default 1/36
  as the tilt mechanism).
convention_version: 1
parameters: {k: 50.0, c: 0.002, n: 0.02778}
elements:
  - {name: Jb, type: "0", domain: rotational}
  - {name: Jd, type: "1", domain: rotational}
  - {name: Ck, type: C, value: 1/k, domain: rotational}
  - {name: c,  type: R, value: c, domain: rotational}
  - {name: n,  type: TF, value: n, domain: rotational}
bonds: [[Jb, Jd], [Jd, Ck], [Jd, c], [Jb, n]]
ports:
  - {name: in,  at: Jb, domain: rotational, power: in}
  - {name: out, at: n,  domain: rotational, power: out}
