# Hard case: a filament close to the bottom wall (its points 2.6 to 4.9 cells from the wall
# at t = 0), where the delta kernel's stencil reaches the wall rows.
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
fluid: {rho: 1.0, mu: 10.0}
flow: {shear_rate: 16.0}
filaments:
  - {center: [1.0, 0.0146], length: 0.1, angle: -5.0, points: 100, bending: 0.05, stretching: 1.0e4}
time: {t_end: 3.0, dt: 1.0e-4}
output: {interval: 0.005, field_interval: 0.1}
# the 4-point kernel these hard cases were measured with (docs/validation.md, "Stability")
ib: {delta: peskin4}
