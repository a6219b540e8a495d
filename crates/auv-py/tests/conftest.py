"""Shared fixtures: the repository, the command-line tool the package is checked against,
and one calibration cache for both (so that both use the same power curves)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = sorted((REPO / "examples").glob("*.toml"))
FIXTURES = REPO / "tests" / "fixtures"


@pytest.fixture(scope="session", autouse=True)
def cache_dir(tmp_path_factory):
    """One calibration cache for the CLI and the package (the package reads the variable when
    it calibrates, in this process)."""
    d = tmp_path_factory.mktemp("cache")
    os.environ["AUV_ENERGY_CACHE_DIR"] = str(d)
    return d


@pytest.fixture(scope="session")
def cli():
    """The `auv-energy` binary: $AUV_ENERGY_BIN, else the workspace's release build (built
    if missing)."""
    exe = os.environ.get("AUV_ENERGY_BIN")
    if exe:
        return exe
    path = REPO / "target" / "release" / "auv-energy"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "auv-energy"], cwd=REPO, check=True
        )
    return str(path)


def run_cli(cli, *args, check=True):
    """Runs the CLI from the repository's root; returns the completed process."""
    r = subprocess.run([cli, *map(str, args)], cwd=REPO, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"{args}: exit {r.returncode}: {r.stderr}")
    return r
