"""The package code a pipeline script runs, and a digest of it (the rules' ``code`` rerun param).

A rule's job executes its script and every ``auvpaper`` module the script imports, transitively.
Snakemake tracks the script itself (by mtime) but not the package, so every rule passes
``code_digest(script)`` as a param: an edit to any module its job runs changes the param and
reruns the rule (Snakemake's params rerun trigger), and an edit elsewhere reruns nothing.

The digest is of each module's syntax tree with docstrings dropped (``ast.unparse``), so comments,
docstrings and formatting do not count: they cannot change a result, and a rerun of the study for
a typo would teach users to switch the trigger off. Imports are found statically, wherever they
are in a module (function-level imports included), so the set errs on the side of rerunning.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

PACKAGE = "auvpaper"
PACKAGE_DIR = Path(__file__).resolve().parent.parent  # src/auvpaper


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


@functools.cache
def _analyse(text: str, path: Path, root: Path) -> tuple[frozenset[str], str]:
    """One parse of a file's ``text`` (cached by content: a file edited in-process is re-read)."""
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


def package_modules(script: str | Path, root: Path = PACKAGE_DIR) -> list[Path]:
    """Every package source file that running ``script`` executes, sorted."""
    seen: set[Path] = set()
    todo = [Path(script)]
    while todo:
        path = todo.pop()
        for name in _module(path, root)[0]:
            for module in _with_parents(name):
                found = _module_file(module, root)
                if found is not None and found not in seen:
                    seen.add(found)
                    todo.append(found)
    return sorted(seen)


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
    h = hashlib.sha256()
    for path in [script, *package_modules(script, root)]:
        name = path.name if path == script else str(path.relative_to(root))
        h.update(f"{name}\0{_module(path, root)[1]}\n".encode())
    return h.hexdigest()[:16]


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``; ``platform.processor()`` elsewhere): part of
    the record, since another CPU kind's floating-point path gives another draw of the study."""
    import platform

    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"
