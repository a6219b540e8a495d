"""Plans, simulations, comparisons and the case study: what the CLI prints as JSON, as
Python objects with numpy arrays and (when pandas is installed) DataFrames."""

from __future__ import annotations

import copy
import json
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import _core
from ._scenario import Scenario, read_text


def _pandas() -> Any:
    try:
        import pandas

        return pandas
    except ImportError:
        return None


def _table(columns: Dict[str, np.ndarray]) -> Any:
    """A DataFrame of ``columns`` with pandas, else the dict of numpy arrays itself."""
    pd = _pandas()
    return pd.DataFrame(columns) if pd is not None else columns


def _records(rows: Sequence[Dict[str, Any]], names: Sequence[str]) -> Dict[str, np.ndarray]:
    out = {}
    for n in names:
        values = [r[n] for r in rows]
        out[n] = np.array(values, dtype=float) if all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
        ) else np.array(values)
    return out


def _check_scenario(scenario: Any) -> Scenario:
    if not isinstance(scenario, Scenario):
        raise TypeError(
            "expected a Scenario (Scenario.from_toml(path) or Scenario.from_dict(d)), "
            f"got a {type(scenario).__name__}"
        )
    return scenario


_SEGMENT_COLUMNS = (
    "start_s",
    "end_s",
    "start_m",
    "end_m",
    "water_speed_mps",
    "ground_speed_mps",
    "power_w",
    "energy_end_j",
    "transient_j",
)


class Plan:
    """A speed schedule and its predicted energy: the fields of ``auv-energy plan --json``
    (``docs/scenario.md``) as attributes; :meth:`to_dict` is that JSON object."""

    __slots__ = ("_d",)

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d

    name = property(lambda self: self._d["name"], doc="The scenario's name.")
    mode = property(lambda self: self._d["mode"], doc="The planner.")
    objective = property(lambda self: self._d["objective"], doc="max_range or min_energy.")
    deadline_s = property(lambda self: self._d["deadline_s"], doc="The deadline (s), if any.")
    deadline_met = property(lambda self: self._d["deadline_met"], doc="Whether it is met.")
    range_m = property(lambda self: self._d["range_m"], doc="Distance along the path (m).")
    endurance_s = property(lambda self: self._d["endurance_s"], doc="Time at the stop (s).")
    energy_used_j = property(lambda self: self._d["energy_used_j"], doc="Energy used (J).")
    reached_end = property(lambda self: self._d["reached_end"], doc="Whether the end is reached.")
    stop_reason = property(lambda self: self._d["stop_reason"], doc="Why it stops.")
    path_length_m = property(lambda self: self._d["path_length_m"], doc="The path's length (m).")
    transients = property(lambda self: self._d["transients"], doc="Transients paid.")
    range_error_m = property(lambda self: self._d["range_error_m"], doc="Audit: range error (m).")
    energy_error_j = property(
        lambda self: self._d["energy_error_j"], doc="Audit: energy error (J)."
    )
    robust = property(
        lambda self: copy.deepcopy(self._d.get("robust")),
        doc="On an ensemble: the robust schedule, the candidates and the value of perfect "
        "information (``plan --json``'s ``robust``); else None.",
    )

    @property
    def segments(self) -> Any:
        """The schedule, a row per segment: a ``pandas.DataFrame`` (a dict of numpy arrays
        without pandas) with the contract's columns (``start_s``, ``end_s``, ``start_m``,
        ``end_m``, ``water_speed_mps``, ``ground_speed_mps``, ``power_w``, ``energy_end_j``,
        ``transient_j``)."""
        return _table(_records(self._d["segments"], _SEGMENT_COLUMNS))

    def to_dict(self) -> Dict[str, Any]:
        """The ``plan --json`` object (a copy)."""
        return copy.deepcopy(self._d)

    def __repr__(self) -> str:
        return (
            f"Plan({self.name!r}, mode={self.mode!r}, range_m={self.range_m:.1f}, "
            f"energy_used_j={self.energy_used_j:.1f}, reached_end={self.reached_end})"
        )


