name: rlc_series
description: >
  Series RLC circuit on one 1-junction (one current), driven by a voltage
  source.
convention_version: 1
elements:
  - {name: V,  type: Se, domain: electrical, input: u_V}
  - {name: J,  type: "1", domain: electrical}
  - {name: R1, type: R, domain: electrical, value: 2.0}     # ohm
  - {name: L1, type: I, domain: electrical, value: 0.5}     # henry
  - {name: C1, type: C, domain: electrical, value: 0.1}     # farad
bonds:
  - [V, J]
  - [J, R1]
  - [J, L1]
  - [J, C1]
outputs: [L1.f, C1.e]
expected:                               # by hand from Kirchhoff's voltage law
  error: null
  order: 2
  states: [L1.p, C1.q]
  inputs: [u_V]
  A: [[-4.0, -10.0], [2.0, 0.0]]        # [[-R/L, -1/C], [1/L, 0]]
  B: [[1.0], [0.0]]
  eigenvalues: [[-2.0, 4.0], [-2.0, -4.0]]   # s^2 + 4 s + 20
  transfer_functions:
    - {input: u_V, output: L1.f, num: [2.0, 0.0], den: [1.0, 4.0, 20.0]}   # I/V = C s/(LC s^2 + RC s + 1)
    - {input: u_V, output: C1.e, num: [20.0], den: [1.0, 4.0, 20.0]}
  causality: {conflict: false, dependent_storage: [], arbitrary_R: 0}
