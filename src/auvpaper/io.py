"""Atomic file writes (write to a temporary file beside the target, then rename over it), and
the folder where the package keeps what it can compute again (compiled kernels, code digests)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path (same folder, same suffix) that replaces ``path`` on success.

    An exception, or an interrupted run, leaves the old file (or none) and no partial one.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def cache_root() -> Path:
    """``$NUMBA_CACHE_DIR``, else ``$XDG_CACHE_HOME/auvpaper``, else ``~/.cache/auvpaper``."""
    return Path(os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache"), "auvpaper"))


def write_text(path: str | os.PathLike, text: str) -> None:
    """Atomically write a text file."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_csv(frame, path: str | os.PathLike, **kw) -> None:
    """Atomically write a pandas DataFrame as CSV: no index, floats to 6 significant digits
    (the project's tables); ``kw`` overrides or extends ``DataFrame.to_csv``'s arguments."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, **{"index": False, "float_format": "%.6g", **kw})


@contextlib.contextmanager
def redirect_output(log_path: str | os.PathLike | None) -> Iterator[None]:
    """Send stdout, stderr and ``logging`` to ``log_path`` (a rule's log); no-op for None."""
    import logging

    if log_path is None:
        yield
        return
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w", buffering=1) as log:
        handler = logging.StreamHandler(log)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
            try:
                yield
            except BaseException:
                import traceback

                traceback.print_exc(file=log)
                raise
            finally:
                root.removeHandler(handler)
