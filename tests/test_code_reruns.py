"""Code-aware reruns: a rule's outputs go out of date when the package code its job runs changes
(auvpaper.pipeline.provenance, the rules' ``code`` param), and only then."""

import os
import shutil
import subprocess
import sys

import pytest

from auvpaper.pipeline.provenance import PACKAGE_DIR, code_digest, package_modules
from conftest import SNAKEMAKE

# ------------------------------------------------------------------ the digest, on a toy package


@pytest.fixture
def toy(tmp_path):
    """A package ``auvpaper`` with relative, absolute and function-level imports, and a script."""
    pkg = tmp_path / "auvpaper"
    (pkg / "sub").mkdir(parents=True)
    files = {
        "__init__.py": '"""Toy."""\n',
        "a.py": "from . import b\nfrom .sub import c\nX = b.Y + c.Z\n",
        "b.py": '"""B."""\n\nY = 1  # a comment\n',
        "sub/__init__.py": "",
        "sub/c.py": "def f():\n    from auvpaper.sub import d\n    return d\nZ = 2\n",
        "sub/d.py": "W = 3\n",
        "lonely.py": "V = 4\n",
    }
    for name, text in files.items():
        (pkg / name).write_text(text)
    script = tmp_path / "script.py"
    script.write_text("import numpy\nfrom auvpaper.a import X\n")
    return pkg, script


def test_the_modules_a_script_runs_are_found_transitively(toy):
    pkg, script = toy
    found = {str(p.relative_to(pkg)) for p in package_modules(script, pkg)}
    assert found == {"__init__.py", "a.py", "b.py", "sub/__init__.py", "sub/c.py", "sub/d.py"}


def test_the_digest_follows_code_not_comments_or_docstrings(toy):
    pkg, script = toy
    before = code_digest(script, pkg)
    copy = pkg.parent / "copy"
    shutil.copytree(pkg.parent, copy, ignore=shutil.ignore_patterns("copy"))
    assert code_digest(copy / "script.py", copy / "auvpaper") == before  # content, not paths

    (pkg / "lonely.py").write_text("V = 5\n")  # imported by nothing the script runs
    (pkg / "b.py").write_text('"""Other words."""\n\n\nY = 1  # another comment\n')
    assert code_digest(script, pkg) == before
    (pkg / "sub/d.py").write_text("W = 4\n")  # two imports down, inside a function
    assert code_digest(script, pkg) != before


def test_the_parses_are_kept_on_disk_and_an_edit_is_parsed_again(toy, tmp_path):
    """A second process (a second `snakemake` command) takes each file's parse from the cache
    folder instead of parsing it again; an edited file is parsed again."""
    pkg, script = toy
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}  # the cache root

    def digest(patch: str = "") -> str:
        code = (f"from pathlib import Path\nfrom auvpaper.pipeline import provenance as p\n{patch}"
                f"print(p.code_digest({str(script)!r}, Path({str(pkg)!r})))")
        proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True)
        assert proc.returncode == 0, proc.stderr[-2000:]
        return proc.stdout.strip()

    first = digest()
    assert (tmp_path / "cache" / "rerun-digests.json").is_file()
    assert digest("p._parse = None\n") == first  # parsing now would fail: it read the cache
    # a copy of the package elsewhere (a test's) has the same parses: read, not parsed again
    copy = tmp_path / "elsewhere"
    shutil.copytree(pkg.parent, copy, ignore=shutil.ignore_patterns("elsewhere", "cache"))
    code = (f"from pathlib import Path\nfrom auvpaper.pipeline import provenance as p\n"
            f"p._parse = None\nprint(p.code_digest({str(copy / 'script.py')!r}, "
            f"Path({str(copy / 'auvpaper')!r})))")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == first
    (pkg / "sub/d.py").write_text("W = 4\n")
    edited = digest()
    assert edited != first and digest("p._parse = None\n") == edited


def test_a_missing_script_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="nosuch.py"):
        code_digest(tmp_path / "nosuch.py")


