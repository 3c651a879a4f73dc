name: pipe
description: >
  Pipe with laminar friction and fluid inertia: the flow resistance Rf and
  the inertance If = rho l / a in series on the 1-junction Jq (the volume
  flow): (rho l / a) dQ/dt = P_in - P_out - Rf Q.
  Ports: in (hydraulic, power in, at Jq), out (hydraulic, power out, at Jq).
  Parameters: rho fluid density [kg/m^3], l length [m], a cross-section
  area [m^2], Rf laminar resistance [Pa s/m^3] (128 mu l / (pi d^4):
  about 2e5 for water in 2 m of a 25 mm pipe).
convention_version: 1
parameters: {rho: 1000.0, l: 2.0, a: 5.0e-4, Rf: 2.0e+5}
elements:
  - {name: Jq, type: "1", domain: hydraulic}
  - {name: Rf, type: R, value: Rf, domain: hydraulic}
  - {name: If, type: I, value: rho*l/a, domain: hydraulic}
bonds: [[Jq, Rf], [Jq, If]]
ports:
  - {name: in,  at: Jq, domain: hydraulic, power: in}
  - {name: out, at: Jq, domain: hydraulic, power: out}
