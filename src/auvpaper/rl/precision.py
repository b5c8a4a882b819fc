"""Which precision the discriminators' update products run in (config key ``training.matmul``).

``fp32`` (config.yaml's default) is the compiled kernel's arithmetic, the pipeline's numbers.
``bf16`` runs the products in bfloat16 with fp32 accumulation inside each product, fp32 master
weights, loss and Adam (``torch.autocast`` over ``discriminator.update_autograd``): another
numerics, so another draw of the study (CHANGELOG.md, "Mixed precision built"). Where the CPU has no
bf16 product hardware torch emulates bf16, 25-50x slower than fp32, so ``bf16`` falls back to
fp32 there and says so in the log.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

log = logging.getLogger(__name__)

MATMUL_CHOICES = ("fp32", "bf16")
BF16_FEATURES = ("amx_bf16", "avx512_bf16")  # /proc/cpuinfo flags of bf16 product hardware
CPUINFO = "/proc/cpuinfo"


def bf16_features(cpuinfo: str | os.PathLike = CPUINFO) -> list[str]:
    """The bf16 product features the CPU reports (``BF16_FEATURES``; none where the file is
    missing): without one, torch emulates bf16 products, 25-50x slower than fp32."""
    try:
        flags = set(Path(cpuinfo).read_text().split())
    except OSError:
        return []
    return [f for f in BF16_FEATURES if f in flags]


def resolve_matmul(requested: str, device: str = "cpu",
                   cpuinfo: str | os.PathLike = CPUINFO) -> str:
    """The products' precision a job uses for ``training.matmul = requested``: ``bf16`` on a
    CPU only where it reports a bf16 feature (else ``fp32``, logged with the features looked
    for); on other devices as requested (CUDA's bf16 is hardware from Ampere on)."""
    if requested not in MATMUL_CHOICES:
        raise ValueError(f"training.matmul must be one of {MATMUL_CHOICES}, got {requested!r}")
    if requested == "fp32" or device != "cpu":
        return requested
    found = bf16_features(cpuinfo)
    if not found:
        log.warning("training.matmul: bf16 requested, but the CPU reports none of %s (%s): "
                    "fp32 products instead (torch would emulate bf16, 25-50x slower)",
                    ", ".join(BF16_FEATURES), cpuinfo)
        return "fp32"
    log.info("training.matmul: bf16 products (the CPU reports %s)", ", ".join(found))
    return "bf16"
