"""The log-log figure the work-precision and stability sections draw."""

from __future__ import annotations

from pathlib import Path


def loglog(path: Path, series, xlabel: str, ylabel: str, title: str = "") -> None:
    """One log-log figure; series: (x values, y values, matplotlib format, label)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for x, y, fmt, label in series:
        ax.loglog(x, y, fmt, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
