name: rlc_stage
description: >
  One RLC ladder stage: the series resistor R and inductor L on the
  1-junction Js (the series current), then the shunt capacitor C on the
  0-junction Jn (the output node voltage):
  L di/dt = v_in - R i - v_C, C dv_C/dt = i - i_out.
  Ports: in (electrical, power in, at Js), out (electrical, power out, at
  Jn). Parameters: R series resistance [ohm], L series inductance [H],
  C shunt capacitance [F]. Stages can be cascaded, out to in.
convention_version: 1
parameters: {R: 1.0, L: 1.0e-3, C: 1.0e-6}
elements:
  - {name: Js, type: "1", domain: electrical}
  - {name: R,  type: R, value: R, domain: electrical}
  - {name: L,  type: I, value: L, domain: electrical}
  - {name: Jn, type: "0", domain: electrical}
  - {name: C,  type: C, value: C, domain: electrical}
bonds: [[Js, R], [Js, L], [Js, Jn], [Jn, C]]
ports:
  - {name: in,  at: Js, domain: electrical, power: in}
  - {name: out, at: Jn, domain: electrical, power: out}
