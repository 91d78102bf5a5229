# Hard case: a filament off the centre line drifts with the flow (u = G (0.35 - 0.25) = 3.2)
# across the periodic boundary at x = lx several times.
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
fluid: {rho: 1.0, mu: 10.0}
flow: {shear_rate: 32.0}
filaments:
  - {center: [1.9, 0.35], length: 0.2, angle: -5.0, points: 100, bending: 0.05, stretching: 1.0e4}
time: {t_end: 3.0, dt: 1.0e-4}
output: {interval: 0.005, field_interval: 0.1}
# the 4-point kernel these hard cases were measured with (docs/validation.md, "Stability")
ib: {delta: peskin4}
