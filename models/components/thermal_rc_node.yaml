name: thermal_rc_node
description: >
  Thermal node with a conduction path (a pseudo bond graph: temperature is
  the effort, heat flow the flow): the heat capacity C on the 0-junction Jn
  (the node temperature T = C.q/C, C.q the stored heat [J]), then the
  conduction resistance R on the 1-junction Jc (the heat flow to the second
  port): C dT/dt = Q_in - (T - T_out)/R.
  Ports: in (thermal, power in, at Jn: the node), out (thermal, power out,
  at Jc: the far side of the conduction path). Parameters: C heat
  capacity [J/K], R thermal resistance [K/W]. Nodes can be cascaded, out
  to in.
convention_version: 1
parameters: {C: 100.0, R: 0.5}
elements:
  - {name: Jn, type: "0", domain: thermal}
  - {name: C,  type: C, value: C, domain: thermal}
  - {name: Jc, type: "1", domain: thermal}
  - {name: R,  type: R, value: R, domain: thermal}
bonds: [[Jn, C], [Jn, Jc], [Jc, R]]
ports:
  - {name: in,  at: Jn, domain: thermal, power: in}
  - {name: out, at: Jc, domain: thermal, power: out}
