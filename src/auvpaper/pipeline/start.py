"""A workflow job's start-up: Python's cyclic garbage collector held off while the script's
imports load (importing this module), then what they built frozen out of every later
collection (``resume_collection``, which ``job_config`` calls). Import it first in a workflow
script, and nowhere else.

Why: importing torch, numba and pandas builds about a million objects, and each collection the
allocations trigger walks them again, as does the final one at exit: ~1.6 s of a job's ~4 s of
start-up CPU on the machines measured (CHANGELOG.md). Freezing changes no number: it only keeps
long-lived objects out of the collector's walks (reference counting still frees them).
"""

import gc

gc.disable()


def resume_collection() -> None:
    """The imports are done: freeze what they built and collect again from here on."""
    gc.freeze()
    gc.enable()
