"""The one numba decorator for the simulator's and environment's kernels.

``error_model="numpy"`` drops numba's per-division zero checks (a division by zero gives inf/nan
as in NumPy; the model never divides by a quantity that can vanish without a guard). The fast-math
flags allow contraction and reassociation but keep inf and nan semantics, which the sensors use.
``cache=True`` keeps compiled code between processes.
"""

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

kernel = njit(cache=True, error_model="numpy", fastmath=FASTMATH)
