evaluator: calib.evaluate:sphwarp_flume
base_config: /work/main/configs/calib/flume_reduced_gpu_base.yaml
evaluator_options:
  output:
    plot: false
  max_steps: 80000
  wall_time_limit: 90
parameters:
  H_dp:
    low: 3.5
    high: 8.0
  coefsound:
    low: 10.0
    high: 30.0
  alpha:
    low: 0.001
    high: 0.03
  coefh:
    low: 0.5
    high: 2.0
  cfl:
    low: 0.1
    high: 0.5
objectives:
- F_S
- F_T
cost_key: wall_time_s
phase1:
  population: 8
  generations: 1
  seed: 0
  crossover_prob: 0.9
  crossover_eta: 15.0
  mutation_prob: 0.6
  mutation_eta: 20.0
phase2:
  training_size: null
  training_select: last
  kernel: matern52
  nugget: 1.0e-08
  noise: false
  restarts: 5
  population: 100
  generations: 200
  seed: 1
  failure_model: true
phase3:
  rule: ideal_distance
  weights: null
  candidates: 1
  eps: 0.05
  iterations: 2
sensitivity:
  split: midpoint
verify: []
report:
  resolution: null
