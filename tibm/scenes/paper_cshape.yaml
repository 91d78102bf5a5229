# The paper's Fig. 2 case "cshape": L = 0.3, G = 16, Kb = 0.01 (phi = mu G L^3 / Kb), two filaments
# side by side on the centre line, midpoints D = 0.3 apart, both inclined 5 degrees against the shear
# (angle -5: into the compressional quadrant, see docs/scenes.md, "The initial angle"); 512x128, t = 3.
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
boundary: {y: walls}
fluid: {rho: 1.0, mu: 10.0, model: navier-stokes}
flow: {shear_rate: 16, initial: shear}
filaments:
  - {center: [0.85, 0.25], length: 0.3, angle: -5.0, points: auto, bending: 0.01, stretching: auto}
  - {center: [1.15, 0.25], length: 0.3, angle: -5.0, points: auto, bending: 0.01, stretching: auto}
# dt = 6.25e-4: a time error under 1e-4 of L at t = 0.3 on the paper cases and the stiffest sweep case
# (docs/performance.md, "Speed at a stated error"); 8 steps an output.
time: {t_end: 3.0, dt: 6.25e-4}
solver: {pressure: fft}
# A filament 0.016 wide (ib.delta: gaussian, the default): an envelope of sigma = 0.004, resolved by
# the grid, so that refining the grid converges to the same filament (docs/method.md, "The width
# of the paper scenes"); points: auto spaces the points at most 1.5 sigma apart. ib.delta: peskin4 with 100
# points is the grid-tied set-up (a filament about one cell wide on every grid).
ib: {delta: gaussian, width: 0.016}
output: {interval: 0.005, field_interval: 0.05}
