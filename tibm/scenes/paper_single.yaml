# One filament alone in the paper's channel: paper_cshape.yaml's F1 without its neighbour, for
# the isolation baseline (isolation_sweep.yaml) against which the pair's interaction is measured.
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
boundary: {y: walls}
fluid: {rho: 1.0, mu: 10.0, model: navier-stokes}
flow: {shear_rate: 16, initial: shear}
filaments:
  - {center: [0.85, 0.25], length: 0.3, angle: -5.0, points: auto, bending: 0.01, stretching: auto}
# dt = 6.25e-4: a time error under 1e-4 of L at t = 0.3 on the paper cases and the stiffest sweep case
# (docs/performance.md, "Speed at a stated error"); 8 steps an output.
time: {t_end: 3.0, dt: 6.25e-4}
solver: {pressure: fft}
# A filament 0.016 wide (docs/method.md, "The width of the paper scenes"); points: auto
# spaces the points at most 1.5 sigma apart (sigma = 0.004).
ib: {delta: gaussian, width: 0.016}
output: {interval: 0.005, field_interval: 0.05}
