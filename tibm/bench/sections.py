"""The registry of bench sections, in bench.md's order, and bench.md rendered from bench.json."""

from __future__ import annotations

from . import (step, case, pressure, couette, rigid, cshape, space, deflection, speed,
               coupling, render, hard, agreement, stability, jeffery, tumbling, confinement)
from .section import Section


SECTIONS: dict[str, Section] = {name: module.SECTION for name, module in (  # in bench.md's order
    ("step", step),
    ("case", case),
    ("pressure", pressure),
    ("couette", couette),
    ("rigid", rigid),
    ("cshape", cshape),
    ("space", space),
    ("deflection", deflection),
    ("speed", speed),
    ("coupling", coupling),
    ("render", render),
    ("hard", hard),
    ("agreement", agreement),
    ("stability", stability),
    ("jeffery", jeffery),
    ("tumbling", tumbling),
    ("confinement", confinement),
)}


def render_markdown(report: dict) -> str:
    """bench.md from the report (every section present in it)."""
    md = [f"# tibm benchmark\n\nMachine: {report['machine']}; backend {report['arch']}, {report['precision']}; "
          "Taichi CPU loops serialised. Sections may come from separate runs (see each one's date).\n"]
    for name, section in SECTIONS.items():
        if name in report:
            md += section.markdown(report[name])
    return "\n".join(md)
