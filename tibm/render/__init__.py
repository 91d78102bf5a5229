"""Headless rendering: frames, movies and the paper's figures (matplotlib Agg; no Taichi)."""