def plan(scenario: Scenario, *, robust: Optional[str] = None) -> Plan:
    """Plans the scenario's speed schedule, as ``auv-energy plan --json`` does. On a scenario
    with an ``[ensemble]``, :attr:`Plan.robust` is the robust schedule over its members, by
    ``robust`` (``"reach_probability"``, ``"range_quantile:0.1"``, ``"off"``; by default the
    scenario's ``[ensemble] robust``), as ``plan --robust``.

    >>> from auv_energy import Scenario, plan
    >>> sc = Scenario.from_dict({
    ...     "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    ...     "battery": {"initial_energy_j": 1.728e6},
    ...     "path": {"straight_m": 50000.0},
    ...     "current": {"kind": "uniform", "velocity_ned_mps": [0.3, 0.0, 0.0]},
    ...     "planner": {"mode": "optimal"},
    ... })
    >>> p = plan(sc)
    >>> p.reached_end, p.stop_reason
    (True, 'end_of_path')
    >>> round(p.to_dict()["range_m"])
    50000
    """
    sc = _check_scenario(scenario)
    return Plan(json.loads(_core.plan_json(sc._core, robust)))


class Route:
    """A route between two points and the speed schedule along it: ``auv-energy route
    --json`` as attributes and :meth:`to_dict`; the waypoints and the segments as tables."""

    __slots__ = ("_d",)

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d

    name = property(lambda self: self._d["name"], doc="The scenario's name.")
    objective = property(
        lambda self: self._d["objective"], doc="min_energy, min_time or max_range."
    )
    reached_end = property(
        lambda self: self._d["reached_end"], doc="Whether the goal is reached."
    )
    endurance_s = property(
        lambda self: self._d["endurance_s"], doc="Time to the goal, or to the stop (s)."
    )
    energy_used_j = property(lambda self: self._d["energy_used_j"], doc="Energy used (J).")
    path_length_m = property(
        lambda self: self._d["path_length_m"], doc="The route's length (m)."
    )
    straight_line_chosen = property(
        lambda self: self._d["straight_line_chosen"],
        doc="Whether the straight line was kept (no better route found).",
    )
    straight_line = property(
        lambda self: copy.deepcopy(self._d["straight_line"]),
        doc="The straight line's plan (a dict), or None when it crosses land or an avoided area.",
    )
    gain = property(
        lambda self: copy.deepcopy(self._d["gain"]),
        doc="The straight line's energy and time less the route's (a dict), or None.",
    )
    method = property(
        lambda self: copy.deepcopy(self._d["method"]),
        doc="The search, the refinement's levels and the stated accuracy (a dict).",
    )

    @property
    def waypoints(self) -> Any:
        """The route's waypoints: ``lat_deg, lon_deg, depth_m`` for a geographic route, else
        ``north_m, east_m, down_m`` (a DataFrame; a dict of numpy arrays without pandas)."""
        if "waypoints_geo" in self._d:
            names, rows = ("lat_deg", "lon_deg", "depth_m"), self._d["waypoints_geo"]
        else:
            names, rows = ("north_m", "east_m", "down_m"), self._d["waypoints_ned_m"]
        a = np.asarray(rows, dtype=float).reshape(-1, 3)
        return _table({n: a[:, i] for i, n in enumerate(names)})

    @property
    def segments(self) -> Any:
        """The speed schedule along the route (``plan --json``'s segments)."""
        return _table(_records(self._d["segments"], _SEGMENT_COLUMNS))

    def to_dict(self) -> Dict[str, Any]:
        """The ``route --json`` object (a copy)."""
        return copy.deepcopy(self._d)

    def __repr__(self) -> str:
        return (
            f"Route({self.name!r}, {self.objective}, {len(self._d['segments'])} segments, "
            f"endurance_s={self.endurance_s:.1f}, energy_used_j={self.energy_used_j:.1f}, "
            f"straight_line_chosen={self.straight_line_chosen})"
        )


