name: hydraulic_tank
description: >
  Open tank with vertical walls: the hydraulic capacitance Ct = A/(rho g) on
  the 0-junction Jp (the pressure at the bottom). Its state Ct.q is the
  stored volume [m^3]; the pressure is rho g h = Ct.q/Ct and the level is
  h = Ct.q/A. Ports: fluid (hydraulic, power in, at Jp: the pressure at the
  bottom, the volume flow into the tank). Parameters: A cross-section
  area [m^2], rho fluid density [kg/m^3], g gravitational
  acceleration [m/s^2].
convention_version: 1
parameters: {A: 1.0, rho: 1000.0, g: 9.81}
elements:
  - {name: Jp, type: "0", domain: hydraulic}
  - {name: Ct, type: C, value: A/(rho*g), domain: hydraulic}
bonds: [[Jp, Ct]]
ports:
  - {name: fluid, at: Jp, domain: hydraulic, power: in}
