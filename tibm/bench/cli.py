"""``python -m tibm bench``: the command line. Runs the sections asked for, merges their records into
OUT/bench.json and renders OUT/bench.md from it (:mod:`tibm.bench.sections`)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from .. import resources
from .sections import SECTIONS, render_markdown


def _case_argument(parser, value: str):
    """--case SWEEP:TIER:INDEX -> (a label, the sweep's Case); argparse's error (exit status 2)
    for anything else."""
    from ..sweep.spec import SweepError, load_sweep

    parts = value.rsplit(":", 2)
    if len(parts) != 3 or not parts[2].isdigit():
        parser.error(f"--case: got {value!r}; SWEEP:TIER:INDEX is required, e.g. scenes/paper_sweep.yaml:full:116")
    path, tier, index = Path(parts[0]), parts[1], int(parts[2])
    try:
        cases = load_sweep(path, tier).cases
    except SweepError as exc:
        parser.error(f"--case: {exc}")
    if index >= len(cases):
        parser.error(f"--case: got index {index}; {path} has cases 0 to {len(cases) - 1}")
    return f"{path.name} tier {tier} case {index}", cases[index]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tibm bench", formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="sections:\n" + "".join(f"  {name:<10}  {section.help}\n" for name, section in SECTIONS.items()),
        description="Benchmarks: the step's cost and its breakdown, the pressure solvers, speed against error,\n"
                    "stability, the hard cases. Writes OUT/bench.md and bench.json (re-running a section keeps\n"
                    "the others), and PNGs for the couette, rigid, cshape, coupling and stability sections.")
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "auto"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--steps", type=int, default=100, help="timed steps per grid")
    p.add_argument("--grids", default="256x64,512x128,1024x256", help="comma-separated NXxNY")
    p.add_argument("--only", default=",".join(name for name, section in SECTIONS.items() if section.default),
                   help="comma-separated sections, of: " + ", ".join(SECTIONS) + " (default: all but "
                        + ", ".join(name for name, section in SECTIONS.items() if not section.default) + ")")
    p.add_argument("--case", default="scenes/paper_sweep.yaml:full:116",
                   help="the case section's SWEEP:TIER:INDEX (default: L = 0.3, G = 16, Kb = 2.5e-3 at 512x128, dt = 1e-4)")
    p.add_argument("--case-repeats", type=int, default=1)
    p.add_argument("--case-t-end", type=float, default=None, help="shorten the case (default: its t_end)")
    p.add_argument("--stability-grid", default="512x128")
    p.add_argument("--stability-cases", default="corners", choices=("corners", "all"),
                   help="corners: L and Kb extremes at each G (12 cases); all: the 144-case sweep")
    p.add_argument("--stability-steps", type=int, default=200)
    p.add_argument("--hard-dir", type=Path, default=Path("scenes/hard"), help="scenes for the hard section")
    p.add_argument("--out", type=Path, default=Path("renders/bench"))
    args = p.parse_args(argv)
    unknown = sorted(set(args.only.split(",")) - set(SECTIONS))
    if unknown:
        p.error(f"--only: got {', '.join(unknown)}; sections are {', '.join(SECTIONS)}")
    case_arg = _case_argument(p, args.case) if "case" in args.only.split(",") else None
    if args.case_repeats < 1:
        p.error(f"--case-repeats: got {args.case_repeats}; at least 1 run is needed")
    from .. import backend

    arch = backend.init(args.arch, args.precision)
    sections = set(args.only.split(","))
    grids = [tuple(int(n) for n in g.split("x")) for g in args.grids.split(",")]
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "bench.json"
    report: dict = json.loads(path.read_text()) if path.exists() else {}
    same = report.get("arch") == arch and report.get("precision") == args.precision
    report = {**(report if same else {}), "machine": resources.machine(), "arch": arch, "precision": args.precision}
    date = time.strftime("%Y-%m-%d %H:%M")
    print(f"[tibm bench] {arch}/{args.precision} on {resources.machine()}", flush=True)

    args.arch, args.grid_sizes, args.case_choice = arch, grids, case_arg
    for name, section in SECTIONS.items():
        if name in sections:
            report[name] = {"date": date, **section.run(args)}

    # merge into the file as it is now: another bench run may have written sections meanwhile
    latest = json.loads(path.read_text()) if path.exists() else {}
    if latest.get("arch") == arch and latest.get("precision") == args.precision:
        report = {**latest, **{k: v for k, v in report.items() if k in sections or k in ("machine", "arch", "precision")}}
    path.write_text(json.dumps(report, indent=2))
    text = render_markdown(report)
    (args.out / "bench.md").write_text(text + "\n")
    print(text)
    return 0
