"""Fluid solver parts: MAC-grid operators (Taichi), direct spectral solves, pressure solvers."""
