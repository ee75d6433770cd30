# calib on real SPH runs, CPU-sized: the tiny flume of tiny_flume_base.yaml, 5-25 s a run on one CPU
# core (about 1e3-2e3 particles, 1e3-4e3 steps), the whole calibration about 5 minutes.
#   python -m calib run configs/calib/tiny_flume.yaml --out runs/calib-tiny
# tests/calib/test_calib_sphwarp.py runs it with fewer designs. The bounds are Table 1's narrowed to the
# cheap, stable corner of the space (coarse H/dp, low coefsound, high CFL).
evaluator: calib.evaluate:sphwarp_flume
base_config: tiny_flume_base.yaml
evaluator_options:
  output: {plot: false}        # besides calib's defaults: no frames (output.vtk), no progress bar
  wall_time_limit: 120         # s; a run stopped by it is a failed design
parameters:
  H_dp: {low: 3.0, high: 4.0}
  coefsound: {low: 10.0, high: 13.0}
  alpha: {low: 0.001, high: 0.03}
  coefh: {low: 1.2, high: 1.8}
  cfl: {low: 0.3, high: 0.45}
objectives: [F_S, F_T]
cost_key: particle_steps
phase1: {population: 8, generations: 2, seed: 0}
phase2: {training_size: null, population: 40, generations: 40, restarts: 2}
phase3: {eps: 0.05, iterations: 2}
verify:                        # python -m calib verify DIR: the optimum on a 3rd-order Stokes reference
  - {name: stokes3, options: {overrides: {wave.theory: stokes3}}}
