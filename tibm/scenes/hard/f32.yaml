# Hard case: paper_cshape in single precision (f32 velocity and filaments; the pressure solve stays f64).
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
fluid: {rho: 1.0, mu: 10.0}
flow: {shear_rate: 16}
filaments:
  - {center: [0.85, 0.25], length: 0.3, angle: -5.0, points: 100, bending: 0.01, stretching: 1.0e4}
  - {center: [1.15, 0.25], length: 0.3, angle: -5.0, points: 100, bending: 0.01, stretching: 1.0e4}
time: {t_end: 3.0, dt: 1.0e-4}
output: {interval: 0.005, field_interval: 0.1}
backend: {precision: f32}
# the 4-point kernel these hard cases were measured with (docs/validation.md, "Stability")
ib: {delta: peskin4}
