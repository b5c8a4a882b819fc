"""The package code a pipeline script runs, and a digest of it (the rules' ``code`` rerun param).

A rule's job executes its script and every ``auvpaper`` module the script imports, transitively.
Snakemake tracks the script itself (by mtime) but not the package, so every rule passes
``code_digest(script)`` as a param: an edit to any module its job runs changes the param and
reruns the rule (Snakemake's params rerun trigger), and an edit elsewhere reruns nothing.

The digest is of each module's syntax tree with docstrings dropped (``ast.unparse``), so comments,
docstrings and formatting do not count: they cannot change a result, and a rerun of the study for
a typo would teach users to switch the trigger off. Imports are found statically, wherever they
are in a module (function-level imports included), so the set errs on the side of rerunning.

Each file's parse (its imports and code digest) is kept on disk by a hash of its path and text
(``cache_root() / "rerun-digests.json"``): every `snakemake` command reads the workflow, and
parsing the package's ~120 files again took ~1.6 s of its ~5.6 s (CHANGELOG.md).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import json
import os
import sys
from pathlib import Path

from auvpaper.config import ConfigError
from auvpaper.io import cache_root, write_text

PACKAGE = "auvpaper"
PACKAGE_DIR = Path(__file__).resolve().parent.parent  # src/auvpaper
PARSE_CACHE_ENTRIES = 5000  # files' parses kept on disk (the oldest dropped beyond)
_parses: dict | None = None  # the on-disk parses, loaded once per process
_new_parses = False  # a parse this process added to them


def _module_file(name: str, root: Path) -> Path | None:
    """The source file of module ``name`` (``auvpaper.rl.ppo``) under ``root``, or None."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = root.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = [PACKAGE, *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _with_parents(name: str) -> list[str]:
    """``auvpaper.rl.ppo`` and the packages importing it runs: auvpaper, auvpaper.rl."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]


def _module(path: Path, root: Path) -> tuple[frozenset[str], str]:
    """The package modules ``path`` imports and the digest of its code."""
    return _analyse(path.read_text(), path, root)


def _parse_cache_path() -> Path:
    return cache_root() / "rerun-digests.json"


def _disk_parses() -> dict:
    """The parses on disk: hash of (Python version, place, text) -> [imports, digest]."""
    global _parses
    if _parses is None:
        try:
            _parses = json.loads(_parse_cache_path().read_text())
        except (OSError, ValueError):  # none yet, or unreadable: parse again
            _parses = {}
        if not isinstance(_parses, dict):  # not a cache of ours: parse again
            _parses = {}
    return _parses


def _save_parses() -> None:
    """Write the parses back if this process added one (atomically: jobs share the file)."""
    global _new_parses
    if not _new_parses:
        return
    parses = _disk_parses()
    for key in list(parses)[:max(0, len(parses) - PARSE_CACHE_ENTRIES)]:
        del parses[key]
    try:
        write_text(_parse_cache_path(), json.dumps(parses))
        _new_parses = False
    except OSError:  # a read-only cache folder costs time, not correctness
        pass


@functools.cache
def _analyse(text: str, path: Path, root: Path) -> tuple[frozenset[str], str]:
    """A file's imports and code digest (cached by content: a file edited in-process is
    re-read), from the parses on disk when they have it. The key holds the file's place in
    the package (its path under ``root``; a script's name), not where the package lies, which
    the parse does not depend on: a copy of the package (a test's) reuses the parses."""
    global _new_parses
    place = path.relative_to(root).as_posix() if path.is_relative_to(root) else f"/{path.name}"
    key = hashlib.sha256(f"{sys.version}\0{place}\0{text}".encode()).hexdigest()
    parses = _disk_parses()
    if key in parses:
        imports, digest = parses.pop(key)  # re-inserted below: the oldest are dropped first
        parses[key] = [imports, digest]
        return frozenset(imports), digest
    imports, digest = _parse(text, path, root)
    parses[key] = [sorted(imports), digest]
    _new_parses = True
    return imports, digest


def _parse(text: str, path: Path, root: Path) -> tuple[frozenset[str], str]:
    """One parse of a file's ``text``: the package modules it imports, its code's digest."""
    try:
        tree = ast.parse(text, filename=str(path))
    except SyntaxError as exc:
        raise SyntaxError(f"{path}: cannot be parsed for the rerun digest: {exc.msg}") from exc
    imports = frozenset(_imported_names(tree, path, root))
    code = ast.unparse(_without_docstrings(tree))
    return imports, hashlib.sha256(code.encode()).hexdigest()


def _imported_names(tree: ast.Module, path: Path, root: Path) -> set[str]:
    """Package modules that ``tree`` (of ``path``) imports: absolute or relative, anywhere."""
    is_package = path.name == "__init__.py"
    here = _module_name(path, root).split(".") if path.is_relative_to(root) else []
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + is_package]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.add(module)
            # ``from auvpaper.rl import ppo`` imports a module; ``from ... import f`` a name
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return {n for n in names if n.split(".")[0] == PACKAGE}


def _tree_state(root: Path) -> tuple:
    """Every source file under ``root`` with its size and mtime (ns): the key of the cached
    import graph, so an edit (in this process or another) rebuilds it."""
    state = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if name.endswith(".py"):
                st = os.stat(os.path.join(folder, name))
                state.append((folder, name, st.st_size, st.st_mtime_ns))
    return tuple(state)


@functools.cache
def _import_graph(root: Path, state: tuple) -> dict[Path, frozenset[Path]]:
    """Each package file under ``root`` -> the package files importing it runs (its imports
    and their parent packages), for the tree ``state``."""
    graph = {path: _imported_files(path, root)
             for path in (Path(folder) / name for folder, name, _, _ in state)}
    _save_parses()
    return graph


def _imported_files(path: Path, root: Path) -> frozenset[Path]:
    """The package files that ``path``'s imports run directly (parents included)."""
    found = (_module_file(module, root) for name in _module(path, root)[0]
             for module in _with_parents(name))
    return frozenset(f for f in found if f is not None)


def package_modules(script: str | Path, root: Path = PACKAGE_DIR) -> list[Path]:
    """Every package source file that running ``script`` executes, sorted. The package's
    import graph is built once per state of its files (a workflow asks for ~50 scripts'
    digests, ~470 times: walking the imports each time took 18 s of a 30 s dry run)."""
    return _reachable(Path(script), root, _tree_state(root))


def _reachable(script: Path, root: Path, state: tuple) -> list[Path]:
    """``package_modules`` for the tree ``state`` (every file reached lies under ``root``)."""
    graph = _import_graph(root, state)
    seen: set[Path] = set()
    todo = list(_imported_files(script, root))
    while todo:
        path = todo.pop()
        if path not in seen:
            seen.add(path)
            todo.extend(graph.get(path, ()))
    return sorted(seen)


def plugin_source(kind: str) -> Path:
    """The file that defines a plug-in method kind's trainer (``file.py:function`` or an
    importable ``module:function``; auvpaper.rl.methods), for its code digest."""
    target, _, _ = kind.rpartition(":")
    if target.endswith(".py"):
        return Path(target)
    spec = importlib.util.find_spec(target)
    if spec is None or spec.origin is None:
        raise ConfigError(f"method kind {kind!r}: module {target!r} is not importable")
    return Path(spec.origin)


def _without_docstrings(tree: ast.Module) -> ast.Module:
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                node.body = body[1:] or [ast.Pass()]
    return tree


def code_digest(script: str | Path, root: Path = PACKAGE_DIR) -> str:
    """One digest of ``script`` and the package modules it runs (16 hex digits): the ``code``
    param of the rule that runs ``script``."""
    script = Path(script)
    if not script.is_file():
        raise FileNotFoundError(f"{script}: no such script (a rule's code digest)")
    st = script.stat()
    return _code_digest(script, (st.st_size, st.st_mtime_ns), root, _tree_state(root))


@functools.cache
def workflow_code_digest(script: str | Path) -> str:
    """``code_digest`` once per script and process: the workflow asks for each script's digest
    in every study module it loads (~300 times a parse), and each call would walk the package's
    files again. A file edited while Snakemake reads the workflow counts from its next command."""
    return code_digest(script)


@functools.cache
def _code_digest(script: Path, script_state: tuple, root: Path, state: tuple) -> str:
    """``code_digest`` for one state of the script and the package's files."""
    h = hashlib.sha256()
    for path in [script, *_reachable(script, root, state)]:
        name = path.name if path == script else str(path.relative_to(root))
        h.update(f"{name}\0{_module(path, root)[1]}\n".encode())
    _save_parses()
    return h.hexdigest()[:16]


def _cpuinfo() -> dict[str, str]:
    """The first processor's fields of ``/proc/cpuinfo`` (empty where there is none)."""
    fields: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if not line.strip():
                break
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    return fields


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``; ``platform.processor()`` elsewhere): part of
    the record, since another CPU kind's floating-point path gives another draw of the study."""
    import platform

    return (_cpuinfo().get("model name") or platform.processor() or platform.machine()
            or "unknown CPU")


def cpu_kind() -> str:
    """The CPU's name with its family, model and widest vector extension (``/proc/cpuinfo``),
    which tell the generation where the name alone ("AMD EPYC") does not."""
    fields = _cpuinfo()
    flags = set(fields.get("flags", "").split())
    vector = next((f for f in ("avx512f", "avx2", "avx") if f in flags), "")
    extra = [f"family {fields['cpu family']} model {fields['model']}"
             if "cpu family" in fields and "model" in fields else "", vector]
    extra = [e for e in extra if e]
    return cpu_name() + (f" ({', '.join(extra)})" if extra else "")
