"""Which OpenBLAS kernels a job's matrix products run: the AVX-512 ones (OpenBLAS's ``SkylakeX``)
on an x86-64 CPU with AVX-512, the AVX2 ones (``Haswell``) on one with AVX2 only, unless the
user set ``OPENBLAS_CORETYPE``.

OpenBLAS picks its kernels by CPU model, and a model it does not know gets the AVX2 kernels: the
OpenBLAS builds NumPy and SciPy ship (0.3.30/0.3.31) run AMD's Zen 5 with them though it has
AVX-512. Other kernels give other last bits of the products, so training makes other runs (a
Zen 5 gave another draw of the study than a Zen 4, with the same commit) and, there, slower ones.
Pinning the kernels to the CPU's vector width makes every CPU of one width take the same path,
known or not (docs/evaluation.md "Another CPU kind"). OpenBLAS reads the variable when it loads,
so this must run before NumPy or SciPy is imported: ``auvpaper.pipeline.start`` does it first
in every workflow job.
"""

from __future__ import annotations

import os
from pathlib import Path

VARIABLE = "OPENBLAS_CORETYPE"
# the instructions OpenBLAS's SkylakeX kernels need (its own test for them, driver/others/dynamic.c)
AVX512_FLAGS = ("avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl")
AVX2_FLAGS = ("avx2", "fma")
X86_64 = ("x86_64", "amd64")


def openblas_core(flags: set[str], machine: str) -> str | None:
    """The OpenBLAS core type for a CPU with these ``/proc/cpuinfo`` flags, or None where the
    choice is OpenBLAS's own (not x86-64, or without AVX2)."""
    if machine.lower() not in X86_64:
        return None
    if all(flag in flags for flag in AVX512_FLAGS):
        return "SkylakeX"
    if all(flag in flags for flag in AVX2_FLAGS):
        return "Haswell"
    return None


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> set[str]:
    """The first CPU's feature flags (Linux); empty where the file is absent."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.partition(":")[2].split())
    return set()


def machine() -> str:
    """The machine's architecture name (``uname -m``; ``platform`` only where there is none)."""
    if hasattr(os, "uname"):
        return os.uname().machine
    import platform

    return platform.machine()


def pin_openblas_core(environ: dict | None = None) -> str | None:
    """Set ``OPENBLAS_CORETYPE`` for this process and the ones it starts, unless it is set
    already; returns the core type in effect (None: OpenBLAS chooses)."""
    environ = os.environ if environ is None else environ
    if environ.get(VARIABLE):
        return environ[VARIABLE]
    core = openblas_core(cpu_flags(), machine())
    if core is not None:
        environ[VARIABLE] = core
    return core
