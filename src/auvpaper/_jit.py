"""The one numba decorator for the simulator's and environment's kernels.

- ``inline="always"`` fuses the small equation kernels into the environment's loop (measured
  here: 1.83 -> 1.42 ms per step of 1024 episodes).
- ``error_model="numpy"`` drops numba's per-division zero checks (a division by zero gives
  inf/nan as in NumPy; the model guards every divisor that can vanish).
- The fast-math flags allow contraction and reassociation but keep inf and nan semantics, which
  the sensors use.
- ``cache=True`` keeps compiled code between processes. Numba only checks the file of the cached
  function itself, not the kernels inlined into it from other files, so the cache lives in a
  folder named by a hash of the kernels' sources: this file and every module of the package that
  imports it (the simulator's and the environment's kernel files). Editing one of them starts a
  fresh cache; editing anything else (a plot label, the training loop) keeps the compiled code.
- Compiling (or loading from the cache) a kernel holds that kernel's file lock in the cache
  folder, so two jobs that start together on an empty cache compile each kernel once: the
  second waits, then loads what the first saved, instead of compiling it a second time on the
  other core. One lock per kernel, not one for the folder: a job that loads kernel A does not
  wait while another compiles kernel B (a fresh clone's first jobs compile different kernels
  side by side). A kernel's compile takes its callees' locks inside its own, always from
  caller to callee; the calls form no cycle, so neither do the waits.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import threading
from pathlib import Path

import numba
from numba import njit

from auvpaper.io import cache_root

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
_PACKAGE = Path(__file__).resolve().parent


def kernel_files(package: Path = _PACKAGE) -> list[Path]:
    """This file and the package's modules that import it (those that define kernels)."""
    return sorted(p for p in package.rglob("*.py")
                  if p.relative_to(package) == Path("_jit.py")
                  or "auvpaper._jit import" in p.read_text())


def _source_hash(package: Path = _PACKAGE) -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    for path in kernel_files(package):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir() -> Path:
    return cache_root() / f"numba-{_source_hash()}"


CACHE_DIR = _cache_dir()  # fixed at import: numba's config.reload_config() forgets it (below)
numba.config.CACHE_DIR = str(CACHE_DIR)

_held = threading.local()  # the kernels whose lock this thread holds, and how deep (re-entry)


@contextlib.contextmanager
def compile_lock(name: str = "compile"):
    """Exclusive use of kernel ``name``'s cache entries across processes (re-entrant within a
    thread)."""
    held = getattr(_held, "names", None)
    if held is None:
        held = _held.names = {}
    if name in held:
        held[name] += 1
        try:
            yield
        finally:
            held[name] -= 1
        return
    folder = CACHE_DIR / "locks"
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / f"{name}.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        held[name] = 1
        try:
            yield
        finally:
            del held[name]
            fcntl.flock(handle, fcntl.LOCK_UN)


def _locked(dispatcher):
    """``dispatcher`` whose compile-or-load of a new signature holds its kernel's lock."""
    compile_ = dispatcher.compile
    fn = dispatcher.py_func
    name = f"{fn.__module__}.{fn.__qualname__}"

    @functools.wraps(compile_)
    def compile(sig):
        with compile_lock(name):
            return compile_(sig)

    dispatcher.compile = compile
    return dispatcher


def _jit(**options):
    decorate = njit(**options)

    def wrap(fn):
        # numba re-reads its settings from the environment (config.reload_config) whenever a
        # NUMBA_* variable changed since import, e.g. NUMBA_NUM_THREADS set by the CLI, and that
        # resets CACHE_DIR to "": a dispatcher made afterwards would cache beside its source file.
        # So every dispatcher is made with our folder set.
        numba.config.CACHE_DIR = str(CACHE_DIR)
        return _locked(decorate(fn))

    return wrap


kernel = _jit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
# the learner's kernels (auvpaper.rl.kernels): IEEE arithmetic, no fast-math, so that a run's
# updates are the same bit for bit whatever other runs share the call
learner_kernel = _jit(cache=True, error_model="numpy")
