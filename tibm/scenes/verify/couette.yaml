# Start-up plane Couette flow: fluid at rest, walls set moving at -G ly/2 and +G ly/2 at t = 0.
# The flow is uniform in x, so a 4-cell-wide channel suffices. Used by tests/test_couette.py.
domain: {lx: 0.125, ly: 1.0, nx: 4, ny: 32}
fluid: {rho: 1.0, mu: 1.0}
flow: {shear_rate: 2.0, initial: rest}
time: {t_end: 0.05, dt: 1.0e-3}
output: {interval: 0.01, field_interval: 0.0}
