name: mass
description: >
  Point mass: the inertia m on the 1-junction Jv (its velocity),
  m dv/dt = F. Ports: contact (translational, power in, at Jv: the force on
  the mass, its velocity). Parameters: m mass [kg].
convention_version: 1
parameters: {m: 1.0}
elements:
  - {name: Jv, type: "1", domain: translational}
  - {name: m,  type: I, value: m, domain: translational}
bonds: [[Jv, m]]
ports:
  - {name: contact, at: Jv, domain: translational, power: in}