def route(path: "os.PathLike[str] | str") -> Route:
    r"""Plans the route and speed schedule between the ends of a scenario file's ``[route]``
    table, as ``auv-energy route FILE --json`` does (``docs/scenario.md``, "Routes").

    >>> import os, tempfile
    >>> from auv_energy import route
    >>> text = "\n".join([
    ...     "[power]", "hotel_w = 20.0", "propulsion_coefficient = 24.0", "max_speed_mps = 2.0",
    ...     "[battery]", "initial_energy_j = 2.0e7",
    ...     "[route]", "from_ned_m = [0.0, 0.0]", "to_ned_m = [0.0, 10000.0]",
    ...     'objective = "min_time"', "water_speed_mps = 1.0", "search_cells = 16",
    ...     "[current]", 'kind = "linear"', "velocity_ned_mps = [0.0, 0.0, 0.0]",
    ...     "gradient_per_s = [[0.0, 0.0, 0.0], [1e-4, 0.0, 0.0], [0.0, 0.0, 0.0]]",
    ... ])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = os.path.join(d, "r.toml")
    ...     _ = open(f, "w").write(text)
    ...     r = route(f)
    >>> r.reached_end, r.straight_line_chosen
    (True, False)
    >>> r.gain["time_fraction"] > 0.03
    True
    """
    p, text, directory = read_text(path)
    return Route(json.loads(_core.route_json(p, text, directory, {})))


class SimulationError(RuntimeError):
    """A simulation that failed numerically (a non-finite state, a singularity, a divergence):
    not a result. Its :attr:`simulation` holds what the run recorded up to the failure."""

    def __init__(self, message: str, simulation: "Simulation") -> None:
        super().__init__(message)
        self.simulation = simulation


class Simulation:
    """A closed-loop run: ``summary.json`` of ``auv-energy simulate`` as attributes and
    :meth:`to_dict`, and the time series (``timeseries.csv``'s columns, at full precision)."""

    __slots__ = ("_d", "_columns", "_values")

    def __init__(self, d: Dict[str, Any], columns: List[str], values: np.ndarray) -> None:
        self._d = d
        self._columns = columns
        self._values = values

    name = property(lambda self: self._d["name"], doc="The scenario's name.")
    vehicle = property(lambda self: self._d["vehicle"], doc="The vehicle's name.")
    distance_m = property(lambda self: self._d["distance_m"], doc="Distance along the path (m).")
    duration_s = property(lambda self: self._d["duration_s"], doc="Duration (s).")
    energy_used_j = property(lambda self: self._d["energy_used_j"], doc="Energy used (J).")
    final_energy_j = property(lambda self: self._d["final_energy_j"], doc="Energy left (J).")
    stop_reason = property(lambda self: self._d["stop_reason"], doc="Why it stopped.")
    fault = property(lambda self: self._d["fault"], doc="The failure's detail, if any.")
    replans = property(lambda self: self._d["replans"], doc="Re-plans of the outer loop.")
    planned = property(lambda self: self._d["planned"], doc="The launch plan's outcome.")

    @property
    def columns(self) -> List[str]:
        """The time series' columns (``timeseries.csv``'s)."""
        return list(self._columns)

    @property
    def values(self) -> np.ndarray:
        """The time series as one array, a row per sample, :attr:`columns` in order (NaN
        where the CSV is empty: no estimate yet)."""
        return self._values

    @property
    def timeseries(self) -> Any:
        """The time series: a ``pandas.DataFrame`` (a dict of numpy arrays without pandas)."""
        return _table({c: self._values[:, i] for i, c in enumerate(self._columns)})

    def to_dict(self) -> Dict[str, Any]:
        """``summary.json`` (a copy)."""
        return copy.deepcopy(self._d)

    def __repr__(self) -> str:
        return (
            f"Simulation({self.name!r}, distance_m={self.distance_m:.1f}, "
            f"energy_used_j={self.energy_used_j:.0f}, stop_reason={self.stop_reason!r}, "
            f"{len(self._values)} samples)"
        )


