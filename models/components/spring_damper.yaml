name: spring_damper
description: >
  Spring and damper in parallel between two points a and b (force = effort,
  velocity = flow). The 0-junction Jf carries the one force the element
  exerts, common to both ends; its bond to the 1-junction Jd carries the
  relative velocity v_a - v_b, which the spring Ck (compliance 1/k) and the
  damper c share while their forces add: F = k q + c (v_a - v_b), q the
  compression [m]. (The ports at a 1-junction instead would give both ends
  one velocity, with the spring and the damper between that point and the
  ground.)
  Ports: a (translational, power in, at Jf), b (translational, power out,
  at Jf). Parameters: k stiffness [N/m], c damping [N s/m].
convention_version: 1
parameters: {k: 1000.0, c: 10.0}
elements:
  - {name: Jf, type: "0", domain: translational}
  - {name: Jd, type: "1", domain: translational}
  - {name: Ck, type: C, value: 1/k, domain: translational}
  - {name: c,  type: R, value: c, domain: translational}
bonds: [[Jf, Jd], [Jd, Ck], [Jd, c]]
ports:
  - {name: a, at: Jf, domain: translational, power: in}
  - {name: b, at: Jf, domain: translational, power: out}
