"""The package's layering: data flows config -> sim -> env -> rl -> eval -> plots;
the workflow's support (pipeline) sits on config and io only, so every layer may use it."""

import ast

import pytest

from conftest import ROOT

PACKAGE = ROOT / "src" / "auvpaper"

# part -> parts of ours it must never import
FORBIDDEN = {
    "sim": ("env", "rl", "eval", "plots", "data"),
    "env": ("rl", "eval", "plots", "torch"),
    "rl": ("eval", "plots"),
    "data": ("rl", "eval", "plots"),
    "marl": ("rl", "eval", "plots", "data"),  # TorchRL/BenchMARL adapters over env (torch here)
    "pipeline": ("sim", "env", "rl", "eval", "plots", "data", "marl", "torch"),
}


def imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


@pytest.mark.parametrize("part", sorted(FORBIDDEN))
def test_a_layer_imports_nothing_above_it(part):
    bad = []
    for path in sorted((PACKAGE / part).rglob("*.py")):
        for name in imports(path):
            for other in FORBIDDEN[part]:
                if name == other or name.startswith((f"auvpaper.{other}", f"{other}.")):
                    bad.append(f"{path.relative_to(ROOT)} imports {name}")
    assert not bad, "\n".join(bad)
