"""Scenarios (the TOML file's keys, from a file or a dict) and currents held in memory."""

from __future__ import annotations

import itertools
import os
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

from . import _core
from ._core import Scenario as _CoreScenario

_memory_names = itertools.count(1)


class GridCurrent:
    """A gridded current held in memory, to use in a scenario in place of ``[current]``.

    Made by :meth:`from_xarray` from any dataset the NetCDF reader accepts (CF coordinates on
    a regular latitude/longitude grid or a curvilinear one, ROMS/CROCO output, a member
    dimension): the dataset is encoded by xarray as a NetCDF image in memory (no file is
    written) and read by the same Rust code as a file, so that it gives exactly what the same
    data read from a file gives.

    Put it in a scenario dict as the ``current`` (or ``forecast``, or an ensemble member's)
    table, or as the ``file`` of a ``kind = "grid"`` table (whose keys then override the
    grid's ``start_time``, ``variables``, ...)::

        sc = Scenario.from_dict({..., "current": GridCurrent.from_xarray(ds, u="uo", v="vo")})
        sc = Scenario.from_toml("mission.toml", current=GridCurrent.from_xarray(ds))
    """

    __slots__ = ("name", "data", "variables", "start_time", "steady", "vertical", "member")

    def __init__(
        self,
        data: bytes,
        variables: Sequence[str],
        start_time: str,
        *,
        steady: Optional[bool] = None,
        vertical: Optional[str] = None,
        member: Optional[int] = None,
        name: Optional[str] = None,
    ) -> None:
        self.name = name or f"<xarray dataset {next(_memory_names)}>"
        self.data = bytes(data)
        self.variables = list(variables)
        self.start_time = start_time
        self.steady = steady
        self.vertical = vertical
        self.member = member

    @classmethod
    def from_xarray(
        cls,
        ds: Any,
        u: str = "uo",
        v: str = "vo",
        w: Optional[str] = None,
        *,
        start_time: Optional[str] = None,
        steady: Optional[bool] = None,
        vertical: Optional[str] = None,
        member: Optional[int] = None,
        keep_all: bool = False,
    ) -> "GridCurrent":
        """The current of ``ds`` (an ``xarray.Dataset``): eastward velocity ``u``, northward
        ``v`` (and upward ``w``), in m/s, with their coordinates.

        ``start_time`` is the mission's time 0 (ISO 8601 with a zone, as the scenario's
        ``start_time``); by default the dataset's first time. ``steady``, ``vertical`` and
        ``member`` are the ``[current]`` keys of the same names.

        What is encoded: the velocities, their coordinates, and the dataset's smaller variables
        (a ROMS/CROCO grid's ``lat_rho``, ``mask_rho``, ``h``, ``angle``, ``zeta``, ``Cs_r``; a
        CF grid mapping); other fields as large as the velocity (temperature, salinity) are
        left out, or kept with ``keep_all=True``. A ROMS/CROCO grid kept in its own file is
        merged in first (``xr.merge([his, grd])``). Select the region and times first
        (``ds.sel(...)``) for a large dataset: the image is held in memory.

        >>> import numpy as np, pandas as pd, xarray as xr
        >>> t = pd.date_range("2026-03-01", periods=4, freq="6h")
        >>> lat, lon = np.linspace(36.0, 37.0, 5), np.linspace(-122.5, -121.5, 6)
        >>> ds = xr.Dataset(
        ...     {"uo": (("time", "lat", "lon"), np.full((4, 5, 6), 0.2)),
        ...      "vo": (("time", "lat", "lon"), np.zeros((4, 5, 6)))},
        ...     coords={"time": t, "lat": ("lat", lat, {"units": "degrees_north"}),
        ...             "lon": ("lon", lon, {"units": "degrees_east"})})
        >>> g = GridCurrent.from_xarray(ds)
        >>> g.start_time
        '2026-03-01T00:00:00Z'
        """
        missing = [n for n in (u, v, w) if n is not None and n not in ds.variables]
        if missing:
            names = ", ".join(sorted(map(str, ds.data_vars)))
            raise ValueError(
                f"from_xarray: no variable {', '.join(map(repr, missing))} in the dataset "
                f"(it has {names}); name them with u=, v="
            )
        velocity = [n for n in (u, v, w) if n is not None]
        sub = ds if keep_all else ds.drop_vars(_other_fields(ds, velocity))
        if start_time is None:
            start_time = _first_time(sub)
        data = _netcdf_bytes(sub)
        return cls(
            data,
            velocity,
            start_time,
            steady=steady,
            vertical=vertical,
            member=member,
        )

    def table(self) -> Dict[str, Any]:
        """The ``[current]`` table it stands for (``kind = "grid"``, its data by name)."""
        t: Dict[str, Any] = {
            "kind": "grid",
            "file": self.name,
            "variables": list(self.variables),
            "start_time": self.start_time,
        }
        for k in ("steady", "vertical", "member"):
            val = getattr(self, k)
            if val is not None:
                t[k] = val
        return t

    def __repr__(self) -> str:
        return (
            f"GridCurrent({self.name}, variables={self.variables}, "
            f"start_time={self.start_time!r}, {len(self.data)} bytes)"
        )


