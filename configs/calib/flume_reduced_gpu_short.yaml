# The reduced GPU calibration of flume_reduced_gpu.yaml cut to fit about 2-3 minutes of one H100: 8 Sobol
# designs in Phase 1 (seed 0; designs over max_steps are rejected before running, and the surrogate
# search avoids them), up to two Phase-3 verifications.
#   python -m calib run configs/calib/flume_reduced_gpu_short.yaml --out runs/calib-short-gpu
evaluator: calib.evaluate:sphwarp_flume
base_config: flume_reduced_gpu_base.yaml
evaluator_options:
  output: {plot: false}        # besides calib's defaults: no frames (output.vtk), no progress bar
  max_steps: 80000             # reject before running: the paper's optimum at H/dp 8 needs 67.8 k
  wall_time_limit: 90          # s (the first run also compiles the CUDA kernels); a run stopped by it fails
parameters:
  H_dp: {low: 3.5, high: 8.0}
  coefsound: {low: 10.0, high: 30.0}    # the rest: the paper's Table 1
  alpha: {low: 0.001, high: 0.03}
  coefh: {low: 0.5, high: 2.0}
  cfl: {low: 0.1, high: 0.5}
objectives: [F_S, F_T]
cost_key: wall_time_s
phase1: {population: 8, generations: 1, seed: 0}
phase2: {training_size: null, population: 100, generations: 200, restarts: 5}
phase3: {eps: 0.05, iterations: 2, candidates: 1}
