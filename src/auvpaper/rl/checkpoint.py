"""Checkpoint files: ``torch.save`` of plain dicts of tensors and numbers, loaded with
``weights_only=True`` (no arbitrary code runs on load), written atomically."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import torch

from auvpaper.io import atomic_path


class CheckpointError(ValueError):
    """A checkpoint file is missing, unreadable or lacks an expected entry."""


def to_storable(value: Any) -> Any:
    """NumPy arrays become tensors (uint64 stored as int64 bits), recursively."""
    if isinstance(value, np.ndarray):
        if value.dtype == np.uint64:
            return {"__uint64__": torch.from_numpy(value.view(np.int64).copy())}
        return torch.from_numpy(np.ascontiguousarray(value).copy())
    if isinstance(value, dict):
        return {k: to_storable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(to_storable(v) for v in value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def from_storable(value: Any, numpy: bool = True) -> Any:
    """Inverse of ``to_storable`` (tensors back to NumPy arrays when ``numpy``)."""
    if isinstance(value, dict):
        if set(value) == {"__uint64__"}:
            return value["__uint64__"].numpy().view(np.uint64).copy()
        return {k: from_storable(v, numpy) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(from_storable(v, numpy) for v in value)
    if numpy and isinstance(value, torch.Tensor):
        return value.numpy().copy()
    return value


def save(path: str | os.PathLike, payload: dict) -> None:
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load(path: str | os.PathLike, required: tuple[str, ...] = ()) -> dict:
    """Load a checkpoint; errors name the file and the missing entry."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for corrupt files
        raise CheckpointError(f"checkpoint {path} cannot be read: {exc}") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"checkpoint {path} does not hold a dict")
    missing = [k for k in required if k not in data]
    if missing:
        raise CheckpointError(f"checkpoint {path} lacks {', '.join(missing)}")
    return data
