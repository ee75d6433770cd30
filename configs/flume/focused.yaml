# CPU-sized focused wave group (NewWave, Tromans et al. 1991): the 64 components of a JONSWAP spectrum (gamma 3.3,
# peak period Tp = 1.2275 s, peak wavelength 2 m in d = 0.4 m, kp d = 1.26) over 0.6-2.0 f_p, amplitudes
# A S(f_i) / sum S and phases k_i x_f - omega_i t_f, so that their crests meet at x_f = 1.5 m, t_f = 5.5 s with the
# linear crest A = 0.05 m (kp A = 0.157); second-order piston (Madsen's condition per pair of components), so the
# target holds the bound second-order waves (sphwarp.waves.focused, sphwarp.waves.irregular_second_order). The
# paddle starts over one peak period; the components carrying 99 % of A reach x_f by 4.3 s. A damping zone on the
# last 1.5 m of the flat bottom takes the group before the beach. Gauges before (0.5, 1.0 m), at (1.5 m) and past
# (2.0 m) the focus; metrics (summary.json metrics.gauges): crest, trough and their times against the target's, and
# the RMS error over A in the window of the group's passage (docs/physics.md, "Focused wave groups").
# Coarse (dp = 0.025 m, A/dp = 2) on the quick flume's Wendland kernel, coefh 1.8, coefsound 12, CFL 0.2.
name: flume_focused
case: flume
dim: 2
dp: 0.025
tmax: 7.5
flume:
  length: 4.0
  depth: 0.4
  beach_slope: 0.3333333333
  freeboard: 0.15
  layers: 3
  damping: {x_start: 2.5, x_end: 4.0, beta_max: 10.0}
wave:
  theory: focused
  H: 0.05
  L: 2.0
  focus_x: 1.5
  focus_t: 5.5
  generation: madsen2
  spectrum: jonswap
  components: 64
  f_range: [0.6, 2.0]
  ramp_periods: 1.0
physics:
  kernel: wendland
  coefh: 1.8
  coefsound: 12.0
  alpha: 3.54e-3
  cfl: 0.2
gauges:
  interval: 0.01
  height_spacing: null
  points:
    - {name: G0.5, x: 0.5}
    - {name: G1.0, x: 1.0}
    - {name: G1.5, x: 1.5}
    - {name: G2.0, x: 2.0}
output:
  frame_interval: 0.25
  diagnostics_interval: 0.05
