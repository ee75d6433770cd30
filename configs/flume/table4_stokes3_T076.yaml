# Paper Table 4: Stokes 3rd order, T = 0.76 s, H/L = 0.07 (L = 0.902 m from linear dispersion, H = 0.06313 m).
# The paper's flume (section 4.3): 15 m flat bottom from the piston at rest to the toe of a 1:3
# beach, still water depth 1.2 m. SPH parameters: the paper's optimum (Table 3), H/dp = 10.204.
name: table4_stokes3_T076
case: flume
dim: 2
dp: 0.0061868
tmax: 25.0
flume:
  length: 15.0
  depth: 1.2
  beach_slope: 0.3333333333
  freeboard: 0.4
  layers: 3
wave:
  H: 0.06313
  T: 0.76
  theory: stokes3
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
  interval: 0.019
  points:
    - {name: x5, x: 5.0}
    - {name: x10, x: 10.0}
    - {name: x15, x: 15.0}
output:
  frame_interval: 0.076
  diagnostics_interval: 0.05
