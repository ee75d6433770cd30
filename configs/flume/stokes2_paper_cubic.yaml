# The paper's calibration case with the kernel its text names: the cubic spline (Monaghan & Lattanzio 1985)
# at the optimum's coefh 1.8 (h = 2.55 dp), in DualSPHysics's formulation, which always applies its tensile
# correction with the cubic. Past the cubic's pairing limit (h <= 1.5 dp) particles pair in DualSPHysics too
# (docs/formulations.md), so this case does not reach the paper's errors; configs/flume/stokes2_paper.yaml
# is the one that reproduces the paper.
# The paper's flume (section 4.3): 15 m flat bottom from the piston at rest to the toe of a 1:3
# beach, still water depth 1.2 m. SPH parameters: the paper's optimum (Table 3), H/dp = 10.204.
name: stokes2_paper_cubic
case: flume
dim: 2
dp: 0.0098001
tmax: 20.0
flume:
  length: 15.0
  depth: 1.2
  beach_slope: 0.3333333333
  freeboard: 0.4
  layers: 3
wave:
  H: 0.1
  L: 2.0
  theory: stokes2
  generation: madsen2
  ramp_periods: 2.0
physics:
  kernel: cubic
  formulation: dualsphysics   # tensile correction on with the cubic, as DualSPHysics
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
  probes:  # orbital velocity under the F_T gauge: mid-depth and 0.2 m below still water (troughs: 0.05 m)
    - {name: P_mid, x: 5.0, z: 0.6}
    - {name: P_top, x: 5.0, z: 1.0}
output:
  frame_interval: 0.1
  diagnostics_interval: 0.05
  checkpoint_interval: 5.0   # restart point every 5 s simulated (`run --resume`)
