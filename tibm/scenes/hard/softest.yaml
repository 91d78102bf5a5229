# Hard case: the softest filaments (L = 0.3, Kb = 1e-4) at G = 32: phi = 8.6e4, strongly buckled, complex orbits.
domain: {lx: 2.0, ly: 0.5, nx: 512, ny: 128}
fluid: {rho: 1.0, mu: 10.0}
flow: {shear_rate: 32}
filaments:
  - {center: [0.85, 0.25], length: 0.3, angle: -5.0, points: 100, bending: 1.0e-4, stretching: 1.0e4}
  - {center: [1.15, 0.25], length: 0.3, angle: -5.0, points: 100, bending: 1.0e-4, stretching: 1.0e4}
time: {t_end: 3.0, dt: 1.0e-4}
output: {interval: 0.005, field_interval: 0.1}
# the 4-point kernel these hard cases were measured with (docs/validation.md, "Stability")
ib: {delta: peskin4}
