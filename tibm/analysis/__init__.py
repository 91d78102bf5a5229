"""tibm.analysis: what the paper measures, from any filament trajectory X of shape (T, N, 2).

NumPy, SciPy and matplotlib only; never imports Taichi. Reads saved runs through :mod:`tibm.io`.

    tumbles(t, X)       half turns: count, times, periods            (tibm.analysis.tumbling)
    classify(t, X, G)   orbit class (.label, .evidence)               (tibm.analysis.orbits)
    analyze_run(run)    the analysis.json content of a saved run      (tibm.analysis.run)
    offset_ratio(mu, G, L, Kb)   phi = mu G L^3 / Kb (Eq. 24)

Shape measures per frame are in :mod:`tibm.analysis.shape`, spectra in
:mod:`tibm.analysis.spectra`, figures in :mod:`tibm.analysis.figures`; the command line is
``python -m tibm analyze RUN_DIR [RUN_DIR ...]`` (:mod:`tibm.analysis.cli`).
"""

from .orbits import CLASSES, OrbitClass, classify
from .run import analyze_filament, analyze_run, filament_series, offset_ratio
from ..geometry import inclination_deg, orientation, unwrapped_orientation
from .shape import shape_series
from .tumbling import Tumbles, count_tumbles, jeffery_fit, tumbles

__all__ = [
    "CLASSES", "OrbitClass", "Tumbles", "analyze_filament", "analyze_run", "classify", "count_tumbles",
    "filament_series", "inclination_deg", "jeffery_fit", "offset_ratio", "orientation", "shape_series",
    "tumbles", "unwrapped_orientation",
]
