"""Shared helpers: the CLI binary the Python results are compared with, its `--json`
documents, and the comparison of a `.to_dict()` with the document's `"result"`."""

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
    """The `"result"` of `drillstab ARGS --json` (a `drillstab.<command>.v1` document)."""
    doc = json.loads(run_cli(cli, *args, "--json").stdout)
    assert set(doc) == {"schema", "drillstab_version", "inputs", "result"}, sorted(doc)
    assert doc["schema"] == f"drillstab.{args[0]}.v1"
    assert doc["drillstab_version"] == drillstab.__version__
    return doc["result"]


# The CLI prints every number rounded to 10 significant digits (records::to_json), a
# relative change of at most 5e-10; `.to_dict()` keeps every bit.
REL = 1e-9


def assert_same(mine, theirs, where="result", rel=REL):
    """`mine` (a `.to_dict()`) is the CLI's JSON `theirs`: the same keys in the same order,
    the same types, strings, bools, integers and None exactly, floats to `rel`."""
    if isinstance(theirs, dict):
        assert isinstance(mine, dict), f"{where}: Python {mine!r} vs CLI {theirs!r}"
        assert list(mine) == list(theirs), f"{where}: keys {list(mine)} vs CLI {list(theirs)}"
        for k, v in theirs.items():
            assert_same(mine[k], v, f"{where}.{k}", rel)
    elif isinstance(theirs, list):
        assert isinstance(mine, list) and len(mine) == len(theirs), (
            f"{where}: Python {mine!r} vs CLI {theirs!r}"
        )
        for i, (a, b) in enumerate(zip(mine, theirs)):
            assert_same(a, b, f"{where}[{i}]", rel)
    elif isinstance(theirs, float):
        assert type(mine) is float, f"{where}: Python {mine!r} vs CLI {theirs!r}"
        assert mine == pytest.approx(theirs, rel=rel, abs=0), (
            f"{where}: Python {mine!r} vs CLI {theirs!r}"
        )
    else:
        assert type(mine) is type(theirs) and mine == theirs, (
            f"{where}: Python {mine!r} vs CLI {theirs!r}"
        )


@pytest.fixture(scope="session")
def model():
    return drillstab.Model(drillstab.Params.default())
