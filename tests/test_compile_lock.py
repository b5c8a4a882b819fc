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
