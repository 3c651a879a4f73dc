name: quarter_car
description: >
  Quarter-car suspension driven by the road's vertical velocity: body mass ms
  and wheel mass mu, suspension spring (Cs = 1/ks) and damper bs between them,
  tyre spring (Ct = 1/kt) between wheel and road. Deflections from static
  equilibrium (no gravity).
convention_version: 1
elements:
  - {name: Vr,   type: Sf, domain: translational, input: u_vr}
  - {name: Jt,   type: "0", domain: translational}                          # tyre force
  - {name: Ct,   type: C, domain: translational, value: 6.666666666666667e-06}   # kt = 150000 N/m
  - {name: Ju,   type: "1", domain: translational}                          # wheel velocity
  - {name: mu,   type: I, domain: translational, value: 40.0}
  - {name: Js,   type: "0", domain: translational}                          # suspension force
  - {name: Jb,   type: "1", domain: translational}                          # body velocity
  - {name: ms,   type: I, domain: translational, value: 250.0}
  - {name: Jrel, type: "1", domain: translational}                          # wheel minus body velocity
  - {name: Cs,   type: C, domain: translational, value: 6.666666666666667e-05}   # ks = 15000 N/m
  - {name: bs,   type: R, domain: translational, value: 1000.0}             # N s/m
bonds:
  - [Vr, Jt]
  - [Jt, Ct]
  - [Jt, Ju]
  - [Ju, mu]
  - [Ju, Js]
  - [Js, Jb]
  - [Jb, ms]
  - [Js, Jrel]
  - [Jrel, Cs]
  - [Jrel, bs]
expected:                               # by hand from Newton's law on each mass
  error: null
  order: 4
  states: [ms.p, mu.p, Cs.q, Ct.q]
  inputs: [u_vr]
  A: [[-4.0, 25.0, 15000.0, 0.0],
      [4.0, -25.0, -15000.0, 150000.0],
      [-0.004, 0.025, 0.0, 0.0],
      [0.0, -0.025, 0.0, 0.0]]
  B: [[0.0], [0.0], [0.0], [1.0]]
  eigenvalues: [[-12.821529970142, 62.280640035316], [-12.821529970142, -62.280640035316],
                [-1.678470029858, 7.268477777894], [-1.678470029858, -7.268477777894]]
  causality: {conflict: false, dependent_storage: [], arbitrary_R: 0}
