"""Section ``confinement``: a lone rigid filament's orbit in the paper channel against a tall
one and against the resolved stadium of its width in the same channel (quasi-steady)."""

from __future__ import annotations

import math

from .jeffery import CHANNEL_LENGTHS, MARKER_SPACING, cells_across, timed_orbit
from .scenes import PAPER_WIDTH
from .section import Section
from .tables import table
from .tumbling import PAPER_GRIDS, PAPER_LENGTHS


CONFINED_STADIUM = (8, 16)  # cells across the stadium in the paper channel
CONFINED_ORIENTATIONS = 64


def run(args) -> dict:
    """Section ``confinement``: the paper's lone rigid filament (width 0.016, points auto) at the
    centre of the paper's channel (2 x 0.5) on 512x128 and 1024x256, quasi-steady, against the
    resolved stadium of its width in the same channel (8 and 16 cells across) and the same
    filament in a channel 10 lengths high (sigma = h). 64 orientations: walls within a body
    length slow the turning near alignment to a few thousandths of G, where 16 samples
    would not resolve Omega's dip."""
    from .. import rigid

    sigma = PAPER_WIDTH / 4.0
    rows = []
    for length in PAPER_LENGTHS:
        points = math.ceil(length / (1.5 * sigma) - 1e-9) + 1
        body = rigid.filament(length, PAPER_WIDTH, points, True)
        paper = [rigid.orbit(rigid.StokesChannel(2.0, 0.5, nx, ny, body, mu=10.0), CONFINED_ORIENTATIONS)
                 for nx, ny in PAPER_GRIDS]
        tall, n, _ = timed_orbit(body, CHANNEL_LENGTHS * length, sigma)
        stadium = {}
        for across in CONFINED_STADIUM:  # the body of its width, resolved, in the same channel
            h = PAPER_WIDTH / across
            shape = rigid.stadium(length + PAPER_WIDTH, PAPER_WIDTH, MARKER_SPACING * h)
            stadium[across] = rigid.orbit(rigid.StokesChannel(2.0, 0.5, cells_across(2.0, h), cells_across(0.5, h), shape, mu=10.0),
                                          CONFINED_ORIENTATIONS)
        filament = [{"grid": f"{nx}x{ny}", **_confined(o)} for (nx, ny), o in zip(PAPER_GRIDS, paper)]
        resolved = [{"across": a, **_confined(o)} for a, o in stadium.items()]
        rows.append({"L": length, "points": points, "confinement": length / 0.5, "filament": filament,
                     "omega_aligned_tall": float(-tall.omega[0] / tall.shear_rate), "half_period_tall": tall.half_period,
                     "tall_grid": n,
                     "stadium": resolved})
        print(f"[bench confinement] L = {length:g}: G t_half " + " / ".join(map(_turning, filament))
              + " in the paper channel (the stadium: " + " / ".join(map(_turning, resolved))
              + f"), {tall.half_period:.2f} in a channel 10 L high", flush=True)
    return {"rows": rows}


def _confined(orbit) -> dict:
    """A confined orbit's record: Omega / G at alignment (signed: positive turns with the shear,
    clockwise), the half period (None if the body stops) and where it stops (deg, or None)."""
    stops = orbit.stationary_angle
    return {"omega_aligned": float(-orbit.omega[0] / orbit.shear_rate),
            "half_period": None if stops is not None else orbit.half_period,
            "stops_deg": None if stops is None else math.degrees(stops)}


def _turning(record: dict) -> str:
    """G t_half, or where the body stops."""
    if record["stops_deg"] is not None:
        return f"stops at {record['stops_deg']:+.2f} deg"
    return f"{record['half_period']:.2f}"


def markdown(sec: dict) -> list[str]:
    def both(items, key, spec):
        return " / ".join(format(x[key], spec) for x in items)

    return table(f"Cross-section: the paper channel's confinement ({sec['date']})",
                  "A lone rigid filament of the paper's width at the centre of the paper's channel (2 x 0.5, "
                  "512x128 / 1024x256), quasi-steady in Stokes shear (64 orientations), beside the resolved stadium "
                  "of its width in the same channel (8 / 16 cells across) and the same filament in a channel 10 "
                  "lengths high (sigma = h): Omega / G at alignment (clockwise, with the shear, positive), "
                  "G t_half or the orientation at which the body stops (counter-clockwise from the flow), the "
                  "filament's half period against the stadium's on its finer grid, and the filament's t_half at "
                  "G = 8 and 32 (`python -m tibm bench --only confinement`).",
                  ["L", "L / channel height", "points", "Omega / G aligned: filament", "stadium", "tall channel",
                   "G t_half: filament", "stadium", "filament / stadium", "tall channel", "t_half at G = 8",
                   "at G = 32"],
                  [f"| {r['L']:g} | {r['confinement']:.1f} | {r['points']} | {both(r['filament'], 'omega_aligned', '+.5f')} | "
                   f"{both(r['stadium'], 'omega_aligned', '+.5f')} | {r['omega_aligned_tall']:+.5f} | "
                   + " / ".join(_turning(x) for x in r["filament"]) + " | "
                   + " / ".join(_turning(x) for x in r["stadium"]) + " | "
                   + (f"{r['filament'][-1]['half_period'] / r['stadium'][-1]['half_period'] - 1.0:+.1%}"
                      if r["filament"][-1]["half_period"] and r["stadium"][-1]["half_period"] else "-")
                   + f" | {r['half_period_tall']:.2f} | "
                   + (f"{r['filament'][0]['half_period'] / 8:.2f} | {r['filament'][0]['half_period'] / 32:.3f} |"
                      if r["filament"][0]["half_period"] else "- | - |")
                   for r in sec["rows"]])


SECTION = Section("a lone rigid filament's orbit in the paper channel against a tall one (quasi-steady)", run, markdown, default=False)
