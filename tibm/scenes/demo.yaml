# Two filaments side by side in wall-driven shear (the paper's C-shape case, Fig. 2c),
# on a 256x64 grid so that it finishes in about a minute on a 2-core CPU. (At 128x32 the two
# filaments, which slide past each other less than a cell apart, grow grid-scale wiggles.)
domain: {lx: 2.0, ly: 0.5, nx: 256, ny: 64}
fluid: {rho: 1.0, mu: 10.0, model: navier-stokes}
flow: {shear_rate: 16.0}
filaments:
  - {center: [0.85, 0.25], length: 0.3, angle: -5.0, points: 40, bending: 0.01, stretching: 5.0e3}
  - {center: [1.15, 0.25], length: 0.3, angle: -5.0, points: 40, bending: 0.01, stretching: 5.0e3}
time: {t_end: 1.5, dt: 1.0e-4}
output: {interval: 0.01, field_interval: 0.05}
# Peskin's 4-point kernel, about a cell wide: a filament of the default kernel's width (ib.width)
# needs a grid that resolves it, and 0.016, the paper scenes' width, needs 512x128
ib: {delta: peskin4}
