"""The package's version, the one place it is written (pyproject.toml reads it; run.h5, the
checkpoint and the xarray view record it)."""

__version__ = "0.1.0"
