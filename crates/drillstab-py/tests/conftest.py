"""Shared helpers: the CLI binary the Python results are compared with, and key look-ups
that tolerate the JSON keys being renamed (e.g. "growth_rate" -> "growth_rate_1_s")."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import drillstab

REPO = Path(__file__).resolve().parents[3]


def cli_path() -> Path:
    """The CLI to compare with: $DRILLSTAB_CLI, else the repository's release build."""
    return Path(os.environ.get("DRILLSTAB_CLI", REPO / "target" / "release" / "drillstab"))


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not path.is_file():
        message = f"the CLI {path} is not built: run `cargo build --release` (or set DRILLSTAB_CLI)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return path


def run_cli(cli, *args, expect_ok=True):
    r = subprocess.run([str(cli), "--quiet", *args], capture_output=True, text=True, timeout=600)
    if expect_ok and r.returncode != 0:
        raise AssertionError(f"drillstab {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r


def cli_json(cli, *args):
    return json.loads(run_cli(cli, *args, "--json").stdout)


def pick(d, *keys):
    """The value of the first of `keys` present in `d` (old and new names of one key)."""
    for k in keys:
        if k in d:
            return d[k]
    raise KeyError(f"none of {keys} in {sorted(d)}")


@pytest.fixture(scope="session")
def model():
    return drillstab.Model(drillstab.Params.default())
