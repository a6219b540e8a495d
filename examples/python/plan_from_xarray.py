"""The day's plan from a forecast opened with xarray: plan a transit through it, compare
with the paper's rule, and draw the current, the path and the speed schedule.

    pip install ./crates/auv-py xarray netCDF4 matplotlib
    python examples/python/plan_from_xarray.py [OUT_DIR]

It reads the HYCOM-like forecast of the tests (tests/fixtures/hycom_like.nc: 6-hourly, three
depths, off Monterey), hands it to the planner without writing a file
(`GridCurrent.from_xarray`), and writes `plan_from_xarray.png` to OUT_DIR (default: the
current directory).
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

import auv_energy as ae  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
out_dir = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(".")
out_dir.mkdir(parents=True, exist_ok=True)

ds = xr.open_dataset(REPO / "tests" / "fixtures" / "hycom_like.nc")
current = ae.GridCurrent.from_xarray(ds, u="water_u", v="water_v")
waypoints = [[35.95, -122.15, 5.0], [36.1, -122.0, 5.0], [36.15, -121.9, 10.0]]
scenario = {
    "name": "Monterey transit from xarray",
    "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    "battery": {"initial_energy_j": 1.728e6, "final_energy_j": 1.0e5},
    "path": {"waypoints_geo": waypoints},
    "current": current,
    "planner": {"mode": "optimal"},
}
optimal = ae.plan(ae.Scenario.from_dict(scenario))
scenario["planner"] = {"mode": "paper"}
paper = ae.plan(ae.Scenario.from_dict(scenario))
print(optimal)
print(
    f"optimal: {optimal.energy_used_j / 1e3:.1f} kJ over {optimal.range_m / 1e3:.2f} km in "
    f"{optimal.endurance_s / 3600:.2f} h; the paper's rule uses "
    f"{paper.energy_used_j - optimal.energy_used_j:+.0f} J more"
)

fig, (ax_map, ax_speed) = plt.subplots(1, 2, figsize=(11, 4.5))
surface = ds.isel(time=0, depth=0)
lon = np.where(surface["lon"] > 180, surface["lon"] - 360, surface["lon"])
ax_map.quiver(lon, surface["lat"], surface["water_u"], surface["water_v"], color="0.5")
wp = np.array(waypoints)
ax_map.plot(wp[:, 1], wp[:, 0], "o-", color="C0", label="path")
ax_map.set(xlabel="longitude (deg)", ylabel="latitude (deg)", title="surface current, t = 0")
ax_map.locator_params(nbins=5)
ax_map.legend()
for p, label in ((optimal, "optimal"), (paper, "paper's rule")):
    seg = p.segments
    ax_speed.step(seg["start_m"] / 1e3, seg["water_speed_mps"], where="post", label=label)
ax_speed.set(xlabel="distance along the path (km)", ylabel="water speed (m/s)")
ax_speed.legend()
fig.tight_layout()
fig.savefig(out_dir / "plan_from_xarray.png", dpi=100)
print(f"wrote {out_dir / 'plan_from_xarray.png'}")
