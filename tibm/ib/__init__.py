"""Immersed-boundary parts: delta kernels, spreading/interpolation, filament forces."""
