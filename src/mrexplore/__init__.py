"""mrexplore: a fast, reproducible test-simulator for multi-robot exploration of 2D indoor areas.

``mrexplore.run(scenario)`` runs one exploration (:func:`mrexplore.sim.loop.run`); strategies are
registered in :mod:`mrexplore.strategies`. Sub-packages follow the data flow: ``world`` and
``sim`` hold the truth, ``robot`` and ``strategies`` the robots' belief, ``evaluation`` the
metrics, ``io`` the files, ``experiments`` the batches, ``analysis`` the reports, ``cli`` the
command line.
"""

from typing import Any

__version__ = "0.1.0"
__all__ = ["__version__", "run"]


def __getattr__(name: str) -> Any:
    # ``run`` is imported on first use: importing the package stays cheap for the CLI and workers
    if name == "run":
        from mrexplore.sim.loop import run

        return run
    raise AttributeError(f"module 'mrexplore' has no attribute {name!r}")
