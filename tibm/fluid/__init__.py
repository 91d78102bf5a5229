"""Fluid solver parts: MAC-grid operators (Taichi), the fused Fourier-space stage for the channel, direct spectral solves, pressure solvers."""
