# A nearly rigid filament (phi = mu G L^3 / Kb = 1) in Stokes shear between walls, started
# near vertical, where it turns fastest. Used by tests/test_jeffery.py, which doubles G with
# Kb, Ks and 1/dt so that phi and G dt stay fixed: the orbit must then take half the time.
# peskin4: on this coarse grid (L = 6 h) the cosine kernel's grid-dependent drag makes the
# turning rate wobble each time the ends cross a cell; Peskin's kernel is nearly translation-invariant.
domain: {lx: 1.0, ly: 1.0, nx: 20, ny: 20}
fluid: {rho: 1.0, mu: 10.0, model: stokes}
ib: {delta: peskin4}
flow: {shear_rate: 4.0}
filaments:
  - {center: [0.5, 0.5], length: 0.3, angle: 80.0, points: 13, bending: 1.08, stretching: 5.0e3}
time: {t_end: 0.45, dt: 1.5e-4}
output: {interval: 0.003, field_interval: 0.0}
