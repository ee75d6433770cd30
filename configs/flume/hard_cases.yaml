# Short, coarse wave flume for the hard-case sweep (benchmarks/hard_cases.py):
# the quick flume's wave (H 0.08 m, L 2 m, d 0.4 m, T = 1.23 s) on a 2.5 m flat bottom with a 1:2 beach
# and 2 s of simulated time. The sweep sets dp = wave.H / H_dp and the four SPH parameters of the
# paper's Table 1 box; the values below (H/dp 3.5, the paper's optimum of Table 3) are only the base.
# The objective windows are set by hand, early, so that F_S and F_T exist in a 2 s run (the default
# windows from the group velocity would start after ~3 s): they measure a wave still developing, so
# their values compare corners with each other, not with the paper.
#   F_T: gauge at x_bar = 0.6 m, t in [0.75, 2.0] s (just over one period);
#   F_S: profile at t_bar = 2.0 s over x in [0.2, 2.2] m (one wavelength; the front has reached ~2 m).
# Particles: 3 170 at H/dp 3.5, 31 779 at H/dp 12.5 (`python benchmarks/hard_cases.py --dry-run`).
name: flume_hard_cases
case: flume
dim: 2
dp: 0.022857142857142857   # 0.08 / 3.5
tmax: 2.0
flume:
  length: 2.5
  depth: 0.4
  beach_slope: 0.5
  freeboard: 0.2
  layers: 3
wave:
  H: 0.08
  L: 2.0
  theory: stokes2
  generation: madsen2
  ramp_periods: 0.5
physics:
  kernel: cubic
  coefh: 1.8
  coefsound: 15.8
  alpha: 3.54e-3
  cfl: 0.176
stability:
  wall_time_limit: 300.0   # the sweep sets its own (--wall-limit)
gauges:
  interval: 0.02
  points: []
  height_spacing: null
objectives:
  x_bar: 0.6
  t_window: [0.75, 2.0]
  t_bar: 2.0
  x_window: [0.2, 2.2]
output:
  frame_interval: 0.0
  vtk: false
  plot: false
  progress: false
  diagnostics_interval: 0.02