# ------------------------------------------------------------------ the pipeline, dry runs


def rules_after_editing(ci_run, tmp_path, module: str | None, edit=None) -> set[str]:
    """The rules a dry run of the CI run wants after ``edit`` (text -> text) of package
    ``module``, in a copy of the package that the dry run imports instead of the installed one;
    ``edit`` defaults to appending a line of code."""
    src = tmp_path / "src"
    shutil.copytree(PACKAGE_DIR, src / "auvpaper", ignore=shutil.ignore_patterns("__pycache__"))
    if module is not None:
        path = src / "auvpaper" / module
        path.write_text((edit or append_code)(path.read_text()))
    env = {**os.environ, "PYTHONPATH": str(src)}
    proc = subprocess.run([*SNAKEMAKE, "-n", "--cores", "2", "--configfile",
                           "tests/config-ci.yaml"], cwd=ci_run, env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
            if line.startswith(("rule ", "localrule "))} - {"all"}


def append_code(text: str) -> str:
    return text + "\n_EDITED = True\n"


DOWNSTREAM_ONLY = {"benchmarks_table"}  # reads every rule's benchmark: reruns after any of them


def test_an_unchanged_package_reruns_nothing(ci_run, tmp_path):
    assert rules_after_editing(ci_run, tmp_path, None) == set()


def test_editing_a_plotting_module_reruns_only_the_figures_that_use_it(ci_run, tmp_path):
    scores = rules_after_editing(ci_run, tmp_path, "plots/scores.py")
    assert scores - DOWNSTREAM_ONLY == {"scores"}
    fig14 = rules_after_editing(ci_run, tmp_path / "b", "plots/delay.py")
    assert fig14 - DOWNSTREAM_ONLY == {"fig14"}


def test_editing_ppo_reruns_training_and_what_depends_on_it(ci_run, tmp_path):
    rerun = rules_after_editing(ci_run, tmp_path, "rl/ppo.py")
    assert {"train_expert_seeds0-1", "train_ippo_seeds1-2", "train_magail_optimal_seeds1-2",
            "select_experts", "export_demos", "evaluate_ippo_seeds1-2", "claims"} <= rerun
    assert not {"calibration", "scenarios"} & rerun


def test_a_comment_or_docstring_edit_reruns_nothing(ci_run, tmp_path):
    def reworded(text: str) -> str:  # the module docstring and a comment
        return text.replace('"""', '"""Reworded. ', 1) + "\n# a note\n"

    assert rules_after_editing(ci_run, tmp_path, "rl/ppo.py", reworded) == set()


def test_editing_a_plug_in_method_reruns_its_runs_only(ci_run, tmp_path):
    """In a copy of the CI run: the scenarios copy ci_run while the tests run, so a test that
    edits a file there, even for a moment, leaks its edit into them."""
    run = tmp_path / "run"
    shutil.copytree(ci_run, run, symlinks=True)
    plugin = run / "examples/bc_share.py"
    plugin.write_text(append_code(plugin.read_text()))
    rerun = rules_after_editing(run, tmp_path, None)
    assert {"train_bc_quarter_seeds1-2", "evaluate_bc_quarter_seeds1-2", "table3"} <= rerun
    assert not {r for r in rerun if r.startswith("train_") and "bc_quarter" not in r}


def test_editing_a_module_no_rule_imports_reruns_nothing(ci_run, tmp_path):
    assert rules_after_editing(ci_run, tmp_path, "pipeline/resume.py") == set()


def test_every_rule_reruns_when_the_package_root_changes(ci_run, tmp_path):
    """Every script imports auvpaper: an edit of its __init__ reruns every rule of the default
    target (all that --forceall would run), so no rule lacks its code param."""
    rerun = rules_after_editing(ci_run, tmp_path, "__init__.py")
    proc = subprocess.run([*SNAKEMAKE, "-n", "--forceall", "--cores", "2", "--configfile",
                           "tests/config-ci.yaml"], cwd=ci_run, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    every = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))} - {"all"}
    assert len(every) > 20
    assert rerun == every
