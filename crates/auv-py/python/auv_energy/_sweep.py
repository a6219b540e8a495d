"""Sweeps: every combination of launch time, ensemble member, direction and hotel load, on
the local cores or spread over a Dask cluster, as one table equal to the CLI's ``sweep.csv``."""

from __future__ import annotations

import io
import json
import math
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Union

from . import _core
from ._results import _check_scenario, _window
from ._scenario import Scenario

if TYPE_CHECKING:
    from ._core import _SweepArgs as _Request


def _request(
    launch_window: Optional[Sequence[float]],
    members: Union[str, Sequence[int], None],
    hotel_w: Optional[Sequence[float]],
    directions: bool,
    vehicles: Optional[Sequence[str]] = None,
) -> _Request:
    if members is None or (isinstance(members, str) and members.strip() == "all"):
        ms = None
    elif isinstance(members, str):
        raise ValueError(f"members: expected 'all' or a list of member numbers, got {members!r}")
    else:
        ms = []
        for m in members:
            if isinstance(m, bool) or int(m) != m or m < 0:
                raise ValueError(f"members: `{m}` is not a member number")
            ms.append(int(m))
    hs = None if hotel_w is None else [float(h) for h in hotel_w]
    if isinstance(vehicles, str):
        raise ValueError(f"vehicles: expected a list of presets or vehicle files, got {vehicles!r}")
    vs = None if vehicles is None else [str(v) for v in vehicles]
    return {
        "launch_window": _window(launch_window),
        "members": ms,
        "hotel_w": hs,
        "directions": bool(directions),
        "vehicles": vs,
    }


def _rows(scenario: Scenario, req: _Request, start: int, stop: int, jobs: Optional[int]) -> str:
    """One batch, planned in Rust (a Dask task)."""
    return _core.sweep_rows(scenario._core, req, start, stop, jobs)


def _frame(text: str) -> Any:
    header = _core.sweep_columns() + "\n"
    try:
        import pandas as pd
    except ImportError as e:
        raise ImportError("sweep returns a pandas.DataFrame: pip install pandas") from e
    return pd.read_csv(io.StringIO(header + text))


def sweep(
    scenario: Scenario,
    *,
    launch_window: Optional[Sequence[float]] = None,
    members: Union[str, Sequence[int], None] = "all",
    hotel_w: Optional[Sequence[float]] = None,
    directions: bool = False,
    vehicles: Optional[Sequence[str]] = None,
    jobs: Optional[int] = None,
    client: Any = None,
    batch_size: Optional[int] = None,
) -> Any:
    """Plans every combination and returns the table ``auv-energy sweep`` writes to
    ``sweep.csv`` (a ``pandas.DataFrame``, a row per combination in the sweep's order: columns
    ``combo``, ``launch_s``, ``member``, ``direction``, ``hotel_w``, ``vehicle``, ``mode``,
    ``range_m``, ``endurance_s``, ``energy_used_j``, ``energy_left_j``, ``reached_end``,
    ``stop_reason``, ``error``).

    ``launch_window = (from_s, to_s, step_s)``, ``members`` (``"all"`` or member numbers),
    ``hotel_w`` (W), ``directions`` and ``vehicles`` (presets or vehicle files, each in place
    of the scenario's ``[vehicle]``, its power curve calibrated) are the CLI's flags. Without ``client`` it plans on
    ``jobs`` threads (every core by default). With a ``dask.distributed.Client`` the
    combinations go to the cluster in batches of ``batch_size`` (default: four batches per
    worker thread), each batch a task that plans in Rust on one thread; the scenario is sent to
    every worker once. The table is the same whatever the threads, batches or workers.

    >>> from auv_energy import Scenario, sweep
    >>> sc = Scenario.from_dict({
    ...     "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    ...     "battery": {"initial_energy_j": 1.728e6},
    ...     "path": {"straight_m": 50000.0},
    ...     "current": {"kind": "tidal", "constituents": [
    ...         {"amplitude_ned_mps": [0.4, 0.0, 0.0], "period_s": 44712.0}]},
    ... })
    >>> df = sweep(sc, launch_window=(0, 21600, 10800), hotel_w=[10, 40])
    >>> len(df), list(df["hotel_w"])
    (6, [10, 40, 10, 40, 10, 40])
    """
    sc = _check_scenario(scenario)
    req = _request(launch_window, members, hotel_w, directions, vehicles)
    n = _core.sweep_count(sc._core, req)
    if client is None:
        return _frame(_rows(sc, req, 0, n, jobs))
    workers = client.nthreads()
    threads = max(1, sum(workers.values()))
    size = batch_size or max(1, math.ceil(n / (4 * threads)))
    if size < 1:
        raise ValueError(f"batch_size: must be >= 1, got {batch_size}")
    shared = client.scatter(sc, broadcast=True)
    futures = [
        client.submit(_rows, shared, req, a, min(a + size, n), 1, pure=False)
        for a in range(0, n, size)
    ]
    return _frame("".join(client.gather(futures)))


class SweepSummary:
    """Over the members, per launch time, direction and hotel load: what ``auv-energy sweep``
    writes to ``summary.csv`` (:attr:`table`) and ``summary.json`` (:meth:`to_dict`: the
    counts and the best launches)."""

    __slots__ = ("table", "_d")

    def __init__(self, table: Any, d: Dict[str, Any]) -> None:
        self.table = table
        self._d = d

    @property
    def best_launches(self) -> List[Dict[str, Any]]:
        """Per direction and hotel load, the launch with the highest probability of reaching
        the end with the reserve intact (then the highest median range)."""
        return [dict(b) for b in self._d["best_launches"]]

    def to_dict(self) -> Dict[str, Any]:
        """``summary.json``."""
        return dict(json.loads(json.dumps(self._d)))


def sweep_summary(rows: Any, name: str = "sweep") -> SweepSummary:
    """The summary of a sweep's rows (the DataFrame :func:`sweep` returns, or ``sweep.csv``
    read with pandas): per launch time, direction and hotel load the probability of reaching
    the end with the reserve intact over the members and the 10/50/90 % quantiles of range and
    of energy left, computed by the same code as the CLI's ``summary.csv``; ``name`` is the
    sweep's name in :meth:`SweepSummary.to_dict`.

    >>> from auv_energy import Scenario, sweep, sweep_summary
    >>> sc = Scenario.from_dict({
    ...     "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    ...     "battery": {"initial_energy_j": 1.728e6},
    ...     "path": {"straight_m": 50000.0},
    ...     "ensemble": {"members": [
    ...         {"kind": "uniform", "velocity_ned_mps": [0.3, 0.0, 0.0]},
    ...         {"kind": "uniform", "velocity_ned_mps": [-0.3, 0.0, 0.0]}]},
    ... })
    >>> s = sweep_summary(sweep(sc, hotel_w=[10, 40]))  # against 0.3 m/s, only the light load gets there
    >>> s.table[["hotel_w", "members", "p_reach_end"]].values.tolist()
    [[10.0, 2.0, 0.5], [40.0, 2.0, 0.0]]
    """
    import pandas as pd

    text = rows.to_csv(index=False, na_rep="", float_format=None)
    csv_text, summary = _core.sweep_summary(text, name)
    return SweepSummary(pd.read_csv(io.StringIO(csv_text)), json.loads(summary))
