name: hydraulic_cylinder
description: >
  Single-acting hydraulic cylinder: the 0-junction Jp (the chamber
  pressure P) with the internal leakage Rl (flow P/Rl past the piston), then
  the piston, a transformer of modulus 1/A from the hydraulic to the
  translational domain (P = F/A, v = Q_piston/A with the convention
  TF e_a = m e_b, f_b = m f_a). Q_in = P/Rl + A v.
  Ports: fluid (hydraulic, power in, at Jp), rod (translational, power out,
  at the piston transformer). Parameters: A piston area [m^2],
  Rl leakage resistance [Pa s/m^3] (large: little leakage).
convention_version: 1
parameters: {A: 1.0e-3, Rl: 1.0e+12}
elements:
  - {name: Jp, type: "0", domain: hydraulic}
  - {name: Rl, type: R, value: Rl, domain: hydraulic}
  - {name: piston, type: TF, value: 1/A}
bonds: [[Jp, Rl], [Jp, piston]]
ports:
  - {name: fluid, at: Jp, domain: hydraulic, power: in}
  - {name: rod,   at: piston, domain: translational, power: out}
