name: flume_reduced
case: flume
dim: 2
dp: 0.012514350581142157
tmax: 7.0
flume:
  length: 6.0
  depth: 1.2
  beach_slope: 0.3333333333
  freeboard: 0.3
  layers: 3
wave:
  H: 0.1
  L: 2.0
  theory: stokes2
  generation: madsen2
  ramp_periods: 1.0
physics:
  kernel: cubic
  coefh: 0.8780824713559081
  coefsound: 10.049417101750878
  alpha: 0.02994106861021429
  cfl: 0.19417819415628132
gauges:
  interval: 0.02
  points:
  - name: x3
    x: 3.0
  height_spacing: 0.5
objectives:
  x_bar: 1.5
  t_window:
  - 5.1
  - 7.0
  t_bar: 7.0
  x_window:
  - 1.2
  - 3.25
output:
  frame_interval: 0.1
  diagnostics_interval: 0.05
