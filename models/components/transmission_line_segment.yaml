name: transmission_line_segment
description: >
  One lumped segment of a transmission line (telegrapher's model): the series
  resistance R and inductance L on the 1-junction Js (the line current), then
  the shunt capacitance C and shunt conductance G (the resistor Gs of
  resistance 1/G) on the 0-junction Jn (the voltage at the segment's end):
  L di/dt = v_in - R i - v, C dv/dt = i - G v - i_out.
  Ports: in (electrical, power in, at Js), out (electrical, power out, at
  Jn). Parameters (for the whole segment, e.g. 1 m of coaxial cable):
  R series resistance [ohm], L series inductance [H], C shunt capacitance
  [F], G shunt conductance [S]. Segments can be cascaded, out to in.
convention_version: 1
parameters: {R: 0.1, L: 2.5e-7, C: 1.0e-10, G: 1.0e-9}
elements:
  - {name: Js, type: "1", domain: electrical}
  - {name: R,  type: R, value: R, domain: electrical}
  - {name: L,  type: I, value: L, domain: electrical}
  - {name: Jn, type: "0", domain: electrical}
  - {name: C,  type: C, value: C, domain: electrical}
  - {name: Gs, type: R, value: 1/G, domain: electrical}
bonds: [[Js, R], [Js, L], [Js, Jn], [Jn, C], [Jn, Gs]]
ports:
  - {name: in,  at: Js, domain: electrical, power: in}
  - {name: out, at: Jn, domain: electrical, power: out}
