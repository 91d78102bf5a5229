"""Benchmark sections with a module of their own, registered in :data:`tibm.bench.SECTIONS`."""
