"""MAC (staggered) grid geometry: the one owner of sizes, spacings and coordinates.

Cells are [i dx, (i+1) dx] x [j dy, (j+1) dy], i < nx, j < ny, on [0, lx] x [0, ly].

=========  ===============================  ==========================================
quantity   location                         array shape
=========  ===============================  ==========================================
u          x-faces (i dx, (j + 1/2) dy)      (nx, ny)
v          y-faces ((i + 1/2) dx, j dy)      (nx, ny + 1) with walls (rows 0, ny are the
                                            walls, where v = 0); (nx, ny) if periodic
p          centres ((i + 1/2) dx, (j+1/2)dy) (nx, ny)
omega      corners (i dx, j dy)              same as v
=========  ===============================  ==========================================

x is periodic (index i wraps mod nx). With walls, u and p have no unknowns on the walls;
u's wall value enters through a ghost row, u_ghost = 2 U_wall - u_adjacent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    lx: float
    ly: float
    nx: int
    ny: int
    walls: bool  # True: no-slip walls at y = 0 and y = ly; False: periodic in y

    @classmethod
    def from_scene(cls, scene) -> "Grid":
        d = scene.domain
        return cls(d.lx, d.ly, d.nx, d.ny, scene.boundary.y == "walls")

    @property
    def dx(self) -> float:
        return self.lx / self.nx

    @property
    def dy(self) -> float:
        return self.ly / self.ny

    @property
    def h(self) -> float:
        """The smaller spacing (stability and accuracy estimates)."""
        return min(self.dx, self.dy)

    @property
    def h_max(self) -> float:
        """The larger spacing: a filament's width and its point spacing must be resolved in both
        directions, so the scene's checks and ``points: auto`` size them by it (h, the smaller,
        sets the stability limits)."""
        return max(self.dx, self.dy)

    @property
    def u_shape(self) -> tuple[int, int]:
        return (self.nx, self.ny)

    @property
    def v_shape(self) -> tuple[int, int]:
        return (self.nx, self.ny + 1) if self.walls else (self.nx, self.ny)

    @property
    def p_shape(self) -> tuple[int, int]:
        return (self.nx, self.ny)

    @property
    def corner_shape(self) -> tuple[int, int]:
        return self.v_shape

    # coordinates, 1-D; combine with np.meshgrid(..., indexing="ij")
    def x_faces(self) -> np.ndarray:
        return np.arange(self.nx) * self.dx

    def x_centres(self) -> np.ndarray:
        return (np.arange(self.nx) + 0.5) * self.dx

    def y_centres(self) -> np.ndarray:
        return (np.arange(self.ny) + 0.5) * self.dy

    def y_faces(self) -> np.ndarray:
        return np.arange(self.v_shape[1]) * self.dy

    def u_coords(self):
        return np.meshgrid(self.x_faces(), self.y_centres(), indexing="ij")

    def v_coords(self):
        return np.meshgrid(self.x_centres(), self.y_faces(), indexing="ij")

    def p_coords(self):
        return np.meshgrid(self.x_centres(), self.y_centres(), indexing="ij")
