# CPU-sized wave flume: the paper's wavelength (2 m) in shallower water (d = 0.4 m) on a 5 m flat
# bottom, coarse (H/dp = 3.2); the paper's optimal coefh and alpha (Table 3) with the Wendland kernel (the
# cubic spline pairs at coefh 1.8: docs/results.md), coefsound 12 and
# CFL 0.2 (larger time steps) to fit a 2-core CPU.
# The first gauge (G1, x = 0.8 m) sees three developed periods (after t_dev = ramp + x/c_g + 2T)
# before the run ends; the F_T gauge at x_bar = 5/3 m is read until the beach reflection returns.
# About 10 minutes on a 2-core CPU (one Warp thread).
name: flume_quick
case: flume
dim: 2
dp: 0.025
tmax: 8.2
flume:
  length: 5.0
  depth: 0.4
  beach_slope: 0.3333333333
  freeboard: 0.15
  layers: 3
wave:
  H: 0.08
  L: 2.0
  theory: stokes2
  generation: madsen2
  ramp_periods: 1.0
physics:
  kernel: wendland
  coefh: 1.8
  coefsound: 12.0
  alpha: 3.54e-3
  cfl: 0.2
gauges:
  interval: 0.02
  points:
    - {name: G1, x: 0.8}
  probes:  # orbital velocity at x_bar, mid-depth and 0.1 m below still water (troughs reach 0.04 m)
    - {name: P_mid, x: 1.6667, z: 0.2}
    - {name: P_top, x: 1.6667, z: 0.3}
output:
  frame_interval: 0.1
  diagnostics_interval: 0.05
