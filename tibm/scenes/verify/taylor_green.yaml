# Taylor-Green vortex in a periodic unit box: u = U sin kx cos ky e^{-2 nu k^2 t}.
# Used by tests/test_taylor_green.py.
domain: {lx: 1.0, ly: 1.0, nx: 32, ny: 32}
boundary: {y: periodic}
fluid: {rho: 1.0, mu: 0.05}
flow: {initial: taylor-green, amplitude: 1.0}
time: {t_end: 0.1, dt: 1.0e-3}
output: {interval: 0.01, field_interval: 0.0}