# Variables of a ROMS/CROCO file the reader needs, whatever their size.
_GRID_VARIABLES = {"zeta", "lat_rho", "lon_rho", "mask_rho", "h", "angle"}


def _other_fields(ds: Any, velocity: Sequence[str]) -> Sequence[str]:
    """The data variables other than the velocity with as many dimensions as it has (other
    model fields), which the reader does not need."""
    ndim = max(ds[n].ndim for n in velocity)
    return [
        n
        for n, var in ds.data_vars.items()
        if n not in velocity and n not in _GRID_VARIABLES and var.ndim >= ndim
    ]


def _first_time(ds: Any) -> str:
    import numpy as np

    for name in ds.coords:
        c = ds.coords[name]
        if c.size and np.issubdtype(c.dtype, np.datetime64):
            first = np.datetime_as_string(np.min(c.values).astype("datetime64[s]"), unit="s")
            return f"{first}Z"
        if c.size and c.dtype == object and hasattr(c.values.flat[0], "isoformat"):
            # cftime dates (360-day and other model calendars)
            return str(c.values.flat[0].isoformat()).replace(" ", "T") + "Z"
    raise ValueError(
        "from_xarray: start_time: the dataset has no time coordinate to start from; "
        "give start_time='2026-01-01T00:00:00Z'"
    )


def _netcdf_bytes(ds: Any) -> bytes:
    """The dataset as a NetCDF file's bytes, in memory (NetCDF-4 when netCDF4 is installed,
    classic through scipy otherwise)."""
    errors = []
    for engine in ("netcdf4", "scipy", "h5netcdf"):
        try:
            return bytes(ds.to_netcdf(engine=engine))
        except (ImportError, ValueError, TypeError) as e:  # engine missing or unable
            errors.append(f"{engine}: {e}")
    raise ValueError(
        "from_xarray: xarray could not encode the dataset as NetCDF in memory (install "
        "netCDF4 or scipy): " + "; ".join(errors)
    )


def _substitute(obj: Any, key: str, memory: Dict[str, bytes]) -> Any:
    """The dict with each GridCurrent replaced by its table, its data collected in ``memory``.
    A GridCurrent given as a table's ``file`` stands for its data, and its other keys
    (``variables``, ``start_time``, ...) fill in those the table does not give."""
    if isinstance(obj, GridCurrent):
        memory[obj.name] = obj.data
        return obj.table()
    if isinstance(obj, Mapping):
        out = {}
        grid = obj.get("file")
        if isinstance(grid, GridCurrent):
            out.update(grid.table())
        for k, v in obj.items():
            out[k] = _substitute(v, f"{key}.{k}" if key else str(k), memory)
        if isinstance(grid, GridCurrent):
            out["file"] = grid.name
        return out
    if isinstance(obj, (list, tuple)):
        return [_substitute(v, key, memory) for v in obj]
    return obj


def _rebuild(src: str, text: str, directory: str, memory: Dict[str, bytes]) -> "Scenario":
    return Scenario._build(src, text, directory, memory)


