name: rotational_load
description: >
  Rotating load: inertia J and viscous friction b on the 1-junction Jw (the
  load speed): J dw/dt = T - b w.
  Ports: shaft (rotational, power in, at Jw).
  Parameters: J inertia [kg m^2], b viscous friction [N m s/rad]. The
  defaults are the tilt load I15 = 0.0056 and R16 = 0.00305 of
  models/tilt_mechanism.yaml.
convention_version: 1
parameters: {J: 0.0056, b: 0.00305}
elements:
  - {name: Jw, type: "1", domain: rotational}
  - {name: J,  type: I, value: J, domain: rotational}
  - {name: b,  type: R, value: b, domain: rotational}
bonds: [[Jw, J], [Jw, b]]
ports:
  - {name: shaft, at: Jw, domain: rotational, power: in}
