"""The scene's schema: its sections as frozen, typed models, with their defaults and the rules
that tie keys together (``stretching: auto``, ``points: auto``, the width's resolution).

A scene is one YAML mapping with the sections below (every key but ``domain`` has a default;
docs/scenes.md lists them all). Reading a scene file, the overrides and the messages of a
scene that is not valid are :mod:`tibm.scene_file`'s; errors are collected into
:class:`SceneError`, one line per problem, each naming the key path (``filaments.0.length``),
the value given and what is allowed.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .coupling import SCHEMES
from .geometry import bending_length
from .grid import Grid
from .ib.support import MIN_SIGMA_CELLS, WIDTH_PER_SIGMA, Kernel

PRESSURE_SOLVERS = ("fft", "cg", "jacobi")


class SceneError(Exception):
    """A scene that cannot be used. ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class _Section(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", frozen=True, allow_inf_nan=False)


class Domain(_Section):
    """Rectangle [0, lx] x [0, ly] split into nx x ny square-or-not cells."""

    lx: float = Field(gt=0, description="channel length (periodic direction)")
    ly: float = Field(gt=0, description="channel height (wall to wall)")
    nx: int = Field(gt=0, description="cells in x (even, >= 4)")
    ny: int = Field(gt=0, description="cells in y (>= 4)")

    @model_validator(mode="after")
    def _sizes(self):
        if self.nx < 4 or self.nx % 2:
            raise ValueError(f"domain.nx: got {self.nx}; must be an even integer >= 4")
        if self.ny < 4:
            raise ValueError(f"domain.ny: got {self.ny}; must be an integer >= 4")
        return self


class Boundary(_Section):
    """x is always periodic; y is bounded by moving no-slip walls, or periodic (verification)."""

    x: Literal["periodic"] = "periodic"
    y: Literal["walls", "periodic"] = "walls"


class Fluid(_Section):
    rho: float = Field(1.0, gt=0, description="density")
    mu: float = Field(10.0, gt=0, description="dynamic viscosity")
    model: Literal["navier-stokes", "stokes"] = "navier-stokes"


class Flow(_Section):
    """Wall-driven shear: walls move at -G ly/2 (bottom) and +G ly/2 (top)."""

    shear_rate: float = Field(16.0, description="G; wall speeds are -G ly/2 and +G ly/2")
    initial: Literal["shear", "rest", "taylor-green"] = Field(
        "shear", description="shear: u = G (y - ly/2); rest: u = 0; taylor-green: periodic vortex"
    )
    amplitude: float = Field(1.0, description="taylor-green velocity amplitude U")


class Filament(_Section):
    """A straight filament at t = 0, centred at ``center``, inclined ``angle`` degrees to x."""

    center: list[float] = Field(min_length=2, max_length=2)
    length: float = Field(gt=0)
    angle: float = Field(0.0, description="degrees, counter-clockwise from the flow direction")
    points: Union[Literal["auto"], Annotated[int, Field(ge=3)]] = Field(
        100, description="Lagrangian points (points - 1 links), or auto: links of at most half a grid cell"
    )
    bending: float = Field(0.01, ge=0, description="Kb")
    stretching: Union[Literal["auto"], Annotated[float, Field(gt=0)]] = Field(
        "auto", description="Ks, or auto: max(1e4, mu G L / 0.005), for a length error below about 0.5 %"
    )
    tie: Union[Literal["auto"], Annotated[float, Field(gt=0)]] = Field(
        "auto", description="Kt, with ib.cross_section: rotlet: how stiffly each point's cross-section is tied to "
                            "the tangent (a shear rigidity, force units); auto: the stretching stiffness Ks"
    )

    def initial_points(self) -> list[tuple[float, float]]:
        """Point coordinates at t = 0, evenly spaced along the straight filament."""
        c, s = math.cos(math.radians(self.angle)), math.sin(math.radians(self.angle))
        n = self.points
        out = []
        for k in range(n):
            arc = self.length * (k / (n - 1) - 0.5)
            out.append((self.center[0] + arc * c, self.center[1] + arc * s))
        return out


# stretching: auto. Inextensibility is a penalty: a filament under tension T stretches by T / Ks.
# The largest tension in shear is that of a straight filament through the extensional axis
# (45 deg): a flat plate of length L in 2D Stokes flow with strain rate E = G / 2 carries
# T = 4 mu E (L / 2) = mu G L at its middle (the traction jump 4 mu E x / sqrt(a^2 - x^2)
# integrated over a half, a = L / 2). Measured at 512x128, (L, G, Kb) = (0.3, 32, 1): peak length
# change 1.05 % at Ks = 1e4 and 0.35 % at 3e4, against mu G L / Ks = 0.96 % and 0.32 %.
AUTO_STRETCHING_FLOOR = 1.0e4  # the value the paper's sweep used throughout before auto
AUTO_STRETCHING_STRAIN = 0.005  # target length error of auto (the bound in the issue is 1 %)


def auto_stretching(mu: float, shear_rate: float, length: float) -> float:
    """Ks for ``stretching: auto``: max(1e4, mu |G| L / 0.005) (see above)."""
    return max(AUTO_STRETCHING_FLOOR, mu * abs(shear_rate) * length / AUTO_STRETCHING_STRAIN)


LINK_PER_SIGMA = 1.5  # points: auto with a Gaussian kernel: links of at most 1.5 sigma


def auto_points(length: float, h: float, kernel: Kernel | None = None) -> int:
    """Points for ``points: auto``. With a grid-tied kernel the fewest whose links are at most
    h / 2 (the usual IB rule, close enough that the fluid sees no gap between points); with the
    Gaussian the fewest whose links are at most 1.5 sigma, whatever the grid: a row of envelopes
    that far apart sums to a line force uniform to exp(-2 pi^2 / 1.5^2) = 1.5e-4, and the
    closer the points, the less the fluid sees the modes in which neighbouring links lengthen
    and shorten in turn, which it then neither drives nor damps (near the free ends such a mode
    grew to 1.5 % of a link with links of sigma, 0.5 % with 1.5 sigma; docs/method.md)."""
    if kernel is None or kernel.grid_tied:
        link = 0.5 * h
    else:
        link = LINK_PER_SIGMA * kernel.sigma
    return max(3, math.ceil(length / link - 1e-9) + 1)


class Time(_Section):
    t_end: float = Field(gt=0)
    dt: Union[Literal["auto"], Annotated[float, Field(gt=0)]] = Field(
        description="time step, or auto: the smallest stability limit of the active terms"
    )
    dt_max: float = Field(1.0e-3, gt=0, description="dt: auto never goes above this")


class Solver(_Section):
    pressure: Literal["fft", "cg", "jacobi"] = "fft"
    tolerance: float = Field(1e-10, gt=0, lt=1, description="relative residual, iterative solvers")
    max_iterations: int = Field(200000, gt=0, description="iterative solvers")


class IB(_Section):
    delta: Literal["gaussian", "peskin4", "cosine4"] = Field(
        "gaussian", description="gaussian (a Gaussian envelope of physical width ib.width, resolved by the grid), "
                               "peskin4 (Peskin's 4-point) or cosine4 (the paper's; a near-rigid filament turns the "
                               "wrong way with it, see docs/method.md); the 4-point kernels are about a grid cell wide"
    )
    width: Union[Annotated[float, Field(gt=0)], Literal["auto"], None] = Field(
        "auto", description=f"the filaments' hydrodynamic width (length units), for delta: gaussian; the envelope's "
                            f"sigma is width / {WIDTH_PER_SIGMA:g} and the grid must resolve it "
                            f"(h <= {MIN_SIGMA_CELLS:g} sigma); auto: the narrowest width the grid resolves "
                            f"({WIDTH_PER_SIGMA * MIN_SIGMA_CELLS:g} h, so that it narrows as the grid is refined), "
                            "none for the 4-point kernels"
    )
    cross_section: Literal["rotlet", "none"] = Field(
        "rotlet", description="rotlet: each point carries its orientation and exchanges torque with the fluid "
                            "through the same envelope as its force, tied to the tangent (a rod of width ib.width "
                            "that tumbles as a body does); none: force-only points (a line that turns as a material "
                            "line does when straight; docs/method.md)"
    )
    coupling: str = Field(
        "implicit",
        description="time stepping of the points, a scheme of tibm.coupling.SCHEMES: implicit (implicit "
                    "midpoint, fluid inside the solve; order 2), damped (linearly implicit; order 0.3-0.8) or "
                    "explicit forces",
    )
    @field_validator("coupling")
    @classmethod
    def _registered_coupling(cls, value: str) -> str:
        if value not in SCHEMES:
            raise ValueError(f"ib.coupling: got {value!r}; allowed are {', '.join(SCHEMES)}")
        return value

    mobility_factor: float = Field(
        1.0, gt=0, description="damped: c = factor x the measured local one-step mobility"
    )
    tolerance: float = Field(
        1e-6, gt=0, lt=1, description="implicit: stop when the points' displacement changes by less than "
                                     "this fraction of dt max|u| (how far the fastest fluid moves in a step)"
    )
    max_iterations: int = Field(50, gt=0, description="implicit: fluid solves a step at most")


class Output(_Section):
    interval: float = Field(0.01, gt=0, description="sim time between filament/diagnostic outputs")
    field_interval: float = Field(0.1, ge=0, description="sim time between flow-field outputs; 0: none")
    log_interval: float = Field(10.0, gt=0, description="wall seconds between progress reports: log lines off a terminal, summary.json and checkpoint rewrites")
    formats: list[Literal["hdf5", "xdmf"]] = Field(
        ["hdf5", "xdmf"], description="the run folder's output formats (tibm.output): hdf5 (run.h5, required: "
                                      "the run's record) and xdmf (run.xdmf, run.h5 described for ParaView and VisIt)")

    @model_validator(mode="after")
    def _formats(self):
        if "hdf5" not in self.formats or len(set(self.formats)) != len(self.formats):
            raise ValueError(f"output.formats: got {self.formats}; each format at most once, and hdf5 among them "
                             "(run.h5 is what analyze, continue and render read)")
        return self


class Render(_Section):
    """Frames drawn during the run (``render: off`` for none); ``python -m tibm render`` redraws."""

    interval: float = Field(0.02, gt=0, description="sim time between frames")
    field: Literal["vorticity", "speed", "pressure"] = "vorticity"
    zoom: Union[None, Literal["auto"], Annotated[str, Field(pattern=r"^F[1-9][0-9]*$")],
                Annotated[list[float], Field(min_length=4, max_length=4)]] = Field(
        None, description="null: the whole channel; auto: a box around the filaments; F1, F2, ...: a box around "
                          "that filament alone; [x0, x1, y0, y1]"
    )
    size: Annotated[list[int], Field(min_length=2, max_length=2)] = Field(
        [960, 320], description="frame [width, height] in pixels"
    )
    fps: int = Field(20, gt=0, description="movie frames per second")
    formats: list[Literal["png", "mp4", "gif"]] = Field(["mp4"], description="png frames, mp4 (H.264), gif")
    points: bool = Field(False, description="mark the Lagrangian points")

    @model_validator(mode="after")
    def _size(self):
        if min(self.size) < 64:
            raise ValueError(f"render.size: got {self.size}; width and height must be >= 64 pixels")
        return self


class Backend(_Section):
    arch: Literal["cpu", "cuda", "auto"] = "cpu"
    precision: Literal["f64", "f32"] = "f64"


class Scene(_Section):
    name: str = Field("", description="run name; default: the scene file's stem")
    domain: Domain
    boundary: Boundary = Boundary()
    fluid: Fluid = Fluid()
    flow: Flow = Flow()
    filaments: list[Filament] = []
    time: Time
    solver: Solver = Solver()
    ib: IB = IB()
    output: Output = Output()
    render: Optional[Render] = Render()
    backend: Backend = Backend()

    @field_validator("render", mode="before")
    @classmethod
    def _render_off(cls, value):
        """``render: off`` (YAML reads it as false), ``render: none`` or null: no frames."""
        return None if value in (False, None, "off", "none") else value

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        d = self.domain
        g = Grid.from_scene(self)  # the spacings (grid.py owns the geometry)
        # stretching and points: auto -> numbers, so that everything downstream (and scene.yaml)
        # sees them; the shear comes from the walls only (a periodic y boundary has none)
        shear = self.flow.shear_rate if self.boundary.y == "walls" else 0.0
        ib = self.ib
        choices = []  # what an auto value was resolved to, one line each (Scene.choices)
        if ib.width in ("auto", None):  # the 4-point kernels have none; the Gaussian the narrowest the grid resolves
            width = WIDTH_PER_SIGMA * MIN_SIGMA_CELLS * g.h_max if ib.delta == "gaussian" and self.filaments else None
            if width is not None:
                choices.append(f"ib.width: auto -> {width:.4g} ({WIDTH_PER_SIGMA * MIN_SIGMA_CELLS:g} h, the narrowest "
                               "width this grid resolves; the filament narrows as the grid is refined: set "
                               "ib.width for a body of its own, e.g. 0.016 as the paper scenes)")
            ib = ib.model_copy(update={"width": width})
            object.__setattr__(self, "ib", ib)
        object.__setattr__(self, "_choices", choices)
        if ib.delta != "gaussian" and ib.width is not None:
            raise ValueError(f"ib.width: got {ib.width}; only ib.delta: gaussian has a width (the {ib.delta} "
                             "kernel's is about one grid cell); remove it (--set ib.width=null) or set ib.delta: gaussian")
        kernel = Kernel.from_ib(ib) if self.filaments else None  # a scene without filaments spreads nothing
        if kernel is not None and not kernel.resolved_by(g.dx, g.dy):
            need = MIN_SIGMA_CELLS / kernel.sigma  # cells per unit length
            nx, ny = math.ceil(d.lx * need - 1e-9), math.ceil(d.ly * need - 1e-9)
            nx += nx % 2
            raise ValueError(
                f"ib.width: got {ib.width} on a {d.nx}x{d.ny} grid (h = {g.h_max:.4g}); the Gaussian's sigma "
                f"= width / {WIDTH_PER_SIGMA:g} = {kernel.sigma:.4g} must span at least {MIN_SIGMA_CELLS:g} cells: "
                f"use domain.nx >= {nx} and domain.ny >= {ny}, or a width >= "
                f"{WIDTH_PER_SIGMA * MIN_SIGMA_CELLS * g.h_max:.4g}")
        if ib.cross_section == "rotlet" and ib.coupling == "damped" and self.filaments:
            raise ValueError("ib.coupling: got 'damped' with ib.cross_section: rotlet; the damped update has no "
                             "orientation unknowns: use ib.coupling: implicit or explicit, or ib.cross_section: none")
        resolved = []
        for fil in self.filaments:
            ks = auto_stretching(self.fluid.mu, shear, fil.length) if fil.stretching == "auto" else fil.stretching
            resolved.append(fil.model_copy(update={
                "stretching": ks, "tie": ks if fil.tie == "auto" and ib.cross_section == "rotlet" else fil.tie,
                "points": auto_points(fil.length, g.h_max, kernel) if fil.points == "auto" else fil.points}))
        object.__setattr__(self, "filaments", resolved)  # frozen model: set once, while validating
        for i, fil in enumerate(self.filaments):
            pts = fil.initial_points()
            cx, cy = fil.center
            if not (0 <= cx < d.lx and 0 < cy < d.ly):
                problems.append(
                    f"filaments.{i}.center: got {fil.center}; must lie inside the domain "
                    f"[0, {d.lx}) x (0, {d.ly})"
                )
            elif self.boundary.y == "walls":
                ys = [p[1] for p in pts]
                margin = kernel.reach(g.dx, g.dy)
                if min(ys) < margin or max(ys) > d.ly - margin:
                    problems.append(
                        f"filaments.{i}: spans y in [{min(ys):.4g}, {max(ys):.4g}]; every point must stay at "
                        f"least the delta kernel's reach, {kernel.reach_cells(g.dx, g.dy):g} cells ({margin:.4g}), "
                        f"from the walls y = 0 and y = {d.ly}"
                    )
        if self.flow.initial == "taylor-green" and self.boundary.y != "periodic":
            problems.append("flow.initial: got 'taylor-green'; needs boundary.y: periodic")
        if self.flow.initial == "taylor-green" and not math.isclose(d.lx, d.ly):
            problems.append(
                f"flow.initial: got 'taylor-green' with lx = {d.lx} != ly = {d.ly}; "
                "the vortex is an exact solution only in a square box"
            )
        zoom = self.render.zoom if self.render is not None else None
        if isinstance(zoom, str) and zoom != "auto" and int(zoom[1:]) > len(self.filaments):
            problems.append(f"render.zoom: got {zoom!r}; the scene has {len(self.filaments)} filament(s): "
                            f"allowed are auto, F1 ... F{len(self.filaments)} or [x0, x1, y0, y1]")
        if self.time.dt != "auto" and self.time.dt > self.time.t_end:
            problems.append(f"time.dt: got {self.time.dt}; must not exceed time.t_end = {self.time.t_end}")
        if problems:
            raise ValueError("\n".join(problems))
        return self

    @property
    def choices(self) -> list[str]:
        """What this scene's ``auto`` values were resolved to, where the choice changes the model
        (ib.width), one line each: the command line prints them before the run."""
        return list(getattr(self, "_choices", []))

    def model_warnings(self) -> list[str]:
        """Where the scene asks the filament model for more than it holds, one line each: a
        filament of physical width w (``ib.delta: gaussian``) whose bending length
        l_b = (Kb / mu |G|)^(1/3) (:func:`tibm.geometry.bending_length`) is below w: outside the
        assumptions of a beam with bending energy alone, and the shapes
        sharpen with each refinement of the grid instead of converging (docs/validation.md,
        "Accuracy of the sweep tiers")."""
        shear = abs(self.flow.shear_rate) if self.boundary.y == "walls" else 0.0
        if self.ib.delta != "gaussian" or self.ib.width is None or shear == 0.0:
            return []
        w = self.ib.width
        lines = []
        for i, fil in enumerate(self.filaments):
            l_b = bending_length(fil.bending, self.fluid.mu, shear)
            if l_b < w:
                lines.append(f"filaments.{i}: bending length (Kb / mu G)^(1/3) = {l_b:.3g} is below the "
                             f"width {w:g} (Kb = {fil.bending:g}): the beam model does not hold and its shapes do not "
                             f"converge with the grid (docs/validation.md); Kb >= "
                             f"{self.fluid.mu * shear * w ** 3:.3g} keeps it above")
        return lines

    @property
    def wall_speeds(self) -> tuple[float, float]:
        """(bottom, top) wall speeds; zero for a periodic y boundary."""
        if self.boundary.y == "periodic":
            return (0.0, 0.0)
        half = 0.5 * self.flow.shear_rate * self.domain.ly
        return (-half, half)
