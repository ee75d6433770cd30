# The paper's calibration case as the paper ran it: 2nd-order Stokes, H = 0.1 m, wavelength 2 m (T = 1.13 s),
# the paper's flume (section 4.3: 15 m flat bottom from the piston at rest to the toe of a 1:3 beach, still
# water depth 1.2 m), its optimum (Table 3: H/dp = 10.204, coefsound 15.8, alpha 3.54e-3, coefh 1.8, CFL 0.176)
# in DualSPHysics's formulation (the code the paper ran; docs/formulations.md).
# Kernel: Wendland C2. The paper's text names the cubic spline, but its Eq. 6 prints 7/(4 pi h^2), the 2D
# Wendland normalisation (the cubic's is 10/(7 pi h^2)), and the cubic at coefh 1.8 (h = 2.55 dp, past its
# pairing limit 1.5 dp) pairs and damps the wave far beyond the paper's errors, in DualSPHysics as in sphwarp
# (docs/formulations.md: DualSPHysics 5.4 on the quick flume, F_T 0.563 with the cubic, 0.134 with Wendland); Wendland at
# the same parameters reaches the paper's level. The cubic as printed: configs/flume/stokes2_paper_cubic.yaml.
name: stokes2_paper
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
  kernel: wendland
  formulation: dualsphysics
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
