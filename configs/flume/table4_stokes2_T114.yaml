# Paper Table 4: Stokes 2nd order, T = 1.14 s, H/L = 0.033 (L = 2.027 m from linear dispersion, H = 0.06688 m).
# The paper's flume (section 4.3): 15 m flat bottom from the piston at rest to the toe of a 1:3
# beach, still water depth 1.2 m. SPH parameters: the paper's optimum (Table 3), H/dp = 10.204.
name: table4_stokes2_T114
case: flume
dim: 2
dp: 0.0065543
tmax: 25.0
flume:
  length: 15.0
  depth: 1.2
  beach_slope: 0.3333333333
  freeboard: 0.4
  layers: 3
wave:
  H: 0.06688
  T: 1.14
  theory: stokes2
  generation: madsen2
  ramp_periods: 2.0
physics:
  kernel: wendland            # as configs/flume/stokes2_paper.yaml (why: there)
  formulation: dualsphysics
  coefh: 1.80
  coefsound: 15.8
  alpha: 3.54e-3
  cfl: 0.176
gauges:
  interval: 0.02
  points:
    - {name: x5, x: 5.0}
    - {name: x10, x: 10.0}
    - {name: x15, x: 15.0}
output:
  frame_interval: 0.114
  diagnostics_interval: 0.05
