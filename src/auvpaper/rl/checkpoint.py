"""Checkpoint files: ``torch.save`` of plain dicts of tensors and numbers, loaded with
``weights_only=True`` (no arbitrary code runs on load), written atomically; ``load_arrays``
reads them as NumPy arrays without torch (for the jobs that only play episodes)."""

from __future__ import annotations

import collections
import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from auvpaper.io import atomic_path


class CheckpointError(ValueError):
    """A checkpoint file is missing, unreadable or lacks an expected entry."""


def to_storable(value: Any) -> Any:
    """NumPy arrays become tensors (uint64 stored as int64 bits), recursively."""
    import torch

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
    """Inverse of ``to_storable`` (tensors back to NumPy arrays when ``numpy``); on what
    ``load_arrays`` read (arrays already), the same result."""
    if isinstance(value, dict):
        if set(value) == {"__uint64__"}:
            bits = value["__uint64__"]
            return np.asarray(bits if isinstance(bits, np.ndarray) else bits.numpy()).view(
                np.uint64).copy()
        return {k: from_storable(v, numpy) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(from_storable(v, numpy) for v in value)
    if numpy and type(value).__module__.startswith("torch"):  # a tensor (torch loaded)
        return value.numpy().copy()
    return value


def save(path: str | os.PathLike, payload: dict) -> None:
    import torch

    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load(path: str | os.PathLike, required: tuple[str, ...] = ()) -> dict:
    """Load a checkpoint; errors name the file and the missing entry."""
    path = _existing(path)
    import torch

    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for corrupt files
        raise CheckpointError(f"checkpoint {path} cannot be read: {exc}") from None
    return _checked(path, data, required)


def load_arrays(path: str | os.PathLike, required: tuple[str, ...] = ()) -> dict:
    """``load`` without torch: the same checkpoint with every tensor a NumPy array of the same
    dtype and shape. It reads torch's file format (a zip of one pickle and the tensors' raw
    storages) and allows only what ``torch.save`` writes for plain dicts of tensors, as
    ``weights_only`` does."""
    path = _existing(path)
    try:
        with zipfile.ZipFile(path) as archive:
            pickles = [n for n in archive.namelist() if n.endswith("/data.pkl")]
            if len(pickles) != 1:
                raise ValueError("not a torch.save file (no data.pkl)")
            prefix = pickles[0][: -len("data.pkl")]
            order = archive.read(prefix + "byteorder").decode() if (
                prefix + "byteorder") in archive.namelist() else "little"
            with archive.open(pickles[0]) as handle:
                data = _ArrayUnpickler(handle, archive, prefix, order).load()
    except Exception as exc:  # a corrupt zip, pickle or storage: several types
        raise CheckpointError(f"checkpoint {path} cannot be read: {exc}") from None
    return _checked(path, data, required)


def _existing(path: str | os.PathLike) -> Path:
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint {path} does not exist")
    return path


def _checked(path: Path, data: Any, required: tuple[str, ...]) -> dict:
    if not isinstance(data, dict):
        raise CheckpointError(f"checkpoint {path} does not hold a dict")
    missing = [k for k in required if k not in data]
    if missing:
        raise CheckpointError(f"checkpoint {path} lacks {', '.join(missing)}")
    return data


# torch's storage classes -> NumPy dtypes (those our checkpoints hold; others are refused)
_STORAGES = {"FloatStorage": np.float32, "DoubleStorage": np.float64, "HalfStorage": np.float16,
             "LongStorage": np.int64, "IntStorage": np.int32, "ShortStorage": np.int16,
             "CharStorage": np.int8, "ByteStorage": np.uint8, "BoolStorage": np.bool_}


class _Storage(str):
    """The name of a torch storage class, as the pickle refers to it."""


def _rebuild_tensor(storage: np.ndarray, offset: int, size: tuple, stride: tuple, *_):
    """torch._utils._rebuild_tensor_v2 for a NumPy storage: a copy of the strided view."""
    item = storage.itemsize
    view = np.lib.stride_tricks.as_strided(storage[offset:], shape=tuple(size),
                                           strides=tuple(s * item for s in stride))
    return view.copy()


class _ArrayUnpickler(pickle.Unpickler):
    """The checkpoint's pickle with tensors rebuilt as NumPy arrays from the zip's storages."""

    def __init__(self, handle, archive: zipfile.ZipFile, prefix: str, byteorder: str) -> None:
        super().__init__(handle)
        self.archive, self.prefix = archive, prefix
        self.endian = "<" if byteorder == "little" else ">"
        self.storages: dict[str, np.ndarray] = {}

    def find_class(self, module: str, name: str):
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return _rebuild_tensor
        if (module, name) == ("collections", "OrderedDict"):
            return collections.OrderedDict
        if module == "torch" and name in _STORAGES:
            return _Storage(name)
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a checkpoint")

    def persistent_load(self, pid):
        kind, storage, key, _location, _numel = pid
        if kind != "storage" or not isinstance(storage, _Storage):
            raise pickle.UnpicklingError(f"unsupported storage {pid!r}")
        if key not in self.storages:
            dtype = np.dtype(_STORAGES[storage]).newbyteorder(self.endian)
            raw = self.archive.read(f"{self.prefix}data/{key}")
            self.storages[key] = np.frombuffer(raw, dtype=dtype).astype(dtype.newbyteorder("="))
        return self.storages[key]
