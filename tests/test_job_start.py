"""What a workflow job costs before it works: the collector is off while a script's imports load
(auvpaper.pipeline.start) and back on, with those objects frozen, once the job begins; the
table and figure jobs start without torch (CHANGELOG.md)."""

import ast
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"
# the jobs that train: the only ones that load torch (those that only play episodes hold the
# policies' actors as arrays, rl.actors)
TRAINING_SCRIPTS = {"train_expert", "train_run"}
EPISODE_SCRIPTS = {"select_experts", "export_demos", "evaluate_expert", "evaluate_runs",
                   "delay_sweep", "column_length", "layout_family", "robustness_world",
                   "mechanism_level"}


def test_every_script_imports_the_job_start_first():
    """The collector is off only while a script's imports load (auvpaper.pipeline.start)."""
    for path in SCRIPTS.glob("*.py"):
        body = [n for n in ast.parse(path.read_text()).body
                if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
        first = body[0]
        assert isinstance(first, ast.Import) and first.names[0].name == "auvpaper.pipeline.start", (
            path.name)


def test_a_job_collects_again_with_its_imports_frozen(tmp_path):
    """After the start module the collector is off; job_config turns it back on with what the
    imports built frozen (in a fresh process: the suite's own collector is left alone)."""
    code = f"""
import gc
import auvpaper.pipeline.start
assert not gc.isenabled()
import pandas
from types import SimpleNamespace
from auvpaper.config import load_config
from auvpaper.pipeline.reads import job_config
job = SimpleNamespace(config=load_config().merged, log=[{str(tmp_path / "job.log")!r}],
                      params=SimpleNamespace(reads={{}}), rule="fake_rule")
with job_config(job) as config:
    assert gc.isenabled() and gc.get_freeze_count() > 100_000, gc.get_freeze_count()
print("ok")
"""
    env = {k: v for k, v in os.environ.items() if k != "AUVPAPER_CHECK_READS"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "ok"


def _imports(path: Path) -> str:
    """The top-level import statements of a script, as source."""
    tree = ast.parse(path.read_text())
    return "\n".join(ast.unparse(n) for n in tree.body
                     if isinstance(n, ast.Import | ast.ImportFrom))


def _none_imports(module: str, scripts: list[Path]) -> None:
    """One process imports each script's imports in turn and asserts ``module`` is not loaded;
    once loaded it stays, so the first script that loads it is the one named."""
    code = "import sys\n" + "".join(
        f"exec({_imports(p)!r})\nassert {module!r} not in sys.modules, {p.name!r}\n"
        for p in scripts)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-1000:]


def test_only_the_training_jobs_load_torch():
    """A job that plays episodes, or a table or figure job, importing torch pays ~1.5 s of CPU
    for nothing (per job, and there are dozens in a run; test_actors checks that playing
    episodes loads it neither)."""
    scripts = sorted(SCRIPTS.glob("*.py"))
    assert TRAINING_SCRIPTS | EPISODE_SCRIPTS <= {p.stem for p in scripts}
    _none_imports("torch", [p for p in scripts if p.stem not in TRAINING_SCRIPTS])


def test_the_jobs_that_play_episodes_do_not_load_the_statistics():
    """scipy.stats (~0.7 s of CPU) serves the tables' intervals, not a rollout."""
    _none_imports("scipy.stats", [SCRIPTS / f"{name}.py" for name in sorted(EPISODE_SCRIPTS)])
