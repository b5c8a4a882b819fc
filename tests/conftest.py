"""Shared fixtures: the default and CI configurations, a calm-water variant for exact tests, and
one CI-config pipeline run (with helpers to copy the pipeline and compare results)."""

import os

# One thread per test process: the CI run (below) goes on beside the tests on the same cores, and
# torch's or OpenBLAS's spinning threads would fight its jobs (a 2 s test took 26 s). Set before
# NumPy and torch load; a job of the pipeline sets its own threads.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
# Every pipeline the suite runs checks that each job reads only the config it declares
# (auvpaper.pipeline.reads): an undeclared read fails that job, and so the run.
os.environ["AUVPAPER_CHECK_READS"] = "1"

import hashlib  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from auvpaper.config import load_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CI_CONFIG = ROOT / "tests" / "config-ci.yaml"

CALM = {"current": {"speed_min": 0.0, "speed_max": 0.0, "initial_speed": [0.0, 0.0]}}


@pytest.fixture(scope="session")
def config():
    return load_config()


@pytest.fixture(scope="session")
def calm_config():
    """No current: the episode is deterministic in the actions alone."""
    return load_config(overrides=CALM)


# The files a fresh clone needs to run the pipeline (the package itself is installed).
PIPELINE_FILES = ("Snakefile", "config.yaml", "workflow", "profiles", "variants", "formations",
                  "methods", "studies", "examples", "tests/config-ci.yaml", "tests/variants",
                  "tests/formations", "tests/studies")
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def copy_pipeline(dst: Path) -> Path:
    """Copy the workflow (not its results) into ``dst``, as a fresh clone would have it."""
    for item in PIPELINE_FILES:
        src = ROOT / item
        target = dst / item
        target.parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy)(src, target)
    return dst


def study_files(folder: Path) -> dict[str, tuple[int, str]]:
    """Every file of the study in ``folder`` (results/, figures/): its mtime in ns and a digest
    of its content, by path."""
    files = {}
    for top in ("results", "figures"):
        for path in sorted((folder / top).rglob("*")):
            if path.is_file():
                digest = hashlib.blake2b(path.read_bytes(), digest_size=16).hexdigest()
                files[path.relative_to(folder).as_posix()] = (path.stat().st_mtime_ns, digest)
    return files


def target_on_ci_copy(target: str | list[str], folder: Path, procs: "Processes",
                      ci: Path) -> Path:
    """`snakemake --cores 2 <target>` (one target or several) with the CI config in ``folder``,
    a copy of the finished CI run ``ci``: its nominal study is reused, not rerun, and running
    the target changes no nominal file, neither its content nor its mtime, so the default
    target still has nothing to do (asserted)."""
    shutil.copytree(ci, folder, dirs_exist_ok=True, symlinks=True)
    nominal = study_files(folder)
    targets = [target] if isinstance(target, str) else list(target)
    code, log = procs.run([*SNAKEMAKE, "--cores", "2", *targets, "--configfile",
                           "tests/config-ci.yaml"],
                          cwd=folder, log=folder.parent / f"{folder.name}.log")
    assert code == 0, log[-3000:]
    assert "rule train_ippo" not in log  # the nominal study was reused, not rerun
    after = study_files(folder)
    changed = sorted(f for f, stamp in nominal.items() if after.get(f) != stamp)
    assert not changed, f"snakemake {target} changed {len(changed)} nominal files: {changed[:5]}"
    dry = run_snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml",
                        cwd=folder)
    assert dry.returncode == 0, dry.stderr[-2000:]
    assert "Nothing to be done" in dry.stdout + dry.stderr, (dry.stdout + dry.stderr)[-3000:]
    return folder


def run_snakemake(*args, cwd=ROOT, timeout=900):
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


# Every background scenario ends within this many seconds of the session's start, or fails: one
# bound for all of them, not one per process, since after the CI run seven scenarios share the two
# cores and each one's time depends on the others' (a per-process 900 s failed on a slower machine
# whose whole suite took 25 min). It keeps .ci/run inside its 90 minutes; the session's summary
# prints each scenario's time.
SCENARIO_BUDGET = 3600


class Processes:
    """The subprocesses of the background scenarios, each in a process group of its own (so that
    killing it kills the jobs it started), killed together if the session ends first; all of them
    by one deadline, SCENARIO_BUDGET after the session's start."""

    def __init__(self, budget: float = SCENARIO_BUDGET):
        self._procs: list[subprocess.Popen] = []
        self._lock = threading.Lock()
        self.deadline = time.monotonic() + budget

    def remaining(self) -> float:
        """Seconds to the deadline (at least 1, so that a late wait still polls once)."""
        return max(1.0, self.deadline - time.monotonic())

    def popen(self, args, cwd, log: Path) -> subprocess.Popen:
        with self._lock, open(log, "w") as out:
            proc = subprocess.Popen(args, cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                                    start_new_session=True)
            self._procs.append(proc)
        return proc

    def run(self, args, cwd, log: Path) -> tuple[int, str]:
        """Run to the end (by the deadline); its exit code and its output (stdout and stderr, in
        ``log``)."""
        proc = self.popen(args, cwd, log)
        return proc.wait(timeout=self.remaining()), log.read_text()

    def kill_all(self):
        for proc in self._procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


