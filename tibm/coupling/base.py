"""The coupling-scheme contract and the registry the schemes are found in by name.

A coupling scheme decides how one time step moves the filament points: which force the
fluid stages spread, at which points, and how the points move (``ib.coupling``). A scheme is
a :class:`CouplingScheme` subclass in its own module of this package, decorated with
:func:`register`; it

* owns its work arrays (allocated in ``__init__`` from the stepper's sizes; the stepper is
  not kept: every call receives it),
* composes a step only from the stepper's public stage parts
  (:meth:`tibm.timestep.TwoStageIB.stage_one`, ``stage_two``, ``stage_two_rhs``,
  ``stage_two_trial``, ``commit_trial``, ``interpolate``, ``local_mobility``, ``max_speed``),
* returns what its next steps depend on from :meth:`~CouplingScheme.state` (a checkpoint,
  flat NumPy arrays and numbers) and takes it back in :meth:`~CouplingScheme.restore`,
* reports what a step cost in :meth:`~CouplingScheme.diagnostics` (summary.json),
* carries ``order``, its order in time measured on the coupled two-filament problem, which
  tests/test_coupling.py asserts.

The registry is what ``ib.coupling`` accepts (:mod:`tibm.config` reads it). So that the
scene's schema needs no compiler, a scheme module imports its Taichi parts (:mod:`tibm.ib`)
inside the methods that take a step, not at the top.

Adding a scheme: a module here with the class, its import in ``tibm/coupling/__init__.py``,
and an order test (tests/test_coupling.py).
"""

from __future__ import annotations

from typing import ClassVar

SCHEMES: dict[str, type["CouplingScheme"]] = {}


class CouplingNotConverged(RuntimeError):
    """A scheme's iteration did not reach its tolerance: the step cannot be taken."""


class CouplingScheme:
    """One way to move the points in a step; see the module docstring for the contract."""

    name: ClassVar[str]
    order: ClassVar[float]  # measured on the coupled problem (tests/test_coupling.py)
    fluid_solves_per_step: ClassVar[float] = 2.0  # fixed-cost schemes: stage 1 and stage 2

    def __init__(self, ib, stepper):
        """ib: the scene's ``ib`` section; stepper: read for sizes only, not kept."""

    def step(self, s, dt: float) -> None:
        """Advance the stepper ``s`` (fluid and points) by dt."""
        raise NotImplementedError

    def state(self) -> dict:
        """What the next steps depend on beyond the stepper's fields and points (a checkpoint)."""
        return {}

    def restore(self, s, state: dict) -> None:
        """Back to a :meth:`state` of the same scheme for the same scene."""

    def diagnostics(self) -> dict:
        """What a step cost, for summary.json."""
        return {"scheme": self.name, "fluid_solves_per_step": self.fluid_solves_per_step}


def register(cls: type[CouplingScheme]) -> type[CouplingScheme]:
    """Class decorator: make the scheme available as ``ib.coupling: <cls.name>``."""
    if cls.name in SCHEMES:
        raise ValueError(f"coupling scheme {cls.name!r} registered twice")
    SCHEMES[cls.name] = cls
    return cls


def build(scene, stepper) -> CouplingScheme:
    """The coupling scheme the scene names (``ib.coupling``), sized for ``stepper``."""
    name = scene.ib.coupling
    if name not in SCHEMES:
        raise ValueError(f"ib.coupling: got {name!r}; allowed are {', '.join(SCHEMES)}")
    return SCHEMES[name](scene.ib, stepper)
