"""Two processes that start on an empty numba cache together compile a kernel once: the compile
lock (auvpaper._jit) makes the second wait and load what the first saved."""

import os
import subprocess
import sys

# Each process signals it is ready, waits for the other, then calls a kernel for the first time
# and prints how often that compiled (cache miss) or loaded (cache hit).
SCRIPT = """
import sys, time
from pathlib import Path
from auvpaper.sim.fastmath import atan2
meet = Path(sys.argv[1])
(meet / f"ready{sys.argv[2]}").touch()
while len(list(meet.glob("ready*"))) < 2:
    time.sleep(0.005)
atan2(1.0, 2.0)
print(sum(atan2.stats.cache_misses.values()), sum(atan2.stats.cache_hits.values()))
"""


def test_two_jobs_starting_together_compile_a_kernel_once(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    procs = [subprocess.Popen([sys.executable, "-c", SCRIPT, str(tmp_path), str(i)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [err[-2000:] for _, err in outs]
    counts = sorted(tuple(map(int, out.split())) for out, _ in outs)
    assert counts == [(0, 1), (1, 0)], counts  # one compiled, the other loaded from the cache


# A NUMBA_* variable set after import makes numba re-read its settings at the next compile
# (config.reload_config), which resets CACHE_DIR; kernels made afterwards must still cache, and
# lock, in our folder, never beside their source file or in the working directory.
LATE = """
import os, sys
from pathlib import Path
from auvpaper.sim.fastmath import atan2
os.environ["NUMBA_NUM_THREADS"] = "1"
atan2(1.0, 2.0)  # a compile after the change: numba reloads its config here
sys.path.insert(0, sys.argv[1])
from late_kernel import twice  # a dispatcher made after the reload
print(twice(2.0))
"""


def test_kernels_made_after_numba_reloads_its_config_cache_in_our_folder(tmp_path):
    source = tmp_path / "src"
    source.mkdir()
    (source / "late_kernel.py").write_text(
        "from auvpaper._jit import learner_kernel\n\n"
        "@learner_kernel\ndef twice(x):\n    return 2.0 * x\n")
    work = tmp_path / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")  # our folder: cache/auvpaper/numba-<hash>
    done = subprocess.run([sys.executable, "-c", LATE, str(source)], cwd=work, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["4.0"]
    assert not list(work.iterdir())  # no compile.lock in the working directory
    assert not list(source.rglob("*.nbi"))  # no cache index beside the source
    ours = tmp_path / "cache" / "auvpaper"
    index = [p.relative_to(ours).parts[0] for p in ours.rglob("late_kernel*.nbi")]
    assert len(index) == 1 and index[0].startswith("numba-")  # auvpaper/numba-<hash>/...


def test_every_fast_math_kernel_is_inlined():
    """A fast-math kernel compiled as a function of its own (not inlined into its caller) made
    a process that compiled it step other episodes than one that loaded it from the cache: the
    6-DOF model's ``advance`` and the RK4 integrator did (CHANGELOG.md, 2026-12-24; found by
    rollout digests, compiled against loaded). So every fast-math kernel is ``kernel``'s."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    import auvpaper

    found = []
    for info in pkgutil.walk_packages(auvpaper.__path__, "auvpaper."):
        if info.name.startswith(("auvpaper.marl", "auvpaper.rl")):  # torch; IEEE learner kernels
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == info.name:
                options = obj.targetoptions
                if options.get("fastmath"):
                    found.append(name)
                    assert options.get("inline") == "always", f"{info.name}.{name} not inlined"
    assert "advance" in found and "_advance_rk4" in found  # the walk sees the dynamics