class Scenario(threading.Thread):
    """A scenario (a function of a fresh folder, the session's Processes and the scenarios
    started before it) run in a thread from the session's first test on; ``result`` waits for it
    and re-raises what it raised."""

    def __init__(self, name: str, fn, folder: Path, procs: Processes, earlier: dict):
        super().__init__(name=name, daemon=True)
        self.fn, self.folder, self.procs, self.earlier = fn, folder, procs, earlier
        self.value, self.error = None, None
        self.began, self.ended = time.monotonic(), None
        self.start()

    def run(self):
        try:
            self.value = self.fn(self.folder, self.procs, self.earlier)
        except BaseException as exc:  # handed to the test that asks for the result
            self.error = exc
        finally:
            self.ended = time.monotonic()

    def result(self):
        self.join(self.procs.remaining())
        assert not self.is_alive(), (f"background scenario {self.name} still runs at the "
                                     f"deadline, {SCENARIO_BUDGET} s after the session's start")
        if self.error is not None:
            raise self.error
        return self.value

    def wait_for(self, relative: str) -> None:
        """Until ``folder/relative`` exists or the scenario has ended (by the deadline)."""
        while self.is_alive() and not (self.folder / relative).exists():
            assert time.monotonic() < self.procs.deadline, f"{self.name}: no {relative} in time"
            time.sleep(0.5)


# The pipeline runs that tests check or compare against, by the name of the fixture that returns
# their result. They go on in the background beside the unit tests (the pipeline's jobs are
# mostly start-up and leave a core idle); a scenario starts when a test of the session asks for
# its fixture. Test modules add theirs at import (collection comes before the first test).
BACKGROUND: dict = {}


def background(name: str):
    """Register ``fn(folder, processes, earlier)`` as the scenario of fixture ``name``."""
    def register(fn):
        BACKGROUND[name] = fn
        return fn
    return register


@background("ci_run")
def run_ci_config(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake --cores 2 --configfile tests/config-ci.yaml` in a fresh copy of the pipeline."""
    path = copy_pipeline(folder)
    code, log = procs.run([*SNAKEMAKE, "--cores", "2", "--configfile", "tests/config-ci.yaml"],
                          cwd=path, log=folder.parent / f"{folder.name}.log")
    assert code == 0, log[-3000:]
    return path


@background("variants_run")
def run_variants(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake variants` in a copy of the finished CI run (its nominal study reused); here
    beside ci_run, as test_variants and test_slurm compare against it."""
    return target_on_ci_copy("variants", folder, procs, earlier["ci_run"].result())


# The scenarios in the order they end (as measured): ci_run first, the others start after it.
FINISH_ORDER = ("ci_run", "killed_and_resumed", "layouts_run", "mechanism_run", "formations_run",
                "three_d_run", "draws_run", "variants_run")


def pytest_collection_modifyitems(items):
    """The unit tests first, then the tests of each background scenario in the order the
    scenarios end (a test goes with the last one it waits for): the unit tests fill the time
    the CI run takes, and the tests that only need the CI run (dry runs, each on one core) the
    time the other scenarios take, instead of running on one core after them."""
    def rank(item) -> int:
        waits = [FINISH_ORDER.index(n) + 1 if n in FINISH_ORDER else len(FINISH_ORDER) + 1
                 for n in item.fixturenames if n in BACKGROUND]
        return max(waits, default=0)

    items.sort(key=rank)


STARTED: dict[str, Scenario] = {}  # the session's scenarios, for its summary


def pytest_terminal_summary(terminalreporter):
    """Each background scenario's wall time and outcome: what to read when one misses the
    deadline."""
    if not STARTED:
        return
    terminalreporter.section("background scenarios")
    for name, sc in STARTED.items():
        took = f"{sc.ended - sc.began:.0f} s" if sc.ended else "still running"
        state = "failed" if sc.error is not None else "ok" if sc.ended else "unfinished"
        terminalreporter.write_line(f"{name}: {took}, {state}")


@pytest.fixture(scope="session", autouse=True)
def _background(request, tmp_path_factory):
    """The background scenarios some test of the session asks for, started in order."""
    wanted = {name for item in request.session.items for name in item.fixturenames}
    procs = Processes()
    started = STARTED
    for name, fn in BACKGROUND.items():
        if name in wanted:
            started[name] = Scenario(name, fn, tmp_path_factory.mktemp(name), procs, dict(started))
    try:
        yield started
    finally:
        procs.kill_all()


@pytest.fixture(scope="session")
def ci_run(_background):
    """A copy of the pipeline after `snakemake --cores 2 --configfile tests/config-ci.yaml`: run
    once per session and shared by the tests that check its outputs or compare against them
    (they must not change it)."""
    return _background["ci_run"].result()


@pytest.fixture(scope="session")
def variants_run(_background):
    """A copy of the CI run after `snakemake variants` too (the CI config's variants and the
    claims matrix): shared like ci_run (tests must not change its results)."""
    return _background["variants_run"].result()


def result_tables(root: Path, only: list[str] | None = None) -> dict[str, pd.DataFrame]:
    """Every CSV under ``root/results`` (or the paths ``only``) without its wall-clock columns:
    what two runs of the same config must agree on. The benchmark tables are all wall time."""
    paths = [root / p for p in only] if only else sorted((root / "results").rglob("*.csv"))
    tables = {}
    for path in paths:
        if path.name.startswith("benchmarks"):
            continue
        table = pd.read_csv(path)
        tables[str(path.relative_to(root))] = table.drop(
            columns=[c for c in table.columns if c.startswith("wall")])
    return tables


def assert_same_results(a: dict[str, pd.DataFrame], b: dict[str, pd.DataFrame]) -> None:
    assert sorted(a) == sorted(b)
    for name in a:
        pd.testing.assert_frame_equal(a[name], b[name], check_exact=True, obj=name)
