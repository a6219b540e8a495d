"""auv_energy: range-optimal speed planning and 6-DOF simulation of underwater vehicles in
ocean currents, from Python. The computation is the Rust library of the ``auv-energy``
command-line tool (``_core``, PyO3); results equal the CLI's JSON and CSV.

- :class:`Scenario` (``from_toml``, ``from_dict``: the scenario file's keys) and
  :class:`GridCurrent` (``from_xarray``: a forecast held in memory);
- :func:`plan` -> :class:`Plan` (``plan --json``; ``segments`` as a DataFrame);
- :func:`simulate` -> :class:`Simulation` (``summary.json`` and the time series);
- :func:`choose` -> :class:`Choice`, :func:`case_study` -> :class:`CaseStudy`;
- :func:`route` -> :class:`Route` (``route --json``: the route between a ``[route]``'s ends);
- :func:`sweep` -> ``pandas.DataFrame`` (``sweep.csv``), on local cores or a Dask cluster;
  :func:`sweep_summary` -> :class:`SweepSummary` (``summary.csv``, ``summary.json``).

The GIL is released while Rust works; Ctrl-C stops a long simulation. Bad input raises
``ValueError`` naming the file (or ``<dict>``), the key and the reason.
"""

from ._core import __version__
from ._results import (
    CaseStudy,
    Choice,
    Plan,
    Route,
    Simulation,
    SimulationError,
    case_study,
    choose,
    plan,
    route,
    simulate,
)
from ._scenario import GridCurrent, Scenario
from ._sweep import SweepSummary, sweep, sweep_summary

__all__ = [
    "__version__",
    "Scenario",
    "GridCurrent",
    "Plan",
    "Route",
    "Simulation",
    "SimulationError",
    "CaseStudy",
    "Choice",
    "plan",
    "route",
    "simulate",
    "choose",
    "case_study",
    "sweep",
    "sweep_summary",
    "SweepSummary",
]
