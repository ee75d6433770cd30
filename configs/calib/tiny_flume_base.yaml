# A tiny 2D wave flume for calibration smoke tests (configs/calib/tiny_flume.yaml): seconds per run
# on a CPU. A 2nd-order Stokes wave, H = 0.1 m, L = 1.6 m (T = 1.08 s), in 0.35 m of water
# (kd = 1.37, H/L = 0.0625, Ursell number 6) on a 1.85 m flat bottom with a 1:1 beach. The
# calibration sets dp = H / H_dp and the four SPH parameters; the values here are a mid-range
# design (H/dp = 3.5). 1.75 s simulated: F_T at x_bar = 0.3 m over [0.6, 1.75] s (a period and three gauge
# samples, so that the samples span a whole period whatever steps they fall on), F_S on
# the profile at t_bar = 1.7 s over [0.15, 1.8] m (one wavelength), so both exist although the wave
# train is still developing: smoke-test numbers, not a validation of the solver.
name: tiny_flume
case: flume
dim: 2
dp: 0.0285714
tmax: 1.75
flume:
  length: 1.85
  depth: 0.35
  beach_slope: 1.0
  freeboard: 0.12
  layers: 3
wave:
  H: 0.1
  L: 1.6
  theory: stokes2
  generation: madsen2
  ramp_periods: 0.5
physics:
  kernel: cubic
  coefh: 1.5
  coefsound: 12.0
  alpha: 3.54e-3
  cfl: 0.375
gauges:
  interval: 0.02
  height_spacing: null
objectives:
  x_bar: 0.3
  t_window: [0.6, 1.75]
  t_bar: 1.7
  x_window: [0.15, 1.8]
output:
  frame_interval: 0.1
  diagnostics_interval: 0.05
