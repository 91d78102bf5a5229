"""A section of ``python -m tibm bench``: what it runs and how bench.md shows it."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Section:
    """One section of the benchmark: a line for --help, its run (args -> the record kept in
    bench.json), its markdown (the record -> bench.md's lines) and whether it is in the default set."""

    help: str
    run: Callable[[argparse.Namespace], dict]
    markdown: Callable[[dict], list[str]]
    default: bool = True