def simulate(scenario: Scenario, *, timeseries: bool = True, allow_large: bool = False) -> Simulation:
    """Flies the scenario's 6-DOF closed loop (controller, actuators, battery, outer loop),
    as ``auv-energy simulate`` does. ``timeseries=False`` keeps only the summary;
    ``allow_large`` runs beyond the limits on steps and rows. Ctrl-C stops it
    (``KeyboardInterrupt``); a numerical failure raises :class:`SimulationError`."""
    sc = _check_scenario(scenario)
    summary, columns, data, rows, failure = _core.simulate(sc._core, timeseries, allow_large)
    values = np.frombuffer(data, dtype=np.float64).reshape(rows, len(columns))
    s = Simulation(json.loads(summary), columns, values)
    if failure is not None:
        raise SimulationError(failure, s)
    return s


class CaseStudy:
    """The paper's case study (Section 4.1): ``case_study.json`` as :meth:`to_dict`, and a
    row per case in :attr:`cases`."""

    __slots__ = ("_d",)

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d

    period_h = property(lambda self: self._d["period_h"], doc="Hours between reversals.")

    @property
    def cases(self) -> Any:
        """A row per case (a DataFrame; a dict of arrays without pandas), the scalar fields
        of ``case_study.json`` as columns."""
        rows = self._d["cases"]
        names = [k for k, v in rows[0].items() if not isinstance(v, (list, dict))]
        return _table(_records(rows, names))

    def to_dict(self) -> Dict[str, Any]:
        """``case_study.json`` (a copy)."""
        return copy.deepcopy(self._d)


def case_study(period_h: float = 6.0) -> CaseStudy:
    """The paper's nine cases by its rule and by the optimal planner, as
    ``auv-energy case-study --out DIR`` writes them to ``case_study.json``."""
    return CaseStudy(json.loads(_core.case_study_json(float(period_h))))


class Choice:
    """Mission choices compared: ``auv-energy choose --json`` as :meth:`to_dict`, and every
    option in :attr:`table`."""

    __slots__ = ("_d",)

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d

    @property
    def comparisons(self) -> List[Dict[str, Any]]:
        """One group per kind of choice: ``what``, ``best`` and the ``options``."""
        groups: List[Dict[str, Any]] = copy.deepcopy(self._d["comparisons"])
        return groups

    def best(self, what: str) -> str:
        """The best option's label for ``what`` (``direction``, ``start``, ``launch_time``)."""
        for c in self._d["comparisons"]:
            if c["what"] == what:
                return str(c["best"])
        raise KeyError(what)

    @property
    def table(self) -> Any:
        """Every option, with its group (``what``) and whether it is the best."""
        rows = [
            dict(o, what=c["what"], best=o["label"] == c["best"])
            for c in self._d["comparisons"]
            for o in c["options"]
        ]
        names = [
            "what",
            "label",
            "range_m",
            "endurance_s",
            "energy_used_j",
            "reached_end",
            "stop_reason",
            "transients",
            "best",
        ]
        return _table(_records(rows, names))

    def to_dict(self) -> Dict[str, Any]:
        """The ``choose --json`` object (a copy)."""
        return copy.deepcopy(self._d)


def choose(
    scenario: Scenario,
    *,
    directions: bool = False,
    starts: bool = False,
    launch_window: Optional[Sequence[float]] = None,
) -> Choice:
    """Compares mission choices by planning each in full, as ``auv-energy choose --json``:
    the two ``directions``, the ``starts`` (a closed loop's waypoints, an out-and-back's
    ends), launch times ``launch_window = (from_s, to_s, step_s)``. Nothing asked: the
    directions, and the start points when the path has them."""
    sc = _check_scenario(scenario)
    window = _window(launch_window)
    return Choice(json.loads(_core.choose_json(sc._core, directions, starts, window)))


def _window(w: Optional[Sequence[float]]) -> Optional[List[float]]:
    if w is None:
        return None
    w = [float(x) for x in w]
    if len(w) != 3:
        raise ValueError(f"launch_window: expected (from_s, to_s, step_s), got {len(w)} numbers")
    return w