def read_text(path: "os.PathLike[str] | str") -> Tuple[str, str, str]:
    """A scenario file's name, text and directory; ``ValueError`` naming it if unreadable."""
    p = os.fspath(path)
    try:
        with open(p, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ValueError(f"{p}: cannot read: {e.strerror or e}") from e
    return p, text, os.path.dirname(p) or "."


class Scenario:
    """A validated scenario: the keys of a scenario file (``docs/scenario.md``), ready to
    plan, simulate, compare and sweep.

    Bad input raises ``ValueError`` whose message names the file (or ``<dict>``), the key and
    the reason, as the command-line tool prints it. A scenario whose ``[vehicle]`` gives no
    power curve is calibrated from its vehicle (cached on disk, as the CLI does).
    Scenarios pickle (their source is kept), so they travel to Dask workers.

    >>> sc = Scenario.from_dict({
    ...     "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    ...     "battery": {"initial_energy_j": 1.728e6},
    ...     "path": {"straight_m": 50000.0},
    ...     "planner": {"mode": "optimal"},
    ... })
    >>> sc.path_length_m
    50000.0
    >>> Scenario.from_dict({"battery": {"initial_energy_j": -1.0}, "path": {"straight_m": 1.0}})
    Traceback (most recent call last):
    ...
    ValueError: <dict>: key `battery.initial_energy_j`: must be > 0, got -1
    """

    __slots__ = ("_core", "_source")
    _core: _CoreScenario
    _source: Tuple[str, str, str, Dict[str, bytes]]

    def __init__(self) -> None:
        raise TypeError("make a Scenario with Scenario.from_toml(path) or Scenario.from_dict(d)")

    @classmethod
    def _build(
        cls, src: str, text: str, directory: str, memory: Dict[str, bytes]
    ) -> "Scenario":
        self = object.__new__(cls)
        self._core = _core.parse_scenario(src, text, directory, memory)
        self._source = (src, text, os.path.abspath(directory), memory)
        return self

    @classmethod
    def from_toml(
        cls,
        path: "os.PathLike[str] | str",
        *,
        current: Optional[GridCurrent] = None,
        forecast: Optional[GridCurrent] = None,
    ) -> "Scenario":
        """Reads a scenario file, as ``auv-energy plan FILE`` does; ``current`` and
        ``forecast`` replace its ``[current]`` and ``[forecast]`` tables with data held in
        memory (the table's ``transient_energy_j``, common to every kind, is kept)."""
        p, text, directory = read_text(path)
        if current is None and forecast is None:
            return cls._build(p, text, directory, {})
        try:
            import tomllib
        except ImportError:  # Python < 3.11
            import tomli as tomllib  # type: ignore[no-redef]
        try:
            d = tomllib.loads(text)
        except tomllib.TOMLDecodeError:
            return cls._build(p, text, directory, {})  # the Rust reader says where
        for key, grid in (("current", current), ("forecast", forecast)):
            if grid is not None:
                # The grid's table, its data by the grid itself (collected by from_dict); the
                # key common to every kind stays the file's.
                table: Dict[str, Any] = dict(grid.table(), file=grid)
                old = d.get(key)
                if isinstance(old, dict) and "transient_energy_j" in old:
                    table["transient_energy_j"] = old["transient_energy_j"]
                d[key] = table
        return cls.from_dict(d, base_dir=directory, name=p)

    @classmethod
    def from_dict(
        cls, d: Mapping[str, Any], *, base_dir: "os.PathLike[str] | str" = ".", name: str = "<dict>"
    ) -> "Scenario":
        """A scenario from a dict with the same keys as the TOML file (tables as dicts,
        arrays as lists or numpy arrays); relative file names resolve against ``base_dir``;
        ``name`` names it in errors. A :class:`GridCurrent` may stand for a ``[current]``
        table or a ``file``."""
        memory: Dict[str, bytes] = {}
        plain = _substitute(d, "", memory) if isinstance(d, Mapping) else d
        text = _core.toml_text(name, plain)
        return cls._build(name, text, os.fspath(base_dir), memory)

    def __reduce__(self) -> Tuple[Any, ...]:
        return (_rebuild, self._source)

    @property
    def name(self) -> str:
        """The scenario's name (``name``, else the file's stem)."""
        return self._core.name

    @property
    def mode(self) -> str:
        """The planner (``[planner] mode``)."""
        return self._core.mode

    @property
    def path_length_m(self) -> float:
        """The path's length (m), ``return_to_start`` applied."""
        return self._core.path_length_m

    @property
    def initial_energy_j(self) -> float:
        """The energy at launch (J)."""
        return self._core.initial_energy_j

    @property
    def vehicle(self) -> Optional[str]:
        """The vehicle's name, ``None`` without a ``[vehicle]``."""
        return self._core.vehicle

    @property
    def members(self) -> int:
        """The number of ``[ensemble]`` members (0 without one)."""
        return self._core.members

    @property
    def toml(self) -> str:
        """The scenario's TOML text (a dict's, as written from it)."""
        return self._source[1]

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, mode={self.mode!r}, path_length_m={self.path_length_m})"
