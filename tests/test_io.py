"""Atomic CSV writes, hard-linked shared files and the numba cache key."""

import shutil

import pandas as pd
import pytest

from auvpaper import _jit
from auvpaper.io import write_csv
from conftest import ROOT


def test_write_csv_writes_the_projects_format(tmp_path):
    path = tmp_path / "sub" / "t.csv"
    write_csv(pd.DataFrame({"a": [1.0 / 3.0], "b": ["x"]}), path)
    assert path.read_text() == "a,b\n0.333333,x\n"
    write_csv(pd.DataFrame({"a": [1.0 / 3.0]}), path, float_format=None)
    assert path.read_text().startswith("a\n0.3333333333")
    assert [p.name for p in path.parent.iterdir()] == ["t.csv"]  # no temporary left


def test_a_failed_write_leaves_the_old_file(tmp_path):
    path = tmp_path / "t.csv"
    write_csv(pd.DataFrame({"a": [1]}), path)
    with pytest.raises(TypeError):
        write_csv(pd.DataFrame({"a": [2]}), path, no_such_argument=True)
    assert path.read_text() == "a\n1\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_numba_cache_key_follows_kernel_sources_only(tmp_path):
    package = tmp_path / "auvpaper"
    shutil.copytree(ROOT / "src" / "auvpaper", package,
                    ignore=shutil.ignore_patterns("__pycache__", "resources"))
    names = {p.relative_to(package).as_posix() for p in _jit.kernel_files(package)}
    assert {"_jit.py", "sim/dynamics.py", "env/equations.py", "env/batch.py"} <= names
    assert "plots/style.py" not in names and "rl/train.py" not in names
    before = _jit._source_hash(package)
    with open(package / "plots" / "style.py", "a") as f:
        f.write("# a new plot label\n")
    assert _jit._source_hash(package) == before  # no recompilation of the simulator
    with open(package / "sim" / "dynamics.py", "a") as f:
        f.write("# an edit to a kernel file\n")
    assert _jit._source_hash(package) != before


