"""The one numba decorator for the simulator's and environment's kernels.

- ``inline="always"`` fuses the small equation kernels into the environment's loop (measured
  here: 1.83 -> 1.42 ms per step of 1024 episodes).
- ``error_model="numpy"`` drops numba's per-division zero checks (a division by zero gives
  inf/nan as in NumPy; the model guards every divisor that can vanish).
- The fast-math flags allow contraction and reassociation but keep inf and nan semantics, which
  the sensors use.
- ``cache=True`` keeps compiled code between processes. Numba only checks the file of the cached
  function itself, not the kernels inlined into it from other files, so the cache lives in a
  folder named by a hash of all of this package's kernel sources: any edit starts a fresh cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
_PACKAGE = Path(__file__).resolve().parent


def _source_hash() -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir() -> Path:
    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache"), "auvpaper"
    )
    return Path(root) / f"numba-{_source_hash()}"


numba.config.CACHE_DIR = str(_cache_dir())

kernel = njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
# the same, but compiled as a separate function (for code kept out of the hot loop)
kernel_call = njit(cache=True, error_model="numpy", fastmath=FASTMATH)
