name: translational_load
description: >
  Translating load: mass m with a viscous damper c to the ground on the
  1-junction Jv (the load velocity): m dv/dt = F - c v.
  Ports: rod (translational, power in, at Jv).
  Parameters: m mass [kg], c damping to ground [N s/m].
convention_version: 1
parameters: {m: 1.0, c: 5.0}
elements:
  - {name: Jv, type: "1", domain: translational}
  - {name: m,  type: I, value: m, domain: translational}
  - {name: c,  type: R, value: c, domain: translational}
bonds: [[Jv, m], [Jv, c]]
ports:
  - {name: rod, at: Jv, domain: translational, power: in}
