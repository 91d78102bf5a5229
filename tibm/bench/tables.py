"""The markdown table every bench.md section is written with."""

from __future__ import annotations


def table(title: str, intro: str, columns: list[str], rows: list[str]) -> list[str]:
    """A markdown section: heading, a sentence, a table."""
    return [f"## {title}\n", f"{intro}\n", "| " + " | ".join(columns) + " |", "|---" * len(columns) + "|",
            *rows, ""]
