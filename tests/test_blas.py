"""A job's OpenBLAS kernels follow the CPU's vector width (``auvpaper.pipeline.blas``), whatever
CPU model OpenBLAS knows, and a user's ``OPENBLAS_CORETYPE`` wins."""

import os
import subprocess
import sys

import pytest

from auvpaper.pipeline import blas

AVX2 = {"sse2", "avx", "avx2", "fma"}
AVX512 = AVX2 | set(blas.AVX512_FLAGS)


@pytest.mark.parametrize(("flags", "machine", "core"), [
    (AVX512 | {"avx512_bf16", "avx512_vp2intersect"}, "x86_64", "SkylakeX"),  # a Zen 5
    (AVX512, "x86_64", "SkylakeX"),
    (AVX512 - {"avx512bw"}, "x86_64", "Haswell"),  # AVX-512F alone is not enough
    (AVX2, "x86_64", "Haswell"),  # a Zen 3
    ({"sse2", "avx"}, "x86_64", None),
    (AVX512, "aarch64", None),
    (set(), "arm64", None),
])
def test_the_core_type_follows_the_vector_width(flags, machine, core):
    assert blas.openblas_core(flags, machine) == core


def test_flags_are_read_from_cpuinfo(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: AuthenticAMD\nflags\t\t: fpu sse2 avx2 fma\n")
    assert blas.cpu_flags(info) == {"fpu", "sse2", "avx2", "fma"}
    assert blas.cpu_flags(tmp_path / "absent") == set()


def test_a_users_setting_is_kept_and_otherwise_the_cpus_is_set():
    environ = {blas.VARIABLE: "Zen"}
    assert blas.pin_openblas_core(environ) == "Zen" and environ == {blas.VARIABLE: "Zen"}
    environ = {}
    core = blas.pin_openblas_core(environ)
    assert core == blas.openblas_core(blas.cpu_flags(), blas.machine())
    assert environ == ({} if core is None else {blas.VARIABLE: core})


def test_a_job_loads_openblas_with_the_pinned_kernels():
    """What NumPy's and SciPy's OpenBLAS report in a process that imports the job start first,
    with the variable unset."""
    core = blas.openblas_core(blas.cpu_flags(), blas.machine())
    if core is None:
        pytest.skip("OpenBLAS chooses on this CPU")
    code = ("import auvpaper.pipeline.start, numpy, scipy.linalg\n"
            "from threadpoolctl import threadpool_info\n"
            "print(sorted({i['architecture'] for i in threadpool_info()"
            " if i['internal_api'] == 'openblas'}))")
    env = {k: v for k, v in os.environ.items() if k != blas.VARIABLE}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == repr([core])
