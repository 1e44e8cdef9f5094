"""The type stubs (drillstab.pyi) name exactly what the module has."""

import ast
from pathlib import Path

import drillstab

STUBS = Path(__file__).resolve().parents[1] / "drillstab.pyi"


def stub_classes():
    tree = ast.parse(STUBS.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
    return out


def test_stubs_match_the_module():
    stubs = stub_classes()
    runtime = {n for n in dir(drillstab) if isinstance(getattr(drillstab, n), type)}
    assert set(stubs) == runtime
    for name, members in stubs.items():
        cls = getattr(drillstab, name)
        public = {m for m in dir(cls) if not m.startswith("_")}
        assert {m for m in members if not m.startswith("_")} == public, name
        for m in public:
            assert getattr(cls, m).__doc__ or m in ("copy",), f"{name}.{m} has no docstring"


def test_the_stubs_are_installed():
    import importlib.util

    origin = Path(importlib.util.find_spec("drillstab").origin)
    installed = origin.parent / "drillstab.pyi"
    if not installed.exists():  # installed as a package directory
        installed = origin.parent / "__init__.pyi"
    assert installed.exists(), f"no stubs next to {origin}"
